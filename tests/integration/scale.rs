//! Scale-out with real processes: static shards, dynamic claims with leases, the gather
//! step, a real single-node Slurm, and the Kubernetes recipe's contract.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::{files_below, item_outputs, node_records, scratch, succeed, symflow};

/// 30 generated meshes (tori and capsules of 240–1 000 vertices), distinct content.
fn thirty_meshes() -> Vec<String> {
    let mut v: Vec<String> = (20..35).map(|n| format!("builtin:torus:{n}")).collect();
    v.extend((16..31).map(|n| format!("builtin:capsule:{n}")));
    v
}

/// A smaller spectrum for the tests of the schedule (shards, claims), where what matters is
/// which process computes which key, not the symmetries: 60 eigenpairs, 40 for the embedding
/// and the WKS. The thirty meshes then take 11 s instead of 38 s (release, one thread).
const LIGHT: [&str; 6] = [
    "--set",
    "spec.k=60",
    "--set",
    "bdm.k=Some(40)",
    "--set",
    "wks.k=Some(40)",
];

/// `LIGHT`, then `more`.
fn light<'a>(more: &[&'a str]) -> Vec<&'a str> {
    LIGHT.iter().chain(more).copied().collect()
}

fn run_args(c: &mut Command, items: &[String], out: &Path, cache: &Path) {
    c.args(["--threads", "1", "run", "default"])
        .args(items)
        .arg("--out")
        .arg(out)
        .arg("--cache")
        .arg(cache);
}

fn spawn(items: &[String], out: &Path, cache: &Path, extra: &[&str]) -> Child {
    let mut c = symflow();
    run_args(&mut c, items, out, cache);
    c.args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn symflow")
}

/// Shards 0/3, 1/3 and 2/3 of `items`, started at once on one store (`LIGHT`, quiet).
fn three_shards(items: &[String], out: &Path, cache: &Path) -> Vec<Child> {
    (0..3)
        .map(|i| {
            spawn(
                items,
                out,
                cache,
                &light(&["-q", "--shard", &format!("{i}/3")]),
            )
        })
        .collect()
}

/// The single-process reference run (one thread, like every shard: outputs are bit-identical
/// for a given thread count), with `extra` arguments.
fn reference(dir: &Path, items: &[String], extra: &[&str]) -> PathBuf {
    let out = dir.join("single");
    let mut c = symflow();
    run_args(&mut c, items, &out, &dir.join("cache-single"));
    succeed(c.args(extra).arg("-q"));
    out
}

fn read(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .unwrap()
}

/// The checkpoint keys in a store (`<kind>/<xx>/<key>.bin`).
fn stored_keys(cache: &Path) -> BTreeSet<String> {
    files_below(cache)
        .into_iter()
        .filter_map(|p| {
            let n = p.file_name()?.to_str()?;
            n.strip_suffix(".bin")
                .filter(|k| !k.starts_with('.'))
                .map(String::from)
        })
        .collect()
}

fn assert_no_temp_files(dirs: &[&Path]) {
    for d in dirs {
        let temps: Vec<PathBuf> = files_below(d)
            .into_iter()
            .filter(|p| {
                let n = p.file_name().unwrap().to_string_lossy();
                n.contains(".tmp-") || n.starts_with(".probe-") || n.contains(".stale-")
            })
            .collect();
        assert!(temps.is_empty(), "temp files left: {temps:?}");
    }
}

/// The gathered run equals the single-process run: item outputs and the batch symmetry space
/// byte for byte, and the same key per (item, node).
fn assert_same_as_reference(out: &Path, single: &Path) {
    succeed(symflow().arg("-q").arg("merge").arg(out));
    // The claim files are the schedule's, not outputs.
    let items_only = |d: &Path| -> Vec<(PathBuf, Vec<u8>)> {
        item_outputs(d)
            .into_iter()
            .filter(|(p, _)| !p.starts_with("claims"))
            .collect()
    };
    let (a, b) = (items_only(out), items_only(single));
    assert_eq!(a.len(), b.len(), "item files");
    for ((pa, ba), (pb, bb)) in a.iter().zip(&b) {
        assert_eq!(pa, pb);
        assert!(
            ba == bb,
            "{} differs from the single-process run",
            pa.display()
        );
    }
    assert_eq!(
        std::fs::read(out.join("symmetry-space.json")).unwrap(),
        std::fs::read(single.join("symmetry-space.json")).unwrap()
    );
    let keys = |m: &serde_json::Value| -> BTreeSet<(String, String, String)> {
        node_records(m)
            .into_iter()
            .map(|(i, n, _, k)| (i, n, k))
            .collect()
    };
    assert_eq!(
        keys(&read(&out.join("run.json"))),
        keys(&read(&single.join("run.json")))
    );
}

/// Waits for `child` to end, at most 3 minutes (a process waiting for a claim nobody takes over
/// would otherwise hang the suite): its output, or a test failure naming `what`.
fn finish(mut child: Child, what: &str) -> std::process::Output {
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            let o = child.wait_with_output().unwrap();
            panic!(
                "{what} did not end in 3 min:\n{}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Waits for `path` (a trace) to hold at least `rows` rows, while `child` runs.
fn wait_for_rows(child: &mut Child, path: &Path, rows: usize) {
    let t0 = Instant::now();
    loop {
        let n = std::fs::read_to_string(path).map_or(0, |t| t.lines().count().saturating_sub(1));
        if n >= rows {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the process ended before {rows} rows of {}",
            path.display()
        );
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no progress in {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn three_shards_compute_every_key_once_and_a_killed_shard_recomputes_only_its_missing_keys() {
    let dir = scratch("scale", "shards");
    let items = thirty_meshes();
    let single = reference(&dir, &items, &LIGHT);

    // Three shards at once on one store.
    let (out, cache) = (dir.join("out"), dir.join("cache"));
    let kids = three_shards(&items, &out, &cache);
    for k in kids {
        let o = finish(k, "a shard");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let mut computed: BTreeMap<String, usize> = BTreeMap::new();
    let mut owners: BTreeMap<String, usize> = BTreeMap::new();
    for i in 0..3 {
        let m = read(&out.join(format!("run.shard-{i}.json")));
        assert_eq!(m["part"]["index"], i);
        for (item, _, status, key) in node_records(&m) {
            assert_eq!(status, "computed", "cold store: {item}");
            *computed.entry(key).or_default() += 1;
            owners.entry(item).or_insert(i);
        }
    }
    assert_eq!(owners.len(), 30, "every item in some shard");
    assert!(
        (0..3).all(|i| owners.values().any(|&o| o == i)),
        "every shard got items: {owners:?}"
    );
    assert!(
        computed.values().all(|&n| n == 1),
        "a key was computed twice"
    );
    assert_eq!(
        computed.keys().cloned().collect::<BTreeSet<_>>(),
        stored_keys(&cache)
    );
    assert_same_as_reference(&out, &single);
    assert_no_temp_files(&[&out, &cache]);

    // Again, cold, with shard 1 killed (SIGKILL) part-way; then only shard 1 is rerun.
    let (out, cache) = (dir.join("out-kill"), dir.join("cache-kill"));
    let mut kids = three_shards(&items, &out, &cache);
    wait_for_rows(&mut kids[1], &out.join("trace.shard-1.tsv"), 12);
    kids[1].kill().unwrap();
    let _ = kids[1].wait();
    for (i, k) in kids.into_iter().enumerate() {
        if i != 1 {
            let o = k.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
    }
    let merge = symflow().arg("merge").arg(&out).output().unwrap();
    assert!(
        !merge.status.success(),
        "a killed shard's items are missing: merge must refuse"
    );
    let before = stored_keys(&cache);
    let rerun = spawn(&items, &out, &cache, &light(&["-q", "--shard", "1/3"]))
        .wait_with_output()
        .unwrap();
    assert!(
        rerun.status.success(),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    let m = read(&out.join("run.shard-1.json"));
    let (mut hits, mut recomputed) = (0, 0);
    for (item, node, status, key) in node_records(&m) {
        let had = before.contains(&key);
        match status.as_str() {
            "cached" => assert!(had, "{item}/{node} was cached without a checkpoint"),
            "computed" => assert!(!had, "{item}/{node} was recomputed although checkpointed"),
            s => panic!("{item}/{node}: {s}"),
        }
        if had {
            hits += 1
        } else {
            recomputed += 1
        }
    }
    assert!(
        hits > 0 && recomputed > 0,
        "killed part-way: {hits} reused, {recomputed} recomputed"
    );
    assert_same_as_reference(&out, &single);
    assert_no_temp_files(&[&out, &cache]);
}

#[test]
fn four_claiming_processes_do_every_item_once_and_take_over_a_killed_ones_claims() {
    let dir = scratch("scale", "claims");
    let items = thirty_meshes();
    let single = reference(&dir, &items, &LIGHT);
    let (out, cache) = (dir.join("out"), dir.join("cache"));
    // A lease of 5 s: renewed every 1.25 s, so that a live process starved of CPU by the
    // other tests (2 cores, debug builds) is not taken for dead.
    let claim = |w: &str| {
        spawn(
            &items,
            &out,
            &cache,
            &light(&["--schedule", "claim", "--lease", "5s", "--worker", w]),
        )
    };
    let mut kids: Vec<Child> = (0..4).map(|i| claim(&format!("w{i}"))).collect();
    // Kill w3 while it holds a running claim (its trace shows a started item's stages).
    wait_for_rows(&mut kids[3], &out.join("trace.claim-w3.tsv"), 2);
    let dead = kids[3].id();
    kids[3].kill().unwrap();
    let _ = kids[3].wait();
    let held_by_dead: Vec<String> = files_below(&out.join("claims"))
        .iter()
        .filter(|p| {
            p.extension().is_some_and(|e| e == "claim")
                && !p.file_name().unwrap().to_string_lossy().starts_with('.')
        })
        .filter_map(|p| {
            let c = read(p);
            (c["state"] == "running" && c["owner"].as_str()?.contains(&format!("-{dead}-")))
                .then(|| p.file_stem().unwrap().to_string_lossy().to_string())
        })
        .collect();
    assert!(!held_by_dead.is_empty(), "the killed process held no claim");
    let mut logs = String::new();
    for k in kids.into_iter().take(3) {
        let o = finish(k, "a claiming process");
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{err}");
        logs.push_str(&err);
    }
    assert!(
        logs.contains("taking over the claim of") && logs.contains(&format!("-{dead}-")),
        "the dead process's claims were not taken over:\n{logs}"
    );
    // Every item is finished in exactly one manifest, or, finished by the killed process
    // too, reused from its checkpoints; no key was computed twice.
    let mut finished: BTreeMap<String, usize> = BTreeMap::new();
    let mut computed: BTreeMap<String, usize> = BTreeMap::new();
    for w in 0..4 {
        let Ok(bytes) = std::fs::read(out.join(format!("run.claim-w{w}.json"))) else {
            assert_eq!(w, 3, "a live worker wrote no manifest");
            continue;
        };
        let m: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        for it in m["items"].as_array().unwrap() {
            if it["finished_at"].is_f64() {
                *finished
                    .entry(it["item"].as_str().unwrap().into())
                    .or_default() += 1;
            }
        }
        for (_, _, status, key) in node_records(&m) {
            if status == "computed" {
                *computed.entry(key).or_default() += 1;
            }
        }
    }
    assert_eq!(finished.len(), 30, "{finished:?}");
    let twice: Vec<_> = computed.iter().filter(|(_, &n)| n > 1).collect();
    assert!(twice.is_empty(), "computed twice: {twice:?}");
    for name in &held_by_dead {
        let c = read(&out.join("claims").join(format!("{name}.claim")));
        assert_eq!(c["state"], "done", "{name}");
        assert!(
            !c["owner"].as_str().unwrap().contains(&format!("-{dead}-")),
            "{name} not taken over"
        );
    }
    assert_same_as_reference(&out, &single);
    assert_no_temp_files(&[&out, &cache]);
}

#[test]
fn bad_shards_and_mismatched_merges_are_usage_errors_that_write_nothing() {
    let dir = scratch("scale", "bad");
    let out = dir.join("out");
    for bad in [
        vec!["--shard", "3/2"],
        vec!["--shard", "0/0"],
        vec!["--shard", "x/2"],
        vec!["--shard", "auto"],
        vec!["--shard", "1/2", "--shards", "2"],
        vec!["--shard", "0/2", "--schedule", "claim"],
        vec!["--schedule", "claim", "--lease", "0s"],
    ] {
        let mut c = symflow();
        run_args(
            &mut c,
            &["builtin:torus:20".into()],
            &out,
            &dir.join("cache"),
        );
        // `--shard auto` must not find a scheduler in the test's own environment.
        let o = c
            .args(&bad)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{bad:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            !String::from_utf8_lossy(&o.stderr).trim().is_empty(),
            "{bad:?}: no message"
        );
        assert!(!out.exists(), "{bad:?} wrote {}", out.display());
    }
    // Shards of two different pipelines (another k) in one folder.
    let cache = dir.join("cache");
    for (i, k) in [(0, "60"), (1, "80")] {
        let mut c = symflow();
        run_args(
            &mut c,
            &["builtin:torus:20".into(), "builtin:torus:22".into()],
            &out,
            &cache,
        );
        succeed(c.args([
            "-q",
            "--shard",
            &format!("{i}/2"),
            "--set",
            &format!("spec.k={k}"),
        ]));
    }
    let o = symflow().arg("merge").arg(&out).output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("different pipelines or params"));
    assert!(!out.join("run.json").exists() && !out.join("trace.tsv").exists());
    // No parts at all.
    let o = symflow()
        .arg("merge")
        .arg(dir.join("nothing"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_kubernetes_indexed_job_runs_its_shards_with_the_variables_kubernetes_sets() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cluster");
    let job: serde_json::Value = serde_yaml_ng::from_str(
        &std::fs::read_to_string(root.join("symflow-indexed-job.yaml")).unwrap(),
    )
    .unwrap();
    assert_eq!(job["apiVersion"], "batch/v1");
    assert_eq!(job["kind"], "Job");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let n = spec["completions"].as_u64().unwrap();
    assert_eq!(spec["template"]["spec"]["restartPolicy"], "Never");
    let c = &spec["template"]["spec"]["containers"][0];
    let env: BTreeMap<String, String> = c["env"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["name"].as_str().unwrap().into(),
                e["value"].as_str().unwrap().into(),
            )
        })
        .collect();
    assert_eq!(
        env["SYMFLOW_SHARDS"],
        n.to_string(),
        "the shard count is the completions"
    );
    let mount = c["volumeMounts"][0]["mountPath"].as_str().unwrap();
    let volume = &spec["template"]["spec"]["volumes"][0];
    assert_eq!(volume["name"], c["volumeMounts"][0]["name"]);
    assert!(
        volume["persistentVolumeClaim"]["claimName"].is_string(),
        "a shared volume"
    );
    let merge: serde_json::Value = serde_yaml_ng::from_str(
        &std::fs::read_to_string(root.join("symflow-merge-job.yaml")).unwrap(),
    )
    .unwrap();
    let mc = &merge["spec"]["template"]["spec"]["containers"][0];
    assert_eq!(
        merge["spec"]["template"]["spec"]["volumes"],
        spec["template"]["spec"]["volumes"]
    );

    // Run the container's command as Kubernetes would: one process per index with
    // JOB_COMPLETION_INDEX set, the shared mount replaced by a scratch folder; then the merge
    // Job's command. Meshes: the job reads `<mount>/meshes`.
    let dir = scratch("scale", "k8s");
    let meshes = dir.join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    for (i, n) in [20u32, 22, 24, 26, 28].into_iter().enumerate() {
        let m = symflow_stages::shapes::torus(1.0, 0.4, n, n / 2);
        let mut f = std::fs::File::create(meshes.join(format!("t{i}.off"))).unwrap();
        symflow_stages::mesh::write_off(&m, &mut f).unwrap();
    }
    let subst = |a: &serde_json::Value| a.as_str().unwrap().replace(mount, dir.to_str().unwrap());
    let args: Vec<String> = c["args"].as_array().unwrap().iter().map(subst).collect();
    assert_eq!(c["command"][0], "symflow");
    let kids: Vec<Child> = (0..n)
        .map(|i| {
            let mut p = symflow();
            p.args(&args)
                .arg("-q")
                .envs(&env)
                .env("JOB_COMPLETION_INDEX", i.to_string())
                .env_remove("SLURM_ARRAY_TASK_ID")
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for k in kids {
        let o = k.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let out = dir.join("run");
    for i in 0..n {
        assert!(
            out.join(format!("run.shard-{i}.json")).exists(),
            "index {i} wrote no manifest"
        );
    }
    // `export` (as `eval` and `report`) on the sharded folder gathers by itself.
    assert!(!out.join("run.json").exists());
    let evals = succeed(
        symflow()
            .arg("export")
            .arg(&out)
            .arg("--cache")
            .arg(dir.join("cache"))
            .args(["--item", "t0", "--node", "spec", "--what", "evals"]),
    );
    assert_eq!(
        String::from_utf8_lossy(&evals.stdout).lines().count(),
        symflow::stages::detect::SPECTRUM_K,
        "the default pipeline's eigenvalues"
    );
    assert!(out.join("run.json").exists() && out.join("symmetry-space.json").exists());
    let margs: Vec<String> = mc["args"].as_array().unwrap().iter().map(subst).collect();
    succeed(symflow().args(&margs));
    let run = read(&out.join("run.json"));
    assert_eq!(run["items"].as_array().unwrap().len(), 5);
}

#[test]
fn a_slurm_job_array_and_its_dependent_merge_match_one_process() {
    if Command::new("slurmctld").arg("-V").output().is_err()
        && !Path::new("/usr/sbin/slurmctld").exists()
    {
        assert!(
            std::env::var("SYMFLOW_REQUIRE_SLURM").is_err(),
            "SYMFLOW_REQUIRE_SLURM is set but Slurm is not installed (apt-get install slurm-wlm munge)"
        );
        eprintln!("SKIPPED a_slurm_job_array…: no slurmctld (apt-get install slurm-wlm munge)");
        return;
    }
    let dir = scratch("scale", "slurm");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join("tests/slurm/single-node.sh");
    let cluster = dir.join("cluster");
    // A port of this test's own, so that another Slurm on the machine does not answer.
    let port = 20000 + std::process::id() % 20000;
    let start = Command::new("bash")
        .arg(&script)
        .arg("start")
        .arg(&cluster)
        .env("SYMFLOW_SLURM_PORT", port.to_string())
        .output()
        .unwrap();
    assert!(
        start.status.success(),
        "the single-node Slurm did not start:\n{}",
        String::from_utf8_lossy(&start.stderr)
    );
    let stop = || {
        let _ = Command::new("bash")
            .arg(&script)
            .arg("stop")
            .arg(&cluster)
            .output();
    };
    let conf = cluster.join("slurm.conf");
    let items: Vec<String> = thirty_meshes().into_iter().step_by(3).collect();
    let single = reference(&dir, &items, &[]);
    let out = dir.join("out");
    let sbatch = |args: &[&str]| -> String {
        let o = Command::new("sbatch")
            .env("SLURM_CONF", &conf)
            .env("SYMFLOW", env!("CARGO_BIN_EXE_symflow"))
            .env("SYMFLOW_SHARDS", "3")
            .env("INPUTS", items.join(" "))
            .env("OUT", &out)
            .env("CACHE", dir.join("cache"))
            .current_dir(&dir)
            .args(["--parsable", "--cpus-per-task=1", "--export=ALL"])
            .args(args)
            .output()
            .unwrap();
        if !o.status.success() {
            stop();
            panic!("sbatch {args:?}: {}", String::from_utf8_lossy(&o.stderr));
        }
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    let array = sbatch(&[
        "--array=0-2",
        root.join("docs/cluster/symflow-array.sbatch")
            .to_str()
            .unwrap(),
    ]);
    let merge = sbatch(&[
        &format!("--dependency=afterok:{array}"),
        root.join("docs/cluster/symflow-merge.sbatch")
            .to_str()
            .unwrap(),
    ]);
    let t0 = Instant::now();
    loop {
        let q = Command::new("squeue")
            .env("SLURM_CONF", &conf)
            .args(["-h", "-o", "%i %T"])
            .output()
            .unwrap();
        if String::from_utf8_lossy(&q.stdout).trim().is_empty() {
            break;
        }
        if t0.elapsed() > Duration::from_secs(300) {
            stop();
            panic!(
                "the jobs did not finish in 5 min:\n{}",
                String::from_utf8_lossy(&q.stdout)
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    stop();
    let log =
        std::fs::read_to_string(dir.join(format!("symflow-merge-{merge}.log"))).unwrap_or_default();
    assert!(
        log.contains("merged 3 parts"),
        "the merge job did not run after the array:\n{log}"
    );
    for i in 0..3 {
        let task_log =
            std::fs::read_to_string(dir.join(format!("symflow-{array}_{i}.log"))).unwrap();
        assert!(
            out.join(format!("run.shard-{i}.json")).exists(),
            "task {i}:\n{task_log}"
        );
    }
    assert_same_as_reference(&out, &single);
}

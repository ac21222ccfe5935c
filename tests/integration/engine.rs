//! The pipeline engine through the real binary: resume, swap, crash safety, corruption,
//! concurrent processes, plan errors.

use std::path::{Path, PathBuf};

use crate::support::{
    eigs_pipeline, files_below, item_outputs, json_vec, node_records, run_cmd, succeed, symflow,
};
use std::process::{Command, Output};

fn scratch(name: &str) -> crate::support::Scratch {
    crate::support::scratch("engine", name)
}

pub(crate) fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const ITEMS: &[&str] = &[
    "builtin:icosphere:3",
    "builtin:torus:24",
    "builtin:capsule:16",
];

pub(crate) fn run(pipe: &Path, out: &Path, cache: &Path, extra: &[&str]) -> Output {
    let mut c = run_cmd(pipe, ITEMS, out, cache);
    c.args(extra);
    c.output().unwrap()
}

/// Per (item, node) status from run.json.
fn statuses(out: &Path) -> Vec<(String, String, String)> {
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
    let mut rows: Vec<_> = node_records(&v)
        .into_iter()
        .map(|(item, node, status, _)| (item, node, status))
        .collect();
    rows.sort();
    rows
}

fn count(rows: &[(String, String, String)], node: &str, status: &str) -> usize {
    rows.iter()
        .filter(|(_, n, s)| n == node && s == status)
        .count()
}

#[test]
fn second_run_is_all_hits_with_identical_outputs_and_a_param_change_reruns_only_dependents() {
    let d = scratch("resume");
    let pipe = write(&d, "p.ron", &eigs_pipeline(12));
    let (out1, out2, out3, cache) = (d.join("o1"), d.join("o2"), d.join("o3"), d.join("cache"));
    let r = run(&pipe, &out1, &cache, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s1 = statuses(&out1);
    assert_eq!(count(&s1, "spec", "computed"), 3, "{s1:?}");
    assert!(out1
        .join("icosphere-3/spec.spectrum.eigenvalues.txt")
        .exists());
    let r = run(&pipe, &out2, &cache, &[]);
    assert!(r.status.success());
    let s2 = statuses(&out2);
    assert_eq!(s2.iter().filter(|r| r.2 == "cached").count(), 9, "{s2:?}");
    assert_eq!(item_outputs(&out1), item_outputs(&out2));
    // Swap one parameter: only `spec` recomputes.
    let r = run(&pipe, &out3, &cache, &["--set", "spec.k=10"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s3 = statuses(&out3);
    assert_eq!(
        (
            count(&s3, "mesh", "cached"),
            count(&s3, "ops", "cached"),
            count(&s3, "spec", "computed")
        ),
        (3, 3, 3),
        "{s3:?}"
    );
    let evals =
        std::fs::read_to_string(out3.join("torus-24/spec.spectrum.eigenvalues.txt")).unwrap();
    assert_eq!(evals.lines().count(), 10);
    // `plan` explains without running.
    let p = symflow()
        .arg("plan")
        .arg(&pipe)
        .args(ITEMS)
        .arg("--out")
        .arg(&out1)
        .arg("--cache")
        .arg(&cache)
        .args(["--set", "spec.k=11"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&p.stdout);
    assert!(
        text.contains("icosphere-3\tops\tlaplacian\thit\tvalid checkpoint"),
        "{text}"
    );
    assert!(
        text.contains("icosphere-3\tspec\teigs\trun\tparams changed (k: 12 -> 11)"),
        "{text}"
    );
    // --force recomputes a node.
    let r = run(&pipe, &d.join("o4"), &cache, &["--force", "ops"]);
    assert!(r.status.success());
    let s4 = statuses(&d.join("o4"));
    assert_eq!(
        (count(&s4, "ops", "computed"), count(&s4, "spec", "cached")),
        (3, 3),
        "early cutoff: same ops output, spec stays cached: {s4:?}"
    );
}

fn checkpoints(cache: &Path, kind: &str) -> Vec<PathBuf> {
    let mut v = Vec::new();
    let Ok(dirs) = std::fs::read_dir(cache.join(kind)) else {
        return v;
    };
    for d in dirs {
        for f in std::fs::read_dir(d.unwrap().path()).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|e| e == "bin") {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

/// The eigs pipeline (k = 12) written into `d`, run once over the items into `d/o1` with
/// the cache `d/cache`: `(pipeline, cache)`.
fn after_first_run(d: &Path) -> (PathBuf, PathBuf) {
    let pipe = write(d, "p.ron", &eigs_pipeline(12));
    let cache = d.join("cache");
    assert!(run(&pipe, &d.join("o1"), &cache, &[]).status.success());
    (pipe, cache)
}

#[test]
fn corrupt_checkpoints_are_recomputed_with_a_warning() {
    let d = scratch("corrupt");
    let (pipe, cache) = after_first_run(&d);
    let files = checkpoints(&cache, "eigs");
    assert_eq!(files.len(), 3);
    // Truncate one, flip a byte in another.
    let bytes = std::fs::read(&files[0]).unwrap();
    std::fs::write(&files[0], &bytes[..bytes.len() / 2]).unwrap();
    let mut bytes = std::fs::read(&files[1]).unwrap();
    let mid = bytes.len() - 100;
    bytes[mid] ^= 0x40;
    std::fs::write(&files[1], &bytes).unwrap();
    let r = run(&pipe, &d.join("o2"), &cache, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stderr = String::from_utf8_lossy(&r.stderr);
    for miss in [
        "is invalid (payload is",
        "is invalid (payload checksum mismatch)",
    ] {
        assert!(stderr.contains(miss), "no `{miss}`: {stderr}");
    }
    let s = statuses(&d.join("o2"));
    assert_eq!(
        (count(&s, "spec", "computed"), count(&s, "spec", "cached")),
        (2, 1),
        "{s:?}"
    );
    assert_eq!(item_outputs(&d.join("o1")), item_outputs(&d.join("o2")));
}

/// Items whose 60-eigenpair solves take long enough to be interrupted between them.
const SLOW_ITEMS: &[&str] = &[
    "builtin:icosphere:4",
    "builtin:icosphere:5",
    "builtin:torus:120",
    "builtin:capsule:96",
    "builtin:torus:140",
    "builtin:icosphere:3",
];

/// A scratch folder with the eigs pipeline at k = 60: `(dir, pipeline, out, cache)`.
fn slow_batch(name: &str) -> (crate::support::Scratch, PathBuf, PathBuf, PathBuf) {
    let d = scratch(name);
    let pipe = write(&d, "p.ron", &eigs_pipeline(60));
    let (out, cache) = (d.join("o"), d.join("cache"));
    (d, pipe, out, cache)
}

#[test]
fn sigkill_mid_batch_then_rerun_finishes_without_recomputing_finished_items() {
    let (_d, pipe, out, cache) = slow_batch("kill");
    let items = SLOW_ITEMS;
    let mut child = run_cmd(&pipe, items, &out, &cache)
        .args(["--jobs", "1", "--threads", "1"])
        .spawn()
        .unwrap();
    // Wait until at least one item is finished, then SIGKILL.
    let t0 = std::time::Instant::now();
    loop {
        let done = std::fs::read(out.join("run.json"))
            .ok()
            .map(|_| statuses(&out))
            .map_or(0, |s| count(&s, "spec", "computed"));
        if done >= 1 {
            break;
        }
        assert!(t0.elapsed().as_secs() < 120, "no item finished in time");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(!status.success());
    let before = statuses(&out);
    let finished: Vec<String> = before
        .iter()
        .filter(|(_, n, s)| n == "spec" && s == "computed")
        .map(|(i, _, _)| i.clone())
        .collect();
    assert!(
        !finished.is_empty() && finished.len() < items.len(),
        "{before:?}"
    );
    succeed(&mut run_cmd(&pipe, items, &out, &cache));
    let after = statuses(&out);
    for item in &finished {
        for node in ["mesh", "ops", "spec"] {
            assert!(
                after.contains(&(item.clone(), node.to_string(), "cached".to_string())),
                "{item}/{node} recomputed: {after:?}"
            );
        }
    }
    assert_eq!(
        count(&after, "spec", "cached") + count(&after, "spec", "computed"),
        items.len()
    );
    // No temp files left behind by the finished writes of the second run.
    let stray: Vec<PathBuf> = files_below(&cache)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".tmp-")
                && !p.to_string_lossy().contains(&format!("-{}-", child.id()))
        })
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn two_processes_share_one_cache() {
    let d = scratch("two");
    let pipe = write(&d, "p.ron", &eigs_pipeline(12));
    let cache = d.join("cache");
    let spawn = |out: &Path| {
        run_cmd(&pipe, ITEMS, out, &cache)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(&d.join("a")), spawn(&d.join("b")));
    let (ra, rb) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(
        ra.status.success() && rb.status.success(),
        "{} / {}",
        String::from_utf8_lossy(&ra.stderr),
        String::from_utf8_lossy(&rb.stderr)
    );
    assert_eq!(item_outputs(&d.join("a")), item_outputs(&d.join("b")));
    let r = run(&pipe, &d.join("c"), &cache, &[]);
    assert!(r.status.success());
    assert_eq!(
        statuses(&d.join("c"))
            .iter()
            .filter(|r| r.2 == "cached")
            .count(),
        9
    );
}

#[test]
fn keep_going_reports_failures_and_exits_1() {
    let d = scratch("fail");
    let pipe = write(&d, "p.ron", &eigs_pipeline(12));
    let bad = write(
        &d,
        "broken.off",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
    );
    let r = symflow()
        .arg("run")
        .arg(&pipe)
        .arg(&bad)
        .arg("builtin:icosphere:2")
        .arg("--out")
        .arg(d.join("o"))
        .arg("--cache")
        .arg(d.join("c"))
        .arg("--keep-going")
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("failed to run node `mesh` (load) on item `broken`: ")
            && stderr.contains("broken.off:6: face 0 refers to vertex 7"),
        "{stderr}"
    );
    let s = statuses(&d.join("o"));
    assert!(
        s.contains(&("broken".into(), "spec".into(), "skipped".into()))
            && s.contains(&("icosphere-2".into(), "spec".into(), "computed".into())),
        "{s:?}"
    );
}

fn plan_error(text: &str, extra: &[&str]) -> String {
    // One folder per call: tests run in parallel threads of one process, and a shared folder
    // would let one test plan another's file.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = scratch(&format!("planerr-{call}"));
    let pipe = write(&d, "bad.ron", text);
    let r = symflow()
        .arg("validate")
        .arg(&pipe)
        .args(extra)
        .output()
        .unwrap();
    assert_eq!(
        r.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
    let e = String::from_utf8_lossy(&r.stderr).to_string();
    let at = e.find("bad.ron:").expect("message names the file");
    e[at..].trim().to_string()
}

#[test]
fn every_plan_error_names_file_line_column_and_what_to_do() {
    assert!(
        plan_error("Pipeline(version: 1, nodes: [", &[]).starts_with("bad.ron:1:"),
        "syntax"
    );
    // (text replaced in the pipeline, replacement, expected message)
    let edits: &[(&str, &str, &str)] = &[
        ("kind: \"eigs\"", "kind: \"eigz\"", "bad.ron:6:28: unknown stage kind `eigz` (known kinds: load, laplacian, eigs, eigs_dense, bdm, wks, hks, sample, vote, fmap, characterize)"),
        (
            "(k: 12)",
            "(kk: 12)",
            "bad.ron:6:85: params of node `spec`: Unexpected field named `kk` in `EigsOptions`, expected one of `k`, \
             `shift`, `tol`, `block_size`, `subspace`, `max_restarts`, `solver`, `seed`, or `orthogonalization` instead",
        ),
        // A params block over several lines: the place inside it (after `tol:` on its 3rd line).
        (
            "(k: 12)",
            "(\n        k: 12,\n        tol: \"x\",\n    )",
            "bad.ron:8:13: params of node `spec`: Expected float",
        ),
        ("(k: 12)", "(k: 0)", "bad.ron:6:76: node `spec`: params.k must be at least 1"),
        ("{\"operators\": \"ops.operators\"}", "{\"ops\": \"ops.operators\"}", "bad.ron:6:45: node `spec` (eigs) has no input port `ops` (its inputs: operators)"),
        ("\"ops.operators\"", "\"mesh.mesh\"", "bad.ron:6:58: type mismatch: input `operators` of node `spec` takes Operators, but `mesh.mesh` gives Mesh"),
        ("\"ops.operators\"", "\"ops.ops\"", "bad.ron:6:58: node `ops` (laplacian) has no output port `ops` (its outputs: operators)"),
        ("\"ops.operators\"", "\"opz.operators\"", "bad.ron:6:58: input `operators` of node `spec` refers to unknown node `opz`"),
        ("\"ops.operators\"", "\"opsoperators\"", "bad.ron:6:58: input `operators` of node `spec`: `opsoperators` is not of the form `node.port`"),
        (
            ", inputs: {\"operators\": \"ops.operators\"}",
            "",
            "bad.ron:6:14: input `operators` of node `spec` (eigs) is not connected; add `inputs: {\"operators\": \"NODE.PORT\"}`",
        ),
        ("id: \"spec\"", "id: \"ops\"", "bad.ron:6:14: duplicate node id `ops`; ids must be unique"),
        ("version: 1", "version: 7", "bad.ron:1:1: unsupported pipeline version 7 (this symflow reads version 1)"),
    ];
    for (from, to, expected) in edits {
        assert_eq!(
            plan_error(&eigs_pipeline(12).replace(from, to), &[]),
            *expected,
            "{from} -> {to}"
        );
    }
    let overrides: &[(&str, &str)] = &[
        (
            "spec.k=-3",
            "bad.ron:6:14: params of node `spec` (after --set): Integer is out of bounds",
        ),
        (
            "nope.k=3",
            "bad.ron:1:1: --set nope.k: no node `nope` (nodes: mesh, ops, spec)",
        ),
        (
            "spec.shift=0.5",
            "bad.ron:6:76: node `spec`: params.shift must be negative and finite",
        ),
    ];
    for (set, expected) in overrides {
        assert_eq!(
            plan_error(&eigs_pipeline(12), &["--set", set]),
            *expected,
            "--set {set}"
        );
    }
}

#[test]
fn cycles_are_named() {
    let text = r#"Pipeline(version: 1, nodes: [
        (id: "mesh", kind: "load"),
        (id: "s1", kind: "eigs", inputs: {"operators": "s2.spectrum"}),
        (id: "s2", kind: "eigs", inputs: {"operators": "s1.spectrum"}),
    ])"#;
    let e = plan_error(text, &[]);
    assert!(
        e.contains(": the pipeline has a cycle: ")
            && (e.contains("s1 -> s2") || e.contains("s2 -> s1")),
        "{e}"
    );
    assert!(e.ends_with("; remove one of its edges"), "{e}");
}

#[test]
fn a_cycle_behind_a_tail_is_named_without_the_tail() {
    // `t` and `u` hang below the cycle and come first in the file: the planner walks
    // from `u` into the cycle and must name only the nodes on it.
    let text = r#"Pipeline(version: 1, nodes: [
        (id: "u", kind: "laplacian", inputs: {"mesh": "t.operators"}),
        (id: "t", kind: "laplacian", inputs: {"mesh": "a0.operators"}),
        (id: "a0", kind: "laplacian", inputs: {"mesh": "a2.operators"}),
        (id: "a1", kind: "laplacian", inputs: {"mesh": "a0.operators"}),
        (id: "a2", kind: "laplacian", inputs: {"mesh": "a1.operators"}),
    ])"#;
    let e = plan_error(text, &[]);
    let cycle = e
        .split(": the pipeline has a cycle: ")
        .nth(1)
        .and_then(|r| r.strip_suffix("; remove one of its edges"))
        .unwrap_or_else(|| panic!("{e}"));
    let names: Vec<&str> = cycle.split(" -> ").collect();
    assert_eq!(names.len(), 4, "{e}");
    assert_eq!(names[0], names[3], "{e}");
    let mut on_cycle = names[..3].to_vec();
    on_cycle.sort_unstable();
    assert_eq!(on_cycle, ["a0", "a1", "a2"], "{e}");
    // Each arrow is a real edge, producer -> consumer.
    let feeds = |a: &str, b: &str| {
        text.contains(&format!(
            "(id: \"{b}\", kind: \"laplacian\", inputs: {{\"mesh\": \"{a}.operators\"}})"
        ))
    };
    assert!(names.windows(2).all(|w| feeds(w[0], w[1])), "{e}");
}

#[test]
fn an_input_given_twice_is_an_error_not_the_last_one_kept() {
    let text = r#"Pipeline(version: 1, nodes: [
        (id: "mesh", kind: "load"),
        (id: "other", kind: "load"),
        (id: "ops", kind: "laplacian", inputs: {"mesh": "mesh.mesh", "mesh": "other.mesh"}),
    ])"#;
    let e = plan_error(text, &[]);
    assert!(e.contains("bad.ron:4:"), "{e}");
    assert!(
        e.contains("input `mesh` is given twice (\"mesh.mesh\", then \"other.mesh\"); keep one"),
        "{e}"
    );
}

#[test]
fn cache_ls_rm_and_gc_trim_the_store() {
    let d = scratch("cachecmd");
    let (pipe, cache) = after_first_run(&d);
    let cmd = |args: &[&str]| {
        symflow()
            .arg("cache")
            .args(args)
            .arg("--cache")
            .arg(&cache)
            .output()
            .unwrap()
    };
    let ls = String::from_utf8_lossy(&cmd(&["ls"]).stdout).to_string();
    assert!(
        ls.lines()
            .any(|l| l.starts_with("eigs") && l.split_whitespace().nth(1) == Some("3")),
        "{ls}"
    );
    let rm = cmd(&["rm", "--kind", "eigs"]);
    assert!(String::from_utf8_lossy(&rm.stdout).contains("removed 3 checkpoints of kind `eigs`"));
    assert!(run(&pipe, &d.join("o2"), &cache, &[]).status.success());
    let s = statuses(&d.join("o2"));
    assert_eq!(
        (count(&s, "ops", "cached"), count(&s, "spec", "computed")),
        (3, 3),
        "{s:?}"
    );
    let gc = cmd(&["gc", "--max-size", "0"]);
    assert!(
        String::from_utf8_lossy(&gc.stdout).starts_with("removed 9 files"),
        "{}",
        String::from_utf8_lossy(&gc.stdout)
    );
    let bad = cmd(&["gc", "--older-than", "soon"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn folders_and_list_files_expand_in_a_deterministic_order_with_unique_safe_names() {
    let d = scratch("inputs");
    let pipe = write(&d, "p.ron", &eigs_pipeline(12).replace("(k: 12)", "(k: 4)"));
    let meshes = d.join("meshes");
    std::fs::create_dir_all(meshes.join("sub")).unwrap();
    let tet = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    write(&meshes, "b.off", tet);
    write(&meshes.join("sub"), "a.off", tet);
    write(&meshes.join("sub"), "B.off", tet); // differs from b.off only in case
    write(&meshes, "notes.txt.bak", "ignored");
    let list = write(
        &d,
        "batch.txt",
        "# a list file\nmeshes/b.off\nbuiltin:icosphere:1\n",
    );
    succeed(
        symflow()
            .arg("run")
            .arg(&pipe)
            .arg(&meshes)
            .arg(&list)
            .arg("--out")
            .arg(d.join("o"))
            .arg("--cache")
            .arg(d.join("c")),
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("o/run.json")).unwrap()).unwrap();
    let names: Vec<&str> = json_vec(&v["items"], |i| i["item"].as_str());
    assert_eq!(names, ["b", "B-2", "a", "b-3", "icosphere-1"]);
    for n in names {
        assert!(
            d.join("o")
                .join(n)
                .join("spec.spectrum.eigenvalues.txt")
                .exists(),
            "{n}"
        );
    }
}

#[test]
fn ctrl_c_stops_admitting_items_and_a_rerun_completes() {
    let (_d, pipe, out, cache) = slow_batch("sigint");
    let items = &SLOW_ITEMS[..5];
    let child = run_cmd(&pipe, items, &out, &cache)
        .args(["--jobs", "1", "--threads", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("run.json").exists() {
        assert!(t0.elapsed().as_secs() < 120, "no item finished in time");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let r = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("interrupted; finishing the running stages"),
        "{stderr}"
    );
    let s = statuses(&out);
    assert!(
        count(&s, "spec", "cancelled") >= 1,
        "items were still admitted after Ctrl-C: {s:?}"
    );
    succeed(&mut run_cmd(&pipe, items, &out, &cache));
    assert_eq!(count(&statuses(&out), "spec", "cancelled"), 0);
}

#[test]
fn every_shipped_pipeline_validates_and_runs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "{files:?}");
    let d = scratch("shipped");
    for (i, f) in files.iter().enumerate() {
        let v = symflow().arg("validate").arg(f).output().unwrap();
        assert!(
            v.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&v.stderr)
        );
        let out = d.join(format!("o{i}"));
        let r = symflow()
            .arg("run")
            .arg(f)
            .arg("builtin:icosphere:2")
            .arg("--out")
            .arg(&out)
            .arg("--cache")
            .arg(d.join("c"))
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&r.stderr)
        );
        let text = std::fs::read_to_string(f).unwrap();
        let expected = if text.contains("\"characterize\"") {
            "icosphere-2/symmetries.json"
        } else {
            "icosphere-2/spec.spectrum.eigenvalues.txt"
        };
        assert!(
            out.join(expected).exists(),
            "{}: no {expected}",
            f.display()
        );
    }
    // `default` is the embedded copy of pipelines/symmetry.ron.
    let text = std::fs::read_to_string(dir.join("symmetry.ron")).unwrap();
    assert_eq!(text, symflow::commands::run::DEFAULT_PIPELINE);
}

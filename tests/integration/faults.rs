//! The fault campaign: SIGKILL at 20 moments over a batch with a resume after each (the final
//! outputs byte-identical to an uninterrupted run, no invalid checkpoint ever met), an
//! unusable cache folder, a full disk (a file-size limit), checkpoints of another store
//! format, and stale temp files of killed writes.

use crate::support::succeed;

use std::path::{Path, PathBuf};

use crate::support::{eigs_pipeline, item_outputs, run_cmd, Scratch};
use std::io::{BufRead, BufReader};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// A scratch folder for test `name` with the eigs pipeline of these tests in it: `(dir, pipe)`.
fn scratch_with_pipeline(name: &str) -> (Scratch, PathBuf) {
    let d = crate::support::scratch("faults", name);
    let pipe = d.join("p.ron");
    std::fs::write(&pipe, eigs_pipeline(40)).unwrap();
    (d, pipe)
}

/// As [`scratch_with_pipeline`], after one successful run into `dir/o` with cache `dir/c`:
/// `(dir, pipe, out, cache)`.
fn after_one_run(name: &str) -> (Scratch, PathBuf, PathBuf, PathBuf) {
    let (d, pipe) = scratch_with_pipeline(name);
    let (out, cache) = (d.join("o"), d.join("c"));
    let r = cmd(&pipe, &out, &cache).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    (d, pipe, out, cache)
}

const ITEMS: &[&str] = &[
    "builtin:icosphere:4",
    "builtin:torus:120",
    "builtin:capsule:96",
    "builtin:icosphere:5",
    "builtin:torus:90",
    "builtin:capsule:64",
];

fn cmd(pipe: &Path, out: &Path, cache: &Path) -> Command {
    let mut c = run_cmd(pipe, ITEMS, out, cache);
    c.args(["--threads", "1", "--jobs", "2"]);
    c
}

/// A deterministic pseudo-random sequence (splitmix64).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The item of an eigensolver restart line (`stage{node=spec item=torus-120}: krylov-schur
/// restart …`, logged while the `spec` stage runs), or `None` for any other line.
fn restart_item(line: &str) -> Option<&str> {
    let rest = line.split("item=").nth(1)?;
    line.contains("krylov-schur restart")
        .then(|| rest.split(['}', ' ']).next())
        .flatten()
}

/// `(computed, from checkpoints)` of a finished run's summary line (`… done in 0.75s (18
/// computed, 0 from checkpoints); …`).
fn summary_counts(stderr: &str) -> (usize, usize) {
    let counts = stderr
        .lines()
        .find_map(|l| l.split_once(" computed, "))
        .unwrap_or_else(|| panic!("no summary line:\n{stderr}"));
    let computed = counts.0.rsplit('(').next().unwrap();
    let hits = counts.1.split(' ').next().unwrap();
    (computed.parse().unwrap(), hits.parse().unwrap())
}

#[test]
fn twenty_sigkills_with_resumes_end_byte_identical_to_an_uninterrupted_run() {
    let (d, pipe) = scratch_with_pipeline("campaign");
    let r = cmd(&pipe, &d.join("ref"), &d.join("ref-cache"))
        .env("RUST_LOG", "debug")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    let reference = item_outputs(&d.join("ref"));
    assert_eq!(reference.len(), ITEMS.len(), "one eigenvalue file per item");
    // Kill points: every restart line of the uninterrupted run but each item's last, so that
    // at least one more restart of that item's eigensolve follows: the kill lands mid-stage.
    // Only the first two thirds: a run interleaves its items differently from the reference,
    // and near the end of the reference's lines it may have no unfinished eigensolve left.
    let lines: Vec<&str> = err.lines().filter_map(restart_item).collect();
    let points: Vec<usize> = (0..lines.len() * 2 / 3)
        .filter(|&i| lines[i + 1..].contains(&lines[i]))
        .collect();
    eprintln!(
        "{} kill points among {} restart lines",
        points.len(),
        lines.len()
    );
    assert!(points.len() >= 20, "only {} kill points", points.len());
    let mut state = 7u64;
    for round in 0..20 {
        // A fresh store each round, so that every round has the whole batch left to do.
        let (out, cache) = (
            d.join(format!("out{round}")),
            d.join(format!("cache{round}")),
        );
        let target = points[(splitmix(&mut state) % points.len() as u64) as usize];
        let mut child = cmd(&pipe, &out, &cache)
            .env("RUST_LOG", "debug")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The runs interleave their items differently: kill after as many restart lines as
        // the reference had reached, at a restart line whose eigensolve is not finished.
        let mut seen = Vec::new();
        let mut killed_in = None;
        let mut computed_before = 0;
        let reader = BufReader::new(child.stderr.take().unwrap());
        let mut lines_read = reader.lines();
        for line in lines_read.by_ref() {
            let line = line.unwrap();
            computed_before += usize::from(line.ends_with(": computed"));
            if let Some(item) = restart_item(&line) {
                seen.push(item.to_string());
                if seen.len() > target && !line.contains("converged=40 ") {
                    assert!(
                        child.try_wait().unwrap().is_none(),
                        "round {round}: the run ended before its kill"
                    );
                    child.kill().unwrap();
                    killed_in = Some(item.to_string());
                    break;
                }
            }
        }
        let item = killed_in.unwrap_or_else(|| panic!("round {round}: no kill point reached"));
        let rest: Vec<String> = lines_read.map_while(Result::ok).collect();
        let status = child.wait().unwrap();
        assert!(!status.success(), "round {round}: the killed run succeeded");
        let killed_err = rest.join("\n");
        assert!(
            !killed_err.contains(&format!("{item} spec: computed")),
            "round {round}: the eigensolve of {item} finished: the kill was not mid-stage"
        );
        // The resume finishes the batch from what the killed run checkpointed.
        let r = cmd(&pipe, &out, &cache).output().unwrap();
        let resume_err = String::from_utf8_lossy(&r.stderr);
        assert!(r.status.success(), "round {round}: {resume_err}");
        for e in [&killed_err[..], &resume_err[..]] {
            assert!(
                !e.contains("invalid"),
                "round {round}: an invalid checkpoint:\n{e}"
            );
            assert!(!e.contains("panicked"), "round {round}: {e}");
        }
        let (computed, hits) = summary_counts(&resume_err);
        assert_eq!(
            computed + hits,
            3 * ITEMS.len(),
            "round {round}: {resume_err}"
        );
        assert!(
            hits >= computed_before,
            "round {round}: {computed_before} stages were checkpointed before the kill, \
             the resume reused {hits}"
        );
        assert_eq!(
            item_outputs(&out),
            reference,
            "round {round}: outputs differ from the uninterrupted run"
        );
    }
}

#[test]
fn an_unusable_cache_folder_is_a_clear_error() {
    let (d, pipe) = scratch_with_pipeline("cache");
    // A cache "folder" that is a file.
    let file = d.join("not-a-folder");
    std::fs::write(&file, "x").unwrap();
    let r = cmd(&pipe, &d.join("o1"), &file.join("sub"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains("not-a-folder") && !err.contains("panicked"),
        "{err}"
    );
    // A read-only one (root ignores permissions: then this part is skipped, visibly).
    let ro = d.join("ro");
    std::fs::create_dir_all(&ro).unwrap();
    let mut perm = std::fs::metadata(&ro).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o555);
    std::fs::set_permissions(&ro, perm).unwrap();
    if std::fs::write(ro.join("probe"), "x").is_ok() {
        eprintln!("SKIPPED read-only cache check: running as root, permissions are not enforced");
    } else {
        let r = cmd(&pipe, &d.join("o2"), &ro).output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{err}");
        assert!(
            err.contains("ro") && err.to_lowercase().contains("permission"),
            "{err}"
        );
    }
}

#[test]
fn a_full_disk_fails_the_items_cleanly_and_the_rerun_succeeds() {
    let (d, pipe) = scratch_with_pipeline("disk");
    let (out, cache) = (d.join("o"), d.join("c"));
    // A 64 KiB file-size limit (SIGXFSZ ignored, so writes fail with EFBIG as on a full disk):
    // meshes and spectra of these items need more.
    let c = cmd(&pipe, &out, &cache);
    let args: Vec<String> = c
        .get_args()
        .map(|a| format!("'{}'", a.to_string_lossy()))
        .collect();
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec '{}' {} --keep-going",
        env!("CARGO_BIN_EXE_symflow"),
        args.join(" ")
    );
    let o: Output = Command::new("bash").args(["-c", &script]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cannot write checkpoint") && err.contains("too large"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let r = cmd(&pipe, &out, &cache).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(item_outputs(&out).len(), ITEMS.len());
}

fn checkpoint_files(cache: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    let mut stack = vec![cache.to_path_buf()];
    while let Some(p) = stack.pop() {
        for e in std::fs::read_dir(&p).unwrap() {
            let e = e.unwrap().path();
            if e.is_dir() {
                stack.push(e);
            } else if e.extension().is_some_and(|x| x == "bin") {
                v.push(e);
            }
        }
    }
    v
}

#[test]
fn other_store_formats_are_misses_and_stale_temp_files_are_collected() {
    let (_d, pipe, out, cache) = after_one_run("format");
    // The header's first field is the store format (bincode varint right after the 12-byte
    // preamble): pretend every checkpoint was written by store format 2.
    let files = checkpoint_files(&cache);
    assert!(!files.is_empty());
    for f in &files {
        let mut b = std::fs::read(f).unwrap();
        assert_eq!(b[12], symflow::store::STORE_FORMAT as u8);
        b[12] = symflow::store::STORE_FORMAT as u8 + 1;
        std::fs::write(f, b).unwrap();
    }
    let r = cmd(&pipe, &out, &cache).output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(err.contains("store format 2"), "the miss is logged: {err}");
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
    for it in v["items"].as_array().unwrap() {
        assert_eq!(it["nodes"]["spec"]["status"], "computed", "{it}");
    }
    // A temp file of a write killed two hours ago goes; a fresh one (a live writer) stays.
    let dir = files[0].parent().unwrap();
    let (stale, fresh) = (
        dir.join(".tmp-99999-0-stale"),
        dir.join(".tmp-99999-1-fresh"),
    );
    std::fs::write(&stale, "partial").unwrap();
    std::fs::write(&fresh, "partial").unwrap();
    let old = std::time::SystemTime::now() - Duration::from_secs(7200);
    std::fs::File::options()
        .write(true)
        .open(&stale)
        .unwrap()
        .set_modified(old)
        .unwrap();
    succeed(
        Command::new(env!("CARGO_BIN_EXE_symflow"))
            .args(["cache", "--cache"])
            .arg(&cache)
            .arg("gc"),
    );
    assert!(!stale.exists(), "the stale temp file is removed");
    assert!(fresh.exists(), "a fresh temp file is kept");
}

#[test]
fn a_rerun_removes_the_output_temp_files_of_a_killed_run_and_keeps_a_live_writers() {
    let (_d, pipe, out, cache) = after_one_run("output-temps");
    let reference = item_outputs(&out);
    // A process that has exited: the writer of a temp file left by a kill between the write
    // and the rename. The test process itself stands for a live writer.
    let mut gone = Command::new(env!("CARGO_BIN_EXE_symflow"))
        .arg("--version")
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let dead = gone.id();
    gone.wait().unwrap();
    let live = std::process::id();
    let item = out.join("capsule-96");
    assert!(item.is_dir(), "{}", item.display());
    let stale = [
        item.join(format!(".spec.spectrum.eigenvalues.txt.tmp-{dead}-3")),
        item.join(format!("spec.spectrum.eigenvalues.tmp-{dead}")),
        out.join(format!(".run.json.tmp-{dead}-0")),
    ];
    let kept = [
        item.join(format!(".spec.spectrum.eigenvalues.txt.tmp-{live}-0")),
        item.join(format!("notes.tmp-{dead}.txt")),
    ];
    for f in stale.iter().chain(&kept) {
        std::fs::write(f, "").unwrap();
    }
    let r = cmd(&pipe, &out, &cache).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in &stale {
        assert!(!f.exists(), "{} is left", f.display());
    }
    for f in &kept {
        assert!(f.exists(), "{} was removed", f.display());
        std::fs::remove_file(f).unwrap();
    }
    assert_eq!(item_outputs(&out), reference);
}

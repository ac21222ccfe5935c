//! Hostile inputs at the engine's edges: file names that try to escape `--out` or collide,
//! size limits, and memory admission.

use std::path::{Path, PathBuf};

use crate::support::eigs_pipeline;
use std::process::{Command, Output};

fn scratch(name: &str) -> crate::support::Scratch {
    crate::support::scratch("hard", name)
}

const TET: &str = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

/// `symflow run PIPE MESH FLAG VALUE --out OUT --no-cache`.
fn run_uncached(pipe: &Path, mesh: &Path, flag: (&str, &std::ffi::OsStr), out: &Path) -> Output {
    let run = "run".as_ref();
    let (flag, value) = (flag.0.as_ref(), flag.1);
    let rest = ["--out".as_ref(), out.as_os_str(), "--no-cache".as_ref()];
    symflow(
        &[
            &[run, pipe.as_os_str(), mesh.as_os_str(), flag, value][..],
            &rest,
        ]
        .concat(),
    )
}

fn symflow(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_symflow"))
        .env_remove("RUST_LOG")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn hostile_file_names_stay_inside_out_and_never_collide() {
    let d = scratch("names");
    let meshes = d.join("in");
    std::fs::create_dir_all(&meshes).unwrap();
    let long_a = format!("{}a.off", "x".repeat(150));
    let long_b = format!("{}b.off", "x".repeat(150));
    let names = [
        "..off",
        "...off",
        ".hidden.off",
        "run.json.off",
        "trace.tsv.off",
        "eval.json.off",
        "report.off",
        "bell\u{7}and\nnewline.off",
        "tab\there.off",
        "Same.off",
        "same.off",
        "ünïcødé.off",
        long_a.as_str(),
        long_b.as_str(),
    ];
    for n in names {
        std::fs::write(meshes.join(n), TET).unwrap();
    }
    let pipe = d.join("p.ron");
    std::fs::write(&pipe, eigs_pipeline(3)).unwrap();
    let out = d.join("out");
    let o = symflow(&[
        "run".as_ref(),
        pipe.as_os_str(),
        meshes.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--no-cache".as_ref(),
        "-q".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The run's own files are whole files, not item folders.
    assert!(out.join("run.json").is_file() && out.join("trace.tsv").is_file());
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
    let items: Vec<String> = v["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["item"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(items.len(), names.len());
    let mut lower: Vec<String> = items.iter().map(|i| i.to_ascii_lowercase()).collect();
    lower.sort();
    lower.dedup();
    assert_eq!(
        lower.len(),
        items.len(),
        "names unique ignoring case: {items:?}"
    );
    for it in &items {
        assert!(
            it.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b)),
            "unsafe name {it:?}"
        );
        // The README's promise: no leading dot, at most 100 bytes.
        assert!(!it.starts_with('.') && it.len() <= 100, "{it:?}");
        assert!(out.join(it).is_dir(), "{it} has its folder");
        assert!(!symflow::engine::items::RESERVED.contains(&it.as_str()));
    }
    // Nothing was written outside --out.
    let outside: Vec<PathBuf> = crate::support::paths_below(&d, true)
        .into_iter()
        .filter(|p| !p.starts_with(&out) && !p.starts_with(&meshes) && p != &pipe)
        .collect();
    assert!(outside.is_empty(), "written outside --out: {outside:?}");
}

#[test]
fn size_limits_fail_the_item_with_the_limit_named() {
    let d = scratch("limits");
    let m = d.join("tet.off");
    std::fs::write(&m, TET).unwrap();
    // A header that declares more vertices than the limit fails before parsing.
    let big = d.join("big.off");
    std::fs::write(&big, "OFF\n6000000 2 0\n0 0 0\n").unwrap();
    let pipe = d.join("p.ron");
    std::fs::write(&pipe, eigs_pipeline(3)).unwrap();
    for (mesh, set, want) in [
        (&m, "mesh.max_vertices=3", "max_vertices = 3"),
        (&m, "mesh.max_faces=2", "max_faces = 2"),
        (&big, "mesh.max_faces=10", "max_vertices = 5000000"),
    ] {
        let o = run_uncached(&pipe, mesh, ("--set", set.as_ref()), &d.join("o"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{set}: {err}");
        assert!(
            err.contains(want),
            "{set}: the error names the limit: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // The file-size limit of the profile.
    let prof = d.join("small.ron");
    std::fs::write(
        &prof,
        "(jobs: 1, workers: 1, cache_dir: None, max_file_bytes: 10, max_memory: None)",
    )
    .unwrap();
    let o = run_uncached(&pipe, &m, ("--profile", prof.as_os_str()), &d.join("o"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("max_file_bytes = 10"),
        "{err}"
    );
}

#[test]
fn max_memory_holds_items_back_and_runs_an_oversized_one_alone() {
    let d = scratch("memory");
    let pipe = d.join("p.ron");
    std::fs::write(&pipe, eigs_pipeline(3)).unwrap();
    // Three 2562-vertex spheres: 76 MiB + 28 MiB each by the model (`engine::memory`); a
    // budget of 220 MiB holds two at a time, 10 MiB runs each alone with a warning.
    for (budget, held, alone) in [
        ("220M", true, false),
        ("10M", true, true),
        ("100G", false, false),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_symflow"))
            .env("RUST_LOG", "debug")
            .args(["run"])
            .arg(&pipe)
            .args([
                "builtin:icosphere:4",
                "builtin:icosphere:4",
                "builtin:icosphere:4",
            ])
            .args(["--jobs", "3", "--max-memory", budget, "--no-cache", "--out"])
            .arg(d.join(format!("o-{budget}")))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{budget}: {err}");
        assert_eq!(err.contains("holding back"), held, "{budget}: {err}");
        assert_eq!(err.contains("running it alone"), alone, "{budget}: {err}");
    }
}

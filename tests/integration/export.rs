//! `symflow export`: artifacts of a run written from their checkpoints (.txt, .json, .npy).

use crate::support::json_vec;

use crate::support::succeed;

use crate::engine::{run, write};
use crate::support::eigs_pipeline;
use crate::support::symflow;

fn scratch(name: &str) -> crate::support::Scratch {
    crate::support::scratch("export", name)
}

#[test]
fn export_writes_artifacts_from_checkpoints() {
    let d = scratch("export");
    let pipe = write(&d, "p.ron", &eigs_pipeline(12));
    let (out, cache) = (d.join("o"), d.join("c"));
    assert!(run(&pipe, &out, &cache, &[]).status.success());
    let export = |args: &[&str]| {
        symflow()
            .arg("export")
            .arg(&out)
            .args(args)
            .arg("--cache")
            .arg(&cache)
            .output()
            .unwrap()
    };
    let evals = export(&["--item", "torus-24", "--node", "spec"]);
    assert!(
        evals.status.success(),
        "{}",
        String::from_utf8_lossy(&evals.stderr)
    );
    assert_eq!(
        evals.stdout,
        std::fs::read(out.join("torus-24/spec.spectrum.eigenvalues.txt")).unwrap()
    );
    // Without --cache, the store the run recorded in run.json (not the default one, which
    // holds nothing of this run).
    let recorded = succeed(
        symflow()
            .arg("export")
            .arg(&out)
            .args(["--item", "torus-24", "--node", "spec"])
            .env("SYMFLOW_CACHE", d.join("elsewhere")),
    );
    assert_eq!(recorded.stdout, evals.stdout);
    let npy = d.join("phi.npy");
    let r = export(&[
        "--item",
        "torus-24",
        "--node",
        "spec",
        "--what",
        "evecs",
        "--format",
        "npy",
        "--output",
        npy.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let bytes = std::fs::read(&npy).unwrap();
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let n = 24 * 12; // torus:24 has 24 × 12 vertices
    assert!(std::str::from_utf8(&bytes[10..10 + hlen])
        .unwrap()
        .contains(&format!("'shape': ({n}, 12)")));
    let report = export(&["--item", "capsule-16", "--node", "mesh", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&report.stdout).unwrap();
    assert_eq!(v["components"], 1);
    let bad = export(&["--item", "nope", "--node", "spec"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("no item `nope`"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
    let wrong = export(&[
        "--item",
        "torus-24",
        "--node",
        "ops",
        "--what",
        "evecs",
        "--format",
        "npy",
        "--output",
        "/dev/null",
    ]);
    assert_eq!(wrong.status.code(), Some(2));
}

/// The `(rows, cols)` and `fortran_order` of an .npy header, and its float64 data.
fn read_npy(bytes: &[u8]) -> ((usize, usize), bool, Vec<f64>) {
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    let shape = header.split("'shape': (").nth(1).unwrap();
    let dims: Vec<usize> = shape
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .map(|t| t.trim().parse().unwrap())
        .collect();
    let data = bytes[10 + hlen..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    (
        (dims[0], dims[1]),
        header.contains("'fortran_order': True"),
        data,
    )
}

#[test]
fn export_writes_the_detection_artifacts() {
    let d = scratch("export-detect");
    let (out, cache) = (d.join("o"), d.join("c"));
    succeed(
        symflow()
            .args(["run", "default", "builtin:creature:0.035", "--out"])
            .arg(&out)
            .arg("--cache")
            .arg(&cache)
            .arg("-q"),
    );
    let item = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.is_dir())
        .unwrap();
    let name = item.file_name().unwrap().to_str().unwrap().to_string();
    let export = |args: &[&str]| {
        let r = succeed(
            symflow()
                .arg("export")
                .arg(&out)
                .args(["--item", &name])
                .args(args)
                .arg("--cache")
                .arg(&cache),
        );
        r.stdout
    };
    // A node's artifact as an `.npy` file: `((rows, cols), fortran order, values)`.
    let export_npy = |node: &str| {
        let path = d.join(format!("{node}.npy"));
        export(&[
            "--node",
            node,
            "--format",
            "npy",
            "--output",
            path.to_str().unwrap(),
        ]);
        read_npy(&std::fs::read(&path).unwrap())
    };
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(item.join("symmetries.json")).unwrap()).unwrap();
    let n = report["n_vertices"].as_u64().unwrap() as usize;
    // Samples, one vertex id per line, and the same ids in the votes.
    let samples: Vec<u64> = String::from_utf8(export(&["--node", "sample"]))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(samples.len(), 100, "n_sample of the default pipeline");
    assert!(samples.iter().all(|&v| (v as usize) < n));
    let votes: serde_json::Value =
        serde_json::from_slice(&export(&["--node", "vote", "--format", "json"])).unwrap();
    let voted: Vec<u64> = json_vec(&votes["samples"], |v| v.as_u64());
    assert_eq!(voted, samples);
    assert!(!votes["candidates"].as_array().unwrap().is_empty());
    // Every pair of the main symmetry is a voted pair of samples.
    let groups = votes["groups"].as_array().unwrap();
    let group_pairs: std::collections::HashSet<(u64, u64)> = groups
        .iter()
        .flat_map(|g| g["pairs"].as_array().unwrap().iter())
        .map(|p| (p[0].as_u64().unwrap(), p[1].as_u64().unwrap()))
        .collect();
    for p in report["symmetries"][0]["pairs"].as_array().unwrap() {
        let (a, b) = (p[0].as_u64().unwrap(), p[1].as_u64().unwrap());
        assert!(
            group_pairs.contains(&(a, b)),
            "pair ({a}, {b}) not among the votes"
        );
        assert!(samples.contains(&a) && samples.contains(&b));
    }
    // The embedding as a row-major (n_verts, dim) matrix: its rows give the biharmonic
    // distances, and the farthest-point samples span the diameter it reports (an estimate,
    // within a few percent).
    let ((rows, dim), fortran, coords) = export_npy("bdm");
    assert_eq!(rows, n);
    assert!(!fortran && coords.len() == n * dim && dim > 0);
    let emb: serde_json::Value =
        serde_json::from_slice(&export(&["--node", "bdm", "--format", "json"])).unwrap();
    assert_eq!(emb["dim"].as_u64().unwrap() as usize, dim);
    let row = |v: u64| &coords[v as usize * dim..(v as usize + 1) * dim];
    let dist = |a: u64, b: u64| -> f64 {
        row(a)
            .iter()
            .zip(row(b))
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let longest = samples
        .iter()
        .flat_map(|&a| samples.iter().map(move |&b| (a, b)))
        .map(|(a, b)| dist(a, b))
        .fold(0.0, f64::max);
    let diameter = emb["diameter"].as_f64().unwrap();
    assert!(
        (longest / diameter - 1.0).abs() < 0.05,
        "longest sample distance {longest}, diameter {diameter}"
    );
    let ((rows, energies), _, values) = export_npy("wks");
    assert_eq!((rows, energies), (n, 100));
    assert!(values.iter().all(|v| v.is_finite() && *v >= 0.0));
    let characterized: serde_json::Value =
        serde_json::from_slice(&export(&["--node", "characterize", "--format", "json"])).unwrap();
    assert_eq!(
        characterized["symmetries"].as_array().unwrap().len(),
        report["symmetries"].as_array().unwrap().len()
    );
}

//! The `symflow` binary: stdout data, stderr logs, exit codes.

use crate::support::{json_vec, succeed, symflow};

#[test]
fn eigs_prints_k_eigenvalues_and_writes_npy() {
    let dir = crate::support::scratch("cli", "eigs");
    let npy = dir.join("phi.npy");
    let out = succeed(
        symflow()
            .args([
                "eigs",
                "builtin:icosphere:3",
                "-k",
                "16",
                "--no-normalize-area",
                "--vectors",
            ])
            .arg(&npy),
    );
    let evals: Vec<f64> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(evals.len(), 16);
    assert!(
        (evals[1] - 2.0).abs() < 0.05 && (evals[15] - 12.0).abs() < 0.3,
        "{evals:?}"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("642 vertices") && stderr.contains("eigensolve"),
        "{stderr}"
    );
    let bytes = std::fs::read(&npy).unwrap();
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert!(std::str::from_utf8(&bytes[10..10 + hlen])
        .unwrap()
        .contains("'shape': (642, 16)"));
    assert_eq!(bytes.len(), 10 + hlen + 642 * 16 * 8);
}

#[test]
fn errors_have_messages_and_documented_exit_codes() {
    let out = symflow()
        .args(["eigs", "/nonexistent/x.off"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("symflow: error: /nonexistent/x.off: cannot read the file"));
    let out = symflow().args(["eigs", "builtin:dragon"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("unknown built-in shape `dragon` (known: creature[:H], icosphere[:LEVEL]"));
    let out = symflow()
        .args(["eigs", "builtin:creature", "--frobnicate"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = symflow().arg("--help").output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("Exit codes:"));
}

#[test]
fn a_reader_that_closes_the_pipe_early_is_not_an_error() {
    // `symflow stages | head -0`: the reader is gone before symflow writes a line.
    for args in [&["stages"][..], &["shapes"], &["dag", "default"]] {
        let mut child = symflow()
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn bench_eigs_keeps_the_fastest_of_its_repeats() {
    let dir = crate::support::scratch("cli", "bench");
    let json = dir.join("bench.jsonl");
    let out = succeed(
        symflow()
            .args([
                "bench",
                "eigs",
                "builtin:icosphere:3",
                "--k",
                "10",
                "20",
                "--repeat",
                "3",
                "--threads",
                "1",
                "--json",
            ])
            .arg(&json),
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        stdout.starts_with("# symflow bench eigs: threads=1, best of 3"),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().count(),
        4,
        "header, column names, one row per k: {stdout}"
    );
    let rows: Vec<serde_json::Value> = std::fs::read_to_string(&json)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 2);
    for (row, k) in rows.iter().zip([10, 20]) {
        assert_eq!(row["k"], k);
        let times: Vec<f64> = json_vec(&row["eigs_s_per_repeat"], |t| t.as_f64());
        assert_eq!(times.len(), 3);
        let best = times.iter().copied().fold(f64::INFINITY, f64::min);
        assert!((row["eigs_s"].as_f64().unwrap() - best).abs() < 1e-12);
        assert!(row["max_residual_rel"].as_f64().unwrap() < 1e-8);
        // No peer: its columns are empty.
        assert!(row["scipy_eigsh_s"].is_null() && row["ratio_paired_median"].is_null());
    }
}

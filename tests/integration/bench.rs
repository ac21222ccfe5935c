//! The bench commands run end to end on small inputs, so that one that breaks fails CI (what
//! they measure is not asserted: timings are benchmarks, not tests). The shared-data parts
//! skip visibly without the data; the Python peer part of `bench compare` skips visibly
//! when no peer is installed (`SYMFLOW_PEER_PYTHON`, else `/tmp/peers/bin/python`).

use std::path::PathBuf;

use crate::support::{data_dir, scratch, succeed, symflow};

#[test]
fn bench_paper_quick_writes_every_experiment_with_its_provenance() {
    let Some(data) = data_dir("bench paper --quick") else {
        return;
    };
    let out = scratch("bench", "paper");
    let o = succeed(
        symflow()
            .args(["--threads", "2", "bench", "paper", "--quick", "--data"])
            .arg(&data)
            .arg("--out")
            .arg(&out),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    for exp in ["table1", "fig6", "fig3", "fig7"] {
        let csv = std::fs::read_to_string(out.join(format!("{exp}.csv")))
            .unwrap_or_else(|e| panic!("{exp}.csv: {e}\n{stdout}"));
        let mut lines = csv.lines();
        let head = lines.next().unwrap_or_default();
        assert!(
            head.starts_with("# symflow ")
                && head.ends_with(" threads")
                && head.contains(" cores, "),
            "{exp}.csv does not say where it ran: {head}"
        );
        assert!(lines.count() >= 2, "{exp}.csv has no rows:\n{csv}");
    }
}

#[test]
fn bench_engine_runs_on_two_small_meshes() {
    let d = scratch("bench", "engine");
    let meshes: Vec<PathBuf> = ["icosphere:3", "torus:40"]
        .iter()
        .map(|s| {
            let p = d.join(format!("{}.off", s.replace(':', "-")));
            let m = symflow::stages::shapes::builtin(s).unwrap().mesh;
            symflow::stages::mesh::write_off(&m, &mut std::fs::File::create(&p).unwrap()).unwrap();
            p
        })
        .collect();
    let o = succeed(
        symflow()
            .args([
                "--threads",
                "2",
                "bench",
                "engine",
                "--tiny",
                "20",
                "--k",
                "10",
            ])
            .args(&meshes),
    );
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("items/s"), "no overhead figure:\n{text}");
}

#[test]
fn bench_compare_scores_two_meshes_and_the_peer_when_installed() {
    let Some(data) = data_dir("bench compare") else {
        return;
    };
    let meshes = [
        data.join("faust_5k/meshes/tr_reg_000.off"),
        data.join("tosca_5k/meshes/cat0.off"),
    ];
    let peer = std::env::var_os("SYMFLOW_PEER_PYTHON")
        .map(PathBuf::from)
        .or_else(|| Some(PathBuf::from("/tmp/peers/bin/python")).filter(|p| p.exists()));
    let mut cmd = symflow();
    cmd.args(["--threads", "2", "bench", "compare"])
        .args(&meshes);
    match &peer {
        Some(py) => {
            cmd.arg("--peer-python").arg(py).arg("--peer-script").arg(
                PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/bench/peer_symmetry.py"),
            );
        }
        None => eprintln!(
            "SKIPPED the peer part of bench compare: no Python peer (set SYMFLOW_PEER_PYTHON \
             or install it in /tmp/peers, ../shared/bench/README.md)"
        ),
    }
    let o = succeed(&mut cmd);
    let table = String::from_utf8_lossy(&o.stdout);
    for stem in ["tr_reg_000", "cat0"] {
        let row = table
            .lines()
            .find(|l| l.contains(stem))
            .unwrap_or_else(|| panic!("no row for {stem}:\n{table}"));
        // Our mean error of symmetry 0 is a number; the peer's too when it ran.
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let ours: Vec<&str> = cells[1].split_whitespace().collect();
        assert!(ours[1].parse::<f64>().is_ok(), "{row}");
        let theirs: Vec<&str> = cells[2].split_whitespace().collect();
        assert_eq!(theirs[1].parse::<f64>().is_ok(), peer.is_some(), "{row}");
    }
}

#[test]
fn bench_pipeline_writes_per_stage_times_and_a_growth_exponent_with_its_provenance() {
    let d = scratch("bench", "pipeline");
    let csv = d.join("pipeline.csv");
    let o = succeed(
        symflow()
            .args([
                "--threads",
                "2",
                "bench",
                "pipeline",
                "builtin:torus:40",
                "builtin:torus:60",
                "--csv",
            ])
            .arg(&csv),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap();
    assert!(
        head.starts_with("# symflow bench pipeline, symflow ") && head.contains(" cores, "),
        "{head}"
    );
    let columns: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &columns[..4],
        ["mesh", "vertices", "process_s", "peak_rss_mb"]
    );
    for node in ["mesh", "spec", "fmap", "characterize"] {
        assert!(columns.contains(&node), "no {node} column: {columns:?}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    // N × N/2 vertices; every stage timed; the process takes at least its stages' longest.
    for (row, n) in rows.iter().zip([800, 1800]) {
        assert_eq!(row[1], n.to_string(), "{row:?}");
        let secs: Vec<f64> = row[2..].iter().map(|s| s.parse().unwrap()).collect();
        assert!(secs.iter().all(|s| s.is_finite() && *s >= 0.0), "{row:?}");
        assert!(
            secs[0] >= secs[2..].iter().cloned().fold(0.0, f64::max),
            "{row:?}"
        );
        assert!(secs[1] > 1.0, "peak RSS in MB: {row:?}");
    }
    assert!(stdout.contains("growth: time ∝ n^"), "{stdout}");
}

#[test]
fn bench_shards_compares_shards_and_claims_with_one_process() {
    let o = succeed(symflow().args([
        "bench",
        "shards",
        "builtin:torus:20",
        "builtin:torus:22",
        "builtin:torus:24",
        "builtin:capsule:16",
    ]));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.starts_with("# symflow "), "{stdout}");
    for row in [
        "1 process",
        "2 shards (items [",
        "2 claiming processes",
        "merge (of the shards)",
        "speed-up: shards ",
    ] {
        assert!(stdout.contains(row), "no `{row}`:\n{stdout}");
    }
}

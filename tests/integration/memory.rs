//! Memory admission's model (`symflow::engine::memory`) against the peak the default
//! pipeline really reaches: the estimate must stay within a factor of the measured peak
//! resident memory, both ways, on a small and a larger generated mesh.

use crate::support::succeed;

use std::process::Command;

use symflow::engine::memory::estimate_bytes;

/// The widest ratio estimate / measured peak accepted. The model was fitted to within
/// 0.80–1.26 of eight meshes (its module doc); the margin covers other machines' allocators.
const WITHIN: f64 = 1.4;

#[test]
fn the_memory_estimate_bounds_the_measured_peak_both_ways() {
    for shape in ["builtin:creature", "builtin:torus:200"] {
        let out = crate::support::scratch("memory", &shape.replace(':', "-"));
        succeed(
            Command::new(env!("CARGO_BIN_EXE_symflow"))
                .args([
                    "--threads",
                    "2",
                    "run",
                    "default",
                    shape,
                    "--no-cache",
                    "-q",
                    "--out",
                ])
                .arg(&out),
        );
        // The process's peak RSS after each node (`peak_rss_mb`); the last is the item's.
        let trace = std::fs::read_to_string(out.join("trace.tsv")).unwrap();
        let header: Vec<&str> = trace.lines().next().unwrap().split('\t').collect();
        let col = header.iter().position(|&h| h == "peak_rss_mb").unwrap();
        let peak_mb = trace
            .lines()
            .skip(1)
            .map(|l| l.split('\t').nth(col).unwrap().parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        let item = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.is_dir())
            .unwrap();
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(item.join("symmetries.json")).unwrap()).unwrap();
        let n = json["n_vertices"].as_u64().unwrap();
        let est_mb = estimate_bytes(n) as f64 / 1e6;
        let ratio = est_mb / peak_mb;
        eprintln!("{shape}: {n} vertices, estimate {est_mb:.0} MB, measured peak {peak_mb:.0} MB");
        assert!(
            (1.0 / WITHIN..=WITHIN).contains(&ratio),
            "{shape} ({n} vertices): estimate {est_mb:.0} MB against a measured peak of \
             {peak_mb:.0} MB (ratio {ratio:.2})"
        );
    }
}

//! `symflow bench pipeline`: the whole pipeline as a user runs it — one cold process per mesh
//! and repeat (`symflow run … --no-cache`), timed from outside — with each stage's seconds from
//! the run's `trace.tsv` and the process's peak RSS. `--growth` runs generated tori from 5k to
//! 1M vertices and fits the exponent of time against vertex count.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::Context;

/// Arguments of `symflow bench pipeline`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchPipelineArgs {
    /// Meshes (files or built-ins), each run on its own.
    pub meshes: Vec<String>,
    /// Also (or, without meshes, only) the growth series: `builtin:torus:N` with about 5k, 50k,
    /// 200k and 1M vertices (N × N/2).
    #[arg(long)]
    pub growth: bool,
    /// Runs per mesh; the fastest is reported.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// The pipeline.
    #[arg(long, default_value = "default")]
    pub pipeline: String,
    /// Also write the table as CSV (with the commit and machine as a `#` line).
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
}

/// The growth series: torus sizes N (vertices N · N/2).
pub const GROWTH: &[u32] = &[100, 316, 632, 1414];

struct Measured {
    mesh: String,
    vertices: usize,
    wall: f64,
    peak_mb: f64,
    stages: Vec<(String, f64)>,
}

/// One cold run of `mesh` in a child process: wall seconds, peak RSS (MB) and per-node seconds.
fn run_once(
    args: &BenchPipelineArgs,
    mesh: &str,
    threads: usize,
    dir: &Path,
) -> anyhow::Result<Measured> {
    let _ = std::fs::remove_dir_all(dir);
    let t = Instant::now();
    let o = Command::new(std::env::current_exe()?)
        .args([
            "-q",
            "--threads",
            &threads.to_string(),
            "run",
            &args.pipeline,
            mesh,
            "--no-cache",
            "--out",
        ])
        .arg(dir)
        .stdout(Stdio::null())
        .output()?;
    let wall = t.elapsed().as_secs_f64();
    if !o.status.success() {
        anyhow::bail!("{mesh}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let trace = std::fs::read_to_string(dir.join("trace.tsv"))
        .with_context(|| format!("{mesh}: no trace.tsv"))?;
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split('\t').collect();
    let col = |name: &str| header.iter().position(|&h| h == name);
    let (node, secs, peak) = (col("node"), col("wall_s"), col("peak_rss_mb"));
    let mut stages = Vec::new();
    let mut peak_mb: f64 = 0.0;
    for l in lines {
        let c: Vec<&str> = l.split('\t').collect();
        let get = |i: Option<usize>| i.and_then(|i| c.get(i)).copied().unwrap_or("");
        stages.push((get(node).to_string(), get(secs).parse().unwrap_or(f64::NAN)));
        peak_mb = peak_mb.max(get(peak).parse().unwrap_or(0.0));
    }
    let vertices = std::fs::read(
        std::fs::read_dir(dir)?
            .flatten()
            .map(|e| e.path())
            .find(|p| p.is_dir())
            .map(|d| d.join("symmetries.json"))
            .unwrap_or_default(),
    )
    .ok()
    .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
    .and_then(|j| j["n_vertices"].as_u64())
    .unwrap_or(0) as usize;
    Ok(Measured {
        mesh: mesh.into(),
        vertices,
        wall,
        peak_mb,
        stages,
    })
}

/// Least-squares slope of `ln t` against `ln n`.
pub fn fitted_exponent(points: &[(f64, f64)]) -> f64 {
    let xs: Vec<f64> = points.iter().map(|p| p.0.ln()).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.1.ln()).collect();
    let m = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Runs `symflow bench pipeline`.
///
/// # Errors
/// A run failed, or the CSV cannot be written.
pub fn run(args: &BenchPipelineArgs, threads: usize) -> anyhow::Result<()> {
    let mut meshes = args.meshes.clone();
    if args.growth || meshes.is_empty() {
        meshes.extend(GROWTH.iter().map(|n| format!("builtin:torus:{n}")));
    }
    let dir = std::env::temp_dir().join(format!("symflow-bench-pipeline-{}", std::process::id()));
    let prov = crate::provenance::Provenance::here();
    let mut rows: Vec<Measured> = Vec::new();
    for mesh in &meshes {
        let mut best: Option<Measured> = None;
        for _ in 0..args.repeat.max(1) {
            let m = run_once(args, mesh, threads, &dir)?;
            if best.as_ref().is_none_or(|b| m.wall < b.wall) {
                best = Some(m);
            }
        }
        let m = best.expect("one repeat");
        eprintln!(
            "bench pipeline: {} ({} vertices) {:.2} s, peak {:.0} MB",
            m.mesh, m.vertices, m.wall, m.peak_mb
        );
        rows.push(m);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let nodes: Vec<String> = rows
        .first()
        .map(|r| r.stages.iter().map(|s| s.0.clone()).collect())
        .unwrap_or_default();
    let mut out = format!(
        "# symflow bench pipeline, {}, fastest of {} cold process(es) per mesh\n",
        prov.line(),
        args.repeat.max(1)
    );
    out.push_str(&format!(
        "mesh,vertices,process_s,peak_rss_mb,{}\n",
        nodes.join(",")
    ));
    for r in &rows {
        let by: BTreeMap<&str, f64> = r.stages.iter().map(|(n, s)| (n.as_str(), *s)).collect();
        let cols: Vec<String> = nodes
            .iter()
            .map(|n| {
                by.get(n.as_str())
                    .map_or(String::new(), |s| format!("{s:.3}"))
            })
            .collect();
        out.push_str(&format!(
            "{},{},{:.3},{:.0},{}\n",
            r.mesh,
            r.vertices,
            r.wall,
            r.peak_mb,
            cols.join(",")
        ));
    }
    let (comment, table) = out.split_once('\n').expect("two lines at least");
    println!("{comment}");
    print!("{}", table.replace(',', "\t"));
    let growth: Vec<&Measured> = rows
        .iter()
        .filter(|r| r.mesh.starts_with("builtin:torus:") && r.vertices > 0)
        .collect();
    if growth.len() >= 2 {
        let pts: Vec<(f64, f64)> = growth.iter().map(|r| (r.vertices as f64, r.wall)).collect();
        println!(
            "growth: time ∝ n^{:.2} over {} to {} vertices (least squares of ln t on ln n)",
            fitted_exponent(&pts),
            growth[0].vertices,
            growth[growth.len() - 1].vertices
        );
        for n in &nodes {
            let pts: Vec<(f64, f64)> = growth
                .iter()
                .filter_map(|r| {
                    r.stages
                        .iter()
                        .find(|s| &s.0 == n)
                        .map(|s| (r.vertices as f64, s.1.max(1e-4)))
                })
                .collect();
            println!("  {n}: n^{:.2}", fitted_exponent(&pts));
        }
        let local: Vec<String> = growth
            .windows(2)
            .map(|w| {
                let e = (w[1].wall / w[0].wall).ln()
                    / (w[1].vertices as f64 / w[0].vertices as f64).ln();
                format!("{}→{}: n^{e:.2}", w[0].vertices, w[1].vertices)
            })
            .collect();
        println!("  between sizes: {}", local.join(", "));
        let last = growth[growth.len() - 1];
        if let Some((node, s)) = last.stages.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
            println!(
                "at {} vertices {node} dominates ({s:.2} of {:.2} s)",
                last.vertices, last.wall
            );
        }
    }
    if let Some(p) = &args.csv {
        std::fs::write(p, &out).with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_exponent_of_a_power_law_is_its_power() {
        let pts: Vec<(f64, f64)> = [5e3, 5e4, 2e5, 1e6]
            .iter()
            .map(|&n: &f64| (n, 3e-6 * n.powf(1.15)))
            .collect();
        assert!((super::fitted_exponent(&pts) - 1.15).abs() < 1e-9);
    }
}

//! `symflow bench engine`: what the engine costs and gains. Engine overhead on many tiny items
//! through trivial stages (items/s), a fully cached rerun of a real batch against its cold run,
//! and the throughput of `--jobs 2` against `--jobs 1`.

use std::path::PathBuf;
use std::time::Instant;

use crate::commands::run::{run as run_pipeline, PipelineArgs};

/// Arguments of `symflow bench engine`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchEngineArgs {
    /// Real meshes (files or folders) for the cached-rerun and jobs measurements; ≥ 10 5k-vertex
    /// meshes make the figures meaningful.
    #[arg(required = true)]
    pub meshes: Vec<String>,
    /// Tiny items for the overhead measurement.
    #[arg(long, default_value_t = 200)]
    pub tiny: usize,
    /// Eigenpairs per mesh in the real batch.
    #[arg(long, default_value_t = 50)]
    pub k: usize,
}

const TRIVIAL: &str = r#"Pipeline(version: 1, nodes: [
    (id: "mesh", kind: "load"),
    (id: "ops", kind: "laplacian", inputs: {"mesh": "mesh.mesh"}),
])"#;

const REAL: &str = r#"Pipeline(version: 1, nodes: [
    (id: "mesh", kind: "load"),
    (id: "ops", kind: "laplacian", inputs: {"mesh": "mesh.mesh"}),
    (id: "spec", kind: "eigs", inputs: {"operators": "ops.operators"}, params: (k: K)),
])"#;

fn args(
    dir: &std::path::Path,
    pipeline: &std::path::Path,
    inputs: Vec<String>,
    tag: &str,
    jobs: usize,
) -> PipelineArgs {
    PipelineArgs {
        pipeline: pipeline.display().to_string(),
        inputs,
        out: dir.join(format!("out-{tag}")),
        cache: Some(dir.join(format!("cache-{}", tag.split('-').next().unwrap_or(tag)))),
        set: vec![],
        force: vec![],
        jobs: Some(jobs),
        max_memory: None,
        profile: None,
        no_cache: false,
        keep_going: false,
        report: false,
    }
}

fn timed(a: &PipelineArgs, par: faer::Par) -> anyhow::Result<f64> {
    let t = Instant::now();
    if !run_pipeline(a, &Default::default(), 1, par, true)? {
        anyhow::bail!(
            "the benchmark run failed; see {}",
            a.out.join("run.json").display()
        );
    }
    Ok(t.elapsed().as_secs_f64())
}

/// Runs the engine benchmark and prints its figures.
///
/// # Errors
/// A failed run or I/O error.
pub fn run_bench(a: &BenchEngineArgs) -> anyhow::Result<()> {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("symflow-bench-engine-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let trivial = dir.join("trivial.ron");
    std::fs::write(&trivial, TRIVIAL)?;
    let real = dir.join("real.ron");
    std::fs::write(&real, REAL.replace("(k: K)", &format!("(k: {})", a.k)))?;
    let seq = faer::Par::Seq;

    let tiny: Vec<String> = (0..a.tiny)
        .map(|_| "builtin:icosphere:1".to_string())
        .collect();
    let t_tiny = timed(&args(&dir, &trivial, tiny.clone(), "tiny-cold", 2), seq)?;
    let t_tiny_hit = timed(&args(&dir, &trivial, tiny, "tiny-warm", 2), seq)?;
    println!("engine overhead: {} tiny items (42 vertices, load + laplacian), --jobs 2: cold {:.3}s = {:.0} items/s; all cached {:.3}s = {:.0} items/s", a.tiny, t_tiny, a.tiny as f64 / t_tiny, t_tiny_hit, a.tiny as f64 / t_tiny_hit);

    let n = crate::engine::items::collect_items(&a.meshes, u64::MAX)
        .map_err(anyhow::Error::msg)?
        .len();
    let t1 = timed(&args(&dir, &real, a.meshes.clone(), "j1-cold", 1), seq)?;
    let t2 = timed(&args(&dir, &real, a.meshes.clone(), "j2-cold", 2), seq)?;
    let t2_par = timed(
        &args(&dir, &real, a.meshes.clone(), "j1par-cold", 1),
        faer::Par::rayon(2),
    )?;
    let t_warm = timed(&args(&dir, &real, a.meshes.clone(), "j2-warm", 2), seq)?;
    println!(
        "real batch: {n} meshes, load + laplacian + eigs (k = {}), cold caches:",
        a.k
    );
    println!(
        "  --jobs 1, 1 thread per stage:  {t1:.2}s  ({:.2} items/s)",
        n as f64 / t1
    );
    println!(
        "  --jobs 1, 2 threads per stage: {t2_par:.2}s  ({:.2} items/s)",
        n as f64 / t2_par
    );
    println!("  --jobs 2, 1 thread per stage:  {t2:.2}s  ({:.2} items/s): {:.2}x the throughput of --jobs 1", n as f64 / t2, t1 / t2);
    println!(
        "  fully cached rerun (--jobs 2): {t_warm:.3}s = {:.1}% of the cold --jobs 2 run",
        100.0 * t_warm / t2
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

pub use run_bench as run;

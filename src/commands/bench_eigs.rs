//! `symflow bench eigs`: per-stage times and peak memory of the spectrum, side by side with the
//! scipy peer (`eigsh(L, k, M, sigma=-0.01)`) when its Python is given.
//!
//! Like is compared with like: the Laplacian is assembled as the peer does (cotangent stiffness,
//! lumped mass, no area normalization), `OPENBLAS_NUM_THREADS` (and `OMP_NUM_THREADS`) of the
//! peer equal `--threads`, and `OPENBLAS_CORETYPE`/`OPENBLAS_L2_SIZE` are unset for the peer
//! (they slow a current numpy; the header says so).

use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use symflow_stages::eigs::{eigs_with_stats, restart_keep, EigsOptions, ShiftInvert, SolverUsed};
use symflow_stages::laplacian::{cotan_laplacian, LaplacianOptions};
use symflow_stages::mesh::{write_off, CleanOptions, ReadOptions};

use crate::input::{is_builtin, load_mesh};
use crate::rss::{peak_rss_bytes, reset_peak_rss};

/// Arguments of `symflow bench eigs`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchEigsArgs {
    /// Meshes: files or built-in shapes (e.g. `builtin:icosphere:7`, 163 842 vertices).
    #[arg(required = true)]
    pub meshes: Vec<String>,
    /// Values of k.
    #[arg(long, num_args = 1.., default_values_t = [50, 100, 200])]
    pub k: Vec<usize>,
    /// Python with numpy and scipy, to run the peer on the same meshes in the same sitting.
    #[arg(long, value_name = "PYTHON")]
    pub peer_python: Option<PathBuf>,
    /// The peer script.
    #[arg(long, default_value = "../shared/bench/peer_eigs.py")]
    pub peer_script: PathBuf,
    /// Also write the rows as JSON lines to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Repeat each measurement and keep the fastest, for machines with noisy neighbours. Each
    /// repeat runs the peer (every k) and then ours (every k), so that a slow spell of the
    /// machine falls on both sides of one repeat: `paired` is the median over repeats of our
    /// time over the peer's in the same repeat, `ratio` the best against the best.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
}

#[derive(Debug, Default, Clone)]
struct PeerRow {
    eigsh: f64,
    assembly: f64,
    peak_mb: f64,
    evals: Vec<f64>,
}

/// Memory read bandwidth of this machine in bytes/s (sums a 256 MiB array; best of 3).
fn read_bandwidth() -> f64 {
    let v = vec![1.0f64; 32 << 20];
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..3 {
        let t = Instant::now();
        sink += v.chunks(8).map(|c| c.iter().sum::<f64>()).sum::<f64>();
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(sink);
    (v.len() * 8) as f64 / best
}

/// Bytes the orthogonalization must read from the basis: one read of `V[:, 0..j+b]` per block
/// step (the least any full reorthogonalization needs; the solver makes two), replaying the
/// restart schedule of the solver.
fn basis_bytes(n: usize, k: usize, m: usize, b: usize, restarts: usize) -> f64 {
    let mut bytes = 0.0;
    let mut start = 0;
    let mm = m / b * b; // the first cycle fills whole blocks
    for cycle in 0..=restarts {
        let end = if cycle == 0 {
            mm
        } else {
            start + (m - start) / b * b
        };
        let mut j = start;
        while j + b <= end {
            bytes += 8.0 * n as f64 * (j + b) as f64;
            j += b;
        }
        start = restart_keep(k, end, b);
    }
    bytes
}

fn run_peer(
    args: &BenchEigsArgs,
    py: &PathBuf,
    mesh_file: &str,
    threads: usize,
    dir: &std::path::Path,
) -> anyhow::Result<HashMap<usize, PeerRow>> {
    let prefix = dir.join("ref");
    let mut cmd = std::process::Command::new(py);
    cmd.arg(&args.peer_script).arg(mesh_file).arg("--k");
    for k in &args.k {
        cmd.arg(k.to_string());
    }
    cmd.args([
        "--lap",
        "cotan",
        "--no-check",
        "--no-factor",
        "--save-prefix",
    ])
    .arg(&prefix);
    let t = threads.to_string();
    cmd.env("OPENBLAS_NUM_THREADS", &t)
        .env("OMP_NUM_THREADS", &t)
        .env("MKL_NUM_THREADS", &t);
    cmd.env_remove("OPENBLAS_CORETYPE")
        .env_remove("OPENBLAS_L2_SIZE");
    let out = cmd
        .output()
        .with_context(|| format!("cannot run the peer {}", py.display()))?;
    if !out.status.success() {
        anyhow::bail!(
            "the peer failed on {mesh_file}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let mut rows = HashMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let v: serde_json::Value =
            serde_json::from_str(line).with_context(|| format!("peer output: {line}"))?;
        let k = v["k"].as_u64().unwrap_or(0) as usize;
        let file = format!("{}_cotan_k{k}.txt", prefix.display());
        let evals = std::fs::read_to_string(&file)?
            .lines()
            .filter_map(|l| l.trim().parse().ok())
            .collect();
        rows.insert(
            k,
            PeerRow {
                eigsh: v["t_eigsh"].as_f64().unwrap_or(f64::NAN),
                assembly: v["t_assembly"].as_f64().unwrap_or(f64::NAN),
                peak_mb: v["peak_rss_mb_before_checks"].as_f64().unwrap_or(f64::NAN),
                evals,
            },
        );
    }
    Ok(rows)
}

/// Our measurements of one k over the repeats.
struct Ours {
    spectrum: symflow_stages::eigs::Spectrum,
    stats: symflow_stages::eigs::EigsStats,
    times: Vec<f64>,
    peak_mb: f64,
}

/// The median over repeats of `ours[r] / theirs[r]` (times of the same repeat).
fn paired_median(ours: &[f64], theirs: &[f64]) -> f64 {
    let mut r: Vec<f64> = ours.iter().zip(theirs).map(|(a, b)| a / b).collect();
    if r.is_empty() {
        return f64::NAN;
    }
    r.sort_by(f64::total_cmp);
    let m = r.len() / 2;
    if r.len() % 2 == 1 {
        r[m]
    } else {
        0.5 * (r[m - 1] + r[m])
    }
}

/// Largest eigenvalue difference relative to the eigenvalue (the first non-zero one for the
/// zero modes).
fn max_rel_diff(ours: &[f64], theirs: &[f64]) -> f64 {
    let floor = theirs
        .iter()
        .copied()
        .find(|&l| l > 1e-8 * theirs.last().copied().unwrap_or(1.0))
        .unwrap_or(1.0);
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| (a - b).abs() / b.abs().max(floor))
        .fold(0.0, f64::max)
}

/// Runs the benchmark and prints one row per (mesh, k).
///
/// # Errors
/// Loading, solver, peer or I/O errors.
pub fn run(args: &BenchEigsArgs, par: faer::Par, threads: usize) -> anyhow::Result<()> {
    if cfg!(debug_assertions) {
        eprintln!("warning: this is a debug build; benchmark with `cargo run --release`");
    }
    let bw = read_bandwidth();
    let mut json = args.json.as_ref().map(std::fs::File::create).transpose()?;
    println!(
        "# symflow bench eigs: threads={threads}, best of {} (peer and ours alternating), read bandwidth {:.1} GB/s; peer: {}",
        args.repeat.max(1),
        bw / 1e9,
        args.peer_python
            .as_ref()
            .map_or("none".to_string(), |p| format!(
                "{} (OPENBLAS_NUM_THREADS={threads}, OPENBLAS_CORETYPE/L2_SIZE unset)",
                p.display()
            ))
    );
    println!(
        "{:<16} {:>7} {:>4} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>4} {:>8} {:>8} {:>6} {:>6} {:>8} {:>7}",
        "mesh", "n", "k", "load", "lap", "factor", "iter", "eigs", "floor", "pk_MB", "res", "rst", "scipy", "py_pkMB", "ratio", "paired", "max_rel", "py_lap"
    );
    for name in &args.meshes {
        reset_peak_rss();
        let t0 = Instant::now();
        let loaded = load_mesh(name, &ReadOptions::default(), &CleanOptions::default())?;
        let t_load = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let ops = cotan_laplacian(
            &loaded.mesh,
            &LaplacianOptions {
                normalize_area: false,
                ..Default::default()
            },
        )?;
        let t_lap = t1.elapsed().as_secs_f64();
        let n = loaded.mesh.n_verts();
        let short = std::path::Path::new(name)
            .file_name()
            .map_or(name.clone(), |s| s.to_string_lossy().to_string());
        let tmp = std::env::temp_dir().join(format!(
            "symflow-bench-{}-{}",
            std::process::id(),
            short.replace(':', "_")
        ));
        std::fs::create_dir_all(&tmp)?;
        // The peer's mesh file (a built-in shape is written out for it).
        let peer_file = match &args.peer_python {
            Some(_) if is_builtin(name) => {
                let f = tmp.join("mesh.off");
                let mut w = std::io::BufWriter::new(std::fs::File::create(&f)?);
                write_off(&loaded.mesh, &mut w)?;
                w.flush()?;
                Some(f.display().to_string())
            }
            Some(_) => Some(name.clone()),
            None => None,
        };
        // Time of one block solve, for the floor.
        let opts0 = EigsOptions::default();
        let sigma = opts0.shift / ops.mass.iter().sum::<f64>();
        let si = ShiftInvert::new(&ops, sigma, opts0.block_size, par)?;
        let mut block = faer::Mat::<f64>::from_fn(n, opts0.block_size, |i, j| {
            ((i * 7 + j * 13) % 101) as f64 / 101.0
        });
        let t = Instant::now();
        for _ in 0..5 {
            si.apply(block.as_mut());
        }
        let per_solve = t.elapsed().as_secs_f64() / 5.0;
        drop(si);
        // Per k: the peer's fastest row and every repeat's time; our spectrum, fastest stats,
        // every repeat's time and the largest peak.
        let mut peer_best: HashMap<usize, PeerRow> = HashMap::new();
        let mut peer_times: HashMap<usize, Vec<f64>> = HashMap::new();
        let mut ours: HashMap<usize, Ours> = HashMap::new();
        for _ in 0..args.repeat.max(1) {
            if let (Some(py), Some(file)) = (&args.peer_python, &peer_file) {
                for (k, row) in run_peer(args, py, file, threads, &tmp)? {
                    peer_times.entry(k).or_default().push(row.eigsh);
                    match peer_best.get(&k) {
                        Some(b) if b.eigsh <= row.eigsh => {}
                        _ => {
                            peer_best.insert(k, row);
                        }
                    }
                }
            }
            for &k in &args.k {
                reset_peak_rss();
                let opts = EigsOptions {
                    k,
                    ..Default::default()
                };
                let (s, stats) = eigs_with_stats(&ops, &opts, par)?;
                let peak = peak_rss_bytes().map_or(f64::NAN, |b| b as f64 / 1048576.0);
                let total = stats.factor_seconds + stats.iterate_seconds;
                let o = ours.entry(k).or_insert_with(|| Ours {
                    spectrum: s,
                    stats: stats.clone(),
                    times: Vec::new(),
                    peak_mb: peak,
                });
                if total < o.stats.factor_seconds + o.stats.iterate_seconds {
                    o.stats = stats;
                }
                o.times.push(total);
                o.peak_mb = o.peak_mb.max(peak);
            }
        }
        for &k in &args.k {
            let Ours {
                spectrum: s,
                stats,
                times,
                peak_mb,
            } = ours.remove(&k).expect("every k ran");
            let res = s.max_relative_residual();
            let eig_total = stats.factor_seconds + stats.iterate_seconds;
            let floor = match s.solver {
                SolverUsed::ShiftInvert {
                    block_size,
                    subspace,
                    ..
                } => {
                    stats.factor_seconds
                        + s.block_solves as f64 * per_solve
                        + basis_bytes(n, k, subspace, block_size, s.restarts) / bw
                }
                SolverUsed::Dense => f64::NAN,
            };
            let p = peer_best.get(&k);
            let paired = peer_times
                .get(&k)
                .map_or(f64::NAN, |pt| paired_median(&times, pt));
            let (scipy, ratio, diff, py_pk, py_lap) = match p {
                Some(p) => (
                    p.eigsh,
                    eig_total / p.eigsh,
                    max_rel_diff(&s.evals, &p.evals),
                    p.peak_mb,
                    p.assembly,
                ),
                None => (f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN),
            };
            println!(
                "{:<16} {:>7} {:>4} {:>6.3} {:>6.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.0} {:>7.0e} {:>4} {:>8.3} {:>8.0} {:>6.3} {:>6.3} {:>8.1e} {:>7.3}",
                short, n, k, t_load, t_lap, stats.factor_seconds, stats.iterate_seconds, eig_total, floor, peak_mb, res, s.restarts, scipy, py_pk, ratio, paired, diff, py_lap
            );
            if let Some(f) = json.as_mut() {
                let row = serde_json::json!({
                    "mesh": name, "n": n, "k": k, "threads": threads, "load_s": t_load, "laplacian_s": t_lap,
                    "factor_s": stats.factor_seconds, "iterate_s": stats.iterate_seconds, "eigs_s": eig_total,
                    "floor_s": floor, "per_block_solve_s": per_solve, "factor_nnz": stats.factor_nnz,
                    "peak_rss_mb": peak_mb, "max_residual_rel": res, "restarts": s.restarts, "block_solves": s.block_solves,
                    "scipy_eigsh_s": scipy, "scipy_assembly_s": py_lap, "scipy_peak_rss_mb": py_pk, "ratio_vs_scipy": ratio,
                    "ratio_paired_median": paired, "eigs_s_per_repeat": times, "scipy_eigsh_s_per_repeat": peer_times.get(&k),
                    "max_rel_eval_diff": diff,
                });
                writeln!(f, "{row}")?;
            }
        }
        let _ = std::fs::remove_dir_all(&tmp);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::paired_median;

    #[test]
    fn the_paired_ratio_is_the_median_of_same_repeat_ratios() {
        // A slow spell in repeat 2 slows both sides: it does not move the median.
        assert_eq!(paired_median(&[1.0, 4.0, 1.2], &[4.0, 8.0, 4.0]), 0.3);
        assert_eq!(paired_median(&[1.0, 2.0], &[4.0, 4.0]), 0.375);
        assert!(paired_median(&[], &[]).is_nan());
    }
}

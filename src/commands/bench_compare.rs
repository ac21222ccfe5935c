//! `symflow bench compare MESH... --peer-python PY`: symflow's symmetry 0 and the Python peer
//! (`../shared/bench/peer_symmetry.py`: GIS sign search + ZoomOut) on the same meshes in the
//! same sitting, both timed end to end and scored with the same scorer against the ground
//! truth found beside each mesh.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use faer::Par;
use symflow_stages::detect::{detect_symmetries, DetectOptions};
use symflow_stages::mesh::{CleanOptions, ReadOptions};

use crate::eval::{dataset_of, ground_truth_beside, Score, ScoreOptions, Scorer};
use crate::input::load_mesh;

/// Arguments of `symflow bench compare`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Set-up of the peer (once per machine), as in ../shared/bench/README.md:
  python3 -m venv /tmp/peers
  /tmp/peers/bin/pip install numpy scipy potpourri3d trimesh robust-laplacian pyfmaps
Then:
  symflow --threads 2 bench compare ../shared/data/tosca_5k/meshes/*.off --peer-python /tmp/peers/bin/python

Both sides get the same thread count (OPENBLAS/OMP/MKL_NUM_THREADS for the peer);
OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE are unset for the peer (they slow current numpy).
Our time is the whole default chain in process (load excluded on both sides: the peer's
t_total minus t_load). Without --peer-python only symflow's columns are filled.")]
pub struct BenchCompareArgs {
    /// Meshes with ground truth beside them (the layout of ../shared/data).
    #[arg(required = true)]
    pub meshes: Vec<PathBuf>,
    /// Python with the peer's packages.
    #[arg(long)]
    pub peer_python: Option<PathBuf>,
    /// The peer script.
    #[arg(long, default_value = "../shared/bench/peer_symmetry.py")]
    pub peer_script: PathBuf,
    /// The peer's ZoomOut samples (`--zo-samples`; 0 = every vertex).
    #[arg(long, default_value_t = 500)]
    pub zo_samples: usize,
    /// Write the table as CSV here too.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
}

struct Side {
    seconds: f64,
    score: Score,
}

fn run_peer(
    args: &BenchCompareArgs,
    py: &PathBuf,
    mesh: &std::path::Path,
    threads: usize,
) -> anyhow::Result<(f64, Vec<i32>)> {
    let out_map = std::env::temp_dir().join(format!("symflow-peer-map-{}.txt", std::process::id()));
    let t = threads.to_string();
    let out = std::process::Command::new(py)
        .arg(&args.peer_script)
        .arg("--mesh")
        .arg(mesh)
        .arg("--out")
        .arg(&out_map)
        .args([
            "--method",
            "zoomout",
            "--zo-samples",
            &args.zo_samples.to_string(),
        ])
        .env("OPENBLAS_NUM_THREADS", &t)
        .env("OMP_NUM_THREADS", &t)
        .env("MKL_NUM_THREADS", &t)
        .env_remove("OPENBLAS_CORETYPE")
        .env_remove("OPENBLAS_L2_SIZE")
        .output()
        .with_context(|| format!("cannot run the peer {}", py.display()))?;
    anyhow::ensure!(
        out.status.success(),
        "the peer failed on {}: {}",
        mesh.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let line = String::from_utf8_lossy(&out.stdout)
        .lines()
        .last()
        .unwrap_or("")
        .to_string();
    let rec: serde_json::Value =
        serde_json::from_str(&line).with_context(|| format!("peer output: {line}"))?;
    let secs = rec["t_total"].as_f64().unwrap_or(f64::NAN) - rec["t_load"].as_f64().unwrap_or(0.0);
    let map = std::fs::read_to_string(&out_map)
        .with_context(|| format!("cannot read the peer's map {}", out_map.display()))?
        .lines()
        .filter_map(|l| l.trim().parse::<i32>().ok())
        .collect();
    let _ = std::fs::remove_file(&out_map);
    Ok((secs, map))
}

/// Runs the comparison; the table goes to stdout.
///
/// # Errors
/// A mesh without ground truth, a failed detection or peer run.
pub fn run(args: &BenchCompareArgs, par: Par, threads: usize) -> anyhow::Result<()> {
    let mut table = String::new();
    let _ = writeln!(
        table,
        "# symflow bench compare: threads={threads}; peer: {}",
        args.peer_python
            .as_ref()
            .map_or("not run (give --peer-python)".to_string(), |p| format!(
                "{} {} --method zoomout --zo-samples {} (OPENBLAS_CORETYPE/L2_SIZE unset)",
                p.display(),
                args.peer_script.display(),
                args.zo_samples
            ))
    );
    let _ = writeln!(
        table,
        "{:<20} {:<14} {:>6} | {:>7} {:>7} {:>6} | {:>7} {:>7} {:>6} | {:>6}",
        "dataset", "mesh", "verts", "ours s", "mean", "<=.25", "peer s", "mean", "<=.25", "time×"
    );
    let mut csv = String::from("dataset,mesh,vertices,ours_s,ours_mean,ours_under_0.25,peer_s,peer_mean,peer_under_0.25,time_ratio\n");
    let (mut sum_ours, mut sum_peer, mut n) = (0.0, 0.0, 0usize);
    let mut per_set: std::collections::BTreeMap<String, SetTotals> = Default::default();
    for mesh_path in &args.meshes {
        let name = mesh_path.display().to_string();
        let l = load_mesh(&name, &ReadOptions::default(), &CleanOptions::default())?;
        anyhow::ensure!(
            l.report.kept_vertices.len() == l.report.source_vertices,
            "{name}: cleaning dropped vertices; the peer's map would not compare"
        );
        let gt = ground_truth_beside(mesh_path)?
            .with_context(|| format!("{name}: no ground truth beside it"))?;
        let scorer = Scorer::new(
            &l.mesh,
            &gt.pairs,
            &gt.orbits,
            &ScoreOptions::default(),
            par,
        )?;
        let t = Instant::now();
        let d = detect_symmetries(&l.mesh, &DetectOptions::default(), par)?;
        let ours = Side {
            seconds: t.elapsed().as_secs_f64(),
            score: scorer.score(&d.report.symmetries[0].map),
        };
        let peer = match &args.peer_python {
            Some(py) => {
                let (seconds, map) = run_peer(args, py, mesh_path, threads)?;
                anyhow::ensure!(
                    map.len() == l.mesh.n_verts(),
                    "{name}: the peer's map has {} lines",
                    map.len()
                );
                Some(Side {
                    seconds,
                    score: scorer.score(&map),
                })
            }
            None => None,
        };
        let stem = mesh_path
            .file_stem()
            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
        let f = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:.p$}"));
        let ratio = peer.as_ref().map(|p| ours.seconds / p.seconds);
        let _ = writeln!(
            table,
            "{:<20} {:<14} {:>6} | {:>7.2} {:>7.4} {:>6.3} | {:>7} {:>7} {:>6} | {:>6}",
            dataset_of(&name),
            stem,
            l.mesh.n_verts(),
            ours.seconds,
            ours.score.mean,
            ours.score.fraction_under(0.25),
            f(peer.as_ref().map(|p| p.seconds), 2),
            f(peer.as_ref().map(|p| p.score.mean), 4),
            f(peer.as_ref().map(|p| p.score.fraction_under(0.25)), 3),
            f(ratio, 2),
        );
        let _ = writeln!(
            csv,
            "{},{stem},{},{},{},{},{},{},{},{}",
            dataset_of(&name),
            l.mesh.n_verts(),
            ours.seconds,
            ours.score.mean,
            ours.score.fraction_under(0.25),
            f(peer.as_ref().map(|p| p.seconds), 4),
            f(peer.as_ref().map(|p| p.score.mean), 6),
            f(peer.as_ref().map(|p| p.score.fraction_under(0.25)), 4),
            f(ratio, 4)
        );
        if let Some(p) = &peer {
            sum_ours += ours.seconds;
            sum_peer += p.seconds;
            n += 1;
            per_set.entry(dataset_of(&name)).or_default().add(
                ours.seconds,
                &ours.score,
                p.seconds,
                &p.score,
            );
        }
        print!("{table}");
        table.clear();
    }
    for (set, t) in &per_set {
        let m = f64::from(t.meshes);
        println!(
            "{set}: {} meshes; mean error ours {:.4}, peer {:.4}; failed shapes ours {}, peer {}; time ours/peer {:.2}",
            t.meshes,
            t.ours_error / m,
            t.peer_error / m,
            t.ours_failed,
            t.peer_failed,
            t.ours_s / t.peer_s
        );
    }
    if n > 0 {
        println!(
            "total over {n} meshes: ours {sum_ours:.1} s, peer {sum_peer:.1} s, ratio {:.2}",
            sum_ours / sum_peer
        );
    }
    if let Some(p) = &args.csv {
        std::fs::write(p, csv).with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

/// One dataset's sums over the meshes both sides ran (failed: < 99% of pairs ≤ 0.25).
#[derive(Default)]
struct SetTotals {
    meshes: u32,
    ours_s: f64,
    peer_s: f64,
    ours_error: f64,
    peer_error: f64,
    ours_failed: u32,
    peer_failed: u32,
}

impl SetTotals {
    fn add(
        &mut self,
        ours_s: f64,
        ours: &crate::eval::Score,
        peer_s: f64,
        peer: &crate::eval::Score,
    ) {
        let failed = |s: &crate::eval::Score| u32::from(s.fraction_under(0.25) < 0.99);
        self.meshes += 1;
        self.ours_s += ours_s;
        self.peer_s += peer_s;
        self.ours_error += ours.mean;
        self.peer_error += peer.mean;
        self.ours_failed += failed(ours);
        self.peer_failed += failed(peer);
    }
}

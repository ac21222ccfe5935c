//! `symflow bench paper --exp table1|fig3|fig6|fig7|all`: the paper's experiments on the
//! shared benchmark meshes, each as tables on stdout plus CSV and PNG/SVG plots in `--out`.
//! Detection runs in process (`symflow_stages::detect`, the default pipeline's chain).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use faer::Par;
use symflow_stages::characterize::cluster_1d;
use symflow_stages::detect::{detect_symmetries, DetectOptions, Detection};
use symflow_stages::fmap::{vertex_areas, SymmetryKind};
use symflow_stages::mesh::{clean, perturb, CleanOptions, Mesh, ReadOptions};

use crate::eval::{
    best_overlaps, ground_truth_beside, line_plot, repeatability_curve, Line, PlotSpec,
    ScoreOptions, Scorer,
};
use crate::input::load_mesh;

/// Arguments of `symflow bench paper`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Experiments (paper section and what is compared):
  table1  Table I: per-stage seconds at ~3.4k, ~10k and ~50k vertices (wolf0 4.3k,
          SHREC'07 152 10.5k, michael0 52.6k from tosca_hires / shrec07), beside the
          paper's figures (3.4 GHz Intel, 24 GB). Columns: biharmonic = laplacian + eigs +
          bdm, fmap, extraction = wks + sample + vote + characterize.
  fig6    Fig. 6: mean normalized error of symmetry 0 against additive Gaussian noise,
          sigma in units of the mean edge length (scored on the clean mesh).
  fig3    Fig. 3: every symmetry of the tosca_5k batch in the 1-D symmetry space
          (off-diagonality score), clustered over the whole batch.
  fig7    Fig. 7: repeatability against overlap of the partial-symmetry regions under
          SHREC'10-style perturbations (noise, micro-holes, scaling, local scaling,
          shortcuts, resampling), generated from TOSCA 5k shapes.
Needs the shared data (../shared/data or --data). Use a release build.")]
pub struct BenchPaperArgs {
    /// Which experiment.
    #[arg(long, value_parser = ["table1", "fig3", "fig6", "fig7", "all"], default_value = "all")]
    pub exp: String,
    /// The shared data folder (default: $SYMFLOW_DATA, else ../shared/data).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Where CSV files and plots go.
    #[arg(long, default_value = "paper-results")]
    pub out: PathBuf,
    /// Fewer shapes and levels (a smoke run of a few minutes at most).
    #[arg(long)]
    pub quick: bool,
}

/// The paper's Table I: `(points, biharmonic, fmap, extraction, total)` seconds.
const PAPER_TABLE1: [(u32, f64, f64, f64, f64); 3] = [
    (3400, 32.0, 2.0, 5.0, 39.0),
    (10000, 41.0, 3.0, 7.0, 51.0),
    (50000, 237.0, 4.0, 15.0, 256.0),
];

struct Ctx<'a> {
    data: PathBuf,
    /// Written at the head of every CSV.
    provenance: crate::provenance::Provenance,
    out: &'a Path,
    quick: bool,
    par: Par,
}

impl Ctx<'_> {
    fn mesh(&self, rel: &str) -> anyhow::Result<(PathBuf, Mesh)> {
        let path = self.data.join(rel);
        let l = load_mesh(
            &path.display().to_string(),
            &ReadOptions::default(),
            &CleanOptions::default(),
        )?;
        anyhow::ensure!(
            l.report.kept_vertices.len() == l.report.source_vertices,
            "{}: cleaning dropped vertices; the ground truth would not carry over",
            path.display()
        );
        Ok((path, l.mesh))
    }

    fn detect(&self, mesh: &Mesh) -> anyhow::Result<Detection> {
        Ok(detect_symmetries(
            mesh,
            &DetectOptions::default(),
            self.par,
        )?)
    }

    fn write(&self, name: &str, text: &str) -> anyhow::Result<()> {
        let p = self.out.join(name);
        let text = format!("{}{text}", self.provenance.csv_comment());
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        eprintln!("wrote {}", p.display());
        Ok(())
    }

    fn plot(&self, name: &str, spec: &PlotSpec) -> anyhow::Result<()> {
        for p in line_plot(&self.out.join(name), spec)? {
            eprintln!("wrote {}", p.display());
        }
        Ok(())
    }
}

/// Runs the chosen experiments.
///
/// # Errors
/// Missing data, a failed detection, unwritable outputs.
pub fn run(args: &BenchPaperArgs, par: Par) -> anyhow::Result<()> {
    let data = args
        .data
        .clone()
        .or_else(|| std::env::var_os("SYMFLOW_DATA").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("../shared/data"));
    anyhow::ensure!(
        data.join("tosca_5k").is_dir(),
        "no shared data at {} (give --data DIR)",
        data.display()
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let provenance = crate::provenance::Provenance::here();
    eprintln!("{}", provenance.line());
    let cx = Ctx {
        data,
        provenance,
        out: &args.out,
        quick: args.quick,
        par,
    };
    let all = args.exp == "all";
    if all || args.exp == "table1" {
        table1(&cx)?;
    }
    if all || args.exp == "fig6" {
        fig6(&cx)?;
    }
    if all || args.exp == "fig3" {
        fig3(&cx)?;
    }
    if all || args.exp == "fig7" {
        fig7(&cx)?;
    }
    Ok(())
}

fn table1(cx: &Ctx<'_>) -> anyhow::Result<()> {
    let meshes = [
        "tosca_hires/meshes/wolf0.off",
        "shrec07_watertight/meshes/152.off",
        "tosca_hires/meshes/michael0.off",
    ];
    let mut out = String::from(
        "Table I: seconds per stage (ours: this machine; paper: Intel 3.4 GHz, 24 GB)\n",
    );
    let _ = writeln!(
        out,
        "{:<36} {:>7} | {:>10} {:>6} {:>10} {:>7} | {:>6} {:>10} {:>6} {:>10} {:>7}",
        "mesh",
        "verts",
        "biharmonic",
        "fmap",
        "extraction",
        "total",
        "paper",
        "biharmonic",
        "fmap",
        "extraction",
        "total"
    );
    let mut csv = String::from("mesh,vertices,biharmonic_s,fmap_s,extraction_s,total_s,paper_points,paper_biharmonic_s,paper_fmap_s,paper_extraction_s,paper_total_s\n");
    for (rel, paper) in meshes.iter().zip(PAPER_TABLE1) {
        let (_, mesh) = cx.mesh(rel)?;
        let t = Instant::now();
        let d = cx.detect(&mesh)?;
        let total = t.elapsed().as_secs_f64();
        let sum = |names: &[&str]| -> f64 {
            d.timings
                .iter()
                .filter(|(s, _)| names.contains(s))
                .map(|x| x.1)
                .sum()
        };
        let bih = sum(&["laplacian", "eigs", "bdm"]);
        let fmap = sum(&["fmap"]);
        let ext = sum(&["wks", "sample", "vote", "characterize"]);
        let _ = writeln!(
            out,
            "{:<36} {:>7} | {:>10.2} {:>6.2} {:>10.2} {:>7.2} | {:>6} {:>10.0} {:>6.0} {:>10.0} {:>7.0}",
            rel, mesh.n_verts(), bih, fmap, ext, total, paper.0, paper.1, paper.2, paper.3, paper.4
        );
        let _ = writeln!(
            csv,
            "{rel},{},{bih},{fmap},{ext},{total},{},{},{},{},{}",
            mesh.n_verts(),
            paper.0,
            paper.1,
            paper.2,
            paper.3,
            paper.4
        );
    }
    print!("{out}");
    cx.write("table1.csv", &csv)
}

fn fig6(cx: &Ctx<'_>) -> anyhow::Result<()> {
    let shapes: &[&str] = if cx.quick {
        &["tosca_5k/meshes/cat0.off", "faust_5k/meshes/tr_reg_000.off"]
    } else {
        &[
            "tosca_5k/meshes/cat0.off",
            "tosca_5k/meshes/centaur0.off",
            "tosca_5k/meshes/dog0.off",
            "tosca_5k/meshes/michael0.off",
            "tosca_5k/meshes/wolf0.off",
            "faust_5k/meshes/tr_reg_000.off",
            "faust_5k/meshes/tr_reg_020.off",
            "faust_5k/meshes/tr_reg_040.off",
            "faust_5k/meshes/tr_reg_060.off",
        ]
    };
    let sigmas: &[f64] = if cx.quick {
        &[0.0, 0.2, 0.5]
    } else {
        &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0]
    };
    let mut csv = String::from("dataset,shape,sigma,mean_error,under_0.25\n");
    let mut rows: Vec<(String, f64, f64)> = Vec::new();
    for (k, rel) in shapes.iter().enumerate() {
        let (path, mesh) = cx.mesh(rel)?;
        let gt = ground_truth_beside(&path)?
            .with_context(|| format!("{}: no ground truth", path.display()))?;
        let scorer = Scorer::new(&mesh, &gt.pairs, &[], &ScoreOptions::default(), cx.par)?;
        let dataset = rel.split('/').next().unwrap_or("").to_string();
        for &s in sigmas {
            let noisy = perturb::gaussian_noise(&mesh, s, 1000 + k as u64);
            let d = cx.detect(&noisy)?;
            let sc = scorer.score(&d.report.symmetries[0].map);
            eprintln!("fig6 {rel} σ={s}: mean error {:.4}", sc.mean);
            let _ = writeln!(
                csv,
                "{dataset},{rel},{s},{},{}",
                sc.mean,
                sc.fraction_under(0.25)
            );
            rows.push((dataset.clone(), s, sc.mean));
        }
    }
    let mut datasets: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
    datasets.dedup();
    let mut table = String::from(
        "Fig. 6: mean normalized error of symmetry 0 against noise σ (× mean edge length)\n",
    );
    let _ = writeln!(table, "{:<10} {}", "sigma", datasets.join("  "));
    let mut lines = Vec::new();
    for ds in &datasets {
        let points: Vec<(f64, f64)> = sigmas
            .iter()
            .map(|&s| {
                let v: Vec<f64> = rows
                    .iter()
                    .filter(|r| &r.0 == ds && r.1 == s)
                    .map(|r| r.2)
                    .collect();
                (s, v.iter().sum::<f64>() / v.len() as f64)
            })
            .collect();
        lines.push(Line {
            label: ds.clone(),
            points,
            markers_only: false,
        });
    }
    for (i, &s) in sigmas.iter().enumerate() {
        let vals: Vec<String> = lines
            .iter()
            .map(|l| format!("{:.4}", l.points[i].1))
            .collect();
        let _ = writeln!(table, "{s:<10} {}", vals.join("  "));
    }
    print!("{table}");
    cx.write("fig6.csv", &csv)?;
    cx.plot(
        "fig6",
        &PlotSpec {
            title: "Mean normalized error against Gaussian noise".into(),
            x_label: "noise sigma / mean edge length".into(),
            y_label: "mean geodesic error / sqrt(area)".into(),
            x_range: None,
            y_range: None,
            lines,
            y_names: Vec::new(),
        },
    )
}

fn fig3(cx: &Ctx<'_>) -> anyhow::Result<()> {
    let dir = cx.data.join("tosca_5k/meshes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "off"))
        .collect();
    files.sort();
    if cx.quick {
        files.truncate(4);
    }
    let mut points: Vec<(String, usize, String, f64)> = Vec::new();
    for f in &files {
        let name = f
            .file_stem()
            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
        let (_, mesh) = cx.mesh(&format!("tosca_5k/meshes/{name}.off"))?;
        let d = cx.detect(&mesh)?;
        for s in &d.report.symmetries {
            let kind = if s.kind == SymmetryKind::Global {
                "global"
            } else {
                "partial"
            };
            points.push((name.clone(), s.id, kind.into(), s.offdiag_score));
        }
    }
    let scores: Vec<f64> = points.iter().map(|p| p.3).collect();
    let gap = symflow_stages::characterize::CharacterizeOptions::default().cluster_gap;
    let clusters = cluster_1d(&scores, gap);
    let mut csv = String::from("shape,symmetry,kind,offdiag_score,batch_cluster\n");
    for (p, c) in points.iter().zip(&clusters) {
        let _ = writeln!(csv, "{},{},{},{},{c}", p.0, p.1, p.2, p.3);
    }
    let n_clusters = clusters.iter().max().map_or(0, |m| m + 1);
    println!(
        "Fig. 3: {} symmetries of {} shapes in the symmetry space, {n_clusters} clusters (single linkage, gap {gap})",
        points.len(),
        files.len()
    );
    for c in 0..n_clusters {
        let members: Vec<&(String, usize, String, f64)> = points
            .iter()
            .zip(&clusters)
            .filter(|(_, &k)| k == c)
            .map(|(p, _)| p)
            .collect();
        let (lo, hi) = members
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.3), b.max(p.3))
            });
        let globals = members.iter().filter(|p| p.2 == "global").count();
        println!(
            "  cluster {c}: {} symmetries ({globals} global), scores {lo:.3}…{hi:.3}",
            members.len()
        );
    }
    cx.write("fig3.csv", &csv)?;
    let row: Vec<String> = files
        .iter()
        .map(|f| {
            f.file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned())
        })
        .collect();
    let lines = (0..n_clusters)
        .map(|c| Line {
            label: format!("cluster {c}"),
            points: points
                .iter()
                .zip(&clusters)
                .filter(|(_, &k)| k == c)
                .map(|(p, _)| (p.3, row.iter().position(|r| r == &p.0).unwrap_or(0) as f64))
                .collect(),
            markers_only: true,
        })
        .collect();
    cx.plot(
        "fig3",
        &PlotSpec {
            title: "Symmetry space: every symmetry of the tosca_5k batch".into(),
            x_label: "off-diagonality score <W,|C|>/sum|C|".into(),
            y_label: "shape".into(),
            x_range: None,
            y_range: Some((-0.5, row.len() as f64 - 0.5)),
            lines,
            y_names: row.clone(),
        },
    )
}

/// Vertex masks of the partial symmetries' regions, in the numbering of the source mesh
/// (`kept[v]` = source index of vertex `v`; vertices at `n_source` or beyond are dropped).
fn regions(d: &Detection, kept: &[u32], n_source: usize) -> Vec<Vec<bool>> {
    d.report
        .symmetries
        .iter()
        .filter(|s| s.kind == SymmetryKind::Partial)
        .map(|s| {
            let mut m = vec![false; n_source];
            for (v, &t) in s.map.iter().enumerate() {
                let src = kept.get(v).copied().unwrap_or(v as u32) as usize;
                if t >= 0 && src < n_source {
                    m[src] = true;
                }
            }
            m
        })
        .collect()
}

fn fig7(cx: &Ctx<'_>) -> anyhow::Result<()> {
    let shapes: &[&str] = if cx.quick {
        &["tosca_5k/meshes/cat0.off"]
    } else {
        &[
            "tosca_5k/meshes/cat0.off",
            "tosca_5k/meshes/dog0.off",
            "tosca_5k/meshes/wolf0.off",
            "tosca_5k/meshes/centaur0.off",
        ]
    };
    type Perturb = fn(&Mesh, u64) -> Mesh;
    let perturbations: [(&str, Perturb); 6] = [
        ("noise 0.3h", |m, s| perturb::gaussian_noise(m, 0.3, s)),
        ("micro-holes", |m, s| perturb::micro_holes(m, 6, 1.5, s)),
        ("scaling x2", |m, _| perturb::scaled(m, 2.0)),
        ("local scaling", |m, s| {
            perturb::local_scaling(m, 1.5, 0.15, s)
        }),
        ("shortcuts", |m, s| perturb::shortcuts(m, 3, s).0),
        ("resampling", |m, s| perturb::resampled(m, 0.5, s)),
    ];
    let grid: Vec<f64> = (0..=20).map(|i| f64::from(i) / 20.0).collect();
    let mut best: Vec<Vec<f64>> = vec![Vec::new(); perturbations.len()];
    let mut csv =
        String::from("perturbation,shape,null_components,perturbed_components,best_overlaps\n");
    for (k, rel) in shapes.iter().enumerate() {
        let (_, x) = cx.mesh(rel)?;
        let n = x.n_verts();
        let area = vertex_areas(&x);
        let dx = cx.detect(&x)?;
        let identity: Vec<u32> = (0..n as u32).collect();
        let xs = regions(&dx, &identity, n);
        for (p, (name, f)) in perturbations.iter().enumerate() {
            let raw = f(&x, 7000 + k as u64);
            let (y, report) = clean(&raw, name, &CleanOptions::default())?;
            let dy = cx.detect(&y)?;
            let ys = regions(&dy, &report.kept_vertices, n);
            let b = best_overlaps(&xs, &ys, &area);
            eprintln!(
                "fig7 {rel} {name}: {} null and {} perturbed components, best overlaps {:?}",
                xs.len(),
                ys.len(),
                b.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>()
            );
            let _ = writeln!(
                csv,
                "{name},{rel},{},{},{}",
                xs.len(),
                ys.len(),
                b.iter()
                    .map(|v| format!("{v:.4}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            best[p].extend(b);
        }
    }
    let mut table = String::from(
        "Fig. 7: repeatability R at overlap O (partial-symmetry regions, pooled over shapes)\n",
    );
    let _ = writeln!(
        table,
        "{:<15} {:>5} {:>6} {:>6} {:>6} {:>6}",
        "perturbation", "comps", "O=0.25", "O=0.5", "O=0.75", "O=0.9"
    );
    let mut lines = Vec::new();
    for (p, (name, _)) in perturbations.iter().enumerate() {
        let curve = repeatability_curve(&best[p], &grid);
        let at = |o: f64| {
            curve
                .iter()
                .find(|c| (c.0 - o).abs() < 1e-9)
                .map_or(f64::NAN, |c| c.1)
        };
        let _ = writeln!(
            table,
            "{name:<15} {:>5} {:>6.2} {:>6.2} {:>6.2} {:>6.2}",
            best[p].len(),
            at(0.25),
            at(0.5),
            at(0.75),
            at(0.9)
        );
        lines.push(Line {
            label: (*name).into(),
            points: curve,
            markers_only: false,
        });
    }
    print!("{table}");
    cx.write("fig7.csv", &csv)?;
    cx.plot(
        "fig7",
        &PlotSpec {
            title: "Repeatability of symmetric components against overlap".into(),
            x_label: "overlap O".into(),
            y_label: "repeatability R(O)".into(),
            x_range: Some((0.0, 1.0)),
            y_range: Some((0.0, 1.02)),
            lines,
            y_names: Vec::new(),
        },
    )
}

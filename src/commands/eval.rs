//! `symflow eval RUN_DIR`: scores a run's symmetry maps against ground truth.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use faer::Par;

use crate::eval::{
    evaluate_item, line_plot, run_items, summarize, DatasetSummary, ItemEval, Line, PlotSpec,
    ScoreOptions, TruthSource,
};

/// Arguments of `symflow eval`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Ground truth is found beside each item's source mesh when the folders follow the layout of
../shared/data (<set>/meshes/<mesh> with <set>/corres/ or <set>/corrs/; or <stem>_symmetry.txt
next to the mesh): dense .vts/.sym.vts (1-based), landmark .pid/.vts + .sym.info (0-based, with
4- and 8-element rotation orbits), full per-vertex maps. --gt DIR looks in DIR instead;
--gt FILE uses one per-vertex map for every item.

Error of a pair (a, b): the geodesic distance from map(a) to b over sqrt(area) (Kim et al.
2011). Within --exact-radius of b it is measured on a Steiner graph (--steiner-points per
edge: near exact, never below the true distance); beyond, by the heat method, clamped between
the straight segment and the edge path. A shape fails when fewer than 99% of its pairs are under 0.25.

The ground truth is checked too: a pair whose target lies, in the median, more than
--truth-tear (0.25) from the targets of the pairs with sources within --exact-radius of its
source is torn in the ground truth (dense sets only). Such pairs are counted, and the mean
without them is printed beside the mean over all pairs, which stays the headline figure.

Examples:
  symflow run default ../shared/data/tosca_5k/meshes --out runs/tosca
  symflow eval runs/tosca
  symflow eval runs/tosca --format json > tosca.json
  symflow eval runs/tosca --curves curves.csv --plot plots/")]
pub struct EvalArgs {
    /// A folder written by `symflow run` (with run.json).
    pub run_dir: PathBuf,
    /// Ground truth: a folder laid out like `corres/`, or one per-vertex map file.
    #[arg(long)]
    pub gt: Option<PathBuf>,
    /// Index base of a `--gt` map file (default: detected from its values).
    #[arg(long, value_parser = ["0", "1"])]
    pub gt_base: Option<String>,
    /// Output format on stdout.
    #[arg(long, value_parser = ["table", "json", "csv"], default_value = "table")]
    pub format: String,
    /// Also write the cumulative error curves (0 … 0.25) as CSV: dataset, item, which
    /// (symmetry0 | best), threshold, fraction.
    #[arg(long, value_name = "FILE.csv")]
    pub curves: Option<PathBuf>,
    /// Also write plots (PNG and SVG) of the curves into this folder.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// At most this many ground-truth pairs per mesh (evenly spaced).
    #[arg(long, default_value_t = 1000)]
    pub max_pairs: usize,
    /// Points inside each edge of the Steiner graph that measures short distances near
    /// exactly (more: closer to the exact geodesic, slower); 0 uses the heat method alone.
    #[arg(long, default_value_t = 8, value_name = "N")]
    pub steiner_points: usize,
    /// Radius around each target, over sqrt(area), measured on the Steiner graph.
    #[arg(long, default_value_t = 0.05, value_name = "R")]
    pub exact_radius: f64,
    /// Distance (over sqrt(area)) at which a ground-truth pair counts as torn from its
    /// neighbours; 0 turns the check off.
    #[arg(long, default_value_t = 0.25, value_name = "D")]
    pub truth_tear: f64,
}

/// The evaluation kept in the run folder (what `--format json` prints), read by `report`.
pub const EVAL_FILE: &str = "eval.json";

/// Evaluates every item of `args.run_dir`. Returns whether every item with ground truth
/// was scored.
///
/// # Errors
/// An unreadable run folder, no item with ground truth, or unwritable outputs.
pub fn run(args: &EvalArgs, par: Par) -> anyhow::Result<bool> {
    let truth = match &args.gt {
        None => TruthSource::Beside,
        Some(p) if p.is_dir() => TruthSource::Folder(p.clone()),
        Some(p) if p.is_file() => TruthSource::File(
            p.clone(),
            args.gt_base
                .as_deref()
                .map(|b| if b == "0" { 0 } else { 1 }),
        ),
        Some(p) => anyhow::bail!("--gt {}: no such file or folder", p.display()),
    };
    let items = run_items(&args.run_dir)?;
    let opts = ScoreOptions {
        max_pairs: args.max_pairs,
        steiner_points: args.steiner_points,
        exact_radius: args.exact_radius,
        truth_tear: args.truth_tear,
        ..Default::default()
    };
    let mut evals = Vec::with_capacity(items.len());
    for (i, it) in items.iter().enumerate() {
        let e = evaluate_item(&args.run_dir, it, &truth, &opts, par);
        match (&e.symmetry0, &e.error) {
            (Some(s), _) => tracing::info!(
                "[{}/{}] {}: mean {:.4}, {:.3} under 0.25",
                i + 1,
                items.len(),
                e.item,
                s.score.mean,
                s.score.fraction_under(0.25)
            ),
            (None, Some(err)) => tracing::warn!("{}: {err}", e.item),
            (None, None) => tracing::info!("{}: {}", e.item, e.status),
        }
        evals.push(e);
    }
    let sums = summarize(&evals);
    if evals.iter().all(|e| e.status == "no_ground_truth") {
        anyhow::bail!(
            "no item of {} has ground truth beside its mesh; give --gt",
            args.run_dir.display()
        );
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "schema": 1,
        // How the errors were measured: figures scored before the bracket (2026-12-21) are
        // 4–10 % lower, before the Steiner graph (2026-12-23) up to 1 % lower.
        "geodesic": opts.geodesic(),
        "run_dir": args.run_dir.display().to_string(),
        "items": evals,
        "datasets": sums,
    }))? + "\n";
    // Kept beside the run for `symflow report`, which shows it (through a temp file, so a
    // killed eval leaves the old one whole).
    let saved = args.run_dir.join(EVAL_FILE);
    let tmp = args
        .run_dir
        .join(format!(".{EVAL_FILE}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, &json)
        .and_then(|()| std::fs::rename(&tmp, &saved))
        .with_context(|| format!("cannot write {}", saved.display()))?;
    let out = match args.format.as_str() {
        "json" => json,
        "csv" => csv(&evals),
        _ => table(&evals, &sums),
    };
    print!("{out}");
    if let Some(path) = &args.curves {
        std::fs::write(path, curves_csv(&evals))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(dir) = &args.plot {
        for f in plot_curves(dir, &evals, &sums)? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(evals.iter().all(|e| e.status != "failed"))
}

fn num(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x.is_finite() {
        format!("{x:.4}")
    } else {
        "inf".into()
    }
}

fn table(evals: &[ItemEval], sums: &[DatasetSummary]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<20} {:<14} {:>6} {:>8} {:>8} {:>7} {:>5} {:>8} {:>7} {:>9}",
        "dataset",
        "item",
        "pairs",
        "mean",
        "median",
        "<=0.25",
        "best",
        "b.mean",
        "b<=.25",
        "orbits"
    );
    for e in evals {
        let orbits = e.orbits.as_ref().map_or("-".to_string(), |o| {
            format!("{}/{}/{}", o.by_symmetry0, o.by_any, o.landmarks)
        });
        match (&e.symmetry0, &e.best) {
            (Some(s0), Some(b)) => {
                let _ = writeln!(
                    s,
                    "{:<20} {:<14} {:>6} {:>8} {:>8} {:>7.3} {:>5} {:>8} {:>7.3} {:>9}",
                    e.dataset,
                    e.item,
                    s0.score.pairs,
                    num(s0.score.mean),
                    num(s0.score.median),
                    s0.score.fraction_under(0.25),
                    b.id,
                    num(b.score.mean_mapped),
                    b.score.fraction_under(0.25),
                    orbits
                );
            }
            _ => {
                let why = match (&e.error, e.orbits.is_some()) {
                    (Some(err), _) => err.clone(),
                    (None, true) => "rotation orbits only (sym0/any/landmarks):".into(),
                    (None, false) => e.status.replace('_', " "),
                };
                let _ = writeln!(s, "{:<20} {:<14} {why} {orbits}", e.dataset, e.item);
            }
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<20} {:>6} {:>6} {:>10} {:>10}  failed (<99% under 0.25)",
        "dataset", "items", "scored", "mean err", "best mean"
    );
    for d in sums {
        let failed = if d.failed_shapes.is_empty() {
            "none".to_string()
        } else {
            d.failed_shapes
                .iter()
                .map(|(n, f)| format!("{n} ({f:.2})"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            s,
            "{:<20} {:>6} {:>6} {:>10} {:>10}  {failed}{}",
            d.dataset,
            d.items,
            d.scored,
            num(d.mean_error),
            num(d.best_mean_error),
            if d.orbit_landmarks[0] > 0 {
                format!(
                    "; orbit landmarks sent within their orbit: {} by symmetry 0, {} by any, of {}",
                    d.orbit_landmarks[1], d.orbit_landmarks[2], d.orbit_landmarks[0]
                )
            } else {
                String::new()
            }
        );
    }
    for d in sums.iter().filter(|d| !d.truth_torn.is_empty()) {
        let items = d
            .truth_torn
            .iter()
            .map(|(n, t)| format!("{n} ({t})"))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            s,
            "{}: the ground truth itself tears at pairs of {items}; mean error without them {}",
            d.dataset,
            num(d.mean_error_untorn)
        );
    }
    for d in sums {
        let c = &d.confidence;
        if c.failed[0] + c.passed[0] == 0 {
            continue;
        }
        let _ = writeln!(
            s,
            "{}: symmetry 0's confidence is under {} (warned on) for {} of {} failed shapes and {} \
             of {} passing ones; AUC {} (the chance that a passing shape's is higher than a \
             failed one's)",
            d.dataset,
            symflow_stages::characterize::LOW_CONFIDENCE,
            c.failed[1],
            c.failed[0],
            c.passed[1],
            c.passed[0],
            c.auc.map_or("- (needs a failed and a passing shape)".into(), |a| format!("{a:.3}"))
        );
    }
    s
}

fn csv(evals: &[ItemEval]) -> String {
    let mut s = String::from(
        "dataset,item,status,pairs,mean,median,under_0.25,best_id,best_mean_mapped,best_under_0.25,orbit_landmarks,orbit_symmetry0,orbit_any\n",
    );
    for e in evals {
        let s0 = e.symmetry0.as_ref().map(|x| &x.score);
        let b = e.best.as_ref();
        let f = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            e.dataset,
            e.item,
            e.status,
            s0.map_or(0, |x| x.pairs),
            f(s0.map(|x| x.mean)),
            f(s0.map(|x| x.median)),
            f(s0.map(|x| x.fraction_under(0.25))),
            b.map_or(String::new(), |b| b.id.to_string()),
            f(b.map(|b| b.score.mean_mapped)),
            f(b.map(|b| b.score.fraction_under(0.25))),
            e.orbits.as_ref().map_or(0, |o| o.landmarks),
            e.orbits.as_ref().map_or(0, |o| o.by_symmetry0),
            e.orbits.as_ref().map_or(0, |o| o.by_any),
        );
    }
    s
}

fn curves_csv(evals: &[ItemEval]) -> String {
    let mut s = String::from("dataset,item,which,threshold,fraction\n");
    for e in evals {
        for (which, sc) in [("symmetry0", &e.symmetry0), ("best", &e.best)] {
            if let Some(sc) = sc {
                for (t, f) in &sc.score.under {
                    let _ = writeln!(s, "{},{},{which},{t},{f}", e.dataset, e.item);
                }
            }
        }
    }
    s
}

/// Cumulative-curve plots: one with the mean curve of every dataset, and one per dataset
/// with a curve per item.
fn plot_curves(
    dir: &Path,
    evals: &[ItemEval],
    sums: &[DatasetSummary],
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let spec = |title: String, lines: Vec<Line>| PlotSpec {
        title,
        x_label: "geodesic error / sqrt(area)".into(),
        y_label: "fraction of ground-truth pairs".into(),
        x_range: Some((0.0, 0.25)),
        y_range: Some((0.0, 1.02)),
        lines,
        y_names: Vec::new(),
    };
    let mut written = Vec::new();
    let all: Vec<Line> = sums
        .iter()
        .filter(|d| !d.curve.is_empty())
        .map(|d| Line {
            label: format!("{} (mean {})", d.dataset, num(d.mean_error)),
            points: d.curve.clone(),
            markers_only: false,
        })
        .collect();
    written.extend(line_plot(
        &dir.join("error-curves"),
        &spec("Symmetry 0: cumulative error, per dataset".into(), all),
    )?);
    for d in sums.iter().filter(|d| d.scored > 0) {
        let lines = evals
            .iter()
            .filter(|e| e.dataset == d.dataset)
            .filter_map(|e| {
                e.symmetry0.as_ref().map(|s| Line {
                    label: e.item.clone(),
                    points: s.score.under.clone(),
                    markers_only: false,
                })
            })
            .collect();
        let name = crate::engine::items::safe_name(&d.dataset);
        written.extend(line_plot(
            &dir.join(format!("error-curves-{name}")),
            &spec(
                format!("{}: cumulative error of symmetry 0", d.dataset),
                lines,
            ),
        )?);
    }
    Ok(written)
}

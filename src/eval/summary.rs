//! Per-dataset summaries of item evaluations.

use serde::Serialize;

use super::run_dir::ItemEval;

/// A shape fails when fewer than this fraction of its pairs are under 0.25 (the issue's
/// "≥ 99 % of its pairs under 0.25").
pub const PASS_FRACTION: f64 = 0.99;

/// One dataset's summary.
#[derive(Clone, Debug, Serialize)]
pub struct DatasetSummary {
    /// The dataset.
    pub dataset: String,
    /// Items in it.
    pub items: usize,
    /// Items scored on reflection pairs.
    pub scored: usize,
    /// Items without ground truth.
    pub no_ground_truth: usize,
    /// Items whose evaluation failed.
    pub failed: usize,
    /// Mean over scored items of symmetry 0's mean error.
    pub mean_error: f64,
    /// Mean over scored items of the best symmetry's mean error over mapped pairs.
    pub best_mean_error: f64,
    /// Mean over scored items of symmetry 0's mean error over the pairs not torn in the
    /// ground truth (`ScoreOptions::truth_tear`); `mean_error` when no pair is torn.
    pub mean_error_untorn: f64,
    /// Items with pairs torn in the ground truth, with their count.
    pub truth_torn: Vec<(String, usize)>,
    /// Items with fewer than 99 % of pairs under 0.25 (symmetry 0), with that fraction.
    pub failed_shapes: Vec<(String, f64)>,
    /// The mean cumulative curve of symmetry 0: `(threshold, mean fraction)`.
    pub curve: Vec<(f64, f64)>,
    /// Rotation-orbit landmarks, and those sent to another orbit member by symmetry 0 and
    /// by any symmetry.
    pub orbit_landmarks: [usize; 3],
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Groups `items` by dataset (in first-seen order) and summarizes each.
pub fn summarize(items: &[ItemEval]) -> Vec<DatasetSummary> {
    let mut names: Vec<&str> = Vec::new();
    for it in items {
        if !names.contains(&it.dataset.as_str()) {
            names.push(&it.dataset);
        }
    }
    names
        .into_iter()
        .map(|name| {
            let of: Vec<&ItemEval> = items.iter().filter(|i| i.dataset == name).collect();
            let scored: Vec<&ItemEval> = of
                .iter()
                .copied()
                .filter(|i| i.symmetry0.is_some())
                .collect();
            let curve =
                scored.first().map_or_else(Vec::new, |first| {
                    let s0 = &first.symmetry0.as_ref().expect("scored").score;
                    s0.under
                        .iter()
                        .enumerate()
                        .map(|(k, &(t, _))| {
                            (
                                t,
                                mean(scored.iter().map(|i| {
                                    i.symmetry0.as_ref().expect("scored").score.under[k].1
                                })),
                            )
                        })
                        .collect()
                });
            let mut orbit = [0; 3];
            for o in of.iter().filter_map(|i| i.orbits.as_ref()) {
                orbit[0] += o.landmarks;
                orbit[1] += o.by_symmetry0;
                orbit[2] += o.by_any;
            }
            DatasetSummary {
                dataset: name.to_string(),
                items: of.len(),
                scored: scored.len(),
                no_ground_truth: of.iter().filter(|i| i.status == "no_ground_truth").count(),
                failed: of.iter().filter(|i| i.status == "failed").count(),
                mean_error: mean(
                    scored
                        .iter()
                        .map(|i| i.symmetry0.as_ref().expect("scored").score.mean),
                ),
                mean_error_untorn: mean(
                    scored
                        .iter()
                        .map(|i| i.symmetry0.as_ref().expect("scored").score.mean_untorn),
                ),
                truth_torn: scored
                    .iter()
                    .filter_map(|i| {
                        let t = i.symmetry0.as_ref().expect("scored").score.truth_torn;
                        (t > 0).then(|| (i.item.clone(), t))
                    })
                    .collect(),
                best_mean_error: mean(
                    scored
                        .iter()
                        .filter_map(|i| i.best.as_ref().map(|b| b.score.mean_mapped)),
                ),
                failed_shapes: scored
                    .iter()
                    .filter_map(|i| {
                        let f = i
                            .symmetry0
                            .as_ref()
                            .expect("scored")
                            .score
                            .fraction_under(0.25);
                        (f < PASS_FRACTION).then(|| (i.item.clone(), f))
                    })
                    .collect(),
                curve,
                orbit_landmarks: orbit,
            }
        })
        .collect()
}

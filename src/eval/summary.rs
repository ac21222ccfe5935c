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
    /// How well symmetry 0's confidence tells the failed shapes from the passing ones.
    pub confidence: Calibration,
}

/// How symmetry 0's `confidence` separates the scored shapes that fail (under
/// [`PASS_FRACTION`] of their pairs under 0.25) from those that pass, over the shapes whose
/// report has a confidence (`docs/sensitivity.md` § Confidence).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Calibration {
    /// The chance that a passing shape's confidence is above a failing one's, ties counting
    /// half (the area under the ROC curve): 1 when every failure is below every pass, 0.5 for
    /// a confidence that knows nothing; `None` without a shape of each kind.
    pub auc: Option<f64>,
    /// Failed shapes, and those of them under the warning line
    /// (`symflow_stages::characterize::LOW_CONFIDENCE`).
    pub failed: [usize; 2],
    /// Passing shapes, and those of them under the warning line.
    pub passed: [usize; 2],
}

impl Calibration {
    /// The calibration of `(confidence, passed)` per shape, warned on below `low`.
    pub fn of(shapes: &[(f64, bool)], low: f64) -> Self {
        let pick = |passed: bool| -> Vec<f64> {
            shapes
                .iter()
                .filter(|s| s.1 == passed)
                .map(|s| s.0)
                .collect()
        };
        let (pass, fail) = (pick(true), pick(false));
        let wins: f64 = pass
            .iter()
            .flat_map(|&p| {
                fail.iter().map(move |&f| match p.total_cmp(&f) {
                    std::cmp::Ordering::Greater => 1.0,
                    std::cmp::Ordering::Equal => 0.5,
                    std::cmp::Ordering::Less => 0.0,
                })
            })
            .sum();
        let warned = |v: &[f64]| v.iter().filter(|&&c| c < low).count();
        Self {
            auc: (!pass.is_empty() && !fail.is_empty())
                .then(|| wins / (pass.len() * fail.len()) as f64),
            failed: [fail.len(), warned(&fail)],
            passed: [pass.len(), warned(&pass)],
        }
    }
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
            let calibration: Vec<(f64, bool)> = scored
                .iter()
                .filter_map(|i| {
                    let s0 = i.symmetry0.as_ref().expect("scored");
                    s0.confidence
                        .map(|c| (c, s0.score.fraction_under(0.25) >= PASS_FRACTION))
                })
                .collect();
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
                confidence: Calibration::of(
                    &calibration,
                    symflow_stages::characterize::LOW_CONFIDENCE,
                ),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibration_counts_pairs_of_a_pass_above_a_failure_and_the_shapes_under_the_line() {
        // Every pass above every failure: 1; and the shapes under 0.5 of each kind.
        let c = Calibration::of(
            &[(0.9, true), (0.6, true), (0.3, false), (0.55, false)],
            0.5,
        );
        assert_eq!(c.auc, Some(1.0));
        assert_eq!((c.failed, c.passed), ([2, 1], [2, 0]));
        // One of the four pairs the wrong way, one tied: (2 + 0.5) / 4.
        let c = Calibration::of(&[(0.9, true), (0.4, true), (0.4, false), (0.7, false)], 0.5);
        assert_eq!(c.auc, Some(0.625));
        assert_eq!((c.failed, c.passed), ([2, 1], [2, 1]));
        // The other way round: 0; no failure: no AUC.
        let c = Calibration::of(&[(0.1, true), (0.9, false)], 0.5);
        assert_eq!(c.auc, Some(0.0));
        assert_eq!(Calibration::of(&[(0.1, true)], 0.5).auc, None);
        assert_eq!(Calibration::of(&[], 0.5), Calibration::default());
    }
}

//! Scoring symmetry maps against ground truth: the benchmarks' ground-truth formats, the
//! geodesic error protocol of Kim, Lipman & Funkhouser 2011, run-folder evaluation with
//! per-dataset summaries, and plots.

mod plot;
mod repeat;
mod run_dir;
mod score;
mod summary;
mod tears;
mod truth;

pub use plot::{line_plot, Line, PlotError, PlotSpec};
pub use repeat::{best_overlaps, overlap, repeatability_curve};
pub use run_dir::{
    clean_options, dataset_of, evaluate_item, read_symmetries, run_items, EvalError, ItemEval,
    OrbitEval, SymScore, SymSummary, TruthSource,
};
pub use score::{score_map, Score, ScoreError, ScoreOptions, Scorer};
pub use summary::{summarize, Calibration, DatasetSummary};
pub use tears::{torn_pairs, MIN_NEIGHBOURS};
pub use truth::{
    detect_base, full_map_truth, ground_truth_beside, ground_truth_in, GroundTruth, TruthError,
    TruthFormat,
};

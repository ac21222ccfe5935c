//! Scoring symmetry maps against ground truth: the benchmarks' ground-truth formats, and the
//! geodesic error protocol of Kim, Lipman & Funkhouser 2011.

mod score;
mod truth;

pub use score::{score_map, Score, ScoreOptions};
pub use truth::{ground_truth_for, GroundTruth, TruthError};

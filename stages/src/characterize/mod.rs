//! Symmetry characterization (paper §IV): the off-diagonality score of each functional map,
//! the 1-D symmetry space it defines, a clustering of it, and each symmetry's distortion and
//! coverage.

mod choice;
mod cluster;
mod confidence;
mod offdiag;
mod own_side;
mod report;

pub use choice::{deciding_branch, order_symmetries, ranked, tie_class, Ranked};
pub use cluster::cluster_1d;
pub use confidence::{
    confidence, margin_factor, rival_margin, set_confidence, LOW as LOW_CONFIDENCE,
};
pub use offdiag::{offdiag_score, offdiag_weights};
pub use own_side::{own_side, OwnSide};
pub(crate) use own_side::{own_side_on, OwnSideMesh};
pub use report::{characterize, CharacterizeOptions, CharacterizedSymmetry, SymmetryReport};

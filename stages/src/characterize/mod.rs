//! Symmetry characterization (paper §IV): the off-diagonality score of each functional map,
//! the 1-D symmetry space it defines, a clustering of it, and each symmetry's distortion and
//! coverage.

mod cluster;
mod offdiag;
mod report;

pub use cluster::cluster_1d;
pub use offdiag::{offdiag_score, offdiag_weights};
pub use report::{characterize, CharacterizeOptions, CharacterizedSymmetry, SymmetryReport};

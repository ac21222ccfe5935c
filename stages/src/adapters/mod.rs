//! Thin adapters from the numerics to the [`crate::stage::Stage`] contract, one per kind.

mod eigs;
mod laplacian;
mod load;

pub use eigs::{EigsDenseStage, EigsStage};
pub use laplacian::LaplacianStage;
pub use load::{LoadParams, LoadStage};

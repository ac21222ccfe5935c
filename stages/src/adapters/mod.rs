//! Thin adapters from the numerics to the [`crate::stage::Stage`] contract, one per kind.

#[macro_use]
mod declare;

mod bdm;
mod characterize;
mod checks;
mod descriptors;
mod eigs;
mod fmap;
mod laplacian;
mod load;
#[cfg(test)]
mod refusals;
mod sample;
mod vote;

pub use bdm::BdmStage;
pub use characterize::CharacterizeStage;
pub use descriptors::{HksStage, WksStage};
pub use eigs::{EigsDenseStage, EigsStage};
pub use fmap::FmapStage;
pub use laplacian::LaplacianStage;
pub use load::{LoadParams, LoadStage, MAX_FACES, MAX_VERTICES};
pub use sample::SampleStage;
pub use vote::VoteStage;

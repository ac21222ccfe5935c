//! Biharmonic distance (Lipman, Rustamov & Funkhouser 2010): a spectral embedding, distances on
//! demand, and an exact variant through the Green's function for small meshes.

mod embedding;
mod exact;

pub(crate) use embedding::{argmax, sq_dist};
pub use embedding::{biharmonic_embedding, BdmError, BdmOptions, Embedding};
pub use exact::exact_biharmonic_distances;

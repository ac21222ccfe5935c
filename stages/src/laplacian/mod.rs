//! The cotangent Laplace–Beltrami operator: stiffness `L` and diagonal mass `M`.

mod cotan;
mod error;

pub use cotan::{cotan_laplacian, LaplacianOptions, MassKind, Operators};
pub use error::LaplacianError;

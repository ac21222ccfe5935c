//! The smallest eigenpairs of `L φ = λ M φ`: shift-invert block Krylov–Schur over a sparse
//! Cholesky factorization, or a dense solve for tiny problems.

mod dense;
pub(crate) mod krylov_schur;
mod options;
mod row_solve;
mod shift_invert;
mod solve;

pub use krylov_schur::{restart_keep, Orthogonalization};
pub use options::{EigsError, EigsOptions, SolverKind, SolverUsed, Spectrum};
pub use shift_invert::ShiftInvert;
pub use solve::{eigs, eigs_with_stats, stiffness_mul, EigsStats};

//! symflow's numerics: meshes, the Laplace–Beltrami operator, its spectrum, and (to come) the
//! symmetry-detection stages, as plain functions over plain data. No orchestration here.
//!
//! Conventions, stated once:
//! - The stiffness `L` is **positive semidefinite** (`L_ij = −(cot α + cot β)/2`,
//!   `L·1 = 0`); `M` is diagonal; eigenproblems are `L φ = λ M φ` with `λ ≥ 0`.
//! - Dense matrices are column-major, shapes written `(rows, cols)`, e.g. `evecs: (n_verts, k)`.
//! - Vertex indices are 0-based everywhere inside symflow.
#![warn(missing_docs)]

pub mod adapters;
pub mod eigs;
pub mod laplacian;
pub mod mesh;
pub mod shapes;
pub mod stage;

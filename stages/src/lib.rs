//! symflow's numerics: meshes, the Laplace–Beltrami operator, its spectrum, and the
//! symmetry-detection stages, as plain functions over plain data. No orchestration here.
//!
//! Conventions, stated once:
//! - The stiffness `L` is **positive semidefinite** (`L_ij = −(cot α + cot β)/2`,
//!   `L·1 = 0`); `M` is diagonal; eigenproblems are `L φ = λ M φ` with `λ ≥ 0`.
//! - Dense matrices are column-major, shapes written `(rows, cols)`, e.g. `evecs: (n_verts, k)`;
//!   per-vertex tables (embeddings, descriptors) are row-major and say so.
//! - Vertex indices are 0-based everywhere inside symflow.
//! - Functional maps follow ZoomOut's pull-back convention: `Φ C ≈ Π Φ` with `Π[v, T(v)] = 1`.
#![warn(missing_docs)]

pub mod adapters;
pub mod bdm;
pub mod characterize;
pub mod descriptors;
pub mod detect;
pub mod eigs;
pub mod fmap;
pub mod geodesic;
pub mod lanes;
pub mod laplacian;
pub mod mesh;
pub mod sample;
pub mod shapes;
pub mod stage;
pub mod vote;

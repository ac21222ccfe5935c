//! Dense solve of `L φ = λ M φ` through `M^{-1/2} L M^{-1/2} u = λ u`, for problems too small
//! for a Krylov subspace. O(n³) time, O(n²) memory.
#![expect(non_snake_case)]

use faer::{Mat, Side};

use super::EigsError;
use crate::laplacian::Operators;

/// The `k` smallest eigenpairs: `(λ ascending, Φ (n, k) M-orthonormal)`.
pub(crate) fn dense_eigs(ops: &Operators, k: usize) -> Result<(Vec<f64>, Mat<f64>), EigsError> {
    let n = ops.n_verts();
    let inv_sqrt: Vec<f64> = ops.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let mut T = Mat::<f64>::zeros(n, n);
    for (j, col) in ops.stiffness.outer_iterator().enumerate() {
        for (i, &v) in col.iter() {
            T[(i, j)] += v * inv_sqrt[i] * inv_sqrt[j];
        }
    }
    let evd = T
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| EigsError::Dense(format!("{e:?}")))?;
    let evals = (0..k).map(|i| evd.S().column_vector()[i]).collect();
    let Phi = Mat::<f64>::from_fn(n, k, |r, c| evd.U()[(r, c)] * inv_sqrt[r]);
    Ok((evals, Phi))
}

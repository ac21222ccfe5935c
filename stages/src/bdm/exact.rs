//! Exact discrete biharmonic distances through the Green's function, for small meshes and for
//! bounding the truncation error of the spectral embedding.
//!
//! With `Δ = M⁻¹L` and the full M-orthonormal eigenbasis, the biharmonic Green's function is
//! `G = Σ_{λ>0} φ φᵀ / λ²`. Its column for a source `y` is found with two singular Poisson
//! solves (Lipman et al. 2010, §4): `L h = e_y − m/A` and `L g = M h`, both with `1ᵀM(·) = 0`.
//! Then `d_B(x, y)² = g_x(x) + g_y(y) − 2 g_y(x)`. The singular `L` is regularized as
//! `L + εM` with `ε = 1e-7 · λ₁` (relative error `ε/λ₁` in the solution) and the constant is
//! projected out exactly.

use faer::{Mat, Par};

use crate::eigs::{EigsError, ShiftInvert};
use crate::laplacian::Operators;

/// Exact biharmonic distances among `verts`, `(m, m)`. `lambda1` is the smallest non-zero
/// eigenvalue (it sets the regularization). Cost: one factorization and `2m` solves.
///
/// # Errors
/// The factorization failed.
pub fn exact_biharmonic_distances(
    ops: &Operators,
    verts: &[u32],
    lambda1: f64,
    par: Par,
) -> Result<Vec<f64>, EigsError> {
    let n = ops.n_verts();
    let m = verts.len();
    let eps = 1e-7 * lambda1;
    let block = m.clamp(1, 16);
    let fact = ShiftInvert::new(ops, -eps, block, par)?;
    let area: f64 = ops.mass.iter().sum();
    let project = |col: &mut [f64]| {
        let mean: f64 = col.iter().zip(&ops.mass).map(|(x, w)| x * w).sum::<f64>() / area;
        col.iter_mut().for_each(|x| *x -= mean);
    };
    // Column j of g becomes g_{verts[j]}, solved in place, `block` columns at a time.
    let mut g = Mat::<f64>::zeros(n, m);
    for start in (0..m).step_by(block) {
        let cols = start..(start + block).min(m);
        for j in cols.clone() {
            let col = column(&mut g, j);
            for (x, w) in col.iter_mut().zip(&ops.mass) {
                *x = -w / area;
            }
            col[verts[j] as usize] += 1.0;
        }
        fact.solve_in_place(g.as_mut().subcols_mut(start, cols.len()));
        for j in cols.clone() {
            let col = column(&mut g, j);
            project(col);
            col.iter_mut().zip(&ops.mass).for_each(|(x, w)| *x *= w);
        }
        fact.solve_in_place(g.as_mut().subcols_mut(start, cols.len()));
        for j in cols {
            project(column(&mut g, j));
        }
    }
    let mut d = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            let (vi, vj) = (verts[i] as usize, verts[j] as usize);
            let sq = g[(vi, i)] + g[(vj, j)] - 2.0 * g[(vi, j)];
            d[i * m + j] = sq.max(0.0).sqrt();
        }
    }
    Ok(d)
}

/// Column `j` of `g` as a slice.
fn column(g: &mut Mat<f64>, j: usize) -> &mut [f64] {
    g.col_mut(j)
        .try_as_col_major_mut()
        .expect("a Mat's columns are contiguous")
        .as_slice_mut()
}

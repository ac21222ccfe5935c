//! Least-squares functional maps (Ovsjanikov et al. 2012, §5): `C` (`(k, k)`, column-major)
//! with `Φ C ≈ Π Φ` (row `v` of `Φ C` ≈ row `T(v)` of `Φ`; the pull-back convention of
//! ZoomOut), regularized by commutativity with the Laplacian, `‖CΛ − ΛC‖²` (an isometry
//! commutes with it exactly).
//!
//! Column `j` solves `(AᵀWA + μ′ D_j) c_j = AᵀW b_j` with `A`, `B` the constrained rows of
//! `Φ` and of `ΠΦ`, `W` the row weights, `D_j = diag((λ_i − λ_j)² / λ_{k−1}²)` and
//! `μ′ = μ · tr(AᵀWA) / k`, so `μ` is free of scale and of the number of rows.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Fits `C` from row pairs: `a` and `b` are `(r, k)` row-major (`a[v]·C ≈ b[v]`), `w` the row
/// weights `(r,)`, `evals` `(k,)`.
pub fn fit_rows(a: &[f64], b: &[f64], w: &[f64], evals: &[f64], k: usize, mu: f64) -> Vec<f64> {
    let r = w.len();
    let am = Mat::<f64>::from_fn(r, k, |i, j| a[i * k + j] * w[i].sqrt());
    let bm = Mat::<f64>::from_fn(r, k, |i, j| b[i * k + j] * w[i].sqrt());
    let g = am.transpose() * &am;
    let rhs = am.transpose() * &bm;
    let trace: f64 = (0..k).map(|i| g[(i, i)]).sum();
    let scale = evals[k - 1].abs().max(1e-300);
    let mu_p = mu * trace / k as f64;
    let ridge = 1e-12 * trace / k as f64;
    let mut c = vec![0.0; k * k];
    if mu_p == 0.0 {
        // No commutativity term: one system for every column.
        let mut lhs = g.clone();
        for i in 0..k {
            lhs[(i, i)] += ridge;
        }
        let sol = solve_spd(&lhs, &rhs);
        for j in 0..k {
            for i in 0..k {
                c[j * k + i] = sol[(i, j)];
            }
        }
        return c;
    }
    for j in 0..k {
        let mut lhs = g.clone();
        for i in 0..k {
            let dl = (evals[i] - evals[j]) / scale;
            lhs[(i, i)] += mu_p * dl * dl + ridge;
        }
        let col = Mat::<f64>::from_fn(k, 1, |i, _| rhs[(i, j)]);
        let sol = solve_spd(&lhs, &col);
        for i in 0..k {
            c[j * k + i] = sol[(i, 0)];
        }
    }
    c
}

/// `lhs⁻¹ rhs` by Cholesky, or by LU when `lhs` is not numerically positive definite.
fn solve_spd(lhs: &Mat<f64>, rhs: &Mat<f64>) -> Mat<f64> {
    match lhs.llt(Side::Lower) {
        Ok(f) => f.solve(rhs),
        Err(_) => lhs.partial_piv_lu().solve(rhs),
    }
}

/// `C` of a point map on `rows` (all vertices when `None`) at size `k`: `a = Φ[rows]`,
/// `b = Φ[T(rows)]`, weights `mass[rows]`. `phi` is `(n, K)` column-major, `K ≥ k`.
#[allow(clippy::too_many_arguments)]
pub fn fit_map(
    phi: &[f64],
    n: usize,
    evals: &[f64],
    mass: &[f64],
    map: &[u32],
    rows: &[u32],
    k: usize,
    mu: f64,
) -> Vec<f64> {
    let a = super::nn::gather_rows(phi, n, k, Some(rows));
    let images: Vec<u32> = rows.iter().map(|&v| map[v as usize]).collect();
    let b = super::nn::gather_rows(phi, n, k, Some(&images));
    let w: Vec<f64> = rows.iter().map(|&v| mass[v as usize]).collect();
    fit_rows(&a, &b, &w, &evals[..k], k, mu)
}

/// `Y = X C`: `x` `(r, k)` row-major, `c` `(k, k)` column-major, result `(r, k)` row-major.
pub fn apply_rows(x: &[f64], c: &[f64], k: usize) -> Vec<f64> {
    use rayon::prelude::*;
    let mut y = vec![0.0; x.len()];
    y.par_chunks_mut(k)
        .zip(x.par_chunks(k))
        .for_each(|(yr, xr)| {
            for (j, yj) in yr.iter_mut().enumerate() {
                *yj = xr
                    .iter()
                    .zip(&c[j * k..(j + 1) * k])
                    .map(|(a, b)| a * b)
                    .sum();
            }
        });
    y
}

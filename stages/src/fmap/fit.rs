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
use rayon::prelude::*;

/// Fits `C` from row pairs: `a` and `b` are `(r, k)` row-major (`a[v]·C ≈ b[v]`), `w` the row
/// weights `(r,)`, `evals` `(k,)`.
pub fn fit_rows(a: &[f64], b: &[f64], w: &[f64], evals: &[f64], k: usize, mu: f64) -> Vec<f64> {
    let r = w.len();
    let sw: Vec<f64> = w.iter().map(|x| x.sqrt()).collect();
    let am = Mat::<f64>::from_fn(r, k, |i, j| a[i * k + j] * sw[i]);
    let bm = Mat::<f64>::from_fn(r, k, |i, j| b[i * k + j] * sw[i]);
    let g = am.transpose() * &am;
    let rhs = am.transpose() * &bm;
    let trace: f64 = (0..k).map(|i| g[(i, i)]).sum();
    let scale = evals[k - 1].abs().max(1e-300);
    let mu_p = mu * trace / k as f64;
    let ridge = 1e-12 * trace / k as f64;
    if mu_p == 0.0 {
        // No commutativity term: one system for every column.
        let mut lhs = g.clone();
        for i in 0..k {
            lhs[(i, i)] += ridge;
        }
        return col_major(&solve_spd(&lhs, &rhs));
    }
    let mut c = vec![0.0; k * k];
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

/// The orthogonal matrix nearest to `c` (`(k, k)`, column-major) in the Frobenius norm,
/// `U Vᵀ` of its SVD `c = U Σ Vᵀ`. The functional map of an area-preserving map is orthogonal
/// in an M-orthonormal basis (Ovsjanikov et al. 2012, Theorem 5.1), so projecting the least-
/// squares fit onto the orthogonal group removes the part of `C` that no isometry has; the
/// input is returned unchanged when the SVD does not converge.
pub fn nearest_orthogonal(c: &[f64], k: usize) -> Vec<f64> {
    let m = Mat::<f64>::from_fn(k, k, |i, j| c[j * k + i]);
    let Ok(svd) = m.svd() else {
        return c.to_vec();
    };
    col_major(&(svd.U() * svd.V().transpose()))
}

/// The orthogonal involution nearest to `c` (`(k, k)`, column-major) in the Frobenius norm:
/// `U sign(Λ) Uᵀ` of the eigendecomposition `(c + cᵀ)/2 = U Λ Uᵀ`. A reflection `T` is an
/// involution, so its functional map has `C² = I` besides `CᵀC = I`, hence `C = Cᵀ` with
/// eigenvalues ±1. The nearest such `Q` maximizes `tr(cᵀQ) = tr(SQ)` over the symmetric
/// orthogonal matrices, which `sign(S)` attains (it is also the polar factor of `S`). The
/// input is returned unchanged when the eigendecomposition fails.
pub fn nearest_involution(c: &[f64], k: usize) -> Vec<f64> {
    let s = Mat::<f64>::from_fn(k, k, |i, j| 0.5 * (c[j * k + i] + c[i * k + j]));
    let Ok(evd) = s.self_adjoint_eigen(Side::Lower) else {
        return c.to_vec();
    };
    let (u, lam) = (evd.U(), evd.S().column_vector());
    let signed = Mat::<f64>::from_fn(k, k, |i, j| {
        u[(i, j)] * if lam[j] < 0.0 { -1.0 } else { 1.0 }
    });
    col_major(&(&signed * u.transpose()))
}

/// The entries of `m` as a column-major buffer.
fn col_major(m: &Mat<f64>) -> Vec<f64> {
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
        .collect()
}

/// `Y = X C`: `x` `(r, k)` row-major, `c` `(k, k)` column-major, result `(r, k)` row-major.
///
/// A row-major `(r, k)` buffer is the column-major `(k, r)` matrix `Xᵀ`, so this computes
/// `Yᵀ = Cᵀ Xᵀ`, one sequential product per block of rows, the blocks in parallel.
pub fn apply_rows(x: &[f64], c: &[f64], k: usize) -> Vec<f64> {
    apply_rows_as(x, k, c, k, 1.0)
}

/// [`apply_rows`] in single precision (the searches' copy of the basis, see
/// `nn::descend_f32`): half the memory traffic and twice the SIMD width. It reads the leading
/// `k` columns of `x` (`(r, stride)` row-major) in place; the result is `(r, k)` row-major.
pub fn apply_rows_f32(x: &[f32], stride: usize, c: &[f32], k: usize) -> Vec<f32> {
    apply_rows_as(x, stride, c, k, 1.0)
}

fn apply_rows_as<T>(x: &[T], stride: usize, c: &[T], k: usize, one: T) -> Vec<T>
where
    T: faer::traits::ComplexField + Copy + Send + Sync + Default,
{
    use faer::linalg::matmul::matmul;
    use faer::{Accum, MatMut, MatRef, Par};
    use rayon::prelude::*;
    const RB: usize = 512;
    assert!(k <= stride && x.len() % stride == 0);
    let mut y = vec![T::default(); x.len() / stride * k];
    let ct = MatRef::from_column_major_slice(c, k, k).transpose();
    y.par_chunks_mut(RB * k)
        .zip(x.par_chunks(RB * stride))
        .for_each(|(yb, xb)| {
            let rows = xb.len() / stride;
            matmul(
                MatMut::from_column_major_slice_mut(yb, k, rows),
                Accum::Replace,
                ct,
                MatRef::from_column_major_slice_with_stride(xb, k, rows, stride),
                one,
                Par::Seq,
            );
        });
    y
}

/// Unregularized fits of many maps on the same rows: `C = argmin Σ_v w_v ‖a_v C − b_v‖²`
/// with `a` and `w` fixed (ZoomOut's dense iterations), so `AᵀWA` is formed once and each
/// fit costs one `(k, r)·(r, k)` product and a `(k, k)` solve. Borrows `a` (no copy: a row-major
/// `(r, k)` buffer is the column-major `Aᵀ`).
pub struct RowFitter<'a> {
    a: &'a [f64],
    w: &'a [f64],
    lhs: Mat<f64>,
    k: usize,
}

impl<'a> RowFitter<'a> {
    /// `a` `(r, k)` row-major, `w` `(r,)`.
    pub fn new(a: &'a [f64], w: &'a [f64], k: usize) -> Self {
        let scaled: Vec<f64> = a
            .chunks(k)
            .zip(w)
            .flat_map(|(row, &wv)| row.iter().map(move |x| x * wv))
            .collect();
        let mut lhs = gram(a, &scaled, k);
        let trace: f64 = (0..k).map(|i| lhs[(i, i)]).sum();
        for i in 0..k {
            lhs[(i, i)] += 1e-12 * trace / k as f64;
        }
        Self { a, w, lhs, k }
    }

    /// `C` (`(k, k)`, column-major) for the targets `b` `(r, k)` row-major (scaled in place
    /// by the weights); equal to [`fit_rows`] with `mu = 0`.
    pub fn fit(&self, mut b: Vec<f64>) -> Vec<f64> {
        let k = self.k;
        for (row, &wv) in b.chunks_mut(k).zip(self.w) {
            row.iter_mut().for_each(|x| *x *= wv);
        }
        col_major(&solve_spd(&self.lhs, &gram(self.a, &b, k)))
    }

    /// `C` (`(k, k)`, column-major) of the point map `map` `(r,)` at size `k ≤` the fitter's:
    /// the targets are the rows `map` of `a`, their first `k` entries, and the fit uses the
    /// first `k` columns of `a` and the leading `(k, k)` block of `AᵀWA`. It costs
    /// `2 r k²` flops where the full fit costs `2 r K²`. For an orthonormal `a` (`AᵀWA = I`:
    /// the eigenvectors with their lumped mass) it is the leading block of the full fit.
    pub fn fit_leading(&self, map: &[u32], k: usize) -> Vec<f64> {
        use faer::linalg::matmul::matmul;
        use faer::{Accum, MatRef};
        let kr = self.k;
        assert!(k <= kr, "fit at size {k} > the fitter's {kr}");
        let r = self.a.len() / kr;
        let mut b = vec![0.0; r * k];
        b.par_chunks_mut(k)
            .zip(map.par_iter().zip(self.w.par_iter()))
            .for_each(|(o, (&t, &wv))| {
                let row = &self.a[t as usize * kr..t as usize * kr + k];
                o.iter_mut().zip(row).for_each(|(x, &y)| *x = y * wv);
            });
        let mut rhs = Mat::<f64>::zeros(k, k);
        matmul(
            rhs.as_mut(),
            Accum::Replace,
            MatRef::from_column_major_slice_with_stride(self.a, k, r, kr),
            MatRef::from_column_major_slice(&b, k, r).transpose(),
            1.0,
            faer::get_global_parallelism(),
        );
        let lhs = self.lhs.as_ref().submatrix(0, 0, k, k).to_owned();
        col_major(&solve_spd(&lhs, &rhs))
    }
}

/// `Xᵀ Y` (`(k, k)`) of two row-major `(r, k)` buffers.
fn gram(x: &[f64], y: &[f64], k: usize) -> Mat<f64> {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, MatRef};
    let r = x.len() / k;
    let mut out = Mat::<f64>::zeros(k, k);
    matmul(
        out.as_mut(),
        Accum::Replace,
        MatRef::from_column_major_slice(x, k, r),
        MatRef::from_column_major_slice(y, k, r).transpose(),
        1.0,
        faer::get_global_parallelism(),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random `(r, c)` row-major matrix.
    fn noise(r: usize, c: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..r * c)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn apply_rows_matches_the_definition_across_row_blocks() {
        let (r, k) = (1100, 7); // three row blocks, the last partial
        let (x, c) = (noise(r, k, 1), noise(k, k, 2));
        let y = apply_rows(&x, &c, k);
        for v in [0, 511, 512, 1099] {
            for j in 0..k {
                let want: f64 = (0..k).map(|i| x[v * k + i] * c[j * k + i]).sum();
                assert!((y[v * k + j] - want).abs() < 1e-12, "row {v} col {j}");
            }
        }
    }

    #[test]
    fn apply_rows_f32_on_leading_columns_is_apply_rows_of_those_columns_bit_for_bit() {
        // Rows of 9 columns, of which the leading 7 are used: the trailing two must not be read,
        // and the product must be the one of the copied columns (the dense iterations' maps
        // depend on it to the last bit).
        let (r, stride, k) = (1100, 9, 7);
        let wide: Vec<f32> = noise(r, stride, 5).iter().map(|&x| x as f32).collect();
        let lead: Vec<f32> = wide
            .chunks(stride)
            .flat_map(|row| row[..k].to_vec())
            .collect();
        let c: Vec<f32> = noise(k, k, 6).iter().map(|&x| x as f32).collect();
        let y = apply_rows_f32(&wide, stride, &c, k);
        assert_eq!(y.len(), r * k);
        let want = apply_rows_f32(&lead, k, &c, k);
        assert!(y.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
        for v in [0, 511, 512, 1099] {
            for j in 0..k {
                let d: f32 = (0..k).map(|i| lead[v * k + i] * c[j * k + i]).sum();
                assert!((y[v * k + j] - d).abs() < 1e-5, "row {v} col {j}");
            }
        }
    }

    #[test]
    fn row_fitter_equals_the_unregularized_fit_and_recovers_a_map() {
        let (r, k) = (300, 6);
        let a = noise(r, k, 3);
        let truth = noise(k, k, 4);
        let b = apply_rows(&a, &truth, k);
        let w: Vec<f64> = (0..r).map(|i| 1.0 + (i % 5) as f64).collect();
        let evals: Vec<f64> = (0..k).map(|i| i as f64).collect();
        let fitted = RowFitter::new(&a, &w, k).fit(b.clone());
        let direct = fit_rows(&a, &b, &w, &evals, k, 0.0);
        for i in 0..k * k {
            assert!((fitted[i] - truth[i]).abs() < 1e-8, "entry {i}");
            assert!((fitted[i] - direct[i]).abs() < 1e-10, "entry {i}");
        }
    }

    #[test]
    fn a_leading_fit_is_the_fit_at_its_size_and_the_leading_block_for_an_orthonormal_basis() {
        let (r, kr, k) = (400, 9, 5);
        let map: Vec<u32> = (0..r as u32).map(|v| (v * 7 + 3) % r as u32).collect();
        let w: Vec<f64> = (0..r).map(|i| 1.0 + (i % 3) as f64).collect();
        let evals: Vec<f64> = (0..k).map(|i| i as f64).collect();
        // Any basis: the fit of the first k columns alone.
        let a = noise(r, kr, 11);
        let a_k = leading(&a, kr, k);
        let b_k: Vec<f64> = map
            .iter()
            .flat_map(|&t| a_k[t as usize * k..(t as usize + 1) * k].to_vec())
            .collect();
        let direct = fit_rows(&a_k, &b_k, &w, &evals, k, 0.0);
        let fitted = RowFitter::new(&a, &w, kr).fit_leading(&map, k);
        for i in 0..k * k {
            assert!((fitted[i] - direct[i]).abs() < 1e-9, "entry {i}");
        }
        // A W-orthonormal basis: the leading block of the full fit.
        let sw: Vec<f64> = w.iter().map(|x| x.sqrt()).collect();
        let q = Mat::<f64>::from_fn(r, kr, |i, j| a[i * kr + j] * sw[i])
            .qr()
            .compute_thin_Q();
        let o: Vec<f64> = (0..r * kr)
            .map(|e| q[(e / kr, e % kr)] / sw[e / kr])
            .collect();
        let fitter = RowFitter::new(&o, &w, kr);
        let b: Vec<f64> = map
            .iter()
            .flat_map(|&t| o[t as usize * kr..(t as usize + 1) * kr].to_vec())
            .collect();
        let full = fitter.fit(b);
        let lead = fitter.fit_leading(&map, k);
        for j in 0..k {
            for i in 0..k {
                assert!(
                    (lead[j * k + i] - full[j * kr + i]).abs() < 1e-10,
                    "({i}, {j})"
                );
            }
        }
    }

    /// The first `k` columns of a row-major `(r, d)` buffer.
    fn leading(x: &[f64], d: usize, k: usize) -> Vec<f64> {
        x.chunks(d).flat_map(|row| row[..k].to_vec()).collect()
    }

    #[test]
    fn nearest_orthogonal_is_orthogonal_and_keeps_an_orthogonal_input() {
        let k = 5;
        let q = nearest_orthogonal(&noise(k, k, 5), k);
        for i in 0..k {
            for j in 0..k {
                let dot: f64 = (0..k).map(|l| q[i * k + l] * q[j * k + l]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-12, "columns {i}, {j}");
            }
        }
        // A scaled orthogonal matrix projects back onto it.
        let scaled: Vec<f64> = q.iter().map(|x| 3.0 * x).collect();
        let back = nearest_orthogonal(&scaled, k);
        assert!(q.iter().zip(&back).all(|(a, b)| (a - b).abs() < 1e-12));
    }

    #[test]
    fn nearest_involution_is_a_symmetric_orthogonal_square_root_of_identity() {
        let k = 6;
        let q = nearest_involution(&noise(k, k, 9), k);
        let at = |m: &[f64], i: usize, j: usize| m[j * k + i];
        for i in 0..k {
            for j in 0..k {
                assert!((at(&q, i, j) - at(&q, j, i)).abs() < 1e-12, "symmetric");
                let sq: f64 = (0..k).map(|l| at(&q, i, l) * at(&q, l, j)).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((sq - want).abs() < 1e-12, "Q² = I at {i}, {j}");
            }
        }
        // A perturbed reflection (a permutation with two swaps and one fixed index, which
        // is its own inverse) projects back onto it, while the nearest orthogonal matrix
        // keeps the perturbation's rotation part.
        let perm = [1usize, 0, 3, 2, 4, 5];
        let mut r = vec![0.0; k * k];
        for (i, &p) in perm.iter().enumerate() {
            r[p * k + i] = 1.0;
        }
        let e = noise(k, k, 11);
        let perturbed: Vec<f64> = r.iter().zip(&e).map(|(a, b)| a + 0.05 * b).collect();
        let back = nearest_involution(&perturbed, k);
        let dist = |m: &[f64]| -> f64 { m.iter().zip(&r).map(|(a, b)| (a - b).powi(2)).sum() };
        assert!(dist(&back) < dist(&nearest_orthogonal(&perturbed, k)));
        assert!(dist(&back) < 0.05f64.powi(2) * dist(&e));
    }
}

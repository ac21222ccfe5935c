//! Block Krylov–Schur with thick restart (Stewart 2001; block form as in Zhou & Saad 2008)
//! for the largest eigenvalues of a symmetric operator `B`.
//!
//! Invariant after each expansion: `B V_m = V_m H_m + V_{m+1} E`, `V` orthonormal
//! (classical Gram–Schmidt, twice, as BLAS-3 products), `H_m` the Rayleigh quotient (symmetric
//! up to rounding; symmetrized before its eigendecomposition). A restart keeps the `p` best Ritz
//! vectors and the residual block, so `H` becomes an arrowhead `[Θ_p; E S_p]` (Krylov–Schur form).
#![expect(non_snake_case)]

use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// What the iteration produced.
pub(crate) struct KrylovResult {
    /// Ritz values, `(k,)`, descending.
    pub theta: Vec<f64>,
    /// Ritz vectors, `(n, k)`, orthonormal.
    pub Y: Mat<f64>,
    /// Converged pairs among the first `k` (all when it succeeded).
    pub converged: usize,
    pub restarts: usize,
    pub block_solves: usize,
}

pub(crate) struct KrylovParams {
    pub n: usize,
    pub k: usize,
    pub block: usize,
    pub subspace: usize,
    pub tol: f64,
    pub max_restarts: usize,
    pub seed: u64,
    pub par: Par,
}

/// SplitMix64, for a deterministic start block and replacement directions.
pub(crate) struct SplitMix(u64);

impl SplitMix {
    pub(crate) fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn col(m: MatRef<'_, f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("contiguous column")
        .as_slice()
}

fn col_mut(m: MatMut<'_, f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("contiguous column")
        .as_slice_mut()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `w_c ← w_c − (w_iᵀ w_c) w_i` for `i < c`; returns the coefficient.
fn subtract_projection(W: MatMut<'_, f64>, i: usize, c: usize) -> f64 {
    let (left, right) = W.split_at_col_mut(c);
    let wi = col(left.rb(), i);
    let wc = col_mut(right, 0);
    let r = dot(wi, wc);
    for (x, y) in wc.iter_mut().zip(wi) {
        *x -= r * y;
    }
    r
}

/// `W ← W − Q (Qᵀ W)` twice; returns the accumulated coefficients `(q, c)`.
fn project_out(Q: MatRef<'_, f64>, mut W: MatMut<'_, f64>, par: Par) -> Mat<f64> {
    let mut h = Mat::<f64>::zeros(Q.ncols(), W.ncols());
    let mut c = Mat::<f64>::zeros(Q.ncols(), W.ncols());
    for _ in 0..2 {
        matmul(c.as_mut(), Accum::Replace, Q.transpose(), W.rb(), 1.0, par);
        matmul(W.rb_mut(), Accum::Add, Q, c.as_ref(), -1.0, par);
        h += &c;
    }
    h
}

/// Orthonormalizes the columns of `W` (already orthogonal to `Q`) among themselves, returning
/// `R` with `W_in = W_out R`. A column that is numerically dependent (`‖w‖ ≤ 1e-10 · ref[c]`)
/// is replaced by a random direction orthogonal to `Q` and the earlier columns, with a zero
/// row in `R`, so the basis never loses rank.
fn orthonormalize_block(
    Q: MatRef<'_, f64>,
    mut W: MatMut<'_, f64>,
    reference: &[f64],
    rng: &mut SplitMix,
    par: Par,
) -> Mat<f64> {
    let b = W.ncols();
    let mut R = Mat::<f64>::zeros(b, b);
    for c in 0..b {
        for _ in 0..2 {
            for i in 0..c {
                R[(i, c)] += subtract_projection(W.rb_mut(), i, c);
            }
        }
        let nrm = dot(col(W.rb(), c), col(W.rb(), c)).sqrt();
        if nrm > 1e-10 * reference[c] && nrm > 0.0 {
            R[(c, c)] = nrm;
            col_mut(W.rb_mut(), c).iter_mut().for_each(|x| *x /= nrm);
            continue;
        }
        // Deflation: a fresh direction, orthogonal to everything so far.
        for _ in 0..3 {
            col_mut(W.rb_mut(), c)
                .iter_mut()
                .for_each(|x| *x = rng.next_f64());
            project_out(Q, W.rb_mut().subcols_mut(c, 1), par);
            for _ in 0..2 {
                for i in 0..c {
                    subtract_projection(W.rb_mut(), i, c);
                }
            }
            let nrm = dot(col(W.rb(), c), col(W.rb(), c)).sqrt();
            if nrm > 1e-8 {
                col_mut(W.rb_mut(), c).iter_mut().for_each(|x| *x /= nrm);
                break;
            }
        }
    }
    R
}

/// Ritz vectors kept at a thick restart of a subspace of `mm` columns (more than `k`, to keep
/// the convergence rate; at most `mm − block` so every cycle expands).
pub fn restart_keep(k: usize, mm: usize, block: usize) -> usize {
    (k + (mm - k) / 2).min(mm - block).max(k)
}

/// Runs block Krylov–Schur on `op` (which applies `B` in place to an `(n, block)` block).
pub(crate) fn krylov_schur(op: &mut dyn FnMut(MatMut<'_, f64>), p: &KrylovParams) -> KrylovResult {
    let (n, k, b) = (p.n, p.k, p.block);
    let m = p.subspace;
    debug_assert!(m + b <= n && m >= k + b);
    let mut rng = SplitMix(p.seed);
    let mut V = Mat::<f64>::zeros(n, m + b);
    let mut H = Mat::<f64>::zeros(m + b, m);
    for c in 0..b {
        col_mut(V.as_mut(), c)
            .iter_mut()
            .for_each(|x| *x = rng.next_f64());
    }
    {
        let ones = vec![1.0; b];
        let (q, w) = V.as_mut().split_at_col_mut(0);
        orthonormalize_block(q.rb(), w.subcols_mut(0, b), &ones, &mut rng, p.par);
    }
    let mut j = 0;
    let mut restarts = 0;
    let mut block_solves = 0;
    let mut W = Mat::<f64>::zeros(n, b);
    loop {
        while j + b <= m {
            W.copy_from(V.subcols(j, b));
            op(W.as_mut());
            block_solves += 1;
            let reference: Vec<f64> = (0..b)
                .map(|c| dot(col(W.as_ref(), c), col(W.as_ref(), c)).sqrt())
                .collect();
            let jb = j + b;
            let h = project_out(V.subcols(0, jb), W.as_mut(), p.par);
            H.submatrix_mut(0, j, jb, b).copy_from(&h);
            let R = orthonormalize_block(V.subcols(0, jb), W.as_mut(), &reference, &mut rng, p.par);
            V.subcols_mut(jb, b).copy_from(&W);
            H.submatrix_mut(jb, j, b, b).copy_from(&R);
            j = jb;
        }
        let mm = j;
        // Rayleigh quotient, symmetrized, and its eigenpairs in descending order.
        let Hm = H.submatrix(0, 0, mm, mm);
        let T = Mat::<f64>::from_fn(mm, mm, |r, c| 0.5 * (Hm[(r, c)] + Hm[(c, r)]));
        let evd = T
            .self_adjoint_eigen(Side::Lower)
            .expect("dense symmetric eigensolve of the Rayleigh quotient");
        let theta: Vec<f64> = (0..mm).rev().map(|i| evd.S().column_vector()[i]).collect();
        let S = Mat::<f64>::from_fn(mm, mm, |r, c| evd.U()[(r, mm - 1 - c)]);
        // Residual norms of the Ritz pairs: ‖E S_i‖, E = H[mm..mm+b, 0..mm].
        let mut ES = Mat::<f64>::zeros(b, mm);
        matmul(
            ES.as_mut(),
            Accum::Replace,
            H.submatrix(mm, 0, b, mm),
            S.as_ref(),
            1.0,
            Par::Seq,
        );
        let resid: Vec<f64> = (0..mm)
            .map(|i| (0..b).map(|r| ES[(r, i)].powi(2)).sum::<f64>().sqrt())
            .collect();
        let converged = (0..k)
            .filter(|&i| resid[i] <= p.tol * theta[i].abs())
            .count();
        tracing::debug!(restarts, converged, k, "krylov-schur restart");
        if converged == k || restarts >= p.max_restarts {
            let mut Y = Mat::<f64>::zeros(n, k);
            matmul(
                Y.as_mut(),
                Accum::Replace,
                V.subcols(0, mm),
                S.subcols(0, k),
                1.0,
                p.par,
            );
            return KrylovResult {
                theta: theta[..k].to_vec(),
                Y,
                converged,
                restarts,
                block_solves,
            };
        }
        // Thick restart: keep p Ritz vectors (more than k, to keep the convergence rate).
        let keep = restart_keep(k, mm, b);
        let chunk = 4096;
        let mut tmp = Mat::<f64>::zeros(chunk.min(n), keep);
        let mut r0 = 0;
        while r0 < n {
            let rows = chunk.min(n - r0);
            matmul(
                tmp.as_mut().subrows_mut(0, rows),
                Accum::Replace,
                V.submatrix(r0, 0, rows, mm),
                S.subcols(0, keep),
                1.0,
                p.par,
            );
            V.submatrix_mut(r0, 0, rows, keep)
                .copy_from(tmp.subrows(0, rows));
            r0 += rows;
        }
        let last = V.subcols(mm, b).to_owned();
        V.subcols_mut(keep, b).copy_from(&last);
        H.fill(0.0);
        for i in 0..keep {
            H[(i, i)] = theta[i];
        }
        H.submatrix_mut(keep, 0, b, keep)
            .copy_from(ES.subcols(0, keep));
        j = keep;
        restarts += 1;
    }
}

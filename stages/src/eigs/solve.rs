//! The eigensolver entry point: validation, solver choice, and the result's conventions
//! (ascending order, M-orthonormality, sign rule, true residuals).
#![expect(non_snake_case)]

use faer::{Mat, Par};
use sprs::CsMat;

use super::dense::dense_eigs;
use super::krylov_schur::{krylov_schur, KrylovParams};
use super::{EigsError, EigsOptions, ShiftInvert, SolverKind, SolverUsed, Spectrum};
use crate::laplacian::Operators;

/// `y = L x` for a CSC matrix (`L` symmetric, so columns serve as rows).
pub fn stiffness_mul(L: &CsMat<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; L.rows()];
    for (j, col) in L.outer_iterator().enumerate() {
        let xj = x[j];
        for (i, &v) in col.iter() {
            y[i] += v * xj;
        }
    }
    y
}

/// The smallest `k` eigenpairs of `L φ = λ M φ` for the operators of one mesh.
///
/// Shift-invert: `L − σM` (σ = `shift / Σ M`) is factorized once by sparse Cholesky (faer,
/// AMD ordering; `par` drives the factorization and the dense block products), then block
/// Krylov–Schur finds the largest `θ = 1/(λ − σ)`. Small problems go to a dense solve (see
/// [`SolverKind::Auto`]); `k > n_verts` is clamped to `n_verts`. Both are logged and recorded
/// in [`Spectrum::notes`].
///
/// # Errors
/// Invalid parameters, a failed factorization, or no convergence within `max_restarts`
/// ("converged m of k after …").
///
/// ```
/// use symflow_stages::{eigs::{eigs, EigsOptions}, laplacian::{cotan_laplacian, LaplacianOptions}, shapes::icosphere};
/// let ops = cotan_laplacian(&icosphere(3), &LaplacianOptions { normalize_area: false, ..Default::default() }).unwrap();
/// let s = eigs(&ops, &EigsOptions { k: 4, ..Default::default() }, faer::Par::Seq).unwrap();
/// assert!(s.evals[0].abs() < 1e-8 && (s.evals[1] - 2.0).abs() < 0.05); // l(l+1) on the unit sphere
/// ```
pub fn eigs(ops: &Operators, opts: &EigsOptions, par: Par) -> Result<Spectrum, EigsError> {
    eigs_with_stats(ops, opts, par).map(|(s, _)| s)
}

/// Where [`eigs`] spent its time, for benchmarks (kept out of [`Spectrum`] so that the result
/// is a deterministic function of its inputs).
#[derive(Clone, Debug, Default)]
pub struct EigsStats {
    /// Symbolic + numeric Cholesky of `L − σM`, seconds (0 for dense).
    pub factor_seconds: f64,
    /// Krylov iteration (or dense solve) and post-processing, seconds.
    pub iterate_seconds: f64,
    /// Non-zeros of the Cholesky factor (0 for dense).
    pub factor_nnz: usize,
}

/// [`eigs`], also returning timings.
///
/// # Errors
/// As [`eigs`].
pub fn eigs_with_stats(
    ops: &Operators,
    opts: &EigsOptions,
    par: Par,
) -> Result<(Spectrum, EigsStats), EigsError> {
    let mut stats = EigsStats::default();
    let n = ops.n_verts();
    let param = |field, reason: &str| {
        Err(EigsError::Params {
            field,
            reason: reason.to_string(),
        })
    };
    if opts.k == 0 {
        return param("k", "must be at least 1");
    }
    if !(opts.shift < 0.0) || !opts.shift.is_finite() {
        return param(
            "shift",
            "must be negative and finite (L − σM must be positive definite)",
        );
    }
    if !(opts.tol > 0.0) {
        return param("tol", "must be > 0");
    }
    if opts.block_size == 0 {
        return param("block_size", "must be at least 1");
    }
    let mut notes = Vec::new();
    let mut note = |msg: String| {
        tracing::warn!("{msg}");
        notes.push(msg);
    };
    let k = opts.k.min(n);
    if k < opts.k {
        note(format!(
            "k = {} exceeds the {n} vertices; returning {k} eigenpairs",
            opts.k
        ));
    }
    let b = opts.block_size;
    let subspace = if opts.subspace == 0 {
        (2 * k).max(k + 4 * b) + b
    } else {
        opts.subspace
    };
    let too_small = n <= 200 || subspace + b > n || subspace < k + b;
    let use_dense = match opts.solver {
        SolverKind::Dense => true,
        SolverKind::ShiftInvert if too_small => return Err(EigsError::TooSmall { k, block: b, n }),
        SolverKind::ShiftInvert => false,
        SolverKind::Auto if too_small => {
            note(format!("k = {k} with {n} vertices is too small for shift-invert Krylov; using the dense solver"));
            true
        }
        SolverKind::Auto => false,
    };

    let t_start = std::time::Instant::now();
    let (evals, Phi, solver, restarts, block_solves) = if use_dense {
        let (evals, Phi) = dense_eigs(ops, k)?;
        (evals, Phi, SolverUsed::Dense, 0, 0)
    } else {
        let total_mass: f64 = ops.mass.iter().sum();
        let sigma = opts.shift / total_mass;
        let t0 = std::time::Instant::now();
        let si = ShiftInvert::new(ops, sigma, b, par)?;
        stats.factor_seconds = t0.elapsed().as_secs_f64();
        stats.factor_nnz = si.factor_nnz();
        let params = KrylovParams {
            orthogonalization: opts.orthogonalization,
            n,
            k,
            block: b,
            subspace,
            tol: opts.tol,
            max_restarts: opts.max_restarts,
            seed: opts.seed,
            par,
        };
        let res = krylov_schur(&mut |y| si.apply(y), &params);
        if res.converged < k {
            return Err(EigsError::NotConverged {
                converged: res.converged,
                requested: k,
                restarts: res.restarts,
                block_solves: res.block_solves,
            });
        }
        let evals: Vec<f64> = res.theta.iter().map(|t| sigma + 1.0 / t).collect();
        let inv_sqrt: Vec<f64> = ops.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
        let Phi = Mat::<f64>::from_fn(n, k, |r, c| res.Y[(r, c)] * inv_sqrt[r]);
        (
            evals,
            Phi,
            SolverUsed::ShiftInvert {
                sigma,
                block_size: b,
                subspace,
            },
            res.restarts,
            res.block_solves,
        )
    };
    let spectrum = finish(
        ops,
        k,
        opts.k,
        evals,
        Phi,
        solver,
        restarts,
        block_solves,
        notes,
    )?;
    stats.iterate_seconds = t_start.elapsed().as_secs_f64() - stats.factor_seconds;
    Ok((spectrum, stats))
}

/// Sorts ascending, applies the sign rule, computes true residuals.
#[allow(clippy::too_many_arguments)]
fn finish(
    ops: &Operators,
    k: usize,
    k_requested: usize,
    evals: Vec<f64>,
    Phi: Mat<f64>,
    solver: SolverUsed,
    restarts: usize,
    block_solves: usize,
    notes: Vec<String>,
) -> Result<Spectrum, EigsError> {
    use rayon::prelude::*;
    let n = ops.n_verts();
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| evals[a].total_cmp(&evals[b]));
    let out_evals: Vec<f64> = order.iter().map(|&i| evals[i]).collect();
    // Column-major Φ in ascending order with the sign rule: the entry of largest magnitude
    // (first on ties) is positive. Columns in parallel.
    let mut evecs = vec![0.0; n * k];
    evecs
        .par_chunks_mut(n.max(1))
        .zip(order.par_iter())
        .for_each(|(dst, &i)| {
            let col = Phi.col(i);
            let mut arg = 0;
            for r in 0..n {
                if col[r].abs() > col[arg].abs() {
                    arg = r;
                }
            }
            let sign = if col[arg] < 0.0 { -1.0 } else { 1.0 };
            for (r, d) in dst.iter_mut().enumerate() {
                *d = sign * col[r];
            }
        });
    // True residuals ‖L φ − λ M φ‖ for all pairs in one pass over L, on a row-major copy of Φ
    // (contiguous k-long rows; L is symmetric, so its CSC columns are its rows): row `j` of
    // `LΦ` is column `j` of `L` against the rows of Φ, so rows are independent and run in
    // parallel, each block of rows adding its squared residuals into its own sums.
    let mut phi_rm = vec![0.0; n * k];
    phi_rm.par_chunks_mut(k).enumerate().for_each(|(r, row)| {
        for (c, x) in row.iter_mut().enumerate() {
            *x = evecs[c * n + r];
        }
    });
    const ROWS: usize = 1024;
    let cols: Vec<_> = ops.stiffness.outer_iterator().collect();
    let res2 = cols
        .par_chunks(ROWS)
        .enumerate()
        .map(|(b, block)| {
            let mut acc = vec![0.0; k];
            let mut lrow = vec![0.0; k];
            for (o, col) in block.iter().enumerate() {
                let j = b * ROWS + o;
                lrow.iter_mut().for_each(|y| *y = 0.0);
                for (i, &v) in col.iter() {
                    for (y, x) in lrow.iter_mut().zip(&phi_rm[i * k..(i + 1) * k]) {
                        *y += v * x;
                    }
                }
                let m = ops.mass[j];
                for c in 0..k {
                    let d = lrow[c] - out_evals[c] * m * phi_rm[j * k + c];
                    acc[c] += d * d;
                }
            }
            acc
        })
        .collect::<Vec<_>>()
        // Blocks summed in order, so the residuals do not depend on the thread count.
        .into_iter()
        .fold(vec![0.0; k], |mut a, b| {
            a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
            a
        });
    let residuals: Vec<f64> = res2.into_iter().map(f64::sqrt).collect();
    Ok(Spectrum {
        n_verts: n,
        k,
        k_requested,
        evals: out_evals,
        evecs,
        residuals,
        solver,
        restarts,
        block_solves,
        notes,
    })
}

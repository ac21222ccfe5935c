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

/// How each new block is orthogonalized against the basis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Orthogonalization {
    /// Block-Lanczos local pass, then one full Gram–Schmidt pass (reads the basis twice).
    #[default]
    LocalThenFull,
    /// Classical Gram–Schmidt twice over the whole basis (reads it three times, fused).
    Cgs2,
}

pub(crate) struct KrylovParams {
    pub orthogonalization: Orthogonalization,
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

use crate::lanes::dot;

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

/// Rows per chunk of the fused pass: a chunk of `Q` (rows × up to a few hundred columns)
/// stays in L2 cache between its two uses.
const FUSE_ROWS: usize = 256;

/// Threads a `Par` allows.
fn threads_of(par: Par) -> usize {
    match par {
        Par::Seq => 1,
        Par::Rayon(t) => t.get(),
    }
}

/// Where the row-split kernels below cut `n` rows in two (a multiple of `FUSE_ROWS`), or
/// `None` when one thread, or too few rows, makes a split not worth it.
fn row_half(n: usize, threads: usize) -> Option<usize> {
    (threads > 1 && n >= 2 * FUSE_ROWS).then(|| (n / 2) / FUSE_ROWS * FUSE_ROWS)
}

/// `W ← W − Q (Qᵀ W)` twice (classical Gram–Schmidt with reorthogonalization); returns the
/// accumulated coefficients `(q, c)`.
///
/// The basis is read three times, not four: the first update `W −= Q c₁` and the second
/// product `c₂ = Qᵀ W` are fused over row chunks of `Q` that stay in cache. With `Par::Rayon`
/// the fused pass runs on disjoint row ranges in parallel.
fn project_out(Q: MatRef<'_, f64>, mut W: MatMut<'_, f64>, par: Par) -> Mat<f64> {
    let mut c1 = Mat::<f64>::zeros(Q.ncols(), W.ncols());
    matmul(c1.as_mut(), Accum::Replace, Q.transpose(), W.rb(), 1.0, par);
    let threads = threads_of(par);
    let c2 = fused_update_and_product(Q, W.rb_mut(), c1.as_ref(), threads);
    matmul(W.rb_mut(), Accum::Add, Q, c2.as_ref(), -1.0, par);
    c1 + c2
}

/// Block Lanczos step with full reorthogonalization: `W ← W − Q (Qᵀ W)` in two passes,
/// the first against the columns `local..` only (in exact arithmetic `Qᵀ B q_j` vanishes
/// outside the last two blocks and, right after a restart, the arrowhead), the second a full
/// classical Gram–Schmidt pass that restores orthogonality to rounding. Reads the basis twice.
/// Returns the coefficients `(q, c)`.
fn project_out_local_then_full(
    Q: MatRef<'_, f64>,
    mut W: MatMut<'_, f64>,
    local: usize,
    par: Par,
) -> Mat<f64> {
    let threads = threads_of(par);
    let q_loc = Q.subcols(local, Q.ncols() - local);
    let c_loc = rows_split_tn(q_loc, W.rb(), threads);
    rows_split_sub(q_loc, W.rb_mut(), c_loc.as_ref(), threads);
    let mut h = rows_split_tn(Q, W.rb(), threads);
    rows_split_sub(Q, W.rb_mut(), h.as_ref(), threads);
    let mut h_loc = h.as_mut().subrows_mut(local, Q.ncols() - local);
    h_loc += &c_loc;
    h
}

/// `Qᵀ W` (`(q, b)`) with the rows of `Q` and `W` split into `threads` contiguous ranges, each
/// range's partial product on its own thread.
fn rows_split_tn(Q: MatRef<'_, f64>, W: MatRef<'_, f64>, threads: usize) -> Mat<f64> {
    let n = Q.nrows();
    if let Some(half) = row_half(n, threads) {
        let (a, b) = rayon::join(
            || rows_split_tn(Q.subrows(0, half), W.subrows(0, half), threads / 2),
            || {
                rows_split_tn(
                    Q.subrows(half, n - half),
                    W.subrows(half, n - half),
                    threads - threads / 2,
                )
            },
        );
        return a + b;
    }
    // As `(Wᵀ Q)ᵀ`: the small `Wᵀ` is the packed operand, `Q` is streamed once (as the left
    // operand `Qᵀ` the whole basis would be packed, an extra pass over it).
    let mut ct = Mat::<f64>::zeros(W.ncols(), Q.ncols());
    matmul(ct.as_mut(), Accum::Replace, W.transpose(), Q, 1.0, Par::Seq);
    ct.transpose().to_owned()
}

/// `W ← W − Q c` with the rows split into `threads` contiguous ranges.
fn rows_split_sub(Q: MatRef<'_, f64>, W: MatMut<'_, f64>, c: MatRef<'_, f64>, threads: usize) {
    let n = Q.nrows();
    if let Some(half) = row_half(n, threads) {
        let (q_top, q_bot) = Q.split_at_row(half);
        let (w_top, w_bot) = W.split_at_row_mut(half);
        rayon::join(
            || rows_split_sub(q_top, w_top, c, threads / 2),
            || rows_split_sub(q_bot, w_bot, c, threads - threads / 2),
        );
        return;
    }
    matmul(W, Accum::Add, Q, c, -1.0, Par::Seq);
}

/// For each row chunk: `W_r −= Q_r c1`, then `c2 += Q_rᵀ W_r`; returns `c2`. Splits the rows
/// over `threads` (each part sums its own `c2`).
fn fused_update_and_product(
    Q: MatRef<'_, f64>,
    W: MatMut<'_, f64>,
    c1: MatRef<'_, f64>,
    threads: usize,
) -> Mat<f64> {
    let n = Q.nrows();
    if let Some(half) = row_half(n, threads) {
        let (q_top, q_bot) = Q.split_at_row(half);
        let (w_top, w_bot) = W.split_at_row_mut(half);
        let (a, b) = rayon::join(
            || fused_update_and_product(q_top, w_top, c1, threads / 2),
            || fused_update_and_product(q_bot, w_bot, c1, threads - threads / 2),
        );
        return a + b;
    }
    let mut W = W;
    let mut c2 = Mat::<f64>::zeros(Q.ncols(), W.ncols());
    let mut r0 = 0;
    while r0 < n {
        let rows = FUSE_ROWS.min(n - r0);
        let q = Q.subrows(r0, rows);
        let mut w = W.rb_mut().subrows_mut(r0, rows);
        matmul(w.rb_mut(), Accum::Add, q, c1, -1.0, Par::Seq);
        matmul(
            c2.as_mut(),
            Accum::Add,
            q.transpose(),
            w.rb(),
            1.0,
            Par::Seq,
        );
        r0 += rows;
    }
    c2
}

/// Cholesky QR, twice (CholQR2): `W ← W R⁻¹` with `RᵀR = WᵀW`, which is BLAS-3 and reads `W`
/// a few times. Returns `None` (leaving `W` untouched) when `W` is numerically rank deficient
/// relative to `reference` (then the Gram–Schmidt path with replacement directions is taken).
///
/// `W` is skinny (`(n, b)`, `b` the block size), so every product here runs sequentially
/// (at `b = 8` a parallel split cost more than it saved: 0.042 against 0.025 s over a
/// 12.5k-vertex solve), and `R⁻¹` (`(b, b)`, upper triangular) is formed explicitly so each
/// pass is one `(n, b)·(b, b)` product rather than a triangular solve along the rows of `Wᵀ`.
fn cholesky_qr2(W: MatMut<'_, f64>, reference: &[f64]) -> Option<Mat<f64>> {
    let (n, b) = (W.nrows(), W.ncols());
    let mut W = W;
    // The current iterate: `W` itself before the first pass.
    let mut work: Option<Mat<f64>> = None;
    let mut R_total = Mat::<f64>::identity(b, b);
    for pass in 0..2 {
        let src = work.as_ref().map_or(W.rb(), Mat::as_ref);
        let mut G = Mat::<f64>::zeros(b, b);
        matmul(
            G.as_mut(),
            Accum::Replace,
            src.transpose(),
            src,
            1.0,
            Par::Seq,
        );
        let llt = G.llt(Side::Lower).ok()?;
        let Rt = llt.L(); // G = Rᵀ R with R = Lᵀ
        if pass == 0 {
            // Rank checks: against the column norms before projection (as the Gram–Schmidt
            // path), and the conditioning of W itself (CholQR2 is accurate up to κ ≈ 1e8).
            let largest = (0..b).map(|c| Rt[(c, c)]).fold(0.0, f64::max);
            for c in 0..b {
                let r = Rt[(c, c)];
                if !(r > 1e-10 * reference[c] && r > 1e-6 * largest) {
                    return None;
                }
            }
        }
        // R⁻¹ = (Lᵀ)⁻¹ = (L⁻¹)ᵀ: solve L X = I, then transpose.
        let mut l_inv = Mat::<f64>::identity(b, b);
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            Rt,
            l_inv.as_mut(),
            Par::Seq,
        );
        let mut next = Mat::<f64>::zeros(n, b);
        matmul(
            next.as_mut(),
            Accum::Replace,
            src,
            l_inv.transpose(),
            1.0,
            Par::Seq,
        );
        work = Some(next);
        let mut Rn = Mat::<f64>::zeros(b, b);
        matmul(
            Rn.as_mut(),
            Accum::Replace,
            Rt.transpose(),
            R_total.as_ref(),
            1.0,
            Par::Seq,
        );
        R_total = Rn;
    }
    W.copy_from(work.as_ref().expect("two passes ran"));
    Some(R_total)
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

/// Thick-restart rotation `V[:, nlock..nlock+ka] ← V[:, nlock..nlock+na] · S[:, ..ka]` in row
/// chunks that stay in cache (the result overwrites its own input, so each chunk goes through
/// a buffer), the rows split over `threads`.
fn rotate_rows(
    V: MatMut<'_, f64>,
    S: MatRef<'_, f64>,
    nlock: usize,
    na: usize,
    ka: usize,
    threads: usize,
) {
    const CHUNK: usize = 4096;
    let n = V.nrows();
    if let Some(half) = row_half(n, threads) {
        let (top, bot) = V.split_at_row_mut(half);
        rayon::join(
            || rotate_rows(top, S, nlock, na, ka, threads / 2),
            || rotate_rows(bot, S, nlock, na, ka, threads - threads / 2),
        );
        return;
    }
    let mut V = V;
    let mut tmp = Mat::<f64>::zeros(CHUNK.min(n), ka);
    let mut r0 = 0;
    while r0 < n {
        let rows = CHUNK.min(n - r0);
        matmul(
            tmp.as_mut().subrows_mut(0, rows),
            Accum::Replace,
            V.rb().submatrix(r0, nlock, rows, na),
            S.subcols(0, ka),
            1.0,
            Par::Seq,
        );
        V.rb_mut()
            .submatrix_mut(r0, nlock, rows, ka)
            .copy_from(tmp.subrows(0, rows));
        r0 += rows;
    }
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
    let threads = threads_of(p.par);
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
    // First basis column coupled to the next block in exact arithmetic (see
    // `project_out_local_then_full`): 0 at the start and right after a restart.
    let mut local_from = 0;
    // Converged, locked Ritz pairs occupy the first `nlock` basis columns.
    let mut nlock = 0;
    let mut locked_theta: Vec<f64> = Vec::new();
    let mut restarts = 0;
    let mut block_solves = 0;
    let mut W = Mat::<f64>::zeros(n, b);
    // Seconds per phase: operator, projection, in-block QR, Rayleigh–Ritz, restart.
    let mut phase = [0.0f64; 5];
    let tick = std::time::Instant::now;
    loop {
        while j + b <= m {
            let t = tick();
            W.copy_from(V.subcols(j, b));
            op(W.as_mut());
            block_solves += 1;
            phase[0] += t.elapsed().as_secs_f64();
            let t = tick();
            let reference: Vec<f64> = (0..b)
                .map(|c| dot(col(W.as_ref(), c), col(W.as_ref(), c)).sqrt())
                .collect();
            let jb = j + b;
            let h = match p.orthogonalization {
                Orthogonalization::Cgs2 => project_out(V.subcols(0, jb), W.as_mut(), p.par),
                Orthogonalization::LocalThenFull => {
                    project_out_local_then_full(V.subcols(0, jb), W.as_mut(), local_from, p.par)
                }
            };
            local_from = j;
            H.submatrix_mut(0, j, jb, b).copy_from(&h);
            phase[1] += t.elapsed().as_secs_f64();
            let t = tick();
            let R = match cholesky_qr2(W.as_mut(), &reference) {
                Some(R) => R,
                None => {
                    orthonormalize_block(V.subcols(0, jb), W.as_mut(), &reference, &mut rng, p.par)
                }
            };
            V.subcols_mut(jb, b).copy_from(&W);
            H.submatrix_mut(jb, j, b, b).copy_from(&R);
            phase[2] += t.elapsed().as_secs_f64();
            j = jb;
        }
        let t = tick();
        let mm = j;
        // Rayleigh–Ritz on the active (unlocked) part, eigenpairs in descending order.
        let na = mm - nlock;
        let Hm = H.submatrix(nlock, nlock, na, na);
        let T = Mat::<f64>::from_fn(na, na, |r, c| 0.5 * (Hm[(r, c)] + Hm[(c, r)]));
        let evd = T
            .self_adjoint_eigen(Side::Lower)
            .expect("dense symmetric eigensolve of the Rayleigh quotient");
        let theta_a: Vec<f64> = (0..na).rev().map(|i| evd.S().column_vector()[i]).collect();
        let S = Mat::<f64>::from_fn(na, na, |r, c| evd.U()[(r, na - 1 - c)]);
        // Residual norms of the active Ritz pairs: ‖E S_i‖, E = H[mm..mm+b, nlock..mm].
        let mut ES = Mat::<f64>::zeros(b, na);
        matmul(
            ES.as_mut(),
            Accum::Replace,
            H.submatrix(mm, nlock, b, na),
            S.as_ref(),
            1.0,
            Par::Seq,
        );
        let resid: Vec<f64> = (0..na)
            .map(|i| (0..b).map(|r| ES[(r, i)].powi(2)).sum::<f64>().sqrt())
            .collect();
        let want = k - nlock;
        let is_conv = |i: usize| resid[i] <= p.tol * theta_a[i].abs();
        let converged = nlock + (0..want).filter(|&i| is_conv(i)).count();
        tracing::debug!(
            restarts,
            converged,
            locked = nlock,
            k,
            "krylov-schur restart"
        );
        phase[3] += t.elapsed().as_secs_f64();
        let t = tick();
        if converged == k || restarts >= p.max_restarts {
            let mut Y = Mat::<f64>::zeros(n, k);
            Y.subcols_mut(0, nlock).copy_from(V.subcols(0, nlock));
            matmul(
                Y.as_mut().subcols_mut(nlock, want),
                Accum::Replace,
                V.subcols(nlock, na),
                S.subcols(0, want),
                1.0,
                p.par,
            );
            let mut theta = locked_theta.clone();
            theta.extend_from_slice(&theta_a[..want]);
            phase[4] += t.elapsed().as_secs_f64();
            tracing::debug!(
                operator_s = phase[0],
                projection_s = phase[1],
                block_qr_s = phase[2],
                rayleigh_ritz_s = phase[3],
                restart_s = phase[4],
                "krylov-schur phases"
            );
            return KrylovResult {
                theta,
                Y,
                converged,
                restarts,
                block_solves,
            };
        }
        // Lock the leading converged Ritz pairs: they leave the rotation and the Rayleigh–Ritz
        // problem; their couplings (below tol·θ) are dropped (deflation).
        let new_locks = (0..want).take_while(|&i| is_conv(i)).count();
        // Thick restart: keep Ritz vectors beyond k, to keep the convergence rate.
        let keep = restart_keep(k, mm, b);
        let ka = keep - nlock;
        rotate_rows(V.as_mut(), S.as_ref(), nlock, na, ka, threads);
        let last = V.subcols(mm, b).to_owned();
        V.subcols_mut(keep, b).copy_from(&last);
        H.fill(0.0);
        for (i, &th) in locked_theta.iter().enumerate() {
            H[(i, i)] = th;
        }
        for i in 0..ka {
            H[(nlock + i, nlock + i)] = theta_a[i];
        }
        locked_theta.extend_from_slice(&theta_a[..new_locks]);
        let nlock_new = nlock + new_locks;
        H.submatrix_mut(keep, nlock_new, b, keep - nlock_new)
            .copy_from(ES.subcols(new_locks, ka - new_locks));
        nlock = nlock_new;
        j = keep;
        local_from = nlock;
        restarts += 1;
        phase[4] += t.elapsed().as_secs_f64();
    }
}

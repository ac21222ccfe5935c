//! Parameters, result and errors of the eigensolver.

use serde::{Deserialize, Serialize};

/// Which solver to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolverKind {
    /// Shift-invert Krylov–Schur, unless the problem is too small for a Krylov subspace
    /// (`n_verts < k + 3·block_size`, or `n_verts ≤ 200`): then dense, with a warning that is
    /// recorded in [`Spectrum::notes`].
    #[default]
    Auto,
    /// Always shift-invert Krylov–Schur; an error when the problem is too small.
    ShiftInvert,
    /// Always a dense eigensolve (O(n³) time, O(n²) memory).
    Dense,
}

/// Parameters of [`super::eigs`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EigsOptions {
    /// Number of eigenpairs wanted (the smallest `k`).
    pub k: usize,
    /// Shift relative to the total mass: `σ = shift / Σ M` (with unit area, `σ = shift`).
    /// Must be negative so that `L − σM` is positive definite.
    pub shift: f64,
    /// Convergence: a Ritz pair is converged when its Krylov residual is at most
    /// `tol · θ` (θ the shift-inverted eigenvalue).
    pub tol: f64,
    /// Block size of the Krylov method.
    pub block_size: usize,
    /// Krylov subspace dimension; 0 chooses `max(2k, k + 4·block) + block`.
    pub subspace: usize,
    /// Restarts before giving up with [`EigsError::NotConverged`] (bounds the work).
    pub max_restarts: usize,
    /// Solver choice.
    pub solver: SolverKind,
    /// Seed of the start block (results are deterministic for a fixed seed and thread count).
    pub seed: u64,
    /// Orthogonalization of new Krylov blocks.
    pub orthogonalization: super::Orthogonalization,
}

impl Default for EigsOptions {
    fn default() -> Self {
        Self {
            k: 100,
            shift: -0.01,
            tol: 1e-12,
            block_size: 8,
            subspace: 0,
            max_restarts: 500,
            solver: SolverKind::Auto,
            seed: 0x5EED,
            orthogonalization: super::Orthogonalization::LocalThenFull,
        }
    }
}

/// The solver that produced a [`Spectrum`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum SolverUsed {
    /// Shift-invert block Krylov–Schur.
    ShiftInvert {
        /// The absolute shift σ.
        sigma: f64,
        /// Block size.
        block_size: usize,
        /// Subspace dimension.
        subspace: usize,
    },
    /// Dense eigensolve.
    Dense,
}

/// The smallest eigenpairs of `L φ = λ M φ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// Vertices (rows of `evecs`).
    pub n_verts: usize,
    /// Eigenpairs returned (`min(k_requested, n_verts)`).
    pub k: usize,
    /// What was asked for.
    pub k_requested: usize,
    /// Eigenvalues `λ`, `(k,)`, ascending.
    pub evals: Vec<f64>,
    /// Eigenvectors `Φ`, `(n_verts, k)`, column-major, M-orthonormal (`ΦᵀMΦ = I`).
    /// Sign rule: each column's entry of largest magnitude (lowest index on ties) is positive.
    pub evecs: Vec<f64>,
    /// `‖L φ_i − λ_i M φ_i‖₂` per pair, `(k,)`.
    pub residuals: Vec<f64>,
    /// The solver used.
    pub solver: SolverUsed,
    /// Krylov restarts performed (0 for dense).
    pub restarts: usize,
    /// Block solves with the factorization (each solves `block_size` right-hand sides).
    pub block_solves: usize,
    /// Fallbacks and clamps taken, one line each.
    pub notes: Vec<String>,
}

impl Spectrum {
    /// `Φ` as a faer view, `(n_verts, k)`.
    pub fn evecs_ref(&self) -> faer::MatRef<'_, f64> {
        faer::MatRef::from_column_major_slice(&self.evecs, self.n_verts, self.k)
    }

    /// The largest residual relative to `max(1, |λ|)`: the solver's accuracy in one number
    /// (the tests require it below 1e-8).
    pub fn max_relative_residual(&self) -> f64 {
        self.residuals
            .iter()
            .zip(&self.evals)
            .map(|(r, l)| r / l.abs().max(1.0))
            .fold(0.0, f64::max)
    }

    /// Indices among the first `k` eigenpairs that are not zero modes (one zero mode per
    /// connected component): `λ > zero_tol · max |λ|` over those `k`.
    pub fn nonzero_modes(&self, k: usize, zero_tol: f64) -> Vec<usize> {
        let k = k.min(self.k);
        let lmax = self.evals[..k].iter().fold(0.0_f64, |a, &l| a.max(l.abs()));
        (0..k)
            .filter(|&i| self.evals[i] > zero_tol * lmax)
            .collect()
    }

    /// Column `i` of `Φ`, `(n_verts,)`.
    pub fn evec(&self, i: usize) -> &[f64] {
        &self.evecs[i * self.n_verts..(i + 1) * self.n_verts]
    }
}

/// The eigensolver failed.
#[derive(Debug, thiserror::Error)]
pub enum EigsError {
    /// Parameters out of range.
    #[error("invalid eigensolver parameter {field}: {reason}")]
    Params {
        /// The parameter.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// `L − σM` is not numerically positive definite.
    #[error("the Cholesky factorization of L - σM (σ = {sigma:e}) failed: {reason}")]
    Factorization {
        /// The shift.
        sigma: f64,
        /// faer's message.
        reason: String,
    },
    /// The Krylov method did not converge within `max_restarts`.
    #[error(
        "eigensolver converged {converged} of {requested} eigenpairs after {restarts} restarts \
         ({block_solves} block solves); raise max_restarts or subspace"
    )]
    NotConverged {
        /// Pairs converged.
        converged: usize,
        /// Pairs wanted.
        requested: usize,
        /// Restarts done.
        restarts: usize,
        /// Block solves done.
        block_solves: usize,
    },
    /// A dense eigendecomposition failed.
    #[error("the dense eigensolver failed: {0}")]
    Dense(String),
    /// The problem is too small for shift-invert Krylov and `solver: ShiftInvert` was forced.
    #[error("k = {k} with block size {block} needs more than {n} vertices for shift-invert; use solver Auto or Dense")]
    TooSmall {
        /// Pairs wanted.
        k: usize,
        /// Block size.
        block: usize,
        /// Vertices.
        n: usize,
    },
}

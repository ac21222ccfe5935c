//! Heat kernel signature (Sun, Ovsjanikov & Guibas 2009):
//! `HKS(x, t) = Σ_k exp(−λ_k t) φ_k(x)² / Σ_k exp(−λ_k t)` (heat-trace normalized, so every
//! time's M-weighted mean is 1), zero modes skipped, at `n_times` times logarithmically spaced
//! in `[4 ln 10 / λ_max, 4 ln 10 / λ₁]` (the paper's range).

use serde::{Deserialize, Serialize};

use super::signature::{weighted_squares, Descriptor, DescriptorError};
use crate::eigs::Spectrum;

/// Parameters of `hks`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HksOptions {
    /// Times in the grid.
    pub n_times: usize,
    /// Relative threshold below which an eigenvalue is a zero mode (skipped).
    pub zero_tol: f64,
    /// Eigenpairs to use (the first `k` of the spectrum, zero modes included); `None`: all.
    /// A spectrum computed larger for the functional maps can keep the descriptor, and so
    /// the vote, on fewer.
    pub k: Option<usize>,
}

impl Default for HksOptions {
    fn default() -> Self {
        Self {
            n_times: 100,
            zero_tol: 1e-8,
            k: None,
        }
    }
}

/// The HKS of every vertex, `(n_verts, n_times)` row-major.
///
/// # Errors
/// Fewer than two distinct non-zero eigenvalues, or `n_times == 0`.
pub fn hks(spec: &Spectrum, opts: &HksOptions) -> Result<Descriptor, DescriptorError> {
    if opts.n_times == 0 {
        return Err(DescriptorError::Invalid("hks needs n_times ≥ 1".into()));
    }
    let modes = spec.nonzero_modes(opts.k.unwrap_or(spec.k).min(spec.k), opts.zero_tol);
    if modes.len() < 2 {
        return Err(DescriptorError::TooFewModes {
            kind: "hks",
            found: modes.len(),
        });
    }
    let l1 = spec.evals[modes[0]];
    let lmax = spec.evals[*modes.last().unwrap_or(&modes[0])];
    let (t0, t1) = ((4.0 * 10f64.ln() / lmax).ln(), (4.0 * 10f64.ln() / l1).ln());
    let n = opts.n_times;
    let scales: Vec<f64> = (0..n)
        .map(|j| {
            let f = if n == 1 {
                0.5
            } else {
                j as f64 / (n - 1) as f64
            };
            (t0 + (t1 - t0) * f).exp()
        })
        .collect();
    let weights: Vec<Vec<f64>> = scales
        .iter()
        .map(|&t| {
            // Shift by the smallest eigenvalue before exp to avoid underflow at large t.
            let w: Vec<f64> = modes
                .iter()
                .map(|&i| (-(spec.evals[i] - l1) * t).exp())
                .collect();
            let c: f64 = w.iter().sum();
            w.into_iter().map(|x| x / c).collect()
        })
        .collect();
    Ok(Descriptor {
        kind: "hks".into(),
        n_verts: spec.n_verts,
        dim: n,
        values: weighted_squares(spec, &modes, &weights),
        scales,
    })
}

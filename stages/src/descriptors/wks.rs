//! Wave kernel signature (Aubry, Schlickewei & Cremers 2011, eq. 7 and §4):
//! `WKS(x, e) = Σ_k φ_k(x)² exp(−(e − log λ_k)² / 2σ²) / C_e`, `C_e = Σ_k exp(−(e − log λ_k)² / 2σ²)`,
//! on a grid of log-energies `e` from `log λ₁ + 2σ` to `log λ_max − 2σ`, `σ = variance · δ` with
//! `δ` the grid step of `[log λ₁, log λ_max]` split in `n_energies` (Aubry's reference code uses
//! 6–7). Per-energy normalization: dividing by `C_e` makes every energy's M-weighted mean
//! exactly 1 (`Σ_x m_x φ_k(x)² = 1`), so all energies weigh alike in comparisons.

use serde::{Deserialize, Serialize};

use super::signature::{weighted_squares, Descriptor, DescriptorError};
use crate::eigs::Spectrum;

/// Parameters of `wks`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WksOptions {
    /// Energies in the grid.
    pub n_energies: usize,
    /// σ as a multiple of the log-energy grid step.
    pub variance: f64,
    /// Relative threshold below which an eigenvalue is a zero mode (skipped).
    pub zero_tol: f64,
    /// Eigenpairs to use (the first `k` of the spectrum, zero modes included); `None`: all.
    /// A spectrum computed larger for the functional maps can keep the descriptor, and so
    /// the vote, on fewer.
    pub k: Option<usize>,
}

impl Default for WksOptions {
    fn default() -> Self {
        Self {
            n_energies: 100,
            variance: 7.0,
            zero_tol: 1e-8,
            k: None,
        }
    }
}

/// The WKS of every vertex, `(n_verts, n_energies)` row-major.
///
/// # Errors
/// Fewer than two distinct non-zero eigenvalues, or bad parameters.
pub fn wks(spec: &Spectrum, opts: &WksOptions) -> Result<Descriptor, DescriptorError> {
    if opts.n_energies == 0 || !(opts.variance > 0.0) {
        return Err(DescriptorError::Invalid(
            "wks needs n_energies ≥ 1 and variance > 0".into(),
        ));
    }
    let modes = spec.nonzero_modes(opts.k.unwrap_or(spec.k).min(spec.k), opts.zero_tol);
    let logs: Vec<f64> = modes.iter().map(|&i| spec.evals[i].ln()).collect();
    let (lo, hi) = (logs[0..].first(), logs.last());
    let (Some(&lo), Some(&hi)) = (lo, hi) else {
        return Err(DescriptorError::TooFewModes {
            kind: "wks",
            found: 0,
        });
    };
    if modes.len() < 2 || hi - lo < 1e-12 {
        return Err(DescriptorError::TooFewModes {
            kind: "wks",
            found: modes.len(),
        });
    }
    let step = (hi - lo) / opts.n_energies as f64;
    let sigma = opts.variance * step;
    let (e0, e1) = (lo + 2.0 * sigma, hi - 2.0 * sigma);
    // When 4σ exceeds the range the grid collapses to its centre; still well defined.
    let (e0, e1) = if e1 > e0 {
        (e0, e1)
    } else {
        ((lo + hi) / 2.0, (lo + hi) / 2.0)
    };
    let n = opts.n_energies;
    let scales: Vec<f64> = (0..n)
        .map(|j| {
            if n == 1 {
                e0
            } else {
                e0 + (e1 - e0) * j as f64 / (n - 1) as f64
            }
        })
        .collect();
    let weights: Vec<Vec<f64>> = scales
        .iter()
        .map(|&e| {
            let w: Vec<f64> = logs
                .iter()
                .map(|&l| (-(e - l) * (e - l) / (2.0 * sigma * sigma)).exp())
                .collect();
            let c: f64 = w.iter().sum();
            w.into_iter().map(|x| x / c).collect()
        })
        .collect();
    Ok(Descriptor {
        kind: "wks".into(),
        n_verts: spec.n_verts,
        dim: n,
        values: weighted_squares(spec, &modes, &weights),
        scales,
    })
}

//! The descriptor artifact and the distance used to compare two points' signatures.

use serde::{Deserialize, Serialize};

use crate::eigs::Spectrum;

/// Per-vertex signatures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Descriptor {
    /// `"wks"` or `"hks"`.
    pub kind: String,
    /// Rows.
    pub n_verts: usize,
    /// Values per vertex (energies or times).
    pub dim: usize,
    /// `(n_verts, dim)`, row-major, all entries ≥ 0.
    pub values: Vec<f64>,
    /// The log-energies (WKS) or times (HKS), `(dim,)`.
    pub scales: Vec<f64>,
}

impl Descriptor {
    /// Signature of vertex `v`, `(dim,)`.
    pub fn row(&self, v: usize) -> &[f64] {
        &self.values[v * self.dim..(v + 1) * self.dim]
    }
}

/// Why a descriptor could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum DescriptorError {
    /// Too few non-zero eigenvalues to span a scale range.
    #[error("{kind} needs at least 2 distinct non-zero eigenvalues, the spectrum has {found}")]
    TooFewModes {
        /// Descriptor.
        kind: &'static str,
        /// Non-zero modes found.
        found: usize,
    },
    /// A parameter is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// The scale-free distance of two signatures: `Σ|a−b| / Σ(a+b)`, in `[0, 1]`.
pub fn relative_l1(a: &[f64], b: &[f64]) -> f64 {
    let (num, den) = a
        .iter()
        .zip(b)
        .fold((0.0, 0.0), |(n, d), (x, y)| (n + (x - y).abs(), d + x + y));
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// `values[v, j] = Σ_i φ_i(v)² · weights[j][i]` over `modes`, row-major `(n_verts, dim)`.
pub(crate) fn weighted_squares(spec: &Spectrum, modes: &[usize], weights: &[Vec<f64>]) -> Vec<f64> {
    use rayon::prelude::*;
    let n = spec.n_verts;
    let dim = weights.len();
    let mut out = vec![0.0; n * dim];
    out.par_chunks_mut(dim).enumerate().for_each(|(v, row)| {
        let sq: Vec<f64> = modes
            .iter()
            .map(|&i| {
                let x = spec.evecs[i * n + v];
                x * x
            })
            .collect();
        for (r, w) in row.iter_mut().zip(weights) {
            *r = sq.iter().zip(w).map(|(a, b)| a * b).sum();
        }
    });
    out
}

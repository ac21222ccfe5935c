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
///
/// One matrix product: the row-major `(n_verts, dim)` result is the column-major
/// `(dim, n_verts)` matrix `Wᵀ Sᵀ`, with `S = φ²` `(n_verts, |modes|)` and
/// `W` `(|modes|, dim)` the weights as columns.
pub(crate) fn weighted_squares(spec: &Spectrum, modes: &[usize], weights: &[Vec<f64>]) -> Vec<f64> {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Mat, MatMut};
    let n = spec.n_verts;
    let dim = weights.len();
    let squares = Mat::<f64>::from_fn(n, modes.len(), |v, c| {
        let x = spec.evecs[modes[c] * n + v];
        x * x
    });
    let w = Mat::<f64>::from_fn(modes.len(), dim, |c, j| weights[j][c]);
    let mut out = vec![0.0; n * dim];
    matmul(
        MatMut::from_column_major_slice_mut(&mut out, dim, n),
        Accum::Replace,
        w.transpose(),
        squares.transpose(),
        1.0,
        faer::get_global_parallelism(),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eigs::{eigs, EigsOptions};
    use crate::laplacian::{cotan_laplacian, LaplacianOptions};
    use crate::shapes::icosphere;

    #[test]
    fn weighted_squares_is_the_defining_sum_for_every_vertex_and_weight() {
        let ops = cotan_laplacian(&icosphere(2), &LaplacianOptions::default()).unwrap();
        let spec = eigs(
            &ops,
            &EigsOptions {
                k: 12,
                ..Default::default()
            },
            faer::Par::Seq,
        )
        .unwrap();
        let modes: Vec<usize> = (1..12).collect();
        let weights: Vec<Vec<f64>> = (0..5)
            .map(|j| {
                modes
                    .iter()
                    .map(|&i| ((i * 7 + j * 3) % 5) as f64 + 0.5)
                    .collect()
            })
            .collect();
        let got = weighted_squares(&spec, &modes, &weights);
        let n = spec.n_verts;
        assert_eq!(got.len(), n * weights.len());
        for v in 0..n {
            for (j, w) in weights.iter().enumerate() {
                let want: f64 = modes
                    .iter()
                    .zip(w)
                    .map(|(&i, wi)| spec.evecs[i * n + v].powi(2) * wi)
                    .sum();
                let err = (got[v * weights.len() + j] - want).abs();
                assert!(err <= 1e-12 * want.abs().max(1.0), "vertex {v}, weight {j}");
            }
        }
    }
}

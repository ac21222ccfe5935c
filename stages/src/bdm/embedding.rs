//! The spectral biharmonic embedding `E(x) = (φ_k(x)/λ_k)_k`, so that
//! `d_B(x, y) = ‖E(x) − E(y)‖₂` (Lipman, Rustamov & Funkhouser 2010, eq. 3, truncated to the
//! computed eigenpairs; zero modes skipped).
//!
//! Memory: the embedding is `n_verts × dim` doubles (52,565 × 99 × 8 B ≈ 42 MB for michael0 at
//! k = 100), while the all-pairs matrix the paper forms would be `n_verts² × 8 B` ≈ 22 GB.
//! Distances from a few sources to all vertices cost `O(n_verts · dim)` each and are computed on
//! demand ([`Embedding::distances_from`]); among `m` samples, `O(m² · dim)`.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::eigs::Spectrum;
pub(crate) use crate::lanes::sq_dist;

/// Parameters of `bdm`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BdmOptions {
    /// Eigenpairs to use (the first `k` of the spectrum, zero modes included); `None`: all.
    pub k: Option<usize>,
    /// An eigenvalue `λ ≤ zero_tol · λ_max` is a zero mode (one per connected component) and
    /// is skipped.
    pub zero_tol: f64,
}

impl Default for BdmOptions {
    fn default() -> Self {
        Self {
            k: None,
            zero_tol: 1e-8,
        }
    }
}

/// Why the embedding could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BdmError {
    /// Every eigenvalue is a zero mode.
    #[error(
        "no non-zero eigenvalue among the {k} eigenpairs (the mesh has at least {k} components?)"
    )]
    NoNonZeroMode {
        /// Eigenpairs examined.
        k: usize,
    },
}

/// The biharmonic embedding of every vertex.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Embedding {
    /// Rows.
    pub n_verts: usize,
    /// Coordinates per vertex (non-zero modes used).
    pub dim: usize,
    /// `(n_verts, dim)`, **row-major** (a vertex's coordinates are contiguous, since every use
    /// is a distance between rows).
    pub coords: Vec<f64>,
    /// Zero modes skipped.
    pub zero_modes: usize,
    /// An estimate of the diameter in biharmonic distance: the longest of a few
    /// farthest-point sweeps (a lower bound, within a few percent in practice).
    pub diameter: f64,
}

/// Builds the embedding from `spec` (`evecs (n_verts, k)` column-major, M-orthonormal).
///
/// # Errors
/// [`BdmError::NoNonZeroMode`].
pub fn biharmonic_embedding(spec: &Spectrum, opts: &BdmOptions) -> Result<Embedding, BdmError> {
    let k = opts.k.unwrap_or(spec.k).min(spec.k);
    let modes = spec.nonzero_modes(k, opts.zero_tol);
    if modes.is_empty() {
        return Err(BdmError::NoNonZeroMode { k });
    }
    let n = spec.n_verts;
    let dim = modes.len();
    let mut coords = vec![0.0; n * dim];
    coords.par_chunks_mut(dim).enumerate().for_each(|(v, row)| {
        for (c, &i) in modes.iter().enumerate() {
            row[c] = spec.evecs[i * n + v] / spec.evals[i];
        }
    });
    let mut e = Embedding {
        n_verts: n,
        dim,
        coords,
        zero_modes: k - dim,
        diameter: 0.0,
    };
    e.diameter = e.estimate_diameter();
    Ok(e)
}

impl Embedding {
    /// Coordinates of vertex `v`, `(dim,)`.
    pub fn row(&self, v: usize) -> &[f64] {
        &self.coords[v * self.dim..(v + 1) * self.dim]
    }

    /// `d_B(a, b)`.
    pub fn dist(&self, a: usize, b: usize) -> f64 {
        sq_dist(self.row(a), self.row(b)).sqrt()
    }

    /// `d_B(src, v)` for every vertex `v`, `(n_verts,)`.
    pub fn distances_from(&self, src: usize) -> Vec<f64> {
        let s = self.row(src);
        self.coords
            .par_chunks(self.dim)
            .map(|r| sq_dist(r, s).sqrt())
            .collect()
    }

    /// `nearest[v] ← min(nearest[v], d_B(src, v))` for every vertex, `nearest` `(n_verts,)`:
    /// [`Self::distances_from`] and the minimum in one pass (farthest-point sampling).
    pub fn relax_nearest(&self, src: usize, nearest: &mut [f64]) {
        const ROWS: usize = 256;
        let s = self.row(src);
        nearest
            .par_chunks_mut(ROWS)
            .zip(self.coords.par_chunks(ROWS * self.dim))
            .for_each(|(near, rows)| {
                for (a, r) in near.iter_mut().zip(rows.chunks(self.dim)) {
                    *a = a.min(sq_dist(r, s).sqrt());
                }
            });
    }

    /// Distances among `verts`, `(m, m)` (symmetric, so either major order).
    pub fn distance_matrix(&self, verts: &[u32]) -> Vec<f64> {
        let m = verts.len();
        let mut d = vec![0.0; m * m];
        d.par_chunks_mut(m).enumerate().for_each(|(i, row)| {
            for (j, x) in row.iter_mut().enumerate() {
                *x = self.dist(verts[i] as usize, verts[j] as usize);
            }
        });
        d
    }

    /// Distances among `verts` through one Gram product, `(m, m)`:
    /// `d_ij = √max(0, ‖e_i‖² + ‖e_j‖² − 2 e_i·e_j)`. Faster than [`Self::distance_matrix`] for
    /// many vertices; absolute error about `1e-8 ·` the embedding's norm from cancellation.
    pub fn gram_distances(&self, verts: &[u32]) -> Vec<f64> {
        let m = verts.len();
        let e = faer::Mat::<f64>::from_fn(m, self.dim, |i, c| self.row(verts[i] as usize)[c]);
        let g = &e * e.transpose();
        let mut d = vec![0.0; m * m];
        for j in 0..m {
            for i in 0..m {
                d[j * m + i] = (g[(i, i)] + g[(j, j)] - 2.0 * g[(i, j)]).max(0.0).sqrt();
            }
        }
        d
    }

    fn estimate_diameter(&self) -> f64 {
        let mut best = 0.0_f64;
        let mut v = 0;
        for _ in 0..4 {
            let d = self.distances_from(v);
            let (far, dmax) = argmax(&d);
            best = best.max(dmax);
            v = far;
        }
        best
    }
}

/// Index and value of the largest entry (first on ties).
pub(crate) fn argmax(d: &[f64]) -> (usize, f64) {
    d.iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &x)| {
            if x > bv {
                (i, x)
            } else {
                (bi, bv)
            }
        })
}

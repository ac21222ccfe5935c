//! The error of a map on ground-truth pairs `(a, b)`: the geodesic distance on the mesh from
//! `map(a)` to `b`, divided by `√area` (Kim et al. 2011; the ZoomOut paper's self-symmetry
//! table). Geodesics by the heat method, one field per distinct `b`.

use faer::Par;
use serde::Serialize;
use symflow_stages::geodesic::{HeatGeodesics, HeatOptions};
use symflow_stages::mesh::Mesh;

/// Scoring parameters.
#[derive(Clone, Debug)]
pub struct ScoreOptions {
    /// At most this many pairs, evenly spaced through the list (each distinct target costs one
    /// heat-method field).
    pub max_pairs: usize,
    /// Thresholds reported as fractions of pairs under them.
    pub thresholds: Vec<f64>,
}

impl Default for ScoreOptions {
    fn default() -> Self {
        Self {
            max_pairs: 1000,
            thresholds: vec![0.05, 0.1, 0.25],
        }
    }
}

/// The score of one map.
#[derive(Clone, Debug, Serialize)]
pub struct Score {
    /// Pairs scored.
    pub pairs: usize,
    /// Mean normalized geodesic error.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// `(threshold, fraction of pairs with error ≤ threshold)`.
    pub under: Vec<(f64, f64)>,
    /// Pairs whose source the map leaves undefined (−1), counted as error ∞.
    pub unmapped: usize,
}

impl Score {
    /// Fraction of pairs with error ≤ `t` (must be one of the thresholds).
    pub fn fraction_under(&self, t: f64) -> f64 {
        self.under
            .iter()
            .find(|(x, _)| (x - t).abs() < 1e-12)
            .map_or(f64::NAN, |u| u.1)
    }
}

/// Scores `map` (`(n_verts,)`, −1 = undefined) on `pairs`.
///
/// # Errors
/// The heat-method set-up failed on this mesh.
pub fn score_map(
    mesh: &Mesh,
    map: &[i32],
    pairs: &[(u32, u32)],
    opts: &ScoreOptions,
    par: Par,
) -> Result<Score, String> {
    let chosen: Vec<(u32, u32)> = if pairs.len() <= opts.max_pairs {
        pairs.to_vec()
    } else {
        (0..opts.max_pairs)
            .map(|i| pairs[i * pairs.len() / opts.max_pairs])
            .collect()
    };
    let heat = HeatGeodesics::new(mesh, &HeatOptions::default(), par).map_err(|e| e.to_string())?;
    let mut targets: Vec<u32> = chosen.iter().map(|p| p.1).collect();
    targets.sort_unstable();
    targets.dedup();
    let fields = heat.distances(&targets);
    let scale = mesh.area().sqrt();
    let mut unmapped = 0;
    let mut errs: Vec<f64> = chosen
        .iter()
        .map(|&(a, b)| {
            let t = map.get(a as usize).copied().unwrap_or(-1);
            if t < 0 {
                unmapped += 1;
                return f64::INFINITY;
            }
            let f = &fields[targets
                .binary_search(&b)
                .expect("every pair's target has a field")];
            f[t as usize] / scale
        })
        .collect();
    errs.sort_by(f64::total_cmp);
    let finite: Vec<f64> = errs.iter().copied().filter(|e| e.is_finite()).collect();
    let n = errs.len().max(1) as f64;
    Ok(Score {
        pairs: errs.len(),
        mean: if unmapped > 0 {
            f64::INFINITY
        } else {
            finite.iter().sum::<f64>() / n
        },
        median: errs.get(errs.len() / 2).copied().unwrap_or(f64::NAN),
        under: opts
            .thresholds
            .iter()
            .map(|&t| (t, errs.iter().filter(|&&e| e <= t).count() as f64 / n))
            .collect(),
        unmapped,
    })
}

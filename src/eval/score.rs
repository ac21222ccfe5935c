//! The error of a map on ground-truth pairs `(a, b)`: the geodesic distance on the mesh from
//! `map(a)` to `b`, divided by `√area` (Kim, Lipman & Funkhouser 2011; the ZoomOut paper's
//! self-symmetry table). Geodesics by the heat method (Crane et al. 2013), one field per
//! distinct target, computed once per mesh so that every symmetry of it is scored cheaply.
//!
//! Each field is then clamped into the bracket that holds the true geodesic: never shorter
//! than the straight segment, never longer than the shortest path along the edges (Dijkstra).
//! Clamping moves an estimate towards the truth whenever it leaves the bracket. It matters:
//! on SCAPE mesh000 the heat method's mean error of symmetry 0 was 8 % below the
//! straight-line error, a bound no geodesic can cross, so the raw heat figures flattered the
//! maps there.

use faer::Par;
use rayon::prelude::*;
use serde::Serialize;
use symflow_stages::geodesic::{dijkstra, EdgeGraph, HeatGeodesics, HeatOptions};
use symflow_stages::mesh::Mesh;

/// How [`Scorer`] measures a distance, as `symflow eval` records it.
pub const GEODESIC: &str =
    "heat method (Crane et al. 2013), clamped to [straight segment, edge path] per vertex";

/// Scoring parameters.
#[derive(Clone, Debug)]
pub struct ScoreOptions {
    /// At most this many pairs, evenly spaced through the list (each distinct target costs one
    /// heat-method field of `n_verts` doubles and one Dijkstra run).
    pub max_pairs: usize,
    /// Thresholds of the cumulative curve: the fraction of pairs with error ≤ each.
    pub thresholds: Vec<f64>,
    /// A rotation-orbit landmark counts as sent to another member of its orbit when its image
    /// is nearest to that member and within this error (geodesic over √area).
    pub orbit_tolerance: f64,
}

impl Default for ScoreOptions {
    /// The cumulative curve on 0, 0.01, …, 0.25; at most 1000 pairs; orbit tolerance 0.25.
    fn default() -> Self {
        Self {
            max_pairs: 1000,
            thresholds: (0..=25).map(|i| f64::from(i) / 100.0).collect(),
            orbit_tolerance: 0.25,
        }
    }
}

/// The score of one map.
#[derive(Clone, Debug, Serialize)]
pub struct Score {
    /// Pairs scored.
    pub pairs: usize,
    /// Mean normalized geodesic error (∞ when some pair's source is unmapped).
    pub mean: f64,
    /// Mean over the pairs whose source is mapped (the region of a partial symmetry).
    pub mean_mapped: f64,
    /// Median (unmapped pairs count as ∞).
    pub median: f64,
    /// `(threshold, fraction of pairs with error ≤ threshold)`: the cumulative curve.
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

/// The scorer could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ScoreError {
    /// The heat method failed on this mesh.
    #[error("heat-method geodesics: {0}")]
    Heat(String),
    /// A ground-truth vertex is not a vertex of the mesh.
    #[error("ground-truth vertex {vertex} out of range: the mesh has {n_verts} vertices")]
    OutOfRange {
        /// The vertex.
        vertex: u32,
        /// Vertices of the mesh.
        n_verts: usize,
    },
}

/// Geodesic fields to the ground truth's targets on one mesh.
pub struct Scorer {
    pairs: Vec<(u32, u32)>,
    orbits: Vec<Vec<u32>>,
    /// Sorted distinct targets; `fields[i]` is the distance to `targets[i]`, `(n_verts,)`.
    targets: Vec<u32>,
    fields: Vec<Vec<f64>>,
    scale: f64,
    opts: ScoreOptions,
}

impl Scorer {
    /// Prepares scoring on `mesh` for `pairs` (at most `opts.max_pairs`, evenly spaced) and the
    /// rotation `orbits` (vertex ids).
    ///
    /// # Errors
    /// A vertex out of range, or the heat method failed.
    pub fn new(
        mesh: &Mesh,
        pairs: &[(u32, u32)],
        orbits: &[Vec<u32>],
        opts: &ScoreOptions,
        par: Par,
    ) -> Result<Self, ScoreError> {
        let chosen: Vec<(u32, u32)> = if pairs.len() <= opts.max_pairs {
            pairs.to_vec()
        } else {
            (0..opts.max_pairs)
                .map(|i| pairs[i * pairs.len() / opts.max_pairs])
                .collect()
        };
        let n = mesh.n_verts();
        let mut targets: Vec<u32> = chosen.iter().map(|p| p.1).collect();
        targets.extend(orbits.iter().flatten());
        let all = chosen.iter().map(|p| p.0).chain(targets.iter().copied());
        if let Some(vertex) = all.clone().find(|&v| v as usize >= n) {
            return Err(ScoreError::OutOfRange { vertex, n_verts: n });
        }
        targets.sort_unstable();
        targets.dedup();
        let heat = HeatGeodesics::new(mesh, &HeatOptions::default(), par)
            .map_err(|e| ScoreError::Heat(e.to_string()))?;
        let mut fields = heat.distances(&targets);
        let graph = EdgeGraph::new(mesh);
        fields
            .par_iter_mut()
            .zip(targets.par_iter())
            .for_each(|(f, &b)| bracket(mesh, &graph, b, f));
        Ok(Self {
            pairs: chosen,
            orbits: orbits.to_vec(),
            targets,
            fields,
            scale: mesh.area().sqrt(),
            opts: opts.clone(),
        })
    }

    fn field(&self, b: u32) -> &[f64] {
        &self.fields[self
            .targets
            .binary_search(&b)
            .expect("every target has a field")]
    }

    /// Normalized error of each scored pair under `map` (`(n_verts,)`, −1 = undefined; ∞ for
    /// an unmapped source), in the order of the pairs.
    pub fn errors(&self, map: &[i32]) -> Vec<f64> {
        self.pairs
            .iter()
            .map(|&(a, b)| match map.get(a as usize).copied().unwrap_or(-1) {
                t if t < 0 => f64::INFINITY,
                t => {
                    self.field(b)
                        .get(t as usize)
                        .copied()
                        .unwrap_or(f64::INFINITY)
                        / self.scale
                }
            })
            .collect()
    }

    /// Scores `map` (`(n_verts,)`, −1 = undefined).
    pub fn score(&self, map: &[i32]) -> Score {
        let mut errs = self.errors(map);
        errs.sort_by(f64::total_cmp);
        let finite: Vec<f64> = errs.iter().copied().filter(|e| e.is_finite()).collect();
        let unmapped = errs.len() - finite.len();
        let n = errs.len().max(1) as f64;
        let sum: f64 = finite.iter().sum();
        Score {
            pairs: errs.len(),
            mean: if unmapped > 0 { f64::INFINITY } else { sum / n },
            mean_mapped: if finite.is_empty() {
                f64::NAN
            } else {
                sum / finite.len() as f64
            },
            median: errs.get(errs.len() / 2).copied().unwrap_or(f64::NAN),
            under: self
                .opts
                .thresholds
                .iter()
                .map(|&t| (t, errs.iter().filter(|&&e| e <= t).count() as f64 / n))
                .collect(),
            unmapped,
        }
    }

    /// For every landmark of every rotation orbit (in order, flattened): the other member
    /// of its orbit that `map` sends it to (its image nearest to that member, within
    /// `orbit_tolerance`), or `None` (unmapped, sent to itself, or off the orbit).
    pub fn orbit_images(&self, map: &[i32]) -> Vec<Option<u32>> {
        let mut out = Vec::new();
        for orbit in &self.orbits {
            for &a in orbit {
                let t = map.get(a as usize).copied().unwrap_or(-1);
                if t < 0 {
                    out.push(None);
                    continue;
                }
                let (best, d) = orbit
                    .iter()
                    .map(|&b| (b, self.field(b)[t as usize] / self.scale))
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .expect("orbits are not empty");
                out.push((best != a && d <= self.opts.orbit_tolerance).then_some(best));
            }
        }
        out
    }

    /// Landmarks in rotation orbits.
    pub fn orbit_landmarks(&self) -> usize {
        self.orbits.iter().map(Vec::len).sum()
    }
}

/// Clamps the distance field `f` from vertex `b` (`(n_verts,)`, mesh units) into
/// `[straight segment, edge path]` at every vertex: the true geodesic lies in between.
fn bracket(mesh: &Mesh, graph: &EdgeGraph, b: u32, f: &mut [f64]) {
    let along_edges = dijkstra(graph, &[b]);
    let p = mesh.positions[b as usize];
    for ((d, q), &e) in f.iter_mut().zip(&mesh.positions).zip(&along_edges) {
        let straight = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt();
        *d = d.max(straight).min(e);
    }
}

/// Scores one `map` (`(n_verts,)`, −1 = undefined) on `pairs`: [`Scorer::new`] then
/// [`Scorer::score`].
///
/// # Errors
/// As [`Scorer::new`].
pub fn score_map(
    mesh: &Mesh,
    map: &[i32],
    pairs: &[(u32, u32)],
    opts: &ScoreOptions,
    par: Par,
) -> Result<Score, ScoreError> {
    Ok(Scorer::new(mesh, pairs, &[], opts, par)?.score(map))
}

#[cfg(test)]
mod tests {
    use super::*;
    use symflow_stages::shapes::icosphere;

    /// On the unit icosphere the clamped field lies between its bounds, and it is closer in
    /// total to the sphere's geodesic (the angle; the mesh's own is a little shorter, its faces
    /// lying inside the sphere) than the raw heat-method field is.
    #[test]
    fn the_bracket_holds_and_brings_the_sphere_field_closer_to_its_geodesic() {
        let mesh = icosphere(3);
        let graph = EdgeGraph::new(&mesh);
        let heat = HeatGeodesics::new(&mesh, &HeatOptions::default(), Par::Seq).unwrap();
        let (mut raw_err, mut clamped_err, mut moved) = (0.0, 0.0, 0usize);
        for b in [0u32, 17, 300] {
            let raw = heat.distances(&[b]).remove(0);
            let mut f = raw.clone();
            bracket(&mesh, &graph, b, &mut f);
            let along = dijkstra(&graph, &[b]);
            let q = mesh.positions[b as usize];
            for (v, p) in mesh.positions.iter().enumerate() {
                let straight = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt();
                assert!(
                    f[v] >= straight - 1e-12 && f[v] <= along[v] + 1e-12,
                    "vertex {v}"
                );
                // Unit vectors: the angle is 2·asin(chord / 2).
                let truth = 2.0 * (straight / 2.0).min(1.0).asin();
                raw_err += (raw[v] - truth).abs();
                clamped_err += (f[v] - truth).abs();
                moved += usize::from(f[v] != raw[v]);
            }
        }
        eprintln!("{moved} entries clamped; error {raw_err:.4} raw, {clamped_err:.4} clamped");
        assert!(moved > 0, "the bracket never bound: the test shows nothing");
        assert!(clamped_err < raw_err, "{clamped_err} ≥ {raw_err}");
    }
}

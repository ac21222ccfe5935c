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
//!
//! Within `exact_radius` of each target, where a map's errors mostly lie and where the heat
//! method errs most, a distance is measured instead on a Steiner graph (points inside every
//! edge, joined across each face), an upper bound that converges to the exact polyhedral
//! geodesic; it is searched for each distance asked for, from the target to the map's image
//! only. On TOSCA 5k the clamped heat figure was 0.5 % under it (0.0082 against 0.00825).
//!
//! The ground truth is checked where it is dense: pairs it tears from their neighbours
//! (`tears.rs`) are counted, and a mean without them is kept beside the mean over all pairs.

use faer::Par;
use serde::Serialize;
use symflow_stages::geodesic::{HeatGeodesics, HeatOptions, SteinerGraph};
use symflow_stages::mesh::{distance, Mesh};

use super::tears::torn_pairs;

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
    /// Within `exact_radius` × √area of each target, distances are measured on a Steiner graph
    /// with this many points inside each edge (near exact, see [`SteinerGraph`]); 0 turns it off.
    pub steiner_points: usize,
    /// The radius (over √area) of that near-exact measurement around each target, and of the
    /// neighbourhood a pair's source is compared with in the ground-truth tear check.
    pub exact_radius: f64,
    /// A pair is *torn in the ground truth* when the pairs whose sources lie within
    /// `exact_radius` of its source send them, in the median, farther than this (over √area)
    /// from its target (`tears.rs`); 0 turns the check off. Such pairs are counted and a mean
    /// without them is reported beside the mean over all pairs, which stays the headline.
    /// 0.25, the error at which a pair counts as failed: the ground truth there is as far from
    /// continuous as a failed map.
    pub truth_tear: f64,
}

impl ScoreOptions {
    /// How a distance is measured, as `symflow eval` records it.
    pub fn geodesic(&self) -> String {
        let heat =
            "heat method (Crane et al. 2013), clamped to [straight segment, edge path] per vertex";
        if self.steiner_points == 0 || self.exact_radius <= 0.0 {
            heat.to_owned()
        } else {
            format!(
                "within {} sqrt(area) of each target: Steiner graph with {} points per edge, \
                 held above the straight segment; beyond it: {heat}",
                self.exact_radius, self.steiner_points
            )
        }
    }
}

impl Default for ScoreOptions {
    /// The cumulative curve on 0, 0.01, …, 0.25; at most 1000 pairs; orbit tolerance 0.25;
    /// 8 Steiner points per edge within 0.05 × √area. On TOSCA 5k and SCAPE, 4, 8 and 16 points
    /// give means within 1 % of each other (converging from above); 0.05 holds most pairs' errors
    /// (the datasets' means are 0.008–0.025) and keeps the search to a small disc per target.
    fn default() -> Self {
        Self {
            max_pairs: 1000,
            thresholds: (0..=25).map(|i| f64::from(i) / 100.0).collect(),
            orbit_tolerance: 0.25,
            steiner_points: 8,
            exact_radius: 0.05,
            truth_tear: 0.25,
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
    /// Pairs torn in the ground truth itself (`ScoreOptions::truth_tear`): a property of the
    /// ground truth, the same for every map of the mesh.
    pub truth_torn: usize,
    /// The mean over the pairs not torn in the ground truth (`mean` when none is).
    pub mean_untorn: f64,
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
    /// `pairs[k]` is torn in the ground truth (`tears.rs`).
    torn: Vec<bool>,
    /// The Steiner graph of the near-exact distances within `radius` (mesh units) of a
    /// target, searched per distance asked for (`distance`).
    steiner: Option<SteinerGraph>,
    radius: f64,
    n_verts: usize,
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
        // Each field clamped as it is made, with the edge paths the heat method's far field
        // computes anyway.
        let fields = heat.distances_then(&targets, Some(&|b, f, edges| bracket(mesh, b, f, edges)));
        let steiner = (opts.steiner_points > 0 && opts.exact_radius > 0.0)
            .then(|| SteinerGraph::new(mesh, opts.steiner_points));
        let radius = opts.exact_radius * mesh.area().sqrt();
        let mut scorer = Self {
            pairs: chosen,
            orbits: orbits.to_vec(),
            targets,
            fields,
            torn: Vec::new(),
            steiner,
            radius,
            n_verts: n,
            scale: mesh.area().sqrt(),
            opts: opts.clone(),
        };
        scorer.torn = if opts.truth_tear > 0.0 && radius > 0.0 {
            // Neighbourhoods along the edges: membership needs no near-exact distance, and
            // the edge graph's discs cost a small part of the Steiner graph's.
            torn_pairs(
                &SteinerGraph::new(mesh, 0),
                &scorer.pairs,
                radius,
                opts.truth_tear * mesh.area().sqrt(),
                |b, c| scorer.distance(b, c),
            )
        } else {
            vec![false; scorer.pairs.len()]
        };
        Ok(scorer)
    }

    fn field(&self, b: u32) -> &[f64] {
        &self.fields[self
            .targets
            .binary_search(&b)
            .expect("every target has a field")]
    }

    /// The distance from target `b` to vertex `v` (mesh units): within the radius of the
    /// Steiner graph its distance, held above the straight segment (an upper bound within a
    /// few per mille of the exact geodesic, where the heat method errs most: near its
    /// source); beyond it, the clamped heat field. Searched for the one vertex asked for
    /// (`SteinerGraph::distance_below`): a map's images lie within a few edges of their
    /// targets, so the search covers a small part of the disc that a field over every
    /// vertex would need, and the scores are the same.
    fn distance(&self, b: u32, v: u32) -> f64 {
        let far = self.field(b)[v as usize];
        let Some(g) = &self.steiner else {
            return far;
        };
        g.distance_below(b, v, self.radius)
            .map_or(far, |d| d.max(g.straight(b, v)))
    }

    /// Normalized error of each scored pair under `map` (`(n_verts,)`, −1 = undefined; ∞ for
    /// an unmapped source), in the order of the pairs.
    pub fn errors(&self, map: &[i32]) -> Vec<f64> {
        self.pairs
            .iter()
            .map(|&(a, b)| match map.get(a as usize).copied().unwrap_or(-1) {
                t if t < 0 => f64::INFINITY,
                t if t as usize >= self.n_verts => f64::INFINITY,
                t => self.distance(b, t as u32) / self.scale,
            })
            .collect()
    }

    /// Scores `map` (`(n_verts,)`, −1 = undefined).
    pub fn score(&self, map: &[i32]) -> Score {
        let mut errs = self.errors(map);
        let untorn: Vec<f64> = errs
            .iter()
            .zip(&self.torn)
            .filter(|(_, &t)| !t)
            .map(|(&e, _)| e)
            .collect();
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
            truth_torn: errs.len() - untorn.len(),
            mean_untorn: untorn.iter().sum::<f64>() / untorn.len().max(1) as f64,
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
                    .map(|&b| (b, self.distance(b, t as u32) / self.scale))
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
/// `[straight segment, edge path]` at every vertex, `along_edges` (`(n_verts,)`) being `b`'s
/// Dijkstra distances: the true geodesic lies in between.
fn bracket(mesh: &Mesh, b: u32, f: &mut [f64], along_edges: &[f64]) {
    let p = mesh.positions[b as usize];
    for ((d, q), &e) in f.iter_mut().zip(&mesh.positions).zip(along_edges) {
        *d = d.max(distance(p, *q)).min(e);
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
    use symflow_stages::geodesic::{dijkstra, EdgeGraph};
    use symflow_stages::shapes::{icosphere, square_patch};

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
            let along = dijkstra(&graph, &[b]);
            bracket(&mesh, b, &mut f, &along);
            let q = mesh.positions[b as usize];
            for (v, p) in mesh.positions.iter().enumerate() {
                let straight = distance(*p, q);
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

    /// The scorer's fields themselves lie in the bracket at every vertex, for every target,
    /// where the raw heat method's do not: the clamp is applied as the fields are made
    /// (`HeatGeodesics::distances_then`), not only by `bracket` when called.
    #[test]
    fn every_scorer_field_lies_between_the_straight_segment_and_the_edge_path() {
        let mesh = icosphere(3);
        let graph = EdgeGraph::new(&mesh);
        let heat = HeatGeodesics::new(&mesh, &HeatOptions::default(), Par::Seq).unwrap();
        let targets = [0u32, 17, 300, 511];
        let pairs: Vec<(u32, u32)> = targets.iter().map(|&b| (b, b)).collect();
        let opts = ScoreOptions {
            steiner_points: 0,
            ..ScoreOptions::default()
        };
        let scorer = Scorer::new(&mesh, &pairs, &[], &opts, Par::Seq).unwrap();
        let mut raw_outside = 0;
        for (&b, raw) in targets.iter().zip(heat.distances(&targets)) {
            let along = dijkstra(&graph, &[b]);
            let q = mesh.positions[b as usize];
            for (v, p) in mesh.positions.iter().enumerate() {
                let (lo, hi) = (distance(*p, q), along[v]);
                let f = scorer.field(b)[v];
                assert!(f >= lo - 1e-12 && f <= hi + 1e-12, "target {b}, vertex {v}");
                raw_outside += usize::from(raw[v] < lo - 1e-12 || raw[v] > hi + 1e-12);
            }
        }
        assert!(
            raw_outside > 0,
            "the raw fields were already bracketed: the test shows nothing"
        );
    }

    /// On a flat square the geodesic is the straight segment. A map shifting every vertex by
    /// two cells and one scores that shift exactly with the Steiner graph (0.4 % off at most per
    /// pair), and visibly off by the heat method alone: the test would fail without it.
    #[test]
    fn short_errors_on_a_flat_square_are_measured_near_exactly() {
        // 60 cells: the shift (2/60, 1/60) lies inside the default radius, 0.05 × √area.
        let n = 60u32;
        let mesh = square_patch(n);
        let id = |i: u32, j: u32| (j * (n + 1) + i) as i32;
        // (a, a): the identity's pairs; the map sends (i, j) to (i + 2, j + 1) where it can.
        let pairs: Vec<(u32, u32)> = (0..mesh.n_verts() as u32).map(|v| (v, v)).collect();
        let map: Vec<i32> = (0..mesh.n_verts() as u32)
            .map(|v| {
                let (i, j) = (v % (n + 1), v / (n + 1));
                if i + 2 <= n && j < n {
                    id(i + 2, j + 1)
                } else {
                    -1
                }
            })
            .collect();
        let truth = (5.0f64).sqrt() / f64::from(n);
        let worst = |opts: &ScoreOptions| {
            let scorer = Scorer::new(&mesh, &pairs, &[], opts, Par::Seq).unwrap();
            scorer
                .errors(&map)
                .iter()
                .filter(|e| e.is_finite())
                .map(|e| (e / truth - 1.0).abs())
                .fold(0.0, f64::max)
        };
        let near = worst(&ScoreOptions::default());
        let heat = worst(&ScoreOptions {
            steiner_points: 0,
            ..ScoreOptions::default()
        });
        eprintln!("worst relative error of a pair: {near:.4} Steiner, {heat:.4} heat");
        assert!(near < 0.004, "{near}");
        assert!(
            heat > 0.02,
            "the heat method alone was already exact: {heat}"
        );
    }

    /// A ground truth torn on an island (four sources sent across the square) costs a map
    /// that follows the continuous mirror there: the mean over all pairs counts the island,
    /// the mean without the torn pairs does not, and exactly the island's pairs are torn.
    #[test]
    fn pairs_torn_in_the_ground_truth_are_counted_and_left_out_of_the_second_mean() {
        let n = 40u32;
        let mesh = square_patch(n);
        let id = |i: u32, j: u32| j * (n + 1) + i;
        let island =
            |v: u32| (10..=11).contains(&(v % (n + 1))) && (20..=21).contains(&(v / (n + 1)));
        let mirror = |v: u32| id(n - v % (n + 1), v / (n + 1));
        let pairs: Vec<(u32, u32)> = (0..mesh.n_verts() as u32)
            .map(|v| {
                (
                    v,
                    if island(v) {
                        id(n - v % (n + 1), 0)
                    } else {
                        mirror(v)
                    },
                )
            })
            .collect();
        let map: Vec<i32> = (0..mesh.n_verts() as u32)
            .map(|v| mirror(v) as i32)
            .collect();
        let opts = ScoreOptions {
            max_pairs: pairs.len(),
            ..ScoreOptions::default()
        };
        let s = Scorer::new(&mesh, &pairs, &[], &opts, Par::Seq)
            .unwrap()
            .score(&map);
        assert_eq!(s.truth_torn, 4);
        assert!(s.mean_untorn < 1e-9, "{}", s.mean_untorn);
        assert!(s.mean > 4.0 * 0.4 / pairs.len() as f64, "{}", s.mean);
        let off = ScoreOptions {
            truth_tear: 0.0,
            ..opts
        };
        let s = Scorer::new(&mesh, &pairs, &[], &off, Par::Seq)
            .unwrap()
            .score(&map);
        assert_eq!((s.truth_torn, s.mean_untorn), (0, s.mean));
    }
}

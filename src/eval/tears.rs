//! Where the ground truth itself tears: a pair `(a, b)` whose target lies far from the targets
//! of the pairs around it.
//!
//! A symmetry is continuous, so the ground truth's targets of the sources near `a` lie near
//! `b`. Dense ground truth made by carrying a reference mirror onto a remeshed pose (TOSCA 5k,
//! Ren et al. 2018) can break that where two parts of the pose nearly touch: on victoria1, 33
//! of the 5,000 pairs send a patch of the hip to the other side of a gap the hand leaves, about
//! 1 √area away along the surface from where the pairs around them go. A continuous map cannot
//! follow such pairs, and each one then counts as an error near 1, more than a hundred pairs of
//! a good map. The check depends on the ground truth alone, never on the map scored, so every
//! symmetry of a mesh is measured against the same pairs.

use rayon::prelude::*;
use symflow_stages::geodesic::SteinerGraph;

/// A pair is judged only when at least this many other pairs have their source within the
/// radius: a median of fewer says little (landmark sets of 10–36 points never qualify, the
/// dense sets of 900–5,000 do).
pub const MIN_NEIGHBOURS: usize = 3;

/// Flags the pairs torn in the ground truth, in the order of `pairs`.
///
/// Pair `k = (a, b)` is torn when at least [`MIN_NEIGHBOURS`] other pairs have their source
/// within `radius` of `a` (on `graph`, mesh units) and the median distance from `b` to their
/// targets, `target_distance(b, b′)` (mesh units), is above `tear` (mesh units).
pub fn torn_pairs(
    graph: &SteinerGraph,
    pairs: &[(u32, u32)],
    radius: f64,
    tear: f64,
    target_distance: impl Fn(u32, u32) -> f64 + Sync,
) -> Vec<bool> {
    pairs
        .par_iter()
        .enumerate()
        .map(|(k, &(a, b))| {
            // The disc around the source, then the other pairs whose source lies in it.
            let near = graph.distances_within(a, radius);
            let mut spread: Vec<f64> = pairs
                .iter()
                .enumerate()
                .filter(|&(j, p)| j != k && near[p.0 as usize].is_finite())
                .map(|(_, p)| target_distance(b, p.1))
                .collect();
            if spread.len() < MIN_NEIGHBOURS {
                return false;
            }
            spread.sort_by(f64::total_cmp);
            spread[spread.len() / 2] > tear
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use symflow_stages::shapes::square_patch;

    /// On a flat square (geodesic = straight segment) with the mirror `x ↦ 1 − x` as ground
    /// truth, an island of sources whose targets were moved far away is flagged, and nothing
    /// else: not the pairs around the island, not the pairs on the mirror line.
    #[test]
    fn an_island_sent_across_the_shape_is_flagged_and_nothing_else() {
        let n = 40u32;
        let mesh = square_patch(n);
        let id = |i: u32, j: u32| j * (n + 1) + i;
        let graph = SteinerGraph::new(&mesh, 2);
        let island = |i: u32, j: u32| (10..=11).contains(&i) && (20..=21).contains(&j);
        let pairs: Vec<(u32, u32)> = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| (i, j)))
            .map(|(i, j)| {
                let target = if island(i, j) {
                    id(n - i, 0)
                } else {
                    id(n - i, j)
                };
                (id(i, j), target)
            })
            .collect();
        let p = &mesh.positions;
        let dist = |x: u32, y: u32| {
            let (a, b) = (p[x as usize], p[y as usize]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
        };
        let torn = torn_pairs(&graph, &pairs, 0.05, 0.25, dist);
        let flagged: Vec<u32> = pairs
            .iter()
            .zip(&torn)
            .filter(|(_, &t)| t)
            .map(|(p, _)| p.0)
            .collect();
        let expected: Vec<u32> = pairs
            .iter()
            .map(|p| p.0)
            .filter(|&v| island(v % (n + 1), v / (n + 1)))
            .collect();
        assert_eq!(flagged, expected);
        // The untouched mirror tears nowhere.
        let mirror: Vec<(u32, u32)> = pairs
            .iter()
            .map(|&(a, _)| (a, id(n - a % (n + 1), a / (n + 1))))
            .collect();
        let torn = torn_pairs(&graph, &mirror, 0.05, 0.25, dist);
        assert!(torn.iter().all(|t| !t));
    }
}

//! Tears of a dense self-map: a map of a surface onto itself that is continuous sends the two
//! ends of every mesh edge to nearby vertices. Where a part is mapped by two different
//! branches (the thin leg of a SHREC'07 ant whose upper half goes to the mirror leg and whose
//! tip stays on itself), some edges' images lie far apart: the map *tears* there. Neither the
//! distortion on a few hundred probes nor the closure `T∘T` sees such a map, since each branch
//! is itself a near-isometry of its part.
//!
//! The measure is Euclidean: an edge is torn when its two images are farther apart in space
//! than [`TEAR_LENGTH`] of the mesh's bounding-box diagonal. A Euclidean distance is never more
//! than the geodesic one, so an edge torn by this measure is torn on the surface too.

use crate::mesh::Mesh;

/// Image distance, over the bounding-box diagonal, above which an edge is torn. A mesh edge
/// of the 5k-vertex benchmark shapes is about 0.01 of the diagonal, so a torn edge's images
/// are some five edges apart or more. At 0.025 and 0.1 (×0.5, ×2) the tear check
/// (`ZoomOutOptions::tear`) still mends the same SHREC'07 ant and moves no other dataset
/// (`docs/sensitivity.md` § Tears).
pub const TEAR_LENGTH: f64 = 0.05;

/// Fraction of the mesh's edges (each counted once) whose images under `map` (`(n_verts,)`,
/// vertex indices) are farther apart than `length` × the bounding-box diagonal; 0 for a mesh
/// without edges.
pub fn torn_fraction(mesh: &Mesh, map: &[u32], length: f64) -> f64 {
    let p = &mesh.positions;
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for x in p {
        for d in 0..3 {
            lo[d] = lo[d].min(x[d]);
            hi[d] = hi[d].max(x[d]);
        }
    }
    let diag2: f64 = (0..3).map(|d| (hi[d] - lo[d]).powi(2)).sum();
    let limit2 = length * length * diag2;
    let (mut torn, mut edges) = (0usize, 0usize);
    for f in &mesh.faces {
        for e in 0..3 {
            let (a, b) = (f[e], f[(e + 1) % 3]);
            // An interior edge of a consistently oriented mesh is in two faces, once each
            // way: counted from its lower end only (an open boundary's edges then count half).
            if a > b {
                continue;
            }
            edges += 1;
            let (x, y) = (p[map[a as usize] as usize], p[map[b as usize] as usize]);
            let d2: f64 = (0..3).map(|d| (x[d] - y[d]).powi(2)).sum();
            if d2 > limit2 {
                torn += 1;
            }
        }
    }
    if edges == 0 {
        0.0
    } else {
        torn as f64 / edges as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::creature;

    #[test]
    fn a_continuous_mirror_does_not_tear_and_a_half_mirrored_map_does() {
        let c = creature(0.05);
        let n = c.mesh.n_verts();
        let id: Vec<u32> = (0..n as u32).collect();
        assert_eq!(torn_fraction(&c.mesh, &id, TEAR_LENGTH), 0.0);
        let mirror = torn_fraction(&c.mesh, &c.mirror, TEAR_LENGTH);
        assert!(mirror < 1e-3, "the known mirror tears {mirror}");
        // The mirror on the back (z < 0), the identity on the front: the seam between the
        // two branches tears, wherever the creature is wide enough for the two images of a
        // seam edge to lie apart.
        let half = c.half_mirror();
        let torn = torn_fraction(&c.mesh, &half, TEAR_LENGTH);
        assert!(
            torn > 10.0 * mirror.max(1e-4),
            "the half-mirrored map tears {torn}"
        );
        // A shorter length counts more edges torn, a longer one fewer.
        assert!(torn_fraction(&c.mesh, &half, 0.5 * TEAR_LENGTH) >= torn);
        assert!(torn_fraction(&c.mesh, &half, 2.0 * TEAR_LENGTH) <= torn);
    }
}

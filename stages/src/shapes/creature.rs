//! A symmetric four-legged creature (body, four legs, head, tail: blended primitives) whose
//! left–right mirror map is known vertex-exactly by construction, and whose legs are partial
//! symmetries of each other with known maps.
//!
//! Axes: x left–right (the mirror is x ↦ −x), y up, z back → front (head at +z).
//! The signed distance function is built so that `f(−x, y, z) == f(x, y, z)` bit for bit, and
//! below the body (`y < LEG_REGION_Y`) also `f(x, y, −z) == f(x, y, z)`; the grid is symmetric
//! in the same way, so the cell of a vertex maps to the cell of its image.

use super::surface_nets::{surface_nets, Grid};
use crate::mesh::Mesh;

/// Vertices with `y` below this lie on a leg, away from where legs blend into the body, head
/// or tail.
pub const LEG_REGION_Y: f64 = -0.45;

/// The four legs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Leg {
    /// x < 0, z > 0.
    FrontLeft,
    /// x > 0, z > 0.
    FrontRight,
    /// x < 0, z < 0.
    BackLeft,
    /// x > 0, z < 0.
    BackRight,
}

/// A partial symmetry with its known map.
#[derive(Clone, Debug)]
pub struct PartialMap {
    /// e.g. `front_left<->back_left`.
    pub name: String,
    /// `map[v]`: the image of vertex `v`, or −1 outside the region.
    pub map: Vec<i64>,
}

/// The creature mesh and its ground truth.
#[derive(Clone, Debug)]
pub struct Creature {
    /// The mesh.
    pub mesh: Mesh,
    /// `mirror[v]`: the image of `v` under x ↦ −x; an involution, exact in positions.
    pub mirror: Vec<u32>,
    /// `leg[v]`: the leg `v` lies on, for vertices below [`LEG_REGION_Y`].
    pub leg: Vec<Option<Leg>>,
    /// The six leg-to-leg partial symmetries (each swaps two legs, −1 elsewhere).
    pub partial: Vec<PartialMap>,
}

impl Creature {
    /// A known *wrong* self-map, for tests of what judges a map: the mirror on the back half
    /// (z ≤ 0), the identity on the front (z > 0). It reverses the orientation on the back
    /// only and tears along the seam between the halves.
    pub fn half_mirror(&self) -> Vec<u32> {
        (0..self.mesh.n_verts())
            .map(|v| {
                if self.mesh.positions[v][2] > 0.0 {
                    v as u32
                } else {
                    self.mirror[v]
                }
            })
            .collect()
    }
}

fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

fn capsule(p: [f64; 3], a: [f64; 3], b: [f64; 3], r: f64) -> f64 {
    let pa = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let ba = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let t = ((pa[0] * ba[0] + pa[1] * ba[1] + pa[2] * ba[2])
        / (ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2]))
        .clamp(0.0, 1.0);
    let d = [pa[0] - t * ba[0], pa[1] - t * ba[1], pa[2] - t * ba[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - r
}

/// The creature's signed distance (approximate away from the surface, exact in sign).
pub fn creature_sdf(p: [f64; 3]) -> f64 {
    // Constants are kept off the grid lines of usual spacings, so no grid point lies exactly on
    // the surface (which would make surface nets produce coincident vertices).
    let [x, y, z] = p;
    let (ax, ay, az) = (0.3217, 0.2613, 0.7031);
    let q = ((x / ax).powi(2) + (y / ay).powi(2) + (z / az).powi(2)).sqrt();
    let body = (q - 1.0) * ay;
    let mut legs = f64::INFINITY;
    for (sx, sz) in [(-1.0, 1.0), (1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        let (lx, lz) = (sx * 0.2037, sz * 0.4519);
        legs = legs.min(capsule(p, [lx, -0.0513, lz], [lx, -0.9041, lz], 0.0913));
    }
    let head = ((x * x) + (y - 0.3017).powi(2) + (z - 0.8523).powi(2)).sqrt() - 0.2211;
    let tail = capsule(p, [0.0, 0.0507, -0.6013], [0.0, 0.4019, -1.0307], 0.0617);
    smin(smin(smin(body, legs, 0.15), head, 0.15), tail, 0.1)
}

/// Builds the creature with grid spacing `h` (0.03 gives about 7 000 vertices; spacings above
/// 0.04 are too coarse for the tail).
///
/// # Panics
/// If the construction's symmetry invariants fail (a bug, not an input problem).
pub fn creature(h: f64) -> Creature {
    let n_for = |half: f64| {
        let n = (2.0 * half / h).ceil() as usize + 3;
        n + (n % 2) // even: the mid-plane passes through cell centres
    };
    let grid = Grid {
        n: [n_for(0.45), n_for(0.95), n_for(1.25)],
        h,
        y_offset: -0.2,
    };
    let net = surface_nets(&grid, &creature_sdf);
    let m = grid.cells();
    let mut mesh = net.mesh;
    let nv = mesh.n_verts();
    let image = |v: usize, flip_x: bool, flip_z: bool| -> u32 {
        let mut c = net.cell_of_vertex[v];
        if flip_x {
            c[0] = m[0] - 1 - c[0];
        }
        if flip_z {
            c[2] = m[2] - 1 - c[2];
        }
        let w = net.vertex_of_cell[grid.cell_id(c)];
        assert!(
            w != u32::MAX,
            "creature: mirrored cell has no vertex (symmetry broken)"
        );
        w
    };
    let cell_center_y = |v: usize| grid.coord(1, net.cell_of_vertex[v][1]) + 0.5 * h;
    let in_legs: Vec<bool> = (0..nv).map(|v| cell_center_y(v) < LEG_REGION_Y).collect();
    // Make positions exactly symmetric: the image of the lower-index cell is written from it.
    for (v, _) in in_legs.iter().enumerate().filter(|&(_, &leg)| leg) {
        let c = net.cell_of_vertex[v];
        if c[2] > m[2] - 1 - c[2] {
            let w = image(v, false, true) as usize;
            let p = mesh.positions[w];
            mesh.positions[v] = [p[0], p[1], -p[2]];
        }
    }
    for v in 0..nv {
        let c = net.cell_of_vertex[v];
        if c[0] > m[0] - 1 - c[0] {
            let w = image(v, true, false) as usize;
            let p = mesh.positions[w];
            mesh.positions[v] = [-p[0], p[1], p[2]];
        } else if c[0] == m[0] - 1 - c[0] {
            mesh.positions[v][0] = 0.0;
        }
    }
    let mirror: Vec<u32> = (0..nv).map(|v| image(v, true, false)).collect();
    let leg: Vec<Option<Leg>> = (0..nv)
        .map(|v| {
            in_legs[v].then(|| {
                let p = mesh.positions[v];
                match (p[0] < 0.0, p[2] > 0.0) {
                    (true, true) => Leg::FrontLeft,
                    (false, true) => Leg::FrontRight,
                    (true, false) => Leg::BackLeft,
                    (false, false) => Leg::BackRight,
                }
            })
        })
        .collect();
    use Leg::*;
    let pairs = [
        (
            "front_left<->front_right",
            FrontLeft,
            FrontRight,
            true,
            false,
        ),
        ("back_left<->back_right", BackLeft, BackRight, true, false),
        ("front_left<->back_left", FrontLeft, BackLeft, false, true),
        (
            "front_right<->back_right",
            FrontRight,
            BackRight,
            false,
            true,
        ),
        ("front_left<->back_right", FrontLeft, BackRight, true, true),
        ("front_right<->back_left", FrontRight, BackLeft, true, true),
    ];
    let partial = pairs
        .iter()
        .map(|&(name, a, b, fx, fz)| PartialMap {
            name: name.to_string(),
            map: (0..nv)
                .map(|v| match leg[v] {
                    Some(l) if l == a || l == b => image(v, fx, fz) as i64,
                    _ => -1,
                })
                .collect(),
        })
        .collect();
    Creature {
        mesh,
        mirror,
        leg,
        partial,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_is_an_exact_involution_and_legs_map_exactly() {
        let c = creature(0.035);
        let nv = c.mesh.n_verts();
        assert!(nv > 1500, "{nv}");
        for v in 0..nv {
            let w = c.mirror[v] as usize;
            assert_eq!(c.mirror[w] as usize, v);
            let (p, q) = (c.mesh.positions[v], c.mesh.positions[w]);
            assert_eq!([p[0], p[1], p[2]], [-q[0], q[1], q[2]]);
        }
        for pm in &c.partial {
            let mut count = 0;
            for (v, &w) in pm.map.iter().enumerate() {
                if w >= 0 {
                    count += 1;
                    assert_eq!(pm.map[w as usize], v as i64, "{}", pm.name);
                    let (p, q) = (c.mesh.positions[v], c.mesh.positions[w as usize]);
                    assert_eq!(p[1], q[1]);
                    assert_eq!((p[0].abs(), p[2].abs()), (q[0].abs(), q[2].abs()));
                }
            }
            assert!(count > 50, "{}: {count}", pm.name);
        }
    }
}

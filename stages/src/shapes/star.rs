//! A flat star of `n` alike arms about a round body: an `n`-fold rotation symmetry (and `n`
//! mirrors) in space and so in its intrinsic metric, for the tests of rotation seeds
//! (`fmap/arms.rs`). The grid of the mesh is not `n`-fold symmetric, so the symmetry holds
//! up to the grid spacing: the known turn is the nearest vertex of each rotated vertex.
//!
//! Axes: the arms lie in the plane y = 0; arm `j` points along angle `2πj/n + ARM_PHASE`
//! from +x towards +z.

use super::surface_nets::{surface_nets, Grid};
use crate::mesh::Mesh;

/// Radius of the body, the arms' length from the centre and their radius.
const BODY: f64 = 0.3;
const ARM_LENGTH: f64 = 1.0;
const ARM_RADIUS: f64 = 0.1;
/// The grid spacing of `builtin:star` (an 8-armed star has about 9 000 vertices).
pub const STAR_SPACING: f64 = 0.03;
/// Angle of arm 0 off the +x axis: no arm along a grid axis.
pub const ARM_PHASE: f64 = 0.3;

fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// The star's signed distance (approximate away from the surface, exact in sign).
fn star_sdf(p: [f64; 3], arms: u32) -> f64 {
    // The body flattened to 0.6 of its radius in y.
    let body = (p[0] * p[0] + (p[1] / 0.6).powi(2) + p[2] * p[2]).sqrt() - BODY;
    (0..arms).fold(body, |d, j| {
        let a = ARM_PHASE + std::f64::consts::TAU * j as f64 / arms as f64;
        let (s, c) = a.sin_cos();
        // Distance to the segment from the centre to the arm's end.
        let t = ((p[0] * c + p[2] * s) / ARM_LENGTH).clamp(0.0, 1.0) * ARM_LENGTH;
        let q = [p[0] - t * c, p[1], p[2] - t * s];
        let arm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt() - ARM_RADIUS;
        smin(d, arm, 0.1)
    })
}

/// The star of `arms` arms on a grid of spacing `h`, and its turn by one arm.
#[derive(Clone, Debug)]
pub struct Star {
    /// The mesh.
    pub mesh: Mesh,
    /// `turn[v]`: the vertex nearest `v` turned by `2π/arms` (from +x towards +z).
    pub turn: Vec<u32>,
    /// The arms' number.
    pub arms: u32,
}

/// A star of `arms` (≥ 2) arms, grid spacing `h`.
pub fn star(arms: u32, h: f64) -> Star {
    let half = ARM_LENGTH + ARM_RADIUS + 2.0 * h;
    let n_for = |half: f64| {
        let n = (2.0 * half / h).ceil() as usize + 3;
        n + (n % 2)
    };
    let grid = Grid {
        n: [n_for(half), n_for(BODY), n_for(half)],
        h,
        y_offset: 0.0,
    };
    let net = surface_nets(&grid, &|p| star_sdf(p, arms));
    let mesh = net.mesh;
    let a = std::f64::consts::TAU / arms as f64;
    let (s, c) = a.sin_cos();
    let turn = mesh
        .positions
        .iter()
        .map(|p| {
            let r = [c * p[0] - s * p[2], p[1], s * p[0] + c * p[2]];
            let (mut best, mut bd) = (0u32, f64::INFINITY);
            for (w, q) in mesh.positions.iter().enumerate() {
                let d = (q[0] - r[0]).powi(2) + (q[1] - r[1]).powi(2) + (q[2] - r[2]).powi(2);
                if d < bd {
                    (best, bd) = (w as u32, d);
                }
            }
            best
        })
        .collect();
    Star { mesh, turn, arms }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_star_is_one_closed_surface_whose_turn_moves_vertices_by_little() {
        let st = star(5, 0.04);
        let m = &st.mesh;
        assert!(m.n_verts() > 1000, "{} vertices", m.n_verts());
        // Closed: Euler characteristic 2 (a sphere: body and arms in one piece).
        let mut edges = std::collections::HashSet::new();
        for f in &m.faces {
            for i in 0..3 {
                let (a, b) = (f[i], f[(i + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        let chi = m.n_verts() as i64 - edges.len() as i64 + m.n_faces() as i64;
        assert_eq!(chi, 2);
        // The turn sends each vertex near where the rotation puts it (within a grid step),
        // and five turns come back near the start.
        let mut v = 17usize;
        for _ in 0..5 {
            v = st.turn[v] as usize;
        }
        let (p, q) = (m.positions[17], m.positions[v]);
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        assert!(d < 0.2, "five turns moved vertex 17 by {d}");
    }
}

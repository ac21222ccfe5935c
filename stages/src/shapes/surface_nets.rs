//! Surface nets: a triangle mesh of the zero level set of a signed distance function on a
//! regular grid (one vertex per cell crossed by the surface, one quad per crossed grid edge;
//! Gibson 1998), with vertices projected onto the level set by Newton steps.

use crate::mesh::Mesh;

/// A regular grid whose coordinates are symmetric about 0 along x and z:
/// `x_i = (2i − (nx − 1))·h/2`, exact negatives of each other in floating point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Grid {
    pub(crate) n: [usize; 3],
    pub(crate) h: f64,
    pub(crate) y_offset: f64,
}

impl Grid {
    pub(crate) fn coord(&self, axis: usize, i: usize) -> f64 {
        let c = (2.0 * i as f64 - (self.n[axis] - 1) as f64) * (self.h / 2.0);
        if axis == 1 {
            c + self.y_offset
        } else {
            c
        }
    }
    pub(crate) fn point(&self, i: [usize; 3]) -> [f64; 3] {
        [
            self.coord(0, i[0]),
            self.coord(1, i[1]),
            self.coord(2, i[2]),
        ]
    }
    pub(crate) fn cells(&self) -> [usize; 3] {
        [self.n[0] - 1, self.n[1] - 1, self.n[2] - 1]
    }
    pub(crate) fn cell_id(&self, c: [usize; 3]) -> usize {
        let m = self.cells();
        (c[2] * m[1] + c[1]) * m[0] + c[0]
    }
}

/// Output of [`surface_nets`]: the mesh and, per vertex, the grid cell that made it.
pub(crate) struct Net {
    pub(crate) mesh: Mesh,
    pub(crate) cell_of_vertex: Vec<[usize; 3]>,
    /// `vertex_of_cell[cell_id]`, or `u32::MAX`.
    pub(crate) vertex_of_cell: Vec<u32>,
}

/// Meshes `{p : f(p) = 0}` (`f < 0` inside). `f` must be positive on the grid's outer layer.
pub(crate) fn surface_nets(grid: &Grid, f: &(dyn Fn([f64; 3]) -> f64 + Sync)) -> Net {
    use rayon::prelude::*;
    let [nx, ny, nz] = grid.n;
    let values: Vec<f64> = (0..nx * ny * nz)
        .into_par_iter()
        .map(|id| f(grid.point([id % nx, (id / nx) % ny, id / (nx * ny)])))
        .collect();
    let val = |i: [usize; 3]| values[(i[2] * ny + i[1]) * nx + i[0]];
    let m = grid.cells();
    let mut vertex_of_cell = vec![u32::MAX; m[0] * m[1] * m[2]];
    let mut positions = Vec::new();
    let mut cell_of_vertex = Vec::new();
    const EDGES: [([usize; 3], [usize; 3]); 12] = [
        ([0, 0, 0], [1, 0, 0]),
        ([0, 1, 0], [1, 1, 0]),
        ([0, 0, 1], [1, 0, 1]),
        ([0, 1, 1], [1, 1, 1]),
        ([0, 0, 0], [0, 1, 0]),
        ([1, 0, 0], [1, 1, 0]),
        ([0, 0, 1], [0, 1, 1]),
        ([1, 0, 1], [1, 1, 1]),
        ([0, 0, 0], [0, 0, 1]),
        ([1, 0, 0], [1, 0, 1]),
        ([0, 1, 0], [0, 1, 1]),
        ([1, 1, 0], [1, 1, 1]),
    ];
    for k in 0..m[2] {
        for j in 0..m[1] {
            for i in 0..m[0] {
                let base = [i, j, k];
                let at = |o: [usize; 3]| [base[0] + o[0], base[1] + o[1], base[2] + o[2]];
                let mut sum = [0.0; 3];
                let mut count = 0.0;
                for (a, b) in EDGES {
                    let (fa, fb) = (val(at(a)), val(at(b)));
                    if (fa < 0.0) != (fb < 0.0) {
                        let t = fa / (fa - fb);
                        let (pa, pb) = (grid.point(at(a)), grid.point(at(b)));
                        for d in 0..3 {
                            sum[d] += pa[d] + t * (pb[d] - pa[d]);
                        }
                        count += 1.0;
                    }
                }
                if count > 0.0 {
                    vertex_of_cell[grid.cell_id(base)] = positions.len() as u32;
                    positions.push(sum.map(|s| s / count));
                    cell_of_vertex.push(base);
                }
            }
        }
    }
    // Newton projection onto the level set, step clamped to half a cell.
    let h = grid.h;
    positions.par_iter_mut().for_each(|p| {
        for _ in 0..4 {
            let fp = f(*p);
            let e = 1e-3 * h;
            let g: [f64; 3] = std::array::from_fn(|d| {
                let (mut a, mut b) = (*p, *p);
                a[d] += e;
                b[d] -= e;
                (f(a) - f(b)) / (2.0 * e)
            });
            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if g2 < 1e-20 {
                break;
            }
            let s = fp / g2;
            let step = [s * g[0], s * g[1], s * g[2]];
            let len = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
            let scale = if len > 0.5 * h { 0.5 * h / len } else { 1.0 };
            for d in 0..3 {
                p[d] -= scale * step[d];
            }
        }
    });
    // One quad per grid edge with a sign change, around the edge, oriented outwards.
    let mut faces = Vec::new();
    for axis in 0..3 {
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        for k in 1..nz - 1 {
            for j in 1..ny - 1 {
                for i in 1..nx - 1 {
                    let p0 = [i, j, k];
                    if p0[axis] + 1 >= grid.n[axis] {
                        continue;
                    }
                    let mut p1 = p0;
                    p1[axis] += 1;
                    let (f0, f1) = (val(p0), val(p1));
                    if (f0 < 0.0) == (f1 < 0.0) {
                        continue;
                    }
                    let cell = |db: usize, dc: usize| {
                        let mut q = p0;
                        q[b] = q[b] + db - 1;
                        q[c] = q[c] + dc - 1;
                        vertex_of_cell[grid.cell_id(q)]
                    };
                    let mut quad = [cell(0, 0), cell(1, 0), cell(1, 1), cell(0, 1)];
                    if !(f0 < 0.0) {
                        quad.reverse();
                    }
                    let d = |u: u32, v: u32| {
                        let (p, q) = (positions[u as usize], positions[v as usize]);
                        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
                    };
                    let [q0, q1, q2, q3] = quad;
                    if d(q0, q2) <= d(q1, q3) {
                        faces.extend([[q0, q1, q2], [q0, q2, q3]]);
                    } else {
                        faces.extend([[q0, q1, q3], [q1, q2, q3]]);
                    }
                }
            }
        }
    }
    Net {
        mesh: Mesh::new(positions, faces),
        cell_of_vertex,
        vertex_of_cell,
    }
}

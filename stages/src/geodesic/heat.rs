//! The heat method for geodesic distance (Crane, Weischedel & Wardetzky 2013, Algorithm 1):
//! 1. integrate heat `(M + tL) u = δ_s` for a short time `t = h²` (h: mean edge length);
//! 2. normalize its gradient per face, `X = −∇u / |∇u|`;
//! 3. solve the Poisson problem `L φ = −∇·X` (our `L` is positive semidefinite, so the sign
//!    is the paper's `Δφ = ∇·X` with `Δ = −L`), and shift so `φ(s) = 0`.
//!
//! Both factorizations are computed once and serve any number of sources, 8 per block solve.
//! Distances are in the mesh's own units. Neumann boundary conditions (the paper's `u_N`).
//!
//! Far field. `u` decays by about `e` per edge length, and where the cotangent weights are
//! not all positive (obtuse triangles) the solve leaves noise of ~1e-16 · max u, so far from
//! the source `∇u` has a meaningless direction (seen: distance 0 between the tips of a
//! star's arms). On faces where `u < far_field · max u` at all three corners, `X` is taken
//! instead from the gradient of the Dijkstra edge distance, a consistent outward direction;
//! the Poisson step then integrates one field everywhere. Near the source (where `u` is
//! reliable) the method is the paper's.

use faer::{Mat, Par};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::dijkstra::{dijkstra, EdgeGraph};
use crate::eigs::{EigsError, ShiftInvert};
use crate::laplacian::{cotan_laplacian, LaplacianError, LaplacianOptions, MassKind};
use crate::mesh::{cross, dot, norm, sub, Mesh};

/// Parameters of the heat method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HeatOptions {
    /// `t = t_factor · h²` (the paper recommends 1).
    pub t_factor: f64,
    /// Faces whose heat is below `far_field · max u` at every corner take their direction
    /// from the Dijkstra distance (see the module doc); 0 turns this off.
    pub far_field: f64,
}

impl Default for HeatOptions {
    fn default() -> Self {
        Self {
            t_factor: 1.0,
            far_field: 1e-13,
        }
    }
}

/// Why the heat method could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum HeatError {
    /// Building `L` failed.
    #[error(transparent)]
    Laplacian(#[from] LaplacianError),
    /// A factorization failed.
    #[error(transparent)]
    Factor(#[from] EigsError),
}

struct FaceGeom {
    verts: [u32; 3],
    /// Edge opposite corner i, counter-clockwise (`p[i+2] − p[i+1]`), rotated: `N × e_i / 2A`.
    grad_basis: [[f64; 3]; 3],
    /// Cotangent at each corner.
    cot: [f64; 3],
    /// Edge vectors `p[(i+1)] − p[i]`, `p[(i+2)] − p[i]` for each corner.
    edges: [[[f64; 3]; 2]; 3],
}

/// A mesh prepared for heat-method distance queries.
pub struct HeatGeodesics {
    n: usize,
    faces: Vec<FaceGeom>,
    mass: Vec<f64>,
    heat: ShiftInvert,
    graph: EdgeGraph,
    far_field: f64,
    poisson: ShiftInvert,
    t: f64,
}

const BLOCK: usize = 8;

/// What [`HeatGeodesics::distances_then`] does with each field: `(source, field,
/// edge_paths)`, both `(n_verts,)` in mesh units.
pub type Finish<'a> = dyn Fn(u32, &mut [f64], &[f64]) + Sync + 'a;

impl HeatGeodesics {
    /// Factorizes `M + tL` and `L + εM` for `mesh` (ε = 1e-10 · tr L / tr M; the Poisson
    /// right-hand side is projected onto the range of `L`, so ε only fixes the constant).
    ///
    /// # Errors
    /// A bad mesh or a failed factorization.
    pub fn new(mesh: &Mesh, opts: &HeatOptions, par: Par) -> Result<Self, HeatError> {
        let ops = cotan_laplacian(
            mesh,
            &LaplacianOptions {
                mass: MassKind::Lumped,
                normalize_area: false,
            },
        )?;
        let mut h = 0.0;
        let mut count = 0usize;
        let faces: Vec<FaceGeom> = mesh
            .faces
            .iter()
            .map(|&f| {
                let p = f.map(|v| mesh.positions[v as usize]);
                let nrm = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                let twice_area = norm(nrm);
                let mut grad_basis = [[0.0; 3]; 3];
                let mut cot = [0.0; 3];
                let mut edges = [[[0.0; 3]; 2]; 3];
                for i in 0..3 {
                    let e = sub(p[(i + 2) % 3], p[(i + 1) % 3]);
                    h += norm(e);
                    count += 1;
                    edges[i] = [sub(p[(i + 1) % 3], p[i]), sub(p[(i + 2) % 3], p[i])];
                    if twice_area > 0.0 {
                        let unit_n = nrm.map(|x| x / twice_area);
                        grad_basis[i] = cross(unit_n, e).map(|x| x / twice_area);
                        cot[i] = dot(edges[i][0], edges[i][1]) / twice_area;
                    }
                }
                FaceGeom {
                    verts: f,
                    grad_basis,
                    cot,
                    edges,
                }
            })
            .collect();
        let h = h / count.max(1) as f64;
        let t = opts.t_factor * h * h;
        let trace_l: f64 = ops.stiffness.diag().data().iter().sum::<f64>();
        let trace_m: f64 = ops.mass.iter().sum();
        let eps = 1e-10 * trace_l / trace_m;
        // (M + tL) = t (L − σM) with σ = −1/t.
        let heat = ShiftInvert::new(&ops, -1.0 / t, BLOCK, par)?;
        let poisson = ShiftInvert::new(&ops, -eps, BLOCK, par)?;
        Ok(Self {
            n: mesh.n_verts(),
            faces,
            mass: ops.mass,
            heat,
            poisson,
            t,
            graph: EdgeGraph::new(mesh),
            far_field: opts.far_field,
        })
    }

    /// The diffusion time used.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Geodesic distance from each of `sources` to every vertex: `sources.len()` fields of
    /// `(n_verts,)`, in mesh units.
    pub fn distances(&self, sources: &[u32]) -> Vec<Vec<f64>> {
        self.distances_then(sources, None)
    }

    /// [`distances`](Self::distances), each field then passed to `finish(source, field,
    /// edge_paths)` with the source's distances along the edges (`dijkstra`, `(n_verts,)`),
    /// which the far field computes anyway: a caller that needs both pays for one Dijkstra
    /// per source, not two. `finish` may change the field; what it leaves is returned.
    pub fn distances_then(&self, sources: &[u32], finish: Option<&Finish<'_>>) -> Vec<Vec<f64>> {
        let mut out = Vec::with_capacity(sources.len());
        for chunk in sources.chunks(BLOCK) {
            out.extend(self.block(chunk, finish));
        }
        out
    }

    fn block(&self, sources: &[u32], finish: Option<&Finish<'_>>) -> Vec<Vec<f64>> {
        let (n, c) = (self.n, sources.len());
        let mut u = Mat::<f64>::zeros(n, c);
        for (j, &s) in sources.iter().enumerate() {
            u[(s as usize, j)] = 1.0;
        }
        self.heat.solve_in_place(u.as_mut());
        let edge_paths = |j: usize| dijkstra(&self.graph, &[sources[j]]);
        let (cols, mut edges): (Vec<Vec<f64>>, Vec<Option<Vec<f64>>>) = (0..c)
            .into_par_iter()
            .map(|j| {
                let uj: Vec<f64> = (0..n).map(|i| u[(i, j)]).collect();
                let tau = self.far_field * uj.iter().fold(0.0_f64, |a, &b| a.max(b));
                // The edge distances, when the far field or `finish` needs them.
                let mut edge: Option<Vec<f64>> = finish.is_some().then(|| edge_paths(j));
                // −(Dijkstra distance): its gradient points to the source, like ∇u.
                let mut far: Option<Vec<f64>> = None;
                let mut div = vec![0.0; n];
                for f in &self.faces {
                    let vals = if f.verts.iter().all(|&v| uj[v as usize] < tau) {
                        far.get_or_insert_with(|| {
                            edge.get_or_insert_with(|| edge_paths(j))
                                .iter()
                                .map(|d| -d)
                                .collect()
                        })
                    } else {
                        &uj
                    };
                    let mut g = [0.0; 3];
                    for i in 0..3 {
                        let ui = vals[f.verts[i] as usize];
                        for (gd, bd) in g.iter_mut().zip(&f.grad_basis[i]) {
                            *gd += ui * bd;
                        }
                    }
                    let gn = norm(g);
                    if !(gn > 0.0) {
                        continue;
                    }
                    let x = g.map(|v| -v / gn);
                    for i in 0..3 {
                        // Corner i: edge to i+1 is opposite corner i+2, edge to i+2 opposite i+1.
                        let val = f.cot[(i + 2) % 3] * dot(f.edges[i][0], x)
                            + f.cot[(i + 1) % 3] * dot(f.edges[i][1], x);
                        div[f.verts[i] as usize] += 0.5 * val;
                    }
                }
                // L φ = −div, projected onto the range of L (Σ = 0).
                let total: f64 = div.iter().sum();
                let area: f64 = self.mass.iter().sum();
                div.iter_mut()
                    .zip(&self.mass)
                    .for_each(|(d, m)| *d = -*d + total * m / area);
                (div, edge)
            })
            .unzip();
        let mut phi = Mat::<f64>::zeros(n, c);
        for (j, col) in cols.iter().enumerate() {
            for i in 0..n {
                phi[(i, j)] = col[i];
            }
        }
        self.poisson.solve_in_place(phi.as_mut());
        edges
            .par_iter_mut()
            .enumerate()
            .map(|(j, edge)| {
                let s = sources[j] as usize;
                let base = phi[(s, j)];
                let mut d: Vec<f64> = (0..n).map(|i| (phi[(i, j)] - base).max(0.0)).collect();
                if let Some(finish) = finish {
                    let e = edge.take().expect("computed for finish");
                    finish(sources[j], &mut d, &e);
                }
                d
            })
            .collect()
    }
}

//! Cotangent stiffness (Pinkall & Polthier 1993) and lumped barycentric or mixed Voronoi mass
//! (Meyer, Desbrun, Schröder, Barr 2003).
//!
//! Sign convention (stated once for the whole crate): `L` is **positive semidefinite**,
//! `L_ij = −(cot α_ij + cot β_ij)/2` for an edge `ij` with opposite angles `α, β`, and
//! `L_ii = −Σ_j L_ij`, so `L·1 = 0` and `xᵀLx = ½ Σ_ij w_ij (x_i − x_j)² ≥ 0`. The generalized
//! eigenproblem is `L φ = λ M φ` with `λ ≥ 0`.
#![expect(non_snake_case)]

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sprs::{CsMat, TriMat};

use super::LaplacianError;
use crate::mesh::{cross, dot, norm, sub, Mesh};

/// Which diagonal mass matrix to assemble.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MassKind {
    /// Barycentric lumping: a third of each incident triangle's area.
    #[default]
    Lumped,
    /// Mixed Voronoi areas (Meyer et al. 2003, Fig. 4): Voronoi regions in non-obtuse
    /// triangles, half/quarter of the area in obtuse ones.
    Voronoi,
}

/// Parameters of [`cotan_laplacian`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LaplacianOptions {
    /// Mass matrix kind.
    pub mass: MassKind,
    /// Scale `M` so the total area is 1 (`L` is scale-invariant, so this equals scaling the
    /// shape to unit area; eigenvalues then compare across shapes of different size).
    pub normalize_area: bool,
}

impl Default for LaplacianOptions {
    fn default() -> Self {
        Self {
            mass: MassKind::Lumped,
            normalize_area: true,
        }
    }
}

/// The discrete Laplace–Beltrami operator of one mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Operators {
    /// Stiffness `L`, `(n_verts, n_verts)`, CSC, symmetric positive semidefinite.
    pub stiffness: CsMat<f64>,
    /// Diagonal of `M`, `(n_verts,)`, all entries > 0; sums to 1 when area is normalized.
    pub mass: Vec<f64>,
    /// The kind of `M`.
    pub mass_kind: MassKind,
    /// Total area of the mesh as given, in squared input units.
    pub source_area: f64,
    /// Factor applied to `M`: `1 / source_area` when normalized, else 1.
    pub mass_scale: f64,
}

impl Operators {
    /// Number of vertices.
    pub fn n_verts(&self) -> usize {
        self.mass.len()
    }
}

/// Per-face geometry: cotangents at the three corners and the area. A degenerate triangle
/// (zero area) contributes nothing, so it never produces NaN or infinity.
fn face_geometry(mesh: &Mesh, f: [u32; 3]) -> ([f64; 3], f64) {
    let p = f.map(|v| mesh.positions[v as usize]);
    let twice_area = norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));
    let scale: f64 = (0..3)
        .map(|i| dot(sub(p[(i + 1) % 3], p[i]), sub(p[(i + 1) % 3], p[i])))
        .sum();
    if !(twice_area > 1e-14 * scale) || !twice_area.is_finite() {
        return ([0.0; 3], 0.0);
    }
    let cot = std::array::from_fn(|i| {
        let (a, b) = (sub(p[(i + 1) % 3], p[i]), sub(p[(i + 2) % 3], p[i]));
        dot(a, b) / twice_area
    });
    (cot, 0.5 * twice_area)
}

/// Assembles the cotangent stiffness `L` and the mass `M` of `mesh`.
///
/// Work is O(n_faces): the per-face geometry is computed in parallel (rayon), the sparse
/// matrix assembled sequentially in face order, so the result is the same for any thread
/// count.
///
/// # Errors
/// An index out of range, a vertex with zero mass, or a zero total area.
///
/// ```
/// use symflow_stages::{laplacian::{cotan_laplacian, LaplacianOptions}, shapes::icosphere};
/// let ops = cotan_laplacian(&icosphere(2), &LaplacianOptions::default()).unwrap();
/// assert!((ops.mass.iter().sum::<f64>() - 1.0).abs() < 1e-12);
/// ```
pub fn cotan_laplacian(mesh: &Mesh, opts: &LaplacianOptions) -> Result<Operators, LaplacianError> {
    let n = mesh.n_verts();
    if let Some((face, vertex)) = mesh
        .faces
        .iter()
        .enumerate()
        .find_map(|(fi, f)| f.iter().find(|&&v| v as usize >= n).map(|&v| (fi, v)))
    {
        return Err(LaplacianError::BadIndex {
            face,
            vertex,
            n_verts: n,
        });
    }
    let geometry: Vec<([f64; 3], f64)> = mesh
        .faces
        .par_iter()
        .map(|&f| face_geometry(mesh, f))
        .collect();

    let mut diag = vec![0.0; n];
    let mut mass = vec![0.0; n];
    let mut tri = TriMat::with_capacity((n, n), 6 * mesh.n_faces() + n);
    for (f, (cot, area)) in mesh.faces.iter().zip(&geometry) {
        for i in 0..3 {
            // The corner i is opposite the edge (j, k).
            let (j, k) = (f[(i + 1) % 3] as usize, f[(i + 2) % 3] as usize);
            let w = 0.5 * cot[i];
            tri.add_triplet(j, k, -w);
            tri.add_triplet(k, j, -w);
            diag[j] += w;
            diag[k] += w;
        }
        match opts.mass {
            MassKind::Lumped => {
                for &v in f {
                    mass[v as usize] += area / 3.0;
                }
            }
            MassKind::Voronoi => voronoi_corners(mesh, *f, cot, *area, &mut mass),
        }
    }
    for (i, &d) in diag.iter().enumerate() {
        tri.add_triplet(i, i, d);
    }
    let L: CsMat<f64> = tri.to_csc();
    let source_area: f64 = geometry.iter().map(|g| g.1).sum();
    if let Some(vertex) = mass.iter().position(|&m| !(m > 0.0)) {
        return Err(LaplacianError::ZeroMass { vertex });
    }
    let mass_scale = if opts.normalize_area {
        if !(source_area > 0.0 && source_area.is_finite()) {
            return Err(LaplacianError::BadArea(source_area));
        }
        1.0 / source_area
    } else {
        1.0
    };
    if mass_scale != 1.0 {
        mass.iter_mut().for_each(|m| *m *= mass_scale);
    }
    Ok(Operators {
        stiffness: L,
        mass,
        mass_kind: opts.mass,
        source_area,
        mass_scale,
    })
}

/// Adds the mixed Voronoi area of one triangle's corners (Meyer et al. 2003, Fig. 4).
fn voronoi_corners(mesh: &Mesh, f: [u32; 3], cot: &[f64; 3], area: f64, mass: &mut [f64]) {
    if area == 0.0 {
        return;
    }
    let p = f.map(|v| mesh.positions[v as usize]);
    // A corner is obtuse when its cotangent is negative.
    let obtuse = (0..3).find(|&i| cot[i] < 0.0);
    for i in 0..3 {
        let a = match obtuse {
            Some(o) if o == i => area / 2.0,
            Some(_) => area / 4.0,
            None => {
                // Voronoi area at corner i: (|e_ij|² cot θ_k + |e_ik|² cot θ_j) / 8.
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                let (eij, eik) = (sub(p[j], p[i]), sub(p[k], p[i]));
                (dot(eij, eij) * cot[k] + dot(eik, eik) * cot[j]) / 8.0
            }
        };
        mass[f[i] as usize] += a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::{icosphere, square_patch};

    #[test]
    fn symmetric_rows_sum_to_zero_and_mass_sums_to_area() {
        for kind in [MassKind::Lumped, MassKind::Voronoi] {
            let mesh = icosphere(3);
            let ops = cotan_laplacian(
                &mesh,
                &LaplacianOptions {
                    mass: kind,
                    normalize_area: false,
                },
            )
            .unwrap();
            let L = &ops.stiffness;
            let Lt = L.transpose_view().to_csc();
            for (v, (i, j)) in L.iter() {
                assert!((v - Lt.get(i, j).copied().unwrap_or(0.0)).abs() < 1e-14);
            }
            let ones = vec![1.0; mesh.n_verts()];
            let r = crate::eigs::stiffness_mul(L, &ones);
            assert!(r.iter().all(|x| x.abs() < 1e-12));
            assert!((ops.mass.iter().sum::<f64>() - mesh.area()).abs() < 1e-10);
        }
    }

    #[test]
    fn degenerate_triangles_give_no_nan() {
        let mut m = square_patch(2);
        for bad in [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]],
            [[1.0; 3], [1.0; 3], [2.0, 0.0, 0.0]],
        ] {
            let (cot, area) = face_geometry(&Mesh::new(bad.to_vec(), vec![]), [0, 1, 2]);
            assert_eq!((cot, area), ([0.0; 3], 0.0));
        }
        // A vertex that only touches a zero-area face is a clear error, not NaN.
        m.positions.push([0.5, 0.0, 0.0]);
        let extra = m.positions.len() as u32 - 1;
        m.faces.push([0, 1, extra]);
        let e = cotan_laplacian(&m, &LaplacianOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "vertex 9 has zero mass (no incident face with area); clean the mesh first"
        );
    }
}

//! The triangle mesh every stage works on, and the report of what loading found in it.

use serde::{Deserialize, Serialize};

/// An indexed triangle mesh.
///
/// `positions[v]` is vertex `v` as `[x, y, z]`; `faces[f]` lists three 0-based vertex indices,
/// counter-clockwise seen from outside where the source was consistently oriented (nothing
/// here depends on orientation).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    /// Vertex positions, `(n_verts, 3)` row-major, in the file's units.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, `(n_faces, 3)`, 0-based vertex indices.
    pub faces: Vec<[u32; 3]>,
}

impl Mesh {
    /// Builds a mesh from positions and faces without any check (see [`super::clean`]).
    pub fn new(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Self {
        Self { positions, faces }
    }

    /// Number of vertices.
    pub fn n_verts(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// Area of triangle `f` (half the norm of the edge cross product).
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.faces[f].map(|i| self.positions[i as usize]);
        0.5 * norm(cross(sub(b, a), sub(c, a)))
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.n_faces()).map(|f| self.face_area(f)).sum()
    }

    /// Applies `x ↦ R x + t` to every vertex (`rot` row-major, 3×3).
    pub fn transformed(&self, rot: [[f64; 3]; 3], t: [f64; 3], scale: f64) -> Mesh {
        let positions = self
            .positions
            .iter()
            .map(|p| {
                let mut q = [0.0; 3];
                for (r, qr) in q.iter_mut().enumerate() {
                    *qr = scale * (rot[r][0] * p[0] + rot[r][1] * p[1] + rot[r][2] * p[2]) + t[r];
                }
                q
            })
            .collect();
        Mesh {
            positions,
            faces: self.faces.clone(),
        }
    }

    /// Renumbers vertices: new vertex `perm[v]` is old vertex `v` (`perm` a permutation of `0..n`).
    pub fn permuted(&self, perm: &[u32]) -> Mesh {
        let mut positions = vec![[0.0; 3]; self.n_verts()];
        for (old, &new) in perm.iter().enumerate() {
            positions[new as usize] = self.positions[old];
        }
        let faces = self
            .faces
            .iter()
            .map(|f| f.map(|v| perm[v as usize]))
            .collect();
        Mesh { positions, faces }
    }
}

/// What [`super::clean`] found and did, kept with the mesh so that every fallback is recorded.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshReport {
    /// Vertices in the source, before cleaning.
    pub source_vertices: usize,
    /// Triangles in the source (after fan triangulation), before cleaning.
    pub source_faces: usize,
    /// Faces of (near-)zero area or with a repeated vertex index; dropped.
    pub degenerate_faces: usize,
    /// Faces with the same vertex set as an earlier face; dropped.
    pub duplicate_faces: usize,
    /// Vertices no kept face refers to; dropped.
    pub unreferenced_vertices: usize,
    /// Edges shared by more than two faces (kept; the cotangent Laplacian handles them).
    pub non_manifold_edges: usize,
    /// Vertices whose faces form more than one fan (kept).
    pub non_manifold_vertices: usize,
    /// Edges with a single incident face.
    pub boundary_edges: usize,
    /// Closed chains of boundary edges.
    pub boundary_loops: usize,
    /// Connected components (by shared vertices) before the component policy.
    pub components: usize,
    /// Faces dropped by the component policy (`largest` keeps the one with most faces).
    pub dropped_component_faces: usize,
    /// `kept_vertices[v]` is the source index of cleaned vertex `v`, so that results can be
    /// reported in the source's numbering.
    pub kept_vertices: Vec<u32>,
    /// Euler characteristic V − E + F of the cleaned mesh.
    pub euler_characteristic: i64,
    /// Human-readable warnings, one per fallback or repair taken.
    pub warnings: Vec<String>,
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The straight segment's length between points `a` and `b` (mesh units): `‖a − b‖`.
pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm(sub(a, b))
}

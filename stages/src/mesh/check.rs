//! Mesh checks and repairs on load: degenerate and duplicate faces dropped, unreferenced
//! vertices removed, components handled by policy, and the topology report
//! (non-manifold edges and vertices, boundary loops, Euler characteristic).

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::error::{MeshError, MeshErrorKind};
use super::{cross, dot, norm, sub, Mesh, MeshReport};

/// What to do with a mesh of several connected components.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ComponentPolicy {
    /// Keep the component with most faces (ties: the one holding the earliest face); drop the
    /// rest with a recorded warning.
    #[default]
    Largest,
    /// Refuse the mesh.
    Error,
}

/// Parameters of [`clean`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CleanOptions {
    /// Connected-component policy.
    pub components: ComponentPolicy,
    /// A face is degenerate when `2·area ≤ ratio · (sum of its squared edge lengths)`
    /// (scale-free; an equilateral triangle has ratio ≈ 0.29).
    pub degenerate_ratio: f64,
}

impl Default for CleanOptions {
    fn default() -> Self {
        Self {
            components: ComponentPolicy::Largest,
            degenerate_ratio: 1e-12,
        }
    }
}

/// Disjoint-set forest with path halving.
pub(crate) struct UnionFind(Vec<u32>);

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        Self((0..n as u32).collect())
    }
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = p;
            x = p;
        }
        x
    }
    pub(crate) fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins, so results do not depend on union order.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

/// Checks and repairs `mesh`, returning the cleaned mesh and the report of what was found.
///
/// `name` (a path or `builtin:…`) is used in errors and warnings. Every repair is logged with
/// `tracing::warn!` and recorded in [`MeshReport::warnings`].
///
/// # Errors
/// No faces left after dropping degenerate ones; several components under
/// [`ComponentPolicy::Error`].
pub fn clean(
    mesh: &Mesh,
    name: &str,
    opts: &CleanOptions,
) -> Result<(Mesh, MeshReport), MeshError> {
    let mut report = MeshReport {
        source_vertices: mesh.n_verts(),
        source_faces: mesh.n_faces(),
        ..Default::default()
    };
    let warn = |report: &mut MeshReport, msg: String| {
        tracing::warn!(mesh = name, "{msg}");
        report.warnings.push(msg);
    };

    // 1. Degenerate and duplicate faces.
    // Ordered sets here and below: no hash seed, so the same mesh always takes the same
    // branches (the fuzz targets rely on that), and no hash a hostile file can make collide.
    let mut seen = BTreeSet::new();
    let mut faces = Vec::with_capacity(mesh.n_faces());
    for f in &mesh.faces {
        let [a, b, c] = f.map(|v| mesh.positions[v as usize]);
        let (e0, e1, e2) = (sub(b, a), sub(c, b), sub(a, c));
        let twice_area = norm(cross(e0, sub(c, a)));
        let scale = dot(e0, e0) + dot(e1, e1) + dot(e2, e2);
        if f[0] == f[1]
            || f[1] == f[2]
            || f[0] == f[2]
            || !(twice_area > opts.degenerate_ratio * scale)
        {
            report.degenerate_faces += 1;
            continue;
        }
        let mut key = *f;
        key.sort_unstable();
        if !seen.insert(key) {
            report.duplicate_faces += 1;
            continue;
        }
        faces.push(*f);
    }
    if report.degenerate_faces > 0 {
        let msg = format!(
            "dropped {} degenerate (zero-area) faces",
            report.degenerate_faces
        );
        warn(&mut report, msg);
    }
    if report.duplicate_faces > 0 {
        let msg = format!("dropped {} duplicate faces", report.duplicate_faces);
        warn(&mut report, msg);
    }
    if faces.is_empty() {
        let why = format!(
            " ({} of {} faces are degenerate)",
            report.degenerate_faces,
            mesh.n_faces()
        );
        return Err(MeshError::new(name, None, MeshErrorKind::NoFaces(why)));
    }

    // 2. Connected components (through shared vertices).
    let mut uf = UnionFind::new(mesh.n_verts());
    for f in &faces {
        uf.union(f[0], f[1]);
        uf.union(f[1], f[2]);
    }
    let mut faces_per_root = std::collections::BTreeMap::<u32, (usize, usize)>::new(); // root -> (count, first face)
    for (i, f) in faces.iter().enumerate() {
        let e = faces_per_root.entry(uf.find(f[0])).or_insert((0, i));
        e.0 += 1;
    }
    report.components = faces_per_root.len();
    if report.components > 1 {
        match opts.components {
            ComponentPolicy::Error => {
                return Err(MeshError::new(
                    name,
                    None,
                    MeshErrorKind::Components(report.components),
                ));
            }
            ComponentPolicy::Largest => {
                let (&keep, _) = faces_per_root
                    .iter()
                    .max_by(|a, b| a.1 .0.cmp(&b.1 .0).then(b.1 .1.cmp(&a.1 .1)))
                    .expect("at least one component");
                let before = faces.len();
                faces.retain(|f| uf.find(f[0]) == keep);
                report.dropped_component_faces = before - faces.len();
                let msg = format!(
                    "kept the largest of {} connected components ({} faces), dropped {} faces",
                    report.components,
                    faces.len(),
                    report.dropped_component_faces
                );
                warn(&mut report, msg);
            }
        }
    }

    // 3. Unreferenced vertices.
    let mut new_index = vec![u32::MAX; mesh.n_verts()];
    let mut kept = Vec::new();
    for f in &faces {
        for &v in f {
            if new_index[v as usize] == u32::MAX {
                new_index[v as usize] = 0;
            }
        }
    }
    for (v, slot) in new_index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = kept.len() as u32;
            kept.push(v as u32);
        }
    }
    report.unreferenced_vertices = mesh.n_verts() - kept.len();
    if report.unreferenced_vertices > 0 {
        let msg = format!(
            "removed {} unreferenced vertices",
            report.unreferenced_vertices
        );
        warn(&mut report, msg);
    }
    let positions = kept.iter().map(|&v| mesh.positions[v as usize]).collect();
    let faces: Vec<[u32; 3]> = faces
        .iter()
        .map(|f| f.map(|v| new_index[v as usize]))
        .collect();
    let out = Mesh::new(positions, faces);
    report.kept_vertices = kept;
    topology(&out, &mut report);
    Ok((out, report))
}

/// The genus of a connected mesh, `(2 − χ − b − p) / 2` with `χ` its Euler characteristic,
/// `b` its boundary loops and `p` its pinched vertices (faces in two fans; each lowers `χ` by
/// one, as SCAPE's scans have one); `None` for several components, a non-manifold edge, or a
/// count that gives no whole genus (a vertex pinched more than once).
pub(crate) fn genus(mesh: &Mesh) -> Option<i64> {
    let mut report = MeshReport::default();
    topology(mesh, &mut report);
    let mut parts = UnionFind::new(mesh.n_verts());
    let mut used = vec![false; mesh.n_verts()];
    for f in &mesh.faces {
        parts.union(f[0], f[1]);
        parts.union(f[1], f[2]);
        used[f[0] as usize] = true;
    }
    let roots: BTreeSet<u32> = (0..mesh.n_verts() as u32)
        .filter(|&v| used[v as usize])
        .map(|v| parts.find(v))
        .collect();
    if roots.len() != 1 || report.non_manifold_edges > 0 {
        return None;
    }
    let twice = 2
        - report.euler_characteristic
        - report.boundary_loops as i64
        - report.non_manifold_vertices as i64;
    (twice >= 0 && twice % 2 == 0).then_some(twice / 2)
}

/// Edge-based topology: boundary and non-manifold edges, boundary loops, non-manifold
/// vertices, Euler characteristic.
fn topology(mesh: &Mesh, report: &mut MeshReport) {
    let mut edges: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * mesh.n_faces());
    for (fi, f) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (f[i], f[(i + 1) % 3]);
            edges.push((a.min(b), a.max(b), fi as u32));
        }
    }
    edges.sort_unstable();
    let corner = |f: u32, v: u32| -> u32 {
        let face = mesh.faces[f as usize];
        3 * f + face.iter().position(|&x| x == v).expect("vertex of face") as u32
    };
    let mut corners = UnionFind::new(3 * mesh.n_faces());
    let mut boundary = UnionFind::new(mesh.n_verts());
    let mut on_boundary = vec![false; mesh.n_verts()];
    let mut n_edges = 0usize;
    let mut i = 0;
    while i < edges.len() {
        let (a, b, _) = edges[i];
        let mut j = i;
        while j < edges.len() && edges[j].0 == a && edges[j].1 == b {
            j += 1;
        }
        let incident = &edges[i..j];
        n_edges += 1;
        match incident.len() {
            1 => {
                report.boundary_edges += 1;
                boundary.union(a, b);
                on_boundary[a as usize] = true;
                on_boundary[b as usize] = true;
            }
            2 => {}
            _ => report.non_manifold_edges += 1,
        }
        // Faces across a manifold edge belong to the same fan at both of its ends.
        if incident.len() == 2 {
            let (f0, f1) = (incident[0].2, incident[1].2);
            for v in [a, b] {
                corners.union(corner(f0, v), corner(f1, v));
            }
        }
        i = j;
    }
    let mut loops = BTreeSet::new();
    for v in 0..mesh.n_verts() as u32 {
        if on_boundary[v as usize] {
            loops.insert(boundary.find(v));
        }
    }
    report.boundary_loops = loops.len();
    let mut fans: Vec<Option<u32>> = vec![None; mesh.n_verts()];
    let mut non_manifold = vec![false; mesh.n_verts()];
    for (fi, f) in mesh.faces.iter().enumerate() {
        for (k, &v) in f.iter().enumerate() {
            let root = corners.find(3 * fi as u32 + k as u32);
            match fans[v as usize] {
                None => fans[v as usize] = Some(root),
                Some(r) if r != root => non_manifold[v as usize] = true,
                _ => {}
            }
        }
    }
    report.non_manifold_vertices = non_manifold.iter().filter(|&&x| x).count();
    report.euler_characteristic = mesh.n_verts() as i64 - n_edges as i64 + mesh.n_faces() as i64;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Mesh {
        Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn drops_degenerate_duplicate_and_unreferenced_and_records_it() {
        let mut m = square();
        m.positions.push([5.0, 5.0, 5.0]); // unreferenced
        m.positions.push([0.5, 0.0, 0.0]); // collinear with 0, 1
        m.faces.push([2, 0, 1]); // duplicate of face 0 (other rotation)
        m.faces.push([0, 1, 5]); // zero area
        m.faces.push([1, 1, 2]); // repeated index
        let (c, r) = clean(&m, "t", &CleanOptions::default()).unwrap();
        assert_eq!(
            (
                r.degenerate_faces,
                r.duplicate_faces,
                r.unreferenced_vertices
            ),
            (2, 1, 2)
        );
        assert_eq!(c.n_faces(), 2);
        assert_eq!(r.kept_vertices, vec![0, 1, 2, 3]);
        assert_eq!(
            (r.boundary_edges, r.boundary_loops, r.euler_characteristic),
            (4, 1, 1)
        );
        assert_eq!(r.warnings.len(), 3);
    }

    #[test]
    fn component_policies() {
        let mut m = square();
        let off = m.positions.len() as u32;
        m.positions
            .extend([[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [3.0, 1.0, 0.0]]);
        m.faces.insert(0, [off, off + 1, off + 2]);
        let (c, r) = clean(&m, "t", &CleanOptions::default()).unwrap();
        assert_eq!(
            (r.components, r.dropped_component_faces, c.n_faces()),
            (2, 1, 2)
        );
        assert_eq!(r.kept_vertices, vec![0, 1, 2, 3]);
        let opts = CleanOptions {
            components: ComponentPolicy::Error,
            ..Default::default()
        };
        let e = clean(&m, "two.off", &opts).unwrap_err().to_string();
        assert_eq!(e, "two.off: the mesh has 2 connected components and the component policy is `error` (use `largest` to keep the largest one)");
    }

    #[test]
    fn non_manifold_edge_and_vertex() {
        // Three triangles on one edge (0, 1).
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 1.0, 0.0],
                [0.5, -1.0, 0.0],
                [0.5, 0.0, 1.0],
            ],
            vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        );
        let (_, r) = clean(&m, "t", &CleanOptions::default()).unwrap();
        assert_eq!(r.non_manifold_edges, 1);
        // Two triangles touching at vertex 0 only (a bow tie).
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [-1.0, 0.0, 0.0],
                [-1.0, -1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 3, 4]],
        );
        let (_, r) = clean(&m, "t", &CleanOptions::default()).unwrap();
        assert_eq!(
            (r.non_manifold_vertices, r.non_manifold_edges, r.components),
            (1, 0, 1)
        );
        assert_eq!(r.boundary_loops, 1);
    }

    /// Genus from χ, boundary loops and pinched vertices: a sphere, a disc and a sphere with
    /// two far points glued (one pinch, as SCAPE's scans) have 0, a torus 1; a bow tie (two
    /// discs at one vertex) and two pieces have none.
    #[test]
    fn genus_counts_boundaries_and_pinches() {
        use crate::shapes::{icosphere, square_patch, torus};
        let sphere = icosphere(2);
        assert_eq!(genus(&sphere), Some(0));
        assert_eq!(genus(&square_patch(6)), Some(0));
        assert_eq!(genus(&torus(2.0, 0.7, 24, 12)), Some(1));
        // Glue the vertex farthest from vertex 0 onto it; the last vertex takes its index.
        let p = &sphere.positions;
        let far = (0..p.len())
            .max_by(|&a, &b| norm(sub(p[a], p[0])).total_cmp(&norm(sub(p[b], p[0]))))
            .unwrap() as u32;
        let last = p.len() as u32 - 1;
        let renumber = |v: u32| match v {
            v if v == far => 0,
            v if v == last => far,
            v => v,
        };
        let faces = sphere.faces.iter().map(|f| f.map(renumber)).collect();
        let mut positions = p.clone();
        positions.swap_remove(far as usize);
        let pinched = Mesh::new(positions, faces);
        assert_eq!(genus(&pinched), Some(0));
        let bow_tie = Mesh::new(
            vec![
                [0.0; 3],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [-1.0, 0.0, 0.0],
                [-1.0, -1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 3, 4]],
        );
        assert_eq!(genus(&bow_tie), None);
        let two = Mesh::new(
            vec![
                [0.0; 3],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [5.0, 0.0, 0.0],
                [6.0, 0.0, 0.0],
                [5.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        assert_eq!(genus(&two), None);
    }

    #[test]
    fn all_degenerate_is_a_clear_error() {
        let m = Mesh::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let e = clean(&m, "line.off", &CleanOptions::default())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "line.off: the mesh has no usable faces (1 of 1 faces are degenerate)"
        );
    }
}

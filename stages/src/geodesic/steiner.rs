//! Shortest paths through Steiner points (Lanthier, Maheshwari & Sack 2001): `m` points evenly
//! spaced inside every edge, each joined by a straight segment to every vertex and point on
//! the boundary of the faces it lies on. Every segment lies in a face, so every path of the
//! graph is a path on the surface: its distance is an upper bound of the exact polyhedral
//! geodesic, and it converges to it as `m` grows (a path crossing a face can be pushed off the
//! geodesic by at most one spacing, `edge / (m + 1)`). The edge graph is the case `m = 0`.
//!
//! Used by scoring, where the distances that matter are short (a map's error is mostly a few
//! edges), so the search stops at a radius.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::thread::LocalKey;

use crate::mesh::{distance, Mesh};

/// The Steiner graph of a mesh, its neighbours computed on demand from the faces.
#[derive(Clone, Debug)]
pub struct SteinerGraph {
    m: usize,
    n_verts: usize,
    /// Vertices, then `m` points per edge: `(n_verts + m · n_edges,)`, mesh units.
    positions: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    /// The edge ids of face `f`'s sides `(f[0], f[1])`, `(f[1], f[2])`, `(f[2], f[0])`.
    face_edges: Vec<[u32; 3]>,
    /// Faces around each vertex, CSR.
    vert_off: Vec<usize>,
    vert_faces: Vec<u32>,
    /// Faces on each edge (two inside a manifold, one on a boundary), CSR.
    edge_off: Vec<usize>,
    edge_faces: Vec<u32>,
}

/// A search's distances, settled flags (both `(n_nodes,)`) and the nodes it touched.
type Buffers = (Vec<f64>, Vec<bool>, Vec<usize>);

thread_local! {
    /// The disc searches' buffers ([`SteinerGraph::distances_within`]).
    static DISC: RefCell<Buffers> = RefCell::default();
    /// The point searches' buffers ([`SteinerGraph::distance_below`]), apart from the disc
    /// searches': scoring alternates the two on graphs of different sizes (`eval/tears.rs`),
    /// and one set would be reallocated at every switch.
    static TARGET: RefCell<Buffers> = RefCell::default();
}

#[derive(PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

fn csr(n: usize, pairs: &[(u32, u32)]) -> (Vec<usize>, Vec<u32>) {
    let mut off = vec![0usize; n + 1];
    for &(a, _) in pairs {
        off[a as usize + 1] += 1;
    }
    for i in 0..n {
        off[i + 1] += off[i];
    }
    let mut fill = off.clone();
    let mut out = vec![0u32; pairs.len()];
    for &(a, f) in pairs {
        out[fill[a as usize]] = f;
        fill[a as usize] += 1;
    }
    (off, out)
}

impl SteinerGraph {
    /// The graph of `mesh` with `points_per_edge` (`m`) points inside every edge.
    pub fn new(mesh: &Mesh, points_per_edge: usize) -> Self {
        let n = mesh.n_verts();
        let m = points_per_edge;
        // Each side of each face, keyed by its sorted ends; one edge id per distinct key.
        let mut sides: Vec<(u32, u32, u32)> = Vec::with_capacity(mesh.faces.len() * 3);
        for (f, t) in mesh.faces.iter().enumerate() {
            for s in 0..3 {
                let (a, b) = (t[s], t[(s + 1) % 3]);
                sides.push((a.min(b), a.max(b), (3 * f + s) as u32));
            }
        }
        sides.sort_unstable();
        let mut face_edges = vec![[0u32; 3]; mesh.faces.len()];
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut on_edge: Vec<(u32, u32)> = Vec::with_capacity(sides.len());
        for (i, &(a, b, slot)) in sides.iter().enumerate() {
            if i == 0 || (sides[i - 1].0, sides[i - 1].1) != (a, b) {
                edges.push([a, b]);
            }
            let e = (edges.len() - 1) as u32;
            face_edges[slot as usize / 3][slot as usize % 3] = e;
            on_edge.push((e, slot / 3));
        }
        on_edge.dedup();
        let (edge_off, edge_faces) = csr(edges.len(), &on_edge);
        let around: Vec<(u32, u32)> = mesh
            .faces
            .iter()
            .enumerate()
            .flat_map(|(f, t)| t.iter().map(move |&v| (v, f as u32)))
            .collect();
        let mut around = around;
        around.sort_unstable();
        around.dedup();
        let (vert_off, vert_faces) = csr(n, &around);
        let mut positions = mesh.positions.clone();
        positions.reserve(m * edges.len());
        for &[a, b] in &edges {
            let (p, q) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            for s in 1..=m {
                let t = s as f64 / (m + 1) as f64;
                positions.push([0, 1, 2].map(|i| p[i] + t * (q[i] - p[i])));
            }
        }
        Self {
            m,
            n_verts: n,
            positions,
            faces: mesh.faces.clone(),
            face_edges,
            vert_off,
            vert_faces,
            edge_off,
            edge_faces,
        }
    }

    /// Nodes of the graph: vertices and Steiner points.
    pub fn n_nodes(&self) -> usize {
        self.positions.len()
    }

    fn faces_of(&self, node: usize) -> &[u32] {
        if node < self.n_verts {
            &self.vert_faces[self.vert_off[node]..self.vert_off[node + 1]]
        } else {
            let e = (node - self.n_verts) / self.m;
            &self.edge_faces[self.edge_off[e]..self.edge_off[e + 1]]
        }
    }

    /// Calls `visit` with every node on the boundary of face `f`.
    fn each_on_face(&self, f: usize, mut visit: impl FnMut(usize)) {
        for &v in &self.faces[f] {
            visit(v as usize);
        }
        for &e in &self.face_edges[f] {
            let first = self.n_verts + e as usize * self.m;
            (first..first + self.m).for_each(&mut visit);
        }
    }

    /// Distances from vertex `source` along the graph to every vertex within `radius` (mesh
    /// units), `f64::INFINITY` beyond it: `(n_verts,)`. The search covers only that disc.
    pub fn distances_within(&self, source: u32, radius: f64) -> Vec<f64> {
        let mut out = vec![f64::INFINITY; self.n_verts];
        self.search(
            source,
            radius,
            |_| 0.0,
            |u, d| {
                if u < self.n_verts {
                    out[u] = d;
                }
                false
            },
            &DISC,
        );
        out
    }

    /// The distance along the graph from vertex `source` to vertex `target` when it is at
    /// most `radius` (mesh units), else `None`: [`SteinerGraph::distances_within`]'s value at
    /// `target`, for one target. A* toward `target`: every segment is straight, so a path
    /// through a node is at least as long as the distance to it plus the straight line on to
    /// `target`, and the search covers little more than the ellipse of nodes that sum can
    /// keep under the distance found, not the whole disc.
    pub fn distance_below(&self, source: u32, target: u32, radius: f64) -> Option<f64> {
        let t = self.positions[target as usize];
        let line = |p: [f64; 3]| distance(p, t);
        // A node is kept when a path through it can be within the radius; the slack keeps
        // the nodes whose sum rounding puts a hair above it (the distance found is still
        // compared with the radius itself).
        let bound = radius * (1.0 + 1e-12);
        if line(self.positions[source as usize]) > bound {
            return None;
        }
        let mut found = None;
        self.search(
            source,
            bound,
            line,
            |u, d| {
                let reached = u == target as usize;
                if reached {
                    found = (d <= radius).then_some(d);
                }
                reached
            },
            &TARGET,
        );
        found
    }

    /// The straight segment's length between nodes `a` and `b` (mesh units): no distance of
    /// the graph, nor any geodesic, is shorter.
    pub fn straight(&self, a: u32, b: u32) -> f64 {
        distance(self.positions[a as usize], self.positions[b as usize])
    }

    /// Best-first search from vertex `source`: a node is queued by its distance plus
    /// `line(its position)` (0 for Dijkstra; a lower bound of the rest of the way for A*) and
    /// only while that sum is at most `bound`; `settle(node, distance)` is called as each node
    /// is settled and ends the search by returning `true`. `buffers` are this thread's
    /// (distances all `+∞` and nodes unsettled between searches: they are reset through the
    /// nodes touched).
    fn search(
        &self,
        source: u32,
        bound: f64,
        line: impl Fn([f64; 3]) -> f64,
        mut settle: impl FnMut(usize, f64) -> bool,
        buffers: &'static LocalKey<RefCell<Buffers>>,
    ) {
        buffers.with(|cell| {
            let (dist, done, touched) = &mut *cell.borrow_mut();
            if dist.len() != self.n_nodes() {
                *dist = vec![f64::INFINITY; self.n_nodes()];
                *done = vec![false; self.n_nodes()];
            }
            let mut heap = BinaryHeap::new();
            dist[source as usize] = 0.0;
            touched.push(source as usize);
            heap.push(Entry(line(self.positions[source as usize]), source));
            while let Some(Entry(_, u)) = heap.pop() {
                let u = u as usize;
                if done[u] {
                    continue;
                }
                done[u] = true;
                let d = dist[u];
                if settle(u, d) {
                    break;
                }
                let p = self.positions[u];
                for &f in self.faces_of(u) {
                    self.each_on_face(f as usize, |w| {
                        if done[w] {
                            return;
                        }
                        let q = self.positions[w];
                        let nd = d + distance(p, q);
                        if nd < dist[w] {
                            let through = nd + line(q);
                            if through <= bound {
                                if dist[w].is_infinite() {
                                    touched.push(w);
                                }
                                dist[w] = nd;
                                heap.push(Entry(through, w as u32));
                            }
                        }
                    });
                }
            }
            for &u in touched.iter() {
                dist[u] = f64::INFINITY;
                done[u] = false;
            }
            touched.clear();
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geodesic::{dijkstra, EdgeGraph};
    use crate::shapes::{icosphere, square_patch};

    /// On a flat patch the distances never undercut the straight segment, and their excess
    /// over it falls as points are added: from the edge path's (`m = 0`) to a few percent.
    #[test]
    fn on_a_flat_patch_steiner_distances_approach_the_straight_segment_from_above() {
        let mesh = square_patch(12);
        let source = 0u32;
        let excess = |m: usize| {
            let d = SteinerGraph::new(&mesh, m).distances_within(source, f64::INFINITY);
            let mut worst = 0.0f64;
            for (v, p) in mesh.positions.iter().enumerate().skip(1) {
                let straight = (p[0].powi(2) + p[1].powi(2)).sqrt();
                assert!(
                    d[v] >= straight - 1e-12,
                    "m {m}, vertex {v}: {} < {straight}",
                    d[v]
                );
                worst = worst.max(d[v] / straight - 1.0);
            }
            worst
        };
        let (e0, e2, e8) = (excess(0), excess(2), excess(8));
        eprintln!("worst relative excess: m 0 {e0:.4}, m 2 {e2:.4}, m 8 {e8:.4}");
        assert!(e0 > 0.05, "the edge path should be visibly longer: {e0}");
        assert!(e2 < e0 && e8 < e2, "{e0} {e2} {e8}");
        assert!(e8 < 0.02, "{e8}");
    }

    /// With no points the graph is the edge graph; the radius cuts the search without changing
    /// the distances inside it.
    #[test]
    fn no_points_is_the_edge_graph_and_the_radius_only_cuts() {
        let mesh = icosphere(2);
        let edges = dijkstra(&EdgeGraph::new(&mesh), &[5]);
        let d0 = SteinerGraph::new(&mesh, 0).distances_within(5, f64::INFINITY);
        for (a, b) in edges.iter().zip(&d0) {
            assert!((a - b).abs() < 1e-12);
        }
        let g = SteinerGraph::new(&mesh, 4);
        let full = g.distances_within(5, f64::INFINITY);
        let cut = g.distances_within(5, 0.5);
        let mut inside = 0;
        for ((a, b), e) in full.iter().zip(&cut).zip(&edges) {
            assert!(a <= &(e + 1e-12), "points only add paths: {a} > {e}");
            if *a <= 0.5 {
                assert_eq!(a, b);
                inside += 1;
            } else {
                assert!(b.is_infinite());
            }
        }
        assert!(inside > 5 && inside < mesh.n_verts() / 2, "{inside}");
    }

    /// The A* search gives `distances_within`'s value at its target, and `None` exactly where
    /// that is beyond the radius, on a curved mesh with points on its edges; the buffers are
    /// clean between calls (the same thread's, reused).
    #[test]
    fn distance_below_is_the_disc_search_at_its_target() {
        let mesh = crate::shapes::capsule(1.0, 1.5, 24, 6, 10);
        let g = SteinerGraph::new(&mesh, 3);
        let n = mesh.n_verts() as u32;
        let mut checked = [0, 0];
        for radius in [0.3, 0.9, 2.5] {
            for source in (0..n).step_by(41) {
                let disc = g.distances_within(source, radius);
                for target in (0..n).step_by(7) {
                    match (
                        disc[target as usize],
                        g.distance_below(source, target, radius),
                    ) {
                        (d, Some(x)) if d.is_finite() => {
                            assert!((x - d).abs() <= 1e-12 * d.max(1.0), "{source}→{target}");
                            checked[0] += 1;
                        }
                        (d, None) if d.is_infinite() => checked[1] += 1,
                        (d, x) => panic!("{source}→{target} within {radius}: disc {d}, A* {x:?}"),
                    }
                }
            }
        }
        assert!(checked[0] > 200 && checked[1] > 200, "{checked:?}");
    }
}

//! Shortest paths along mesh edges (Euclidean edge lengths): distances to the nearest of a set
//! of sources. An upper bound of the geodesic distance (exact on edge paths only).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::mesh::{norm, sub, Mesh};

/// The vertex adjacency with edge lengths, CSR.
#[derive(Clone, Debug)]
pub struct EdgeGraph {
    offsets: Vec<usize>,
    targets: Vec<(u32, f64)>,
}

impl EdgeGraph {
    /// The edge graph of `mesh` (each undirected edge stored both ways, duplicates merged).
    pub fn new(mesh: &Mesh) -> Self {
        let n = mesh.n_verts();
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(mesh.faces.len() * 6);
        for f in &mesh.faces {
            for i in 0..3 {
                let (a, b) = (f[i], f[(i + 1) % 3]);
                edges.push((a, b));
                edges.push((b, a));
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let mut offsets = vec![0usize; n + 1];
        for &(a, _) in &edges {
            offsets[a as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let targets = edges
            .iter()
            .map(|&(a, b)| {
                let (p, q) = (mesh.positions[a as usize], mesh.positions[b as usize]);
                let d =
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                (b, d)
            })
            .collect();
        Self { offsets, targets }
    }

    /// Vertices.
    pub fn n_verts(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Neighbours of `v` with edge lengths.
    pub fn neighbours(&self, v: usize) -> &[(u32, f64)] {
        &self.targets[self.offsets[v]..self.offsets[v + 1]]
    }

    /// Lowers `dist` (distances to the nearest source so far, `(n_verts,)`) by the paths from
    /// `source`, visiting only vertices whose distance improves: the incremental step of
    /// farthest-point sampling.
    pub fn relax_from(&self, source: usize, dist: &mut [f64]) {
        self.lower_from(&[source as u32], dist);
    }

    /// Dijkstra from `seeds` (whose `dist` is already set), lowering `dist` and, when given,
    /// carrying each seed's `label` to the vertices it reaches first.
    fn grow(&self, seeds: Vec<u32>, dist: &mut [f64], mut label: Option<&mut [u32]>) {
        let mut heap: BinaryHeap<Entry> = seeds
            .into_iter()
            .map(|s| Entry(dist[s as usize], s))
            .collect();
        while let Some(Entry(d, v)) = heap.pop() {
            if d > dist[v as usize] {
                continue;
            }
            for &(w, len) in self.neighbours(v as usize) {
                let nd = d + len;
                if nd < dist[w as usize] {
                    dist[w as usize] = nd;
                    if let Some(l) = label.as_deref_mut() {
                        l[w as usize] = l[v as usize];
                    }
                    heap.push(Entry(nd, w));
                }
            }
        }
    }

    /// Lowers `dist` (`(n_verts,)`) to the distances to `sources` where those are shorter,
    /// visiting only the vertices that improve: adding sources to a set already grown.
    pub fn lower_from(&self, sources: &[u32], dist: &mut [f64]) {
        for &s in sources {
            dist[s as usize] = 0.0;
        }
        self.grow(sources.to_vec(), dist, None);
    }

    /// Buffers for [`EdgeGraph::distance_below`], reused across calls (one per thread).
    pub fn scratch(&self) -> Scratch {
        Scratch {
            dist: vec![f64::INFINITY; self.n_verts()],
            touched: Vec::new(),
            heap: BinaryHeap::new(),
        }
    }

    /// The distance along edges from `source` to `target` when it is below `radius`, else
    /// `None`. A* toward `target` over `positions` (`(n_verts,)`, the mesh's): a path through
    /// `v` is at least as long as the distance along edges to `v` plus the straight line from
    /// `v` to `target` (edges are straight), so the search stops once that sum reaches
    /// `radius` and visits little more than it needs.
    pub fn distance_below(
        &self,
        positions: &[[f64; 3]],
        source: u32,
        target: u32,
        radius: f64,
        s: &mut Scratch,
    ) -> Option<f64> {
        let t = positions[target as usize];
        let line = |v: u32| norm(sub(positions[v as usize], t));
        let mut found = None;
        s.dist[source as usize] = 0.0;
        s.touched.push(source);
        s.heap.push(Entry(line(source), source));
        while let Some(Entry(bound, v)) = s.heap.pop() {
            if bound >= radius {
                break;
            }
            let d = s.dist[v as usize];
            if v == target {
                found = Some(d);
                break;
            }
            if bound > d + line(v) {
                continue;
            }
            for &(w, len) in self.neighbours(v as usize) {
                let nd = d + len;
                if nd < s.dist[w as usize] {
                    if s.dist[w as usize].is_infinite() {
                        s.touched.push(w);
                    }
                    s.dist[w as usize] = nd;
                    s.heap.push(Entry(nd + line(w), w));
                }
            }
        }
        for &v in &s.touched {
            s.dist[v as usize] = f64::INFINITY;
        }
        s.touched.clear();
        s.heap.clear();
        found
    }

    /// Geodesic Voronoi cells along edges: for every vertex, the index (into `sources`) of its
    /// nearest source, `(n_verts,)`; `u32::MAX` where unreachable.
    pub fn voronoi(&self, sources: &[u32]) -> Vec<u32> {
        let n = self.n_verts();
        let mut dist = vec![f64::INFINITY; n];
        let mut label = vec![u32::MAX; n];
        for (i, &s) in sources.iter().enumerate() {
            dist[s as usize] = 0.0;
            label[s as usize] = i as u32;
        }
        self.grow(sources.to_vec(), &mut dist, Some(&mut label));
        label
    }
}

/// Distances along edges from the nearest of `sources` to every vertex, `(n_verts,)`;
/// unreachable vertices get `+∞`.
pub fn dijkstra(graph: &EdgeGraph, sources: &[u32]) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; graph.n_verts()];
    for &s in sources {
        graph.relax_from(s as usize, &mut dist);
    }
    dist
}

/// Buffers of [`EdgeGraph::distance_below`]: all distances `+∞` between calls.
pub struct Scratch {
    dist: Vec<f64>,
    touched: Vec<u32>,
    heap: BinaryHeap<Entry>,
}

#[derive(PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on distance.
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::capsule;

    /// The bounded A* gives Dijkstra's distance exactly when it is below the radius, and
    /// `None` otherwise; the scratch is clean between calls (reused across all of them).
    #[test]
    fn distance_below_is_dijkstra_below_the_radius() {
        let mesh = capsule(1.0, 1.5, 24, 6, 10);
        let g = EdgeGraph::new(&mesh);
        let mut s = g.scratch();
        let n = mesh.n_verts() as u32;
        let mut checked = [0, 0];
        for source in (0..n).step_by(37) {
            let exact = dijkstra(&g, &[source]);
            for target in (0..n).step_by(53) {
                let d = exact[target as usize];
                for radius in [0.5 * d, d, 1.0001 * d + 1e-9, 3.0] {
                    let got = g.distance_below(&mesh.positions, source, target, radius, &mut s);
                    match got {
                        Some(x) => {
                            assert!(d < radius && (x - d).abs() < 1e-12, "{source}→{target}");
                            checked[0] += 1;
                        }
                        None => {
                            assert!(d >= radius, "{source}→{target}: {d} < {radius}");
                            checked[1] += 1;
                        }
                    }
                }
            }
        }
        assert!(checked[0] > 100 && checked[1] > 100, "{checked:?}");
    }
}

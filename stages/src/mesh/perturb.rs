//! Perturbations of a mesh in the style of the SHREC'10 feature detection benchmark (Bronstein
//! et al. 2010): additive Gaussian noise, micro-holes, global and local scaling, topological
//! shortcuts, resampling. Every perturbation keeps the source vertices at their indices
//! (`0..n`, new vertices appended, holes leave vertices unreferenced), so a ground truth or a
//! region on the source carries over. Seeded: the same seed gives the same mesh.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

use super::{norm, sub, Mesh};
use crate::geodesic::{dijkstra, EdgeGraph};

/// Mean edge length (each face's three edges, interior edges counted twice).
pub fn mean_edge_length(mesh: &Mesh) -> f64 {
    let mut sum = 0.0;
    for f in &mesh.faces {
        for i in 0..3 {
            let (a, b) = (f[i] as usize, f[(i + 1) % 3] as usize);
            sum += norm(sub(mesh.positions[a], mesh.positions[b]));
        }
    }
    sum / (3 * mesh.faces.len()).max(1) as f64
}

/// Adds independent Gaussian noise of standard deviation `sigma · h` (h: the mean edge
/// length) to every coordinate of every vertex.
pub fn gaussian_noise(mesh: &Mesh, sigma: f64, seed: u64) -> Mesh {
    let s = sigma * mean_edge_length(mesh);
    let mut out = mesh.clone();
    if s > 0.0 {
        let mut rng = StdRng::seed_from_u64(seed);
        let normal = Normal::new(0.0, s).expect("σ is finite and positive");
        for p in &mut out.positions {
            for x in p.iter_mut() {
                *x += normal.sample(&mut rng);
            }
        }
    }
    out
}

/// Removes the faces within `radius · h` (face centroid to vertex) of `count` random vertices:
/// micro-holes. Their vertices stay in the array, unreferenced.
pub fn micro_holes(mesh: &Mesh, count: usize, radius: f64, seed: u64) -> Mesh {
    let mut rng = StdRng::seed_from_u64(seed);
    let r = radius * mean_edge_length(mesh);
    let centres: Vec<[f64; 3]> = (0..count)
        .map(|_| mesh.positions[rng.random_range(0..mesh.n_verts())])
        .collect();
    let faces = mesh
        .faces
        .iter()
        .filter(|f| {
            let c = centroid(mesh, f);
            centres.iter().all(|&x| norm(sub(c, x)) > r)
        })
        .copied()
        .collect();
    Mesh::new(mesh.positions.clone(), faces)
}

fn centroid(mesh: &Mesh, f: &[u32; 3]) -> [f64; 3] {
    let p = f.map(|v| mesh.positions[v as usize]);
    [0, 1, 2].map(|d| (p[0][d] + p[1][d] + p[2][d]) / 3.0)
}

/// Scales every coordinate by `factor` about the origin.
pub fn scaled(mesh: &Mesh, factor: f64) -> Mesh {
    let mut out = mesh.clone();
    for p in &mut out.positions {
        *p = p.map(|x| x * factor);
    }
    out
}

/// Local scaling: around a random vertex `c`, `p ↦ c + (p − c)(1 + (factor − 1) w)` with the
/// smooth weight `w = (1 − (d/R)²)²` for `d = |p − c| < R`, `R = radius ×` the bounding-box
/// diagonal.
pub fn local_scaling(mesh: &Mesh, factor: f64, radius: f64, seed: u64) -> Mesh {
    let mut rng = StdRng::seed_from_u64(seed);
    let c = mesh.positions[rng.random_range(0..mesh.n_verts())];
    let (lo, hi) = mesh.positions.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|d| lo[d].min(p[d])),
                [0, 1, 2].map(|d| hi[d].max(p[d])),
            )
        },
    );
    let big_r = radius * norm(sub(hi, lo));
    let mut out = mesh.clone();
    for p in &mut out.positions {
        let d = norm(sub(*p, c));
        if d < big_r {
            let w = (1.0 - (d / big_r).powi(2)).powi(2);
            let s = 1.0 + (factor - 1.0) * w;
            *p = [0, 1, 2].map(|k| c[k] + (p[k] - c[k]) * s);
        }
    }
    out
}

/// Topological shortcuts: `count` times, a random vertex `a` is joined by two triangles to
/// the vertex `b` within 5 h (Euclidean) that is farthest from it along the surface, when
/// that is at least 4× the Euclidean distance (a bridge between parts that touch in space).
/// Returns the mesh and the shortcuts made `(a, b)`.
pub fn shortcuts(mesh: &Mesh, count: usize, seed: u64) -> (Mesh, Vec<(u32, u32)>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let h = mean_edge_length(mesh);
    let graph = EdgeGraph::new(mesh);
    let mut faces = mesh.faces.clone();
    let mut made = Vec::new();
    for _ in 0..count * 20 {
        if made.len() == count {
            break;
        }
        let a = rng.random_range(0..mesh.n_verts());
        let d = dijkstra(&graph, &[a as u32]);
        let pa = mesh.positions[a];
        let best = (0..mesh.n_verts())
            .filter(|&b| {
                let e = norm(sub(mesh.positions[b], pa));
                e < 5.0 * h && d[b].is_finite() && d[b] > 4.0 * e.max(h)
            })
            .max_by(|&x, &y| d[x].total_cmp(&d[y]));
        let Some(b) = best else { continue };
        let (Some(&(an, _)), Some(&(bn, _))) =
            (graph.neighbours(a).first(), graph.neighbours(b).first())
        else {
            continue;
        };
        faces.push([a as u32, b as u32, an]);
        faces.push([b as u32, bn, an]);
        made.push((a as u32, b as u32));
    }
    (Mesh::new(mesh.positions.clone(), faces), made)
}

/// Resampling: each face is split at its centroid into three with probability `fraction`
/// (the mesh stays conforming); new vertices are appended after the source's.
pub fn resampled(mesh: &Mesh, fraction: f64, seed: u64) -> Mesh {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut positions = mesh.positions.clone();
    let mut faces = Vec::with_capacity(mesh.faces.len() * 2);
    for f in &mesh.faces {
        if rng.random::<f64>() < fraction {
            let c = positions.len() as u32;
            positions.push(centroid(mesh, f));
            faces.extend([[f[0], f[1], c], [f[1], f[2], c], [f[2], f[0], c]]);
        } else {
            faces.push(*f);
        }
    }
    Mesh::new(positions, faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::icosphere;

    #[test]
    fn perturbations_keep_source_vertices_and_are_seeded() {
        let m = icosphere(3);
        let n = m.n_verts();
        let a = gaussian_noise(&m, 0.2, 7);
        assert_eq!(a.positions, gaussian_noise(&m, 0.2, 7).positions);
        assert_ne!(a.positions, gaussian_noise(&m, 0.2, 8).positions);
        let moved: f64 = a
            .positions
            .iter()
            .zip(&m.positions)
            .map(|(p, q)| norm(sub(*p, *q)))
            .sum::<f64>()
            / n as f64;
        // E|N(0, σ²I₃)| = σ·2√(2/π) ≈ 1.6 σ.
        let s = 0.2 * mean_edge_length(&m);
        assert!(
            (moved / s - 1.596).abs() < 0.15,
            "mean move {moved} for σ {s}"
        );
        let holes = micro_holes(&m, 5, 1.5, 1);
        assert!(holes.n_faces() < m.n_faces() && holes.n_verts() == n);
        let r = resampled(&m, 0.5, 3);
        assert_eq!(&r.positions[..n], &m.positions[..]);
        assert!(r.n_verts() > n && (r.area() - m.area()).abs() < 1e-9 * m.area());
        let sc = scaled(&m, 2.0);
        assert!((sc.area() - 4.0 * m.area()).abs() < 1e-9 * m.area());
        let l = local_scaling(&m, 1.5, 0.3, 2);
        assert!(l.area() > m.area());
    }
}

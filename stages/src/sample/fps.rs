//! Farthest-point sampling: from a seeded start, repeatedly add the vertex farthest from the
//! samples so far (Eldar et al. 1997). Under the biharmonic distance the samples gather at
//! the shape's extremities first (paper §III-G, "selection of surface points").

use serde::{Deserialize, Serialize};

use crate::bdm::Embedding;
use crate::geodesic::{EdgeGraph, HeatGeodesics, HeatOptions};
use crate::mesh::Mesh;

/// The distance FPS works with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SampleDistance {
    /// Biharmonic distance from the embedding (the paper's choice).
    #[default]
    Biharmonic,
    /// Shortest paths along edges.
    Dijkstra,
    /// Heat-method geodesics (two solves per sample).
    Heat,
}

/// Parameters of `sample`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SampleOptions {
    /// Samples to draw (clamped to the vertex count).
    pub n_sample: usize,
    /// The distance.
    pub distance: SampleDistance,
    /// Chooses the start vertex: `seed mod n_verts`.
    pub seed: u64,
}

impl Default for SampleOptions {
    fn default() -> Self {
        Self {
            n_sample: 100,
            distance: SampleDistance::Biharmonic,
            seed: 0,
        }
    }
}

/// The samples of one mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Samples {
    /// Vertex ids, in the order drawn, `(n_sample,)`.
    pub vertices: Vec<u32>,
    /// The distance used.
    pub distance: SampleDistance,
    /// Covering radius after the last sample: the largest distance of any vertex to its
    /// nearest sample (in the units of `distance`).
    pub radius: f64,
}

/// Sampling failed.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    /// The geodesic set-up failed.
    #[error("heat-method set-up failed: {0}")]
    Heat(String),
    /// Nothing to sample.
    #[error("cannot sample an empty mesh")]
    Empty,
}

/// Draws `opts.n_sample` farthest-point samples. `mesh` is used by the geodesic distances,
/// `emb` by the biharmonic one.
///
/// # Errors
/// An empty mesh, or a failed heat-method factorization.
pub fn farthest_point_sampling(
    mesh: &Mesh,
    emb: &Embedding,
    opts: &SampleOptions,
    par: faer::Par,
) -> Result<Samples, SampleError> {
    let n = mesh.n_verts().min(emb.n_verts);
    if n == 0 {
        return Err(SampleError::Empty);
    }
    let m = opts.n_sample.clamp(1, n);
    let start = (opts.seed % n as u64) as usize;
    let mut nearest = vec![f64::INFINITY; n];
    let mut vertices = Vec::with_capacity(m);
    let graph = matches!(opts.distance, SampleDistance::Dijkstra).then(|| EdgeGraph::new(mesh));
    let heat = match opts.distance {
        SampleDistance::Heat => Some(
            HeatGeodesics::new(mesh, &HeatOptions::default(), par)
                .map_err(|e| SampleError::Heat(e.to_string()))?,
        ),
        _ => None,
    };
    let add = |v: usize, nearest: &mut Vec<f64>| match opts.distance {
        SampleDistance::Biharmonic => emb.relax_nearest(v, nearest),
        SampleDistance::Dijkstra => graph.as_ref().map_or((), |g| g.relax_from(v, nearest)),
        SampleDistance::Heat => {
            if let Some(h) = &heat {
                let d = h.distances(&[v as u32]).pop().unwrap_or_default();
                nearest.iter_mut().zip(d).for_each(|(a, b)| *a = a.min(b));
            }
        }
    };
    let mut v = start;
    loop {
        vertices.push(v as u32);
        add(v, &mut nearest);
        let (far, _) = crate::bdm::argmax(&nearest);
        if vertices.len() == m {
            break;
        }
        v = far;
    }
    let radius = nearest.iter().copied().fold(0.0, f64::max);
    Ok(Samples {
        vertices,
        distance: opts.distance,
        radius,
    })
}

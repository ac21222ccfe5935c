//! The dense part of ZoomOut (`zoomout.rs`): from a chosen selection run on the samples, the
//! samples' run on to `k_final`, the map on every vertex, and the dense iterations at the sizes
//! `dense_sizes` with their priors (orthogonal or involutive `C`, Laplacian-commutativity
//! damping). One call per refined start; [`super::start::dense_map`] chooses among them.

use rayon::prelude::*;

use super::fit::{apply_rows, apply_rows_f32, nearest_involution, nearest_orthogonal, RowFitter};
use super::nn::{descend_f32, gather_rows, nearest_rows};
use super::orient::{orientation_residual, OrientationOps};
use super::orientation::reversed_fraction;
use super::zoomout::{
    clamped_sizes, dedup, take_rows, to_f32, zoomout_on_samples, Candidate, DenseMap, PairSense,
    ZoomOutOptions, KEEPS,
};
use crate::bdm::Embedding;
use crate::eigs::Spectrum;
use crate::geodesic::EdgeGraph;
use crate::mesh::Mesh;

/// Vertex normals `(n_verts,)` and the samples' triangles, for `orientation::reversed_fraction`.
pub(super) type OrientationTests<'a> = (&'a [[f64; 3]], &'a [Option<[u32; 2]>]);

/// What every refinement of one seed shares.
#[derive(Clone, Copy)]
pub(super) struct Refine<'a> {
    /// The mesh (positions for the orientation tests and the tears, edges for the searches).
    pub mesh: &'a Mesh,
    /// Its spectrum: `evecs` `(n_verts, k)` column-major, M-orthonormal.
    pub spec: &'a Spectrum,
    /// Biharmonic embedding, for the samples' selection criteria.
    pub emb: &'a Embedding,
    /// Lumped vertex areas, `(n_verts,)`: the dense fits' weights.
    pub mass: &'a [f64],
    /// The iterations' samples, sorted vertex indices (the seed pairs' vertices among them).
    pub samples: &'a [u32],
    /// Area-weighted vertex normals `(n_verts,)` and the samples' triangles
    /// (`orientation::sample_triangles`), for a reflection's seeds (`None` for a turn's).
    pub triangles: Option<OrientationTests<'a>>,
    /// The mesh's edge graph, for the greedy searches.
    pub graph: &'a EdgeGraph,
    /// The seed pairs `[x, x′]`, read as `sense` says.
    pub pairs: &'a [[u32; 2]],
    /// Swap (a reflection's pairs) or directed (a turn's).
    pub sense: PairSense,
    /// Orientation operators at `k_final` or more, when the term is on (`opts.orient > 0`).
    pub ops: Option<&'a OrientationOps>,
    /// ZoomOut's parameters.
    pub opts: &'a ZoomOutOptions,
}

/// The dense map from the selection run `chosen`, whose `C` is at size `k_chosen`; what was
/// done is appended to `notes` (the returned map's own `notes` are empty).
pub(super) fn refine(
    ctx: &Refine<'_>,
    chosen: Candidate,
    k_chosen: usize,
    notes: &mut Vec<String>,
) -> DenseMap {
    let Refine {
        mesh,
        spec,
        emb,
        mass,
        samples,
        triangles,
        graph,
        pairs,
        sense,
        ops,
        opts,
    } = *ctx;
    let directed = sense == PairSense::Directed;
    let n = spec.n_verts;
    let phi = &spec.evecs;
    let kf = opts.k_final.clamp(1, spec.k);
    let step = opts.step.max(1);
    let t0 = std::time::Instant::now();
    let term = ops.zip(chosen.orient).map(|(t, o)| (t, opts.orient, o));
    if let Some((t, weight, o)) = term {
        notes.push(format!(
            "orientation term {weight} ({o:?}): residual {:.3} at size {k_chosen}",
            orientation_residual(t, &chosen.c, k_chosen.min(t.k), o)
        ));
    }
    let Candidate { c, t_s, .. } = zoomout_on_samples(
        spec, emb, samples, pairs, sense, chosen.c, k_chosen, kf, step, term,
    );
    tracing::debug!(
        seconds = t0.elapsed().as_secs_f64(),
        "zoomout to k_final on samples"
    );
    // A map that keeps the orientation is a rotation, an involution only if a half turn:
    // the projection on involutions is for reflections.
    let involution = opts.orthogonal && opts.involution && !directed && {
        let (normals, tri) = triangles.expect("a reflection's seeds have the orientation tests");
        let r = reversed_fraction(mesh, normals, samples, tri, &t_s);
        if r < KEEPS {
            notes.push(format!(
                "the sample map keeps the orientation (reverses {r:.2} of the sample \
                 triangles): a rotation, so C is projected on the orthogonal matrices, not \
                 the involutions"
            ));
        }
        r >= KEEPS
    };
    let t0 = std::time::Instant::now();
    let x_all = gather_rows(phi, n, kf, None);
    let mut map: Vec<u32> = if n <= opts.exact_max {
        notes.push("exact final search".into());
        nearest_rows(&apply_rows(&x_all, &c, kf), &x_all, kf)
    } else {
        notes.push("final search by greedy descent from sample images".into());
        let label = graph.voronoi(samples);
        // In single precision, as the dense iterations below (see `descend_f32`).
        let x32 = to_f32(&x_all);
        let y = apply_rows_f32(&x32, kf, &to_f32(&c), kf);
        (0..n)
            .into_par_iter()
            .map(|v| {
                let starts: Vec<u32> = std::iter::once(v as u32)
                    .chain(graph.neighbours(v).iter().map(|&(w, _)| w))
                    .filter_map(|w| {
                        let l = label[w as usize];
                        (l != u32::MAX).then(|| samples[t_s[l as usize] as usize])
                    })
                    .collect();
                descend_f32(graph, &x32, kf, &y[v * kf..(v + 1) * kf], &dedup(starts))
            })
            .collect()
    };
    tracing::debug!(seconds = t0.elapsed().as_secs_f64(), "zoomout final search");
    let t0 = std::time::Instant::now();
    drop(x_all);
    // Dense iterations at the sizes of `dense_sizes`: the map moves by a few edges at most per
    // iteration, so each search is a greedy descent from the previous images of the vertex
    // and of its neighbours. `C` is fitted at each size on the leading columns of the largest
    // size's rows (`RowFitter::fit_leading`, `2 n k²` flops): it is the leading block of the
    // largest fit (`ΦᵀMΦ = I`: the normal equations are diagonal when the weights are the
    // lumped mass the eigenvectors are orthonormal in), at a fraction of its cost.
    let sizes = clamped_sizes(&opts.dense_sizes, kf, spec.k);
    let kr = sizes.iter().copied().max().unwrap_or(kf);
    let x_r = gather_rows(phi, n, kr, None);
    let fitter = RowFitter::new(&x_r, mass, kr);
    // The searches' copy of the basis, in single precision (see `descend_f32`); each size's
    // queries and searches read its leading `k` columns in place.
    let x32_r = to_f32(&x_r);
    for &k in &sizes {
        let mut c = fitter.fit_leading(&map, k);
        if opts.commute > 0.0 {
            let lk = spec.evals[k - 1].abs().max(f64::MIN_POSITIVE);
            for j in 0..k {
                for i in 0..k {
                    let d = (spec.evals[i] - spec.evals[j]) / lk;
                    c[j * k + i] /= 1.0 + opts.commute * d * d;
                }
            }
        }
        if involution {
            c = nearest_involution(&c, k);
        } else if opts.orthogonal {
            c = nearest_orthogonal(&c, k);
        }
        let y = apply_rows_f32(&x32_r, kr, &to_f32(&c), k);
        let prev = map;
        map = (0..n)
            .into_par_iter()
            .map(|v| {
                let starts: Vec<u32> = std::iter::once(prev[v])
                    .chain(graph.neighbours(v).iter().map(|&(w, _)| prev[w as usize]))
                    .collect();
                descend_f32(graph, &x32_r, kr, &y[v * k..(v + 1) * k], &dedup(starts))
            })
            .collect();
    }
    notes.push(format!(
        "dense iterations at sizes {sizes:?}{}{}",
        match (involution, opts.orthogonal) {
            (true, _) => ", C projected on the orthogonal involutions",
            (false, true) => ", C orthogonalized",
            (false, false) => "",
        },
        if opts.commute > 0.0 {
            format!(", Laplacian-commutativity damping {}", opts.commute)
        } else {
            String::new()
        }
    ));
    tracing::debug!(
        seconds = t0.elapsed().as_secs_f64(),
        "zoomout dense iterations"
    );
    let fixed = map
        .iter()
        .enumerate()
        .filter(|&(v, &t)| v as u32 == t)
        .count();
    if fixed * 2 > n {
        notes.push(format!(
            "warning: the map fixes {fixed} of {n} vertices (near identity)"
        ));
    }
    let fmap = fitter.fit(take_rows(&x_r, kr, &map));
    DenseMap {
        map,
        fmap,
        k: kr,
        notes: Vec::new(),
    }
}

//! `sample`: farthest-point samples (biharmonic by default, or geodesic).

use super::checks::ensure;
use crate::bdm::Embedding;
use crate::sample::{farthest_point_sampling, SampleOptions, Samples};
use crate::stage::{LoadedMesh, ParamsError, StageCtx, StageError};

stage!(
    /// The `sample` stage.
    SampleStage(SampleOptions) = "sample" v 1, [mesh: Mesh, embedding: Embedding] ->
    samples: Samples, check, compute,
    "farthest-point samples, seeded; distance Biharmonic (default), Dijkstra or Heat"
);

fn check(opts: &mut SampleOptions) -> Result<(), ParamsError> {
    ensure("n_sample", opts.n_sample >= 2, "must be at least 2")
}

/// `emb`: `(n_verts, k)` biharmonic coordinates, the distance FPS follows by default.
fn compute(
    opts: &SampleOptions,
    mesh: &LoadedMesh,
    emb: &Embedding,
    cx: &StageCtx<'_>,
) -> Result<Samples, StageError> {
    farthest_point_sampling(&mesh.mesh, emb, opts, cx.par).map_err(StageError::numerics)
}

//! `sample`: farthest-point samples (biharmonic by default, or geodesic).

use crate::input;
use crate::sample::{farthest_point_sampling, SampleOptions};
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

/// The `sample` stage.
pub struct SampleStage {
    opts: SampleOptions,
}

impl Stage for SampleStage {
    const KIND: &'static str = "sample";
    const VERSION: u32 = 1;
    const DOC: &'static str =
        "farthest-point samples, seeded; distance Biharmonic (default), Dijkstra or Heat";
    const INPUTS: &'static [Port] = &[
        Port::new("mesh", ArtifactKind::Mesh),
        Port::new("embedding", ArtifactKind::Embedding),
    ];
    const OUTPUTS: &'static [Port] = &[Port::new("samples", ArtifactKind::Samples)];
    type Params = SampleOptions;

    fn new(opts: SampleOptions) -> Result<Self, ParamsError> {
        if opts.n_sample < 2 {
            return Err(ParamsError::invalid("n_sample", "must be at least 2"));
        }
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let mesh = input!(inputs, 0, Mesh, "mesh");
        let emb = input!(inputs, 1, Embedding, "embedding");
        let s = farthest_point_sampling(&mesh.mesh, emb, &self.opts, cx.par)
            .map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Samples(s)])
    }
}

//! `fmap`: one functional map and dense vertex map per voted symmetry.

use crate::fmap::{symmetry_maps, FmapOptions};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

/// The `fmap` stage.
pub struct FmapStage {
    opts: FmapOptions,
}

impl Stage for FmapStage {
    const KIND: &'static str = "fmap";
    const VERSION: u32 = 6;
    const DOC: &'static str =
        "functional map per symmetry (least squares + ZoomOut for the global one, grown regions for partial ones)";
    const INPUTS: &'static [Port] = &[
        Port::new("mesh", ArtifactKind::Mesh),
        Port::new("spectrum", ArtifactKind::Spectrum),
        Port::new("embedding", ArtifactKind::Embedding),
        Port::new("votes", ArtifactKind::Votes),
    ];
    const OUTPUTS: &'static [Port] = &[Port::new("symmetries", ArtifactKind::Symmetries)];
    type Params = FmapOptions;

    fn new(opts: FmapOptions) -> Result<Self, ParamsError> {
        let z = &opts.zoomout;
        if z.k_init.is_empty() || z.k_init.iter().any(|&k| k == 0 || k > z.k_final) || z.step == 0 {
            return Err(ParamsError::invalid(
                "zoomout",
                "needs a non-empty k_init list with 1 ≤ k_init ≤ k_final, and step ≥ 1",
            ));
        }
        if opts.partial.growth <= 1.0 || opts.partial.r0 <= 0.0 {
            return Err(ParamsError::invalid(
                "partial",
                "needs growth > 1 and r0 > 0",
            ));
        }
        if opts.partial_k == 0 {
            return Err(ParamsError::invalid("partial_k", "must be at least 1"));
        }
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let mesh = input!(inputs, 0, Mesh, "mesh");
        let spec = input!(inputs, 1, Spectrum, "spectrum");
        let emb = input!(inputs, 2, Embedding, "embedding");
        let votes = input!(inputs, 3, Votes, "votes");
        if spec.n_verts != mesh.mesh.n_verts() || emb.n_verts != spec.n_verts {
            return Err(StageError::Numerics(format!(
                "inputs disagree: mesh {} vertices, spectrum {}, embedding {}",
                mesh.mesh.n_verts(),
                spec.n_verts,
                emb.n_verts
            )));
        }
        cx.check_cancelled()?;
        let s = symmetry_maps(&mesh.mesh, spec, emb, votes, &self.opts);
        Ok(vec![Artifact::Symmetries(s)])
    }
}

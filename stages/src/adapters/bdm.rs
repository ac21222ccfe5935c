//! `bdm`: the biharmonic embedding of a spectrum.

use crate::bdm::{biharmonic_embedding, BdmOptions};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

/// The `bdm` stage.
pub struct BdmStage {
    opts: BdmOptions,
}

impl Stage for BdmStage {
    const KIND: &'static str = "bdm";
    const VERSION: u32 = 1;
    const DOC: &'static str =
        "biharmonic distance embedding φ_k/λ_k (Lipman et al. 2010); distances on demand";
    const INPUTS: &'static [Port] = &[Port::new("spectrum", ArtifactKind::Spectrum)];
    const OUTPUTS: &'static [Port] = &[Port::new("embedding", ArtifactKind::Embedding)];
    type Params = BdmOptions;

    fn new(opts: BdmOptions) -> Result<Self, ParamsError> {
        if opts.k == Some(0) {
            return Err(ParamsError::invalid(
                "k",
                "must be at least 2 (or absent: all)",
            ));
        }
        if !(opts.zero_tol >= 0.0 && opts.zero_tol < 1.0) {
            return Err(ParamsError::invalid("zero_tol", "must be in [0, 1)"));
        }
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let spec = input!(inputs, 0, Spectrum, "spectrum");
        let e = biharmonic_embedding(spec, &self.opts)
            .map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Embedding(e)])
    }
}

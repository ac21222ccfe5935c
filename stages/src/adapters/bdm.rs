//! `bdm`: the biharmonic embedding of a spectrum.

use super::checks::tolerance;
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
        if matches!(opts.k, Some(k) if k < 2) {
            return Err(ParamsError::invalid(
                "k",
                "must be at least 2 (or absent: all)",
            ));
        }
        tolerance("zero_tol", opts.zero_tol)?;
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let spec = input!(inputs, 0, Spectrum, "spectrum");
        let e = biharmonic_embedding(spec, &self.opts)
            .map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Embedding(e)])
    }
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_each_spoil_is_refused, Spoil};
    use super::BdmStage;
    use crate::bdm::BdmOptions;

    #[test]
    fn every_bad_value_is_refused_and_the_defaults_pass() {
        let bad: [Spoil<BdmOptions>; 2] = [
            ("k", |o| o.k = Some(1)),
            ("zero_tol", |o| o.zero_tol = f64::NAN),
        ];
        assert_each_spoil_is_refused::<BdmStage>(&bad);
    }
}

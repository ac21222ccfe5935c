//! `wks` and its swappable alternative `hks`: per-vertex signatures with the same ports.

use crate::descriptors::{hks, wks, HksOptions, WksOptions};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

const INPUTS: &[Port] = &[Port::new("spectrum", ArtifactKind::Spectrum)];
const OUTPUTS: &[Port] = &[Port::new("descriptor", ArtifactKind::Descriptor)];

/// The `wks` stage.
pub struct WksStage {
    opts: WksOptions,
}

impl Stage for WksStage {
    const KIND: &'static str = "wks";
    const VERSION: u32 = 1;
    const DOC: &'static str = "wave kernel signature (Aubry et al. 2011), log-energy grid";
    const INPUTS: &'static [Port] = INPUTS;
    const OUTPUTS: &'static [Port] = OUTPUTS;
    type Params = WksOptions;

    fn new(opts: WksOptions) -> Result<Self, ParamsError> {
        if opts.n_energies == 0 {
            return Err(ParamsError::invalid("n_energies", "must be at least 1"));
        }
        if !(opts.variance > 0.0 && opts.variance.is_finite()) {
            return Err(ParamsError::invalid("variance", "must be > 0"));
        }
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let spec = input!(inputs, 0, Spectrum, "spectrum");
        let d = wks(spec, &self.opts).map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Descriptor(d)])
    }
}

/// The `hks` stage.
pub struct HksStage {
    opts: HksOptions,
}

impl Stage for HksStage {
    const KIND: &'static str = "hks";
    const VERSION: u32 = 1;
    const DOC: &'static str =
        "heat kernel signature (Sun et al. 2009), log-spaced times; a drop-in for wks";
    const INPUTS: &'static [Port] = INPUTS;
    const OUTPUTS: &'static [Port] = OUTPUTS;
    type Params = HksOptions;

    fn new(opts: HksOptions) -> Result<Self, ParamsError> {
        if opts.n_times == 0 {
            return Err(ParamsError::invalid("n_times", "must be at least 1"));
        }
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let spec = input!(inputs, 0, Spectrum, "spectrum");
        let d = hks(spec, &self.opts).map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Descriptor(d)])
    }
}

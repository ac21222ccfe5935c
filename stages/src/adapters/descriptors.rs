//! `wks` and its swappable alternative `hks`: per-vertex signatures with the same ports.

use super::checks::{above, tolerance};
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
        above("variance", opts.variance, 0.0)?;
        tolerance("zero_tol", opts.zero_tol)?;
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
        tolerance("zero_tol", opts.zero_tol)?;
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let spec = input!(inputs, 0, Spectrum, "spectrum");
        let d = hks(spec, &self.opts).map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Descriptor(d)])
    }
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_each_spoil_is_refused, Spoil};
    use super::{HksStage, WksStage};
    use crate::descriptors::{HksOptions, WksOptions};

    #[test]
    fn every_bad_value_is_refused_and_the_defaults_pass() {
        let wks: [Spoil<WksOptions>; 4] = [
            ("n_energies", |o| o.n_energies = 0),
            ("variance", |o| o.variance = f64::INFINITY),
            ("zero_tol", |o| o.zero_tol = f64::NAN),
            ("zero_tol", |o| o.zero_tol = -1e-9),
        ];
        assert_each_spoil_is_refused::<WksStage>(&wks);
        let hks: [Spoil<HksOptions>; 2] = [
            ("n_times", |o| o.n_times = 0),
            ("zero_tol", |o| o.zero_tol = 1.0),
        ];
        assert_each_spoil_is_refused::<HksStage>(&hks);
    }
}

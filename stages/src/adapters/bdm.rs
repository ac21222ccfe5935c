//! `bdm`: the biharmonic embedding of a spectrum.

use super::checks::{ensure, tolerance};
use crate::bdm::{biharmonic_embedding, BdmOptions, Embedding};
use crate::eigs::Spectrum;
use crate::stage::{ParamsError, StageCtx, StageError};

stage!(
    /// The `bdm` stage.
    BdmStage(BdmOptions) = "bdm" v 1, [spectrum: Spectrum] -> embedding: Embedding, check, compute,
    "biharmonic distance embedding φ_k/λ_k (Lipman et al. 2010); distances on demand"
);

fn check(opts: &mut BdmOptions) -> Result<(), ParamsError> {
    let k_ok = !matches!(opts.k, Some(k) if k < 2);
    ensure("k", k_ok, "must be at least 2 (or absent: all)")?;
    tolerance("zero_tol", opts.zero_tol)
}

fn compute(opts: &BdmOptions, spec: &Spectrum, _: &StageCtx<'_>) -> Result<Embedding, StageError> {
    biharmonic_embedding(spec, opts).map_err(StageError::numerics)
}

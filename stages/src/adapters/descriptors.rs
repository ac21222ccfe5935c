//! `wks` and its swappable alternative `hks`: per-vertex signatures with the same ports.

use super::checks::{above, ensure, tolerance};
use crate::descriptors::{hks, wks, Descriptor, HksOptions, WksOptions};
use crate::eigs::Spectrum;
use crate::stage::{ParamsError, StageCtx, StageError};

stage!(
    /// The `wks` stage.
    WksStage(WksOptions) = "wks" v 1, [spectrum: Spectrum] -> descriptor: Descriptor,
    check_wks, compute_wks, "wave kernel signature (Aubry et al. 2011), log-energy grid"
);

fn check_wks(opts: &mut WksOptions) -> Result<(), ParamsError> {
    ensure("n_energies", opts.n_energies >= 1, "must be at least 1")?;
    above("variance", opts.variance, 0.0)?;
    check_k(opts.k)?;
    tolerance("zero_tol", opts.zero_tol)
}

stage!(
    /// The `hks` stage.
    HksStage(HksOptions) = "hks" v 1, [spectrum: Spectrum] -> descriptor: Descriptor,
    check_hks, compute_hks,
    "heat kernel signature (Sun et al. 2009), log-spaced times; a drop-in for wks"
);

fn check_hks(opts: &mut HksOptions) -> Result<(), ParamsError> {
    ensure("n_times", opts.n_times >= 1, "must be at least 1")?;
    check_k(opts.k)?;
    tolerance("zero_tol", opts.zero_tol)
}

/// A descriptor needs two distinct non-zero eigenvalues at least: `k ≥ 3` (the constant mode
/// counts).
fn check_k(k: Option<usize>) -> Result<(), ParamsError> {
    let ok = !matches!(k, Some(k) if k < 3);
    ensure("k", ok, "must be at least 3 (or absent: all)")
}

fn compute_wks(o: &WksOptions, s: &Spectrum, _: &StageCtx<'_>) -> Result<Descriptor, StageError> {
    wks(s, o).map_err(StageError::numerics)
}

fn compute_hks(o: &HksOptions, s: &Spectrum, _: &StageCtx<'_>) -> Result<Descriptor, StageError> {
    hks(s, o).map_err(StageError::numerics)
}

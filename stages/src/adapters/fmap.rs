//! `fmap`: one functional map and dense vertex map per voted symmetry.

use super::checks::{above, ensure, non_negative, share};
use crate::bdm::Embedding;
use crate::eigs::Spectrum;
use crate::fmap::{symmetry_maps, FmapOptions, Symmetries};
use crate::stage::{LoadedMesh, ParamsError, StageCtx, StageError};
use crate::vote::Votes;

stage!(
    /// The `fmap` stage.
    FmapStage(FmapOptions) = "fmap" v 25,
    [mesh: Mesh, spectrum: Spectrum, embedding: Embedding, votes: Votes] -> symmetries: Symmetries,
    check, compute,
    "functional map per symmetry (least squares + ZoomOut for the global one, grown regions for partial ones)"
);

fn check(opts: &mut FmapOptions) -> Result<(), ParamsError> {
    let z = &opts.zoomout;
    if z.k_init.is_empty() || z.k_init.iter().any(|&k| k == 0 || k > z.k_final) || z.step == 0 {
        return Err(ParamsError::invalid(
            "zoomout",
            "needs a non-empty k_init list with 1 ≤ k_init ≤ k_final, and step ≥ 1",
        ));
    }
    for (field, x) in [
        ("zoomout.switch_margin", z.switch_margin),
        ("zoomout.mu", z.mu),
        ("zoomout.prefer_reflection", z.prefer_reflection),
        ("zoomout.commute", z.commute),
        ("zoomout.orient", z.orient),
        ("zoomout.tear", z.tear),
        ("zoomout.same_start", z.same_start),
        ("partial_mu", opts.partial_mu),
        ("promote_ratio", opts.promote_ratio),
        ("pre_drop", opts.pre_drop),
    ] {
        non_negative(field, x)?;
    }
    let p = &opts.partial;
    above("partial.growth", p.growth, 1.0)?;
    above("partial.r0", p.r0, 0.0)?;
    above("partial.max_distortion", p.max_distortion, 0.0)?;
    share("promote_coverage", opts.promote_coverage)?;
    share("zoomout.tear_distortion", z.tear_distortion)?;
    share("zoomout.flip_own_side", z.flip_own_side)?;
    non_negative("zoomout.flip_distortion", z.flip_distortion)?;
    ensure("zoomout.samples", z.samples >= 1, "must be at least 1")?;
    let pairs = "must be at least 2 (distortion is measured on pairs)";
    ensure("partial.probe", p.probe >= 2, pairs)?;
    ensure("partial_k", opts.partial_k >= 1, "must be at least 1")?;
    let seeds = opts.extrinsic_seeds;
    let planes = format!("must be 0 to 3 (a shape has three principal planes), got {seeds}");
    ensure("extrinsic_seeds", seeds <= 3, &planes)?;
    let seeds = opts.unsure_seeds;
    let planes = format!("must be 0 to 3 (a shape has three principal planes), got {seeds}");
    ensure("unsure_seeds", seeds <= 3, &planes)
}

/// The inputs are checked to be of one mesh: a pipeline that wires two items' artifacts
/// together is refused here, not mapped.
fn compute(
    opts: &FmapOptions,
    mesh: &LoadedMesh,
    spec: &Spectrum,
    emb: &Embedding,
    votes: &Votes,
    cx: &StageCtx<'_>,
) -> Result<Symmetries, StageError> {
    if spec.n_verts != mesh.mesh.n_verts() || emb.n_verts != spec.n_verts {
        return Err(StageError::Numerics(format!(
            "inputs disagree: mesh {} vertices, spectrum {}, embedding {}",
            mesh.mesh.n_verts(),
            spec.n_verts,
            emb.n_verts
        )));
    }
    cx.check_cancelled()?;
    Ok(symmetry_maps(&mesh.mesh, spec, emb, votes, opts))
}

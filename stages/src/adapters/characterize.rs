//! `characterize`: off-diagonality scores, the symmetry space and its clusters, distortion and
//! coverage of each symmetry.

use super::checks::{ensure, non_negative, share};
use crate::bdm::Embedding;
use crate::characterize::{characterize, CharacterizeOptions, SymmetryReport};
use crate::fmap::Symmetries;
use crate::stage::{LoadedMesh, ParamsError, StageCtx, StageError};

stage!(
    /// The `characterize` stage.
    CharacterizeStage(CharacterizeOptions) = "characterize" v 13,
    [mesh: Mesh, embedding: Embedding, symmetries: Symmetries] -> report: Report, check, compute,
    "off-diagonality ⟨W,|C|⟩/Σ|C| per symmetry, 1-D symmetry space clusters, distortion, coverage, confidence"
);

fn check(opts: &mut CharacterizeOptions) -> Result<(), ParamsError> {
    // An infinite gap is meaningful: every symmetry in one cluster.
    ensure("cluster_gap", opts.cluster_gap >= 0.0, "must be ≥ 0")?;
    ensure(
        "distortion_probes",
        opts.distortion_probes >= 2,
        "must be at least 2",
    )?;
    non_negative("fixed_radius", opts.fixed_radius)?;
    share("max_fixed", opts.max_fixed)?;
    // An infinite factor is meaningful: every map about as isometric, involution decides.
    ensure(
        "near_distortion",
        opts.near_distortion >= 1.0,
        "must be ≥ 1 (a map is within any factor ≥ 1 of the least distortion it sets)",
    )?;
    share("repeat_agreement", opts.repeat_agreement)?;
    non_negative("confidence_margin", opts.confidence_margin)?;
    non_negative("own_side_far", opts.own_side_far)?;
    non_negative("own_side_merge", opts.own_side_merge)?;
    share("max_own_side", opts.max_own_side)
}

/// The report numbers vertices as the source file does (loading may have dropped some).
fn compute(
    opts: &CharacterizeOptions,
    mesh: &LoadedMesh,
    emb: &Embedding,
    syms: &Symmetries,
    _: &StageCtx<'_>,
) -> Result<SymmetryReport, StageError> {
    let mut r = characterize(&mesh.mesh, emb, syms, opts);
    r.set_source_numbering(mesh.report.source_vertices, &mesh.report.kept_vertices);
    Ok(r)
}

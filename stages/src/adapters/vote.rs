//! `vote`: correspondence-space voting over the samples.

use super::checks::{above, ensure, fraction, share, tolerance};
use crate::bdm::Embedding;
use crate::descriptors::Descriptor;
use crate::sample::Samples;
use crate::stage::{ParamsError, StageCtx, StageError};
use crate::vote::{vote, VoteOptions, Votes};

stage!(
    /// The `vote` stage.
    VoteStage(VoteOptions) = "vote" v 4,
    [embedding: Embedding, descriptor: Descriptor, samples: Samples] -> votes: Votes,
    check, compute,
    "correspondence-space voting: WKS-alike sample pairs kept by biharmonic distance support, grouped per symmetry"
);

fn check(opts: &mut VoteOptions) -> Result<(), ParamsError> {
    for (field, x) in [
        ("eps", opts.eps),
        ("min_support", opts.min_support),
        ("consistency", opts.consistency),
        ("link_radius", opts.link_radius),
        ("extremity_radius", opts.extremity_radius),
        ("global_agreement", opts.global_agreement),
    ] {
        fraction(field, x)?;
    }
    tolerance("min_separation", opts.min_separation)?;
    let counts = opts.per_sample >= 1 && opts.max_symmetries >= 1 && opts.min_pairs >= 2;
    let rule = "per_sample and max_symmetries must be ≥ 1 and min_pairs ≥ 2";
    ensure("per_sample", counts, rule)?;
    above(
        "partial_descriptor_factor",
        opts.partial_descriptor_factor,
        0.0,
    )?;
    above("reach", opts.reach, 0.0)?;
    above("descriptor_threshold", opts.descriptor_threshold, 0.0)?;
    share("merge_global", opts.merge_global)?;
    share("second_global", opts.second_global)
}

/// A batch item with no symmetry is no error, but it is said.
fn compute(
    opts: &VoteOptions,
    emb: &Embedding,
    desc: &Descriptor,
    samples: &Samples,
    _: &StageCtx<'_>,
) -> Result<Votes, StageError> {
    let v = vote(emb, desc, &samples.vertices, opts).map_err(StageError::numerics)?;
    if v.groups.is_empty() {
        let (candidates, min_pairs) = (v.candidates.len(), opts.min_pairs);
        tracing::warn!(
            candidates,
            "vote found no symmetry (no group of {min_pairs}+ consistent pairs)"
        );
    }
    Ok(v)
}

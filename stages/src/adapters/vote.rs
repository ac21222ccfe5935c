//! `vote`: correspondence-space voting over the samples.

use super::checks::{above, fraction, share, tolerance};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};
use crate::vote::{vote, VoteOptions};

/// The `vote` stage.
pub struct VoteStage {
    opts: VoteOptions,
}

impl Stage for VoteStage {
    const KIND: &'static str = "vote";
    const VERSION: u32 = 3;
    const DOC: &'static str =
        "correspondence-space voting: WKS-alike sample pairs kept by biharmonic distance support, grouped per symmetry";
    const INPUTS: &'static [Port] = &[
        Port::new("embedding", ArtifactKind::Embedding),
        Port::new("descriptor", ArtifactKind::Descriptor),
        Port::new("samples", ArtifactKind::Samples),
    ];
    const OUTPUTS: &'static [Port] = &[Port::new("votes", ArtifactKind::Votes)];
    type Params = VoteOptions;

    fn new(opts: VoteOptions) -> Result<Self, ParamsError> {
        fraction("eps", opts.eps)?;
        fraction("min_support", opts.min_support)?;
        fraction("consistency", opts.consistency)?;
        fraction("link_radius", opts.link_radius)?;
        tolerance("min_separation", opts.min_separation)?;
        if opts.per_sample == 0 || opts.max_symmetries == 0 || opts.min_pairs < 2 {
            return Err(ParamsError::invalid(
                "per_sample",
                "per_sample and max_symmetries must be ≥ 1 and min_pairs ≥ 2",
            ));
        }
        fraction("extremity_radius", opts.extremity_radius)?;
        fraction("global_agreement", opts.global_agreement)?;
        above(
            "partial_descriptor_factor",
            opts.partial_descriptor_factor,
            0.0,
        )?;
        above("reach", opts.reach, 0.0)?;
        above("descriptor_threshold", opts.descriptor_threshold, 0.0)?;
        share("merge_global", opts.merge_global)?;
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let emb = input!(inputs, 0, Embedding, "embedding");
        let desc = input!(inputs, 1, Descriptor, "descriptor");
        let samples = input!(inputs, 2, Samples, "samples");
        let v = vote(emb, desc, &samples.vertices, &self.opts)
            .map_err(|e| StageError::Numerics(e.to_string()))?;
        if v.groups.is_empty() {
            tracing::warn!(
                candidates = v.candidates.len(),
                "vote found no symmetry (no group of at least {} consistent pairs)",
                self.opts.min_pairs
            );
        }
        Ok(vec![Artifact::Votes(v)])
    }
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_each_spoil_is_refused, Spoil};
    use super::VoteStage;
    use crate::vote::VoteOptions;

    #[test]
    fn every_bad_value_is_refused_and_the_defaults_pass() {
        let bad: [Spoil<VoteOptions>; 8] = [
            ("eps", |o| o.eps = 0.0),
            ("min_support", |o| o.min_support = f64::NAN),
            ("min_separation", |o| o.min_separation = 1.0),
            ("per_sample", |o| o.min_pairs = 1),
            ("partial_descriptor_factor", |o| {
                o.partial_descriptor_factor = f64::INFINITY
            }),
            ("reach", |o| o.reach = f64::NAN),
            ("descriptor_threshold", |o| {
                o.descriptor_threshold = f64::INFINITY
            }),
            ("merge_global", |o| o.merge_global = -0.1),
        ];
        assert_each_spoil_is_refused::<VoteStage>(&bad);
    }
}

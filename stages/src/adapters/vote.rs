//! `vote`: correspondence-space voting over the samples.

use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};
use crate::vote::{vote, VoteOptions};

/// The `vote` stage.
pub struct VoteStage {
    opts: VoteOptions,
}

fn fraction(field: &'static str, x: f64) -> Result<(), ParamsError> {
    if x > 0.0 && x <= 1.0 {
        Ok(())
    } else {
        Err(ParamsError::invalid(
            field,
            format!("must be in (0, 1], got {x}"),
        ))
    }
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
        if !(opts.min_separation >= 0.0 && opts.min_separation < 1.0) {
            return Err(ParamsError::invalid("min_separation", "must be in [0, 1)"));
        }
        if opts.per_sample == 0 || opts.max_symmetries == 0 || opts.min_pairs < 2 {
            return Err(ParamsError::invalid(
                "per_sample",
                "per_sample and max_symmetries must be ≥ 1 and min_pairs ≥ 2",
            ));
        }
        fraction("extremity_radius", opts.extremity_radius)?;
        fraction("global_agreement", opts.global_agreement)?;
        if !(opts.partial_descriptor_factor > 0.0) || !(opts.reach > 0.0) {
            return Err(ParamsError::invalid(
                "partial_descriptor_factor",
                "partial_descriptor_factor and reach must be > 0",
            ));
        }
        if !(opts.descriptor_threshold > 0.0) {
            return Err(ParamsError::invalid("descriptor_threshold", "must be > 0"));
        }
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

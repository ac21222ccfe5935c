//! `characterize`: off-diagonality scores, the symmetry space and its clusters, distortion and
//! coverage of each symmetry.

use super::checks::{non_negative, share};
use crate::characterize::{characterize, CharacterizeOptions};
use crate::input;
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

/// The `characterize` stage.
pub struct CharacterizeStage {
    opts: CharacterizeOptions,
}

impl Stage for CharacterizeStage {
    const KIND: &'static str = "characterize";
    const VERSION: u32 = 5;
    const DOC: &'static str =
        "off-diagonality ⟨W,|C|⟩/Σ|C| per symmetry, 1-D symmetry space clusters, distortion, coverage";
    const INPUTS: &'static [Port] = &[
        Port::new("mesh", ArtifactKind::Mesh),
        Port::new("embedding", ArtifactKind::Embedding),
        Port::new("symmetries", ArtifactKind::Symmetries),
    ];
    const OUTPUTS: &'static [Port] = &[Port::new("report", ArtifactKind::Report)];
    type Params = CharacterizeOptions;

    fn new(opts: CharacterizeOptions) -> Result<Self, ParamsError> {
        // An infinite gap is meaningful: every symmetry in one cluster.
        if !(opts.cluster_gap >= 0.0) {
            return Err(ParamsError::invalid("cluster_gap", "must be ≥ 0"));
        }
        if opts.distortion_probes < 2 {
            return Err(ParamsError::invalid(
                "distortion_probes",
                "must be at least 2",
            ));
        }
        non_negative("fixed_radius", opts.fixed_radius)?;
        share("max_fixed", opts.max_fixed)?;
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let mesh = input!(inputs, 0, Mesh, "mesh");
        let emb = input!(inputs, 1, Embedding, "embedding");
        let syms = input!(inputs, 2, Symmetries, "symmetries");
        let mut r = characterize(&mesh.mesh, emb, syms, &self.opts);
        r.set_source_numbering(mesh.report.source_vertices, &mesh.report.kept_vertices);
        Ok(vec![Artifact::Report(r)])
    }
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_each_spoil_is_refused, Spoil};
    use super::CharacterizeStage;
    use crate::characterize::CharacterizeOptions;

    #[test]
    fn every_bad_value_is_refused_and_the_defaults_pass() {
        let bad: [Spoil<CharacterizeOptions>; 4] = [
            ("cluster_gap", |o| o.cluster_gap = -1.0),
            ("distortion_probes", |o| o.distortion_probes = 1),
            ("fixed_radius", |o| o.fixed_radius = f64::INFINITY),
            ("max_fixed", |o| o.max_fixed = f64::NAN),
        ];
        assert_each_spoil_is_refused::<CharacterizeStage>(&bad);
    }
}

//! `characterize`: off-diagonality scores, the symmetry space and its clusters, distortion and
//! coverage of each symmetry.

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
        if !(opts.cluster_gap >= 0.0) {
            return Err(ParamsError::invalid("cluster_gap", "must be ≥ 0"));
        }
        if opts.distortion_probes < 2 {
            return Err(ParamsError::invalid(
                "distortion_probes",
                "must be at least 2",
            ));
        }
        if !(opts.fixed_radius >= 0.0) || !(0.0..=1.0).contains(&opts.max_fixed) {
            return Err(ParamsError::invalid(
                "fixed_radius",
                "fixed_radius must be ≥ 0 and max_fixed in [0, 1]",
            ));
        }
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

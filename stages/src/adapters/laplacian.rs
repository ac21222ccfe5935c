//! `laplacian`: cotangent stiffness and mass of a mesh.

use crate::input;
use crate::laplacian::{cotan_laplacian, LaplacianOptions};
use crate::stage::{Artifact, ArtifactKind, ParamsError, Port, Stage, StageCtx, StageError};

/// The `laplacian` stage.
pub struct LaplacianStage {
    opts: LaplacianOptions,
}

impl Stage for LaplacianStage {
    const KIND: &'static str = "laplacian";
    const VERSION: u32 = 1;
    const DOC: &'static str =
        "cotangent stiffness L (positive semidefinite) and lumped or Voronoi mass M";
    const INPUTS: &'static [Port] = &[Port::new("mesh", ArtifactKind::Mesh)];
    const OUTPUTS: &'static [Port] = &[Port::new("operators", ArtifactKind::Operators)];
    type Params = LaplacianOptions;

    fn new(opts: LaplacianOptions) -> Result<Self, ParamsError> {
        Ok(Self { opts })
    }

    fn run(&self, inputs: &[&Artifact], _cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let mesh = input!(inputs, 0, Mesh, "mesh");
        let ops = cotan_laplacian(&mesh.mesh, &self.opts)
            .map_err(|e| StageError::Numerics(e.to_string()))?;
        Ok(vec![Artifact::Operators(ops)])
    }
}

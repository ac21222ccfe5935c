//! `laplacian`: cotangent stiffness and mass of a mesh.

use crate::laplacian::{cotan_laplacian, LaplacianOptions, Operators};
use crate::stage::{LoadedMesh, ParamsError, StageCtx, StageError};

stage!(
    /// The `laplacian` stage.
    LaplacianStage(LaplacianOptions) = "laplacian" v 1, [mesh: Mesh] -> operators: Operators,
    check, compute,
    "cotangent stiffness L (positive semidefinite) and lumped or Voronoi mass M"
);

/// Every value of the options is valid (an enum and a flag).
fn check(_: &mut LaplacianOptions) -> Result<(), ParamsError> {
    Ok(())
}

fn compute(
    opts: &LaplacianOptions,
    mesh: &LoadedMesh,
    _: &StageCtx<'_>,
) -> Result<Operators, StageError> {
    cotan_laplacian(&mesh.mesh, opts).map_err(StageError::numerics)
}

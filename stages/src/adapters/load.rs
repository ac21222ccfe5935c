//! `load`: reads (or generates) one item's mesh and cleans it.

use serde::{Deserialize, Serialize};

use crate::mesh::{clean, parse_mesh_bytes, CleanOptions, ComponentPolicy};
use crate::shapes::builtin;
use crate::stage::{
    Artifact, ArtifactKind, ItemSource, LoadedMesh, ParamsError, Port, Stage, StageCtx, StageError,
};

/// Parameters of `load`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadParams {
    /// Connected components: `Largest` (default) keeps the largest, `Error` refuses.
    pub components: ComponentPolicy,
    /// Degenerate-face threshold (scale-free; default 1e-12), see `CleanOptions`.
    pub degenerate_ratio: Option<f64>,
}

/// The `load` stage.
pub struct LoadStage {
    opts: CleanOptions,
}

impl Stage for LoadStage {
    const KIND: &'static str = "load";
    const VERSION: u32 = 1;
    const DOC: &'static str = "read a mesh file (.off/.obj/.ply) or a built-in shape, and clean it";
    const INPUTS: &'static [Port] = &[];
    const OUTPUTS: &'static [Port] = &[Port::new("mesh", ArtifactKind::Mesh)];
    type Params = LoadParams;

    fn new(p: LoadParams) -> Result<Self, ParamsError> {
        let mut opts = CleanOptions {
            components: p.components,
            ..Default::default()
        };
        if let Some(r) = p.degenerate_ratio {
            if !(0.0..1.0).contains(&r) {
                return Err(ParamsError::invalid(
                    "degenerate_ratio",
                    "must be in [0, 1)",
                ));
            }
            opts.degenerate_ratio = r;
        }
        Ok(Self { opts })
    }

    fn run(&self, _inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let num = |e: crate::mesh::MeshError| StageError::Numerics(e.to_string());
        let (name, raw) = match cx.source {
            Some(ItemSource::File { path, bytes }) => {
                (path.clone(), parse_mesh_bytes(path, bytes).map_err(num)?)
            }
            Some(ItemSource::Builtin(spec)) => (spec.clone(), builtin(spec).map_err(num)?.mesh),
            None => return Err(StageError::Numerics("load has no item source".into())),
        };
        let (mesh, report) = clean(&raw, &name, &self.opts).map_err(num)?;
        Ok(vec![Artifact::Mesh(LoadedMesh { mesh, report })])
    }
}

//! `load`: reads (or generates) one item's mesh and cleans it.

use serde::{Deserialize, Serialize};

use crate::mesh::{clean, parse_mesh_bytes, peek_counts, CleanOptions, ComponentPolicy};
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
    /// Largest vertex count accepted (default 5 000 000), checked against the file's header
    /// before parsing: the default pipeline needs about 11 KiB per vertex.
    pub max_vertices: Option<u64>,
    /// Largest face count accepted (default 10 000 000), as `max_vertices`.
    pub max_faces: Option<u64>,
}

/// Default `max_vertices`.
pub const MAX_VERTICES: u64 = 5_000_000;
/// Default `max_faces`.
pub const MAX_FACES: u64 = 10_000_000;

/// The `load` stage.
pub struct LoadStage {
    opts: CleanOptions,
    max_vertices: u64,
    max_faces: u64,
}

impl LoadStage {
    fn check(&self, name: &str, verts: u64, faces: u64) -> Result<(), StageError> {
        for (what, count, max, param) in [
            ("vertices", verts, self.max_vertices, "max_vertices"),
            ("faces", faces, self.max_faces, "max_faces"),
        ] {
            if count > max {
                return Err(StageError::Numerics(format!(
                    "{name}: {count} {what}, more than the limit {param} = {max} \
                     (raise it with --set <load node>.{param}=N if the machine has the memory)"
                )));
            }
        }
        Ok(())
    }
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
        Ok(Self {
            opts,
            max_vertices: p.max_vertices.unwrap_or(MAX_VERTICES),
            max_faces: p.max_faces.unwrap_or(MAX_FACES),
        })
    }

    fn run(&self, _inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        let num = |e: crate::mesh::MeshError| StageError::Numerics(e.to_string());
        let (name, raw) = match cx.source {
            Some(ItemSource::File { path, bytes }) => {
                if let Some((v, f)) = peek_counts(path, bytes) {
                    self.check(path, v, f)?;
                }
                let mesh = parse_mesh_bytes(path, bytes).map_err(num)?;
                self.check(path, mesh.n_verts() as u64, mesh.n_faces() as u64)?;
                (path.clone(), mesh)
            }
            Some(ItemSource::Builtin(spec)) => {
                let mesh = builtin(spec).map_err(num)?.mesh;
                self.check(spec, mesh.n_verts() as u64, mesh.n_faces() as u64)?;
                (spec.clone(), mesh)
            }
            None => return Err(StageError::Numerics("load has no item source".into())),
        };
        let (mesh, report) = clean(&raw, &name, &self.opts).map_err(num)?;
        Ok(vec![Artifact::Mesh(LoadedMesh { mesh, report })])
    }
}

//! Resolving a mesh argument (a file or `builtin:NAME[:ARG]`) into a cleaned mesh.

use std::path::Path;

use symflow_stages::mesh::{
    clean, read_mesh, CleanOptions, Mesh, MeshError, MeshReport, ReadOptions,
};
use symflow_stages::shapes::builtin;

/// A loaded, cleaned mesh with what loading found.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The argument as given.
    pub name: String,
    /// The cleaned mesh.
    pub mesh: Mesh,
    /// The checks' report.
    pub report: MeshReport,
}

/// Is `arg` a built-in shape name?
pub fn is_builtin(arg: &str) -> bool {
    arg.starts_with("builtin:")
}

/// Reads (or generates) and cleans the mesh named by `arg`.
///
/// # Errors
/// Reading or cleaning errors, naming the file and line.
pub fn load_mesh(
    arg: &str,
    read: &ReadOptions,
    clean_opts: &CleanOptions,
) -> Result<Loaded, MeshError> {
    let raw = if is_builtin(arg) {
        builtin(arg)?.mesh
    } else {
        read_mesh(Path::new(arg), read)?
    };
    let (mesh, report) = clean(&raw, arg, clean_opts)?;
    Ok(Loaded {
        name: arg.to_string(),
        mesh,
        report,
    })
}

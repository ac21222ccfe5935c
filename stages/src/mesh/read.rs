//! Reading a mesh file by its extension, with the file-size limit checked before reading.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::{MeshError, MeshErrorKind};
use super::{parse_obj, parse_off, parse_ply, Mesh};

/// Limits applied while reading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReadOptions {
    /// Largest file accepted, in bytes (default 2 GiB).
    pub max_file_bytes: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            max_file_bytes: 2 << 30,
        }
    }
}

/// The formats [`read_mesh`] understands, by lowercase extension.
pub const MESH_EXTENSIONS: &[&str] = &["off", "obj", "ply"];

/// Reads `.off`, `.obj` or `.ply` from `path`.
///
/// # Errors
/// See [`MeshErrorKind`]; every error names the file (and the line in text formats).
pub fn read_mesh(path: &Path, opts: &ReadOptions) -> Result<Mesh, MeshError> {
    let name = path.display().to_string();
    let io = |e: std::io::Error| MeshError::new(&name, None, MeshErrorKind::Io(e));
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > opts.max_file_bytes {
        return Err(MeshError::new(
            &name,
            None,
            MeshErrorKind::FileTooLarge {
                size,
                max: opts.max_file_bytes,
            },
        ));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    parse_mesh_bytes(&name, &bytes)
}

/// Parses mesh bytes, choosing the format by the extension of `name`.
///
/// # Errors
/// As [`read_mesh`]; text formats must be UTF-8.
pub fn parse_mesh_bytes(name: &str, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let ext = Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let text = || {
        std::str::from_utf8(bytes).map_err(|e| {
            MeshError::new(
                name,
                None,
                MeshErrorKind::Syntax(format!("the file is not UTF-8 text ({e})")),
            )
        })
    };
    match ext.as_str() {
        "off" => parse_off(name, text()?),
        "obj" => parse_obj(name, text()?),
        "ply" => parse_ply(name, bytes),
        other => Err(MeshError::new(
            name,
            None,
            MeshErrorKind::UnsupportedFormat(other.to_string()),
        )),
    }
}

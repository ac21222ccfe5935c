//! Errors of mesh reading and cleaning: each names the source, the line where there is one,
//! and what is wrong.

use std::fmt;

/// A mesh could not be read or cleaned.
///
/// Displays as `source:line: problem` (the line only for text formats), e.g.
/// `cat0.off:17: face 3 refers to vertex 9, but the file has 8 vertices`.
#[derive(Debug, thiserror::Error)]
pub struct MeshError {
    /// The file path, or a name such as `builtin:creature`.
    pub source_name: String,
    /// 1-based line number in text formats, where the problem is on one line.
    pub line: Option<usize>,
    /// What is wrong.
    #[source]
    pub kind: MeshErrorKind,
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.source_name, line, self.kind),
            None => write!(f, "{}: {}", self.source_name, self.kind),
        }
    }
}

impl MeshError {
    /// Creates an error about `source_name`, optionally at a 1-based `line`.
    pub fn new(source_name: impl Into<String>, line: Option<usize>, kind: MeshErrorKind) -> Self {
        Self {
            source_name: source_name.into(),
            line,
            kind,
        }
    }
}

/// The problem behind a [`MeshError`].
#[derive(Debug, thiserror::Error)]
pub enum MeshErrorKind {
    /// The file could not be opened or read.
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    /// The extension names no format we read.
    #[error("unsupported mesh format `{0}` (supported: .off, .obj, .ply)")]
    UnsupportedFormat(String),
    /// The file is larger than `max_file_bytes`.
    #[error("the file has {size} bytes, more than max_file_bytes = {max}")]
    FileTooLarge {
        /// File size in bytes.
        size: u64,
        /// The limit in bytes.
        max: u64,
    },
    /// Malformed text or header.
    #[error("{0}")]
    Syntax(String),
    /// Header counts need more bytes than the file has (checked before allocating).
    #[error(
        "the header declares {vertices} vertices and {faces} faces, which need at least {needed} \
         bytes, but the file has only {size}"
    )]
    CountsExceedFile {
        /// Declared vertex count.
        vertices: u64,
        /// Declared face count.
        faces: u64,
        /// Minimum bytes such counts need.
        needed: u64,
        /// Actual file size.
        size: u64,
    },
    /// The content ends before the declared counts are met.
    #[error("the file ends after {found} of the {expected} declared {what}")]
    Truncated {
        /// `vertices` or `faces`.
        what: &'static str,
        /// Declared count.
        expected: u64,
        /// Count actually present.
        found: u64,
    },
    /// More content than the header declares.
    #[error("unexpected data after the {faces} declared faces")]
    TrailingData {
        /// Declared face count.
        faces: u64,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but the file has {n_verts} vertices")]
    IndexOutOfRange {
        /// 0-based face number in the file.
        face: u64,
        /// The offending index as written (OBJ: 1-based or negative).
        index: i64,
        /// Vertices in the file.
        n_verts: u64,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate ({value})")]
    NonFinite {
        /// 0-based vertex number.
        vertex: u64,
        /// The value as parsed.
        value: f64,
    },
    /// A face with fewer than three corners.
    #[error("face {face} has {corners} corners; a face needs at least 3")]
    FaceTooSmall {
        /// 0-based face number.
        face: u64,
        /// Corners given.
        corners: u64,
    },
    /// Too many vertices or faces for 32-bit indices or for a limit.
    #[error("{what} count {count} exceeds the limit of {max}")]
    TooMany {
        /// `vertices` or `faces`.
        what: &'static str,
        /// The count.
        count: u64,
        /// The limit.
        max: u64,
    },
    /// Nothing is left to compute on.
    #[error("the mesh has no usable faces{0}")]
    NoFaces(String),
    /// Several components under `components: error`.
    #[error(
        "the mesh has {0} connected components and the component policy is `error` \
         (use `largest` to keep the largest one)"
    )]
    Components(usize),
}

//! Meshes: the type, the OFF/OBJ/PLY readers, and the checks and repairs applied on load.

mod check;
mod error;
mod obj;
mod off;
mod peek;
pub mod perturb;
mod ply;
mod read;
mod text;
mod types;
mod write;

pub use check::{clean, CleanOptions, ComponentPolicy};
pub(crate) use check::{genus, UnionFind};
pub use error::{MeshError, MeshErrorKind};
pub use obj::parse_obj;
pub use off::parse_off;
pub use peek::peek_counts;
pub use ply::{parse_ply, parse_ply_coloured};
pub use read::{parse_mesh_bytes, read_mesh, ReadOptions, MESH_EXTENSIONS};
pub(crate) use types::{cross, dot, norm, sub};
pub use types::{distance, Mesh, MeshReport};
pub use write::{write_off, write_ply_coloured};

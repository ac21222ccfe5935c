//! Errors of operator assembly.

/// The operators could not be assembled.
#[derive(Debug, thiserror::Error)]
pub enum LaplacianError {
    /// A vertex has no area (it touches only degenerate faces, or none).
    #[error("vertex {vertex} has zero mass (no incident face with area); clean the mesh first")]
    ZeroMass {
        /// 0-based vertex.
        vertex: usize,
    },
    /// The total area is zero or not finite.
    #[error("the mesh has total area {0}, cannot normalize")]
    BadArea(f64),
    /// A face refers to a missing vertex.
    #[error("face {face} refers to vertex {vertex}, but the mesh has {n_verts} vertices")]
    BadIndex {
        /// 0-based face.
        face: usize,
        /// The vertex index.
        vertex: u32,
        /// Vertex count.
        n_verts: usize,
    },
}

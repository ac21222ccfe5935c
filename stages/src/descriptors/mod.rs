//! Point descriptors from the spectrum: the wave kernel signature and the heat kernel
//! signature, both `(n_verts, dim)` row-major, invariant to eigenvector signs and vertex order.

mod hks;
mod signature;
mod wks;

pub use hks::{hks, HksOptions};
pub use signature::{relative_l1, Descriptor, DescriptorError};
pub use wks::{wks, WksOptions};

//! Transformation-space mapping (paper §III-H): one functional map per voted symmetry, with
//! its dense vertex map.

mod arms;
mod dense;
mod extrinsic;
mod fit;
mod flip;
mod nn;
mod orient;
mod orientation;
mod partial;
pub(crate) mod rotations;
mod seeded;
mod start;
mod symmetries;
mod tear;
mod zoomout;

pub use arms::{arm_cycle, seed_distortion, turn_pairs, ArmCycle};
pub use extrinsic::{mirror_seeds, MirrorSeed};
pub use fit::{apply_rows, fit_map, fit_rows, nearest_involution, nearest_orthogonal, RowFitter};
pub use nn::{descend, descend_f32, gather_rows, nearest_rows};
pub use orient::{
    closer_sense, fit_oriented, orientation_ops, orientation_residual, Orient, OrientationOps,
};
pub use orientation::{
    reversed_area_fraction, reversed_fraction, sample_triangles, vertex_normals,
};
pub(crate) use partial::probes;
pub use partial::{distortion, partial_map, PartialMap, PartialOptions, PartialRegion};
pub use rotations::{compose, return_error, rotation_order};
pub use start::{dense_map, global_map, refine_start, select_start, Seed, Start};
pub use symmetries::{
    agreement, symmetry_maps, vertex_areas, FmapOptions, Origin, Symmetries, SymmetryKind,
    SymmetryMap, SAME_MAP,
};
pub use tear::{torn_fraction, TEAR_LENGTH};
pub use zoomout::{euclidean_fps, DenseMap, PairSense, ZoomOutOptions};

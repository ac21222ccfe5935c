//! Built-in shapes, generated in code, for the demo and the tests (no files shipped).

mod builtin;
mod creature;
mod primitives;
mod star;
mod surface_nets;

pub use builtin::{builtin, Builtin, BUILTIN_NAMES};
pub use creature::{creature, creature_sdf, Creature, Leg, PartialMap, LEG_REGION_Y};
pub use primitives::{capsule, icosphere, square_patch, torus};
pub use star::{star, Star, ARM_PHASE, STAR_SPACING};

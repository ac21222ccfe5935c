//! The pipeline engine: spec (RON as written) → plan (checked DAG) → exec (threads, channels),
//! with the registry of stage kinds in one place.

pub mod claims;
pub mod exec;
pub mod feed;
pub mod items;
pub mod manifest;
pub mod memory;
pub mod outputs;
pub mod plan;
pub mod registry;
pub mod shard;
pub mod spec;

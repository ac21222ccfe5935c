//! The fuzz targets' bodies, each target one call. They live in `symflow::fuzzing`, so that
//! a crash found by `cargo fuzz` replays as a plain call in the test suite, which also runs
//! them on bounded mutants and on the kept corpus (`fuzz/grown/`).

pub use symflow::fuzzing::{checkpoint, mesh, pipeline, profile};

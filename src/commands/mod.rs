//! The subcommands.

pub mod bench_eigs;
pub mod bench_engine;
pub mod cache;
pub mod eigs;
pub mod export;
pub mod outputs;
pub mod run;

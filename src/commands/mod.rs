//! The subcommands.

pub mod bench_eigs;
pub mod cache;
pub mod eigs;
pub mod run;

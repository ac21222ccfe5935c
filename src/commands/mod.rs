//! The subcommands.

pub mod bench_eigs;
pub mod eigs;
pub mod run;

//! The subcommands.

pub mod bench_compare;
pub mod bench_eigs;
pub mod bench_engine;
pub mod bench_paper;
pub mod bench_pipeline;
pub mod bench_render;
pub mod bench_shards;
pub mod cache;
pub mod eigs;
pub mod eval;
pub mod export;
pub mod merge;
pub mod report;
pub mod run;

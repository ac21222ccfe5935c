//! symflow's integration tests: one binary (one link step).

mod accuracy;
mod bench;
mod cli;
mod degenerate;
mod detection;
mod engine;
mod eval;
mod export;
mod faults;
mod flips;
mod hardening;
mod loaders;
mod memory;
mod mutation;
mod operators;
mod partial;
mod report;
mod rotations;
mod scale;
mod shared_data;
mod spectra;
mod support;

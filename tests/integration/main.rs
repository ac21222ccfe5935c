//! symflow's integration tests: one binary (one link step).

mod accuracy;
mod cli;
mod detection;
mod engine;
mod eval;
mod loaders;
mod operators;
mod shared_data;
mod spectra;
mod support;

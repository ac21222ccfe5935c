//! symflow's engine and command-line tool. The numerics live in `symflow-stages`; this crate
//! resolves inputs, runs commands, measures, and writes outputs.

pub mod commands;
pub mod engine;
pub mod eval;
pub mod fuzzing;
pub mod input;
pub mod npy;
pub mod profile;
pub mod progress;
pub mod provenance;
pub mod report;
pub mod rss;
pub mod store;
pub mod usage;

pub use symflow_stages as stages;

/// Exit codes of the `symflow` binary.
pub mod exit {
    /// Success.
    pub const OK: i32 = 0;
    /// A run failed (an input could not be processed, a solver did not converge, …).
    pub const FAILURE: i32 = 1;
    /// Bad usage: unknown flags, invalid parameters, unreadable configuration.
    pub const USAGE: i32 = 2;
}

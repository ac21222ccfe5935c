//! Run profiles (`configs/*.ron`): runtime knobs that are never part of a cache key. Layering:
//! the embedded `configs/default.ron` → `--profile FILE` → command-line flags.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

/// The embedded default profile.
pub const DEFAULT_PROFILE: &str = include_str!("../configs/default.ron");

/// A run profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Profile {
    /// Items in flight at once.
    pub jobs: usize,
    /// Worker threads per node when the pipeline does not say; 0 means as many as `jobs`, so
    /// that every item in flight can be in the slowest stage at once.
    pub workers: usize,
    /// Checkpoint folder; `None` uses $SYMFLOW_CACHE, else $XDG_CACHE_HOME/symflow, else
    /// ~/.cache/symflow.
    pub cache_dir: Option<PathBuf>,
    /// Largest mesh file accepted, in bytes.
    pub max_file_bytes: u64,
    /// Memory budget in bytes for the items in flight (see `engine::memory`); `None`: no
    /// admission by memory, only `jobs`.
    pub max_memory: Option<u64>,
}

impl Default for Profile {
    /// The same values as `configs/default.ron` (a test keeps the two equal).
    fn default() -> Self {
        Self {
            jobs: 2,
            workers: 0,
            cache_dir: None,
            max_file_bytes: 2 << 30,
            max_memory: None,
        }
    }
}

impl Profile {
    /// The default profile, or `path` over it.
    ///
    /// # Errors
    /// An unreadable or invalid profile (with the RON position).
    pub fn load(path: Option<&Path>) -> anyhow::Result<Self> {
        let Some(path) = path else {
            return Ok(Self::default());
        };
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read profile {}", path.display()))?;
        Self::parse(&path.display().to_string(), &text)
            .map_err(|e| anyhow::anyhow!(crate::usage::PlanUsage(e)))
    }

    /// Parses a profile's text; the error is `name:line:col: what`. Never panics on hostile
    /// text (fuzzed).
    ///
    /// # Errors
    /// Invalid RON or fields.
    pub fn parse(name: &str, text: &str) -> Result<Self, String> {
        crate::engine::spec::ron_options()
            .from_str(text)
            .map_err(|e| {
                format!(
                    "{name}:{}:{}: {}",
                    e.span.start.line, e.span.start.col, e.code
                )
            })
    }

    /// Worker threads per node for `jobs` items in flight.
    pub fn workers_for(&self, jobs: usize) -> usize {
        if self.workers == 0 {
            jobs
        } else {
            self.workers
        }
    }

    /// The checkpoint folder: `flag`, else the profile's, else the per-user default.
    pub fn cache_dir(&self, flag: Option<&Path>) -> PathBuf {
        if let Some(f) = flag {
            return f.to_path_buf();
        }
        if let Some(d) = &self.cache_dir {
            return d.clone();
        }
        if let Some(d) = std::env::var_os("SYMFLOW_CACHE") {
            return PathBuf::from(d);
        }
        if let Some(d) = std::env::var_os("XDG_CACHE_HOME") {
            return PathBuf::from(d).join("symflow");
        }
        std::env::var_os("HOME").map_or_else(
            || PathBuf::from(".symflow-cache"),
            |h| PathBuf::from(h).join(".cache/symflow"),
        )
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn embedded_profile_equals_the_default() {
        let parsed: super::Profile = ron::from_str(super::DEFAULT_PROFILE).unwrap();
        assert_eq!(parsed, super::Profile::default());
    }
}

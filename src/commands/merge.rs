//! `symflow merge RUN_DIR`: gathers a sharded or claimed run's part manifests (see
//! [`crate::engine::manifest::merge`]).

use std::path::Path;

use crate::engine::manifest::{merge, ManifestError};
use crate::usage::PlanUsage;

/// Runs `symflow merge`; parts that do not belong together are a usage error (exit code 2).
///
/// # Errors
/// No parts, parts of different runs, missing shards or items, I/O errors.
pub fn run(run_dir: &Path, quiet: bool) -> anyhow::Result<()> {
    let merged = merge(run_dir).map_err(|e| match e {
        ManifestError::Mismatch { .. } | ManifestError::Read { .. } => {
            anyhow::anyhow!(PlanUsage(e.to_string()))
        }
        e => anyhow::Error::new(e),
    })?;
    if !quiet {
        eprintln!(
            "symflow: merged {} parts: {} items ({} failed), {} symmetries in the batch symmetry space; wrote run.json, trace.tsv, {}",
            merged.parts,
            merged.items,
            merged.failed,
            merged.symmetries,
            crate::engine::manifest::SPACE_JSON
        );
    }
    if merged.failed > 0 {
        anyhow::bail!(
            "{} items failed in their shards: rerun those shards (their failures are in run.json)",
            merged.failed
        );
    }
    Ok(())
}

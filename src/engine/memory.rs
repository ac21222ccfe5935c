//! Memory admission: an estimate of an item's peak memory from its mesh size, so that
//! `--max-memory` can hold items back instead of running the machine out of memory.
//!
//! The model is the default pipeline's (k = 100) measured peak resident memory: 331 MB at
//! 52 565 vertices (tosca_hires/michael0, `trace.tsv`), about 5.5 KiB per vertex above the base, dominated
//! by the eigensolver's factor and Krylov basis, the biharmonic embedding `(n, k)` and the
//! ZoomOut blocks; plus a 48 MiB base. It scales with k, so a pipeline with a much larger k
//! needs a proportionally smaller `--max-memory` margin.
//!
//! Per stage (michael0's process RSS after each node, `trace.tsv`): load 23 MB, laplacian
//! +32, eigs +186, wks +48, fmap +42, the rest under 1 MB. An item's stages run one after
//! another and keep their artifacts, so the item's estimate is the sum, which is what
//! admission reserves.

use symflow_stages::mesh::peek_counts;
use symflow_stages::shapes::builtin;
use symflow_stages::stage::ItemSource;

use super::exec::Item;

/// Bytes per vertex of the default pipeline's peak.
pub const BYTES_PER_VERTEX: u64 = 5632;
/// Bytes of the process before any item.
pub const BASE_BYTES: u64 = 48 << 20;

/// Estimated peak bytes of one item with `n_verts` vertices.
pub fn estimate_bytes(n_verts: u64) -> u64 {
    BASE_BYTES + n_verts * BYTES_PER_VERTEX
}

/// Vertex count of an item from its file header or its generated shape (`None` when the
/// header cannot be read: the load stage will report why).
pub fn item_vertices(item: &Item) -> Option<u64> {
    match &item.source {
        ItemSource::File { path, bytes } => peek_counts(path, bytes).map(|c| c.0),
        ItemSource::Builtin(spec) => builtin(spec).ok().map(|b| b.mesh.n_verts() as u64),
    }
}

/// Estimated peak bytes of each item (unknown sizes count as the base).
pub fn estimates(items: &[Item]) -> Vec<u64> {
    items
        .iter()
        .map(|i| estimate_bytes(item_vertices(i).unwrap_or(0)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_matches_the_measured_peak() {
        let mb = estimate_bytes(52_565) as f64 / 1e6;
        assert!((mb - 331.0).abs() < 0.15 * 331.0, "{mb} MB");
    }
}

//! Memory admission: an estimate of an item's peak memory from its mesh size, so that
//! `--max-memory` can hold items back instead of running the machine out of memory.
//!
//! The model is the default pipeline's (200 eigenpairs, 100 of them for the embedding)
//! peak resident memory, `BASE_BYTES + n_verts · BYTES_PER_VERTEX`, fitted (minimax of the
//! ratio) to the peaks `trace.tsv` records for 7 meshes of 5 k to 53 k vertices (the
//! built-in creature, torus:200 and icosphere:6, FAUST tr_reg_000, SCAPE mesh000, TOSCA
//! high-res cat0 and michael0) at `--threads 1` and `2`: the estimate is within 0.79–1.26 of
//! every measured peak. Per vertex it is dominated by the eigensolver's
//! factor and Krylov basis, the biharmonic embedding `(n, k)` and the functional-map stage,
//! whose working set grows with the number of global maps in flight (one per thread), which
//! is most of the spread. It scales with k, so a pipeline with a much larger k needs a
//! proportionally smaller `--max-memory` margin.
//!
//! `tests/integration/memory.rs` runs the default pipeline and bounds this estimate against
//! the measured peak both ways. An item's stages run one after another and keep their
//! artifacts, so the peak is the item's last stage's, which is what admission reserves.

use symflow_stages::mesh::peek_counts;
use symflow_stages::shapes::builtin;
use symflow_stages::stage::ItemSource;

use super::exec::Item;

/// Bytes per vertex of the default pipeline's peak (fitted, see the module doc).
pub const BYTES_PER_VERTEX: u64 = 45 << 8;
/// Bytes of the process and an item's fixed costs (fitted, see the module doc).
pub const BASE_BYTES: u64 = 76 << 20;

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

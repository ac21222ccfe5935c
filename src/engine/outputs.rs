//! What `symflow run` writes for each item, and how `eval`, `report` and `export` read it
//! back: the symmetry report (`symmetries.json`, `symmetry-<id>.map`, `fmap-<id>.txt`) and
//! small summaries of other sink artifacts. The run's own manifests are in
//! [`super::manifest`].

use std::io::Write as _;
use std::path::Path;
use std::sync::Arc;

use super::exec::Item;
use super::plan::Plan;
use crate::store::{write_atomic, Record};

use symflow_stages::characterize::SymmetryReport;
use symflow_stages::fmap::{Origin, SymmetryKind};
use symflow_stages::stage::Artifact;

/// Version of the `symmetries.json` schema.
pub const SYMMETRIES_SCHEMA: u32 = 1;

/// The `symmetries.json` document of `report` for mesh `mesh` (the item name) read from
/// `source` (a path or `builtin:NAME`). Vertex numbers (pairs, maps) are the source file's.
pub fn symmetries_json(mesh: &str, source: &str, report: &SymmetryReport) -> serde_json::Value {
    let syms: Vec<serde_json::Value> = report
        .symmetries
        .iter()
        .map(|s| {
            serde_json::json!({
                "id": s.id,
                "kind": match (s.kind, s.order) {
                    (SymmetryKind::Global, Some(_)) => "rotation",
                    (SymmetryKind::Global, None) => "global",
                    (SymmetryKind::Partial, _) => "partial",
                },
                "order": s.order,
                "origin": match s.origin {
                    Origin::Vote => "vote",
                    Origin::Extrinsic => "extrinsic",
                    Origin::Arms => "arms",
                    Origin::Composition => "composition",
                },
                "reversed": s.reversed,
                "displacement": s.displacement,
                "involution_error": s.involution_error,
                "closure_error": s.closure_error,
                "confidence": s.confidence,
                "margin": s.margin,
                "own_side": s.own_side,
                "support": s.support,
                "coverage": s.coverage,
                "distortion": s.distortion,
                "fixed": s.fixed,
                "offdiag_score": s.offdiag_score,
                "cluster": s.cluster,
                "k": s.k,
                "pairs": s.pairs.iter().map(|p| p.map(|v| report.source_index(v))).collect::<Vec<_>>(),
                "map_file": format!("symmetry-{}.map", s.id),
                "fmap_file": format!("fmap-{}.txt", s.id),
                "notes": s.notes,
            })
        })
        .collect();
    serde_json::json!({
        "schema": SYMMETRIES_SCHEMA,
        "mesh": mesh,
        "source": source,
        "n_vertices": report.source_vertices,
        "n_vertices_processed": report.n_vertices,
        "diameter": report.diameter,
        "symmetries": syms,
    })
}

/// Writes the report files of one item into `dir`; maps are written in the source file's
/// vertex numbering (−1 for vertices cleaning dropped).
pub fn write_report(
    dir: &Path,
    mesh: &str,
    source: &str,
    report: &SymmetryReport,
) -> std::io::Result<()> {
    let json = serde_json::to_vec_pretty(&symmetries_json(mesh, source, report))
        .map_err(std::io::Error::other)?;
    write_atomic(&dir.join("symmetries.json"), &json)?;
    for s in &report.symmetries {
        let mut map = Vec::with_capacity(s.map.len() * 6);
        for t in &report.map_in_source(&s.map) {
            writeln!(map, "{t}")?;
        }
        write_atomic(&dir.join(format!("symmetry-{}.map", s.id)), &map)?;
        write_atomic(
            &dir.join(format!("fmap-{}.txt", s.id)),
            fmap_text(&s.fmap, s.k).as_bytes(),
        )?;
    }
    Ok(())
}

/// `C` (`(k, k)` column-major) as text, one row per line.
pub fn fmap_text(c: &[f64], k: usize) -> String {
    let mut out = String::with_capacity(k * k * 12);
    for i in 0..k {
        let row: Vec<String> = (0..k).map(|j| format!("{:.9e}", c[j * k + i])).collect();
        out.push_str(&row.join(" "));
        out.push('\n');
    }
    out
}

/// Writes one sink artifact of node `id`, port `port`, into `dir`.
pub fn write_artifact(
    dir: &Path,
    item: &str,
    source: &str,
    id: &str,
    port: &str,
    artifact: &Artifact,
) -> std::io::Result<()> {
    let json = |v: serde_json::Value| serde_json::to_vec_pretty(&v).map_err(std::io::Error::other);
    let path = |ext: &str| dir.join(format!("{id}.{port}.{ext}"));
    match artifact {
        Artifact::Spectrum(s) => {
            let text: String = s.evals.iter().map(|l| format!("{l:.17e}\n")).collect();
            write_atomic(&path("eigenvalues.txt"), text.as_bytes())
        }
        Artifact::Mesh(m) => write_atomic(
            &path("report.json"),
            &serde_json::to_vec_pretty(&m.report).map_err(std::io::Error::other)?,
        ),
        Artifact::Operators(o) => write_atomic(
            &path("json"),
            &json(
                serde_json::json!({"n_verts": o.n_verts(), "nnz": o.stiffness.nnz(), "source_area": o.source_area, "mass_scale": o.mass_scale}),
            )?,
        ),
        Artifact::Embedding(e) => write_atomic(
            &path("json"),
            &json(
                serde_json::json!({"n_verts": e.n_verts, "dim": e.dim, "zero_modes": e.zero_modes, "diameter": e.diameter}),
            )?,
        ),
        Artifact::Descriptor(d) => write_atomic(
            &path("json"),
            &json(
                serde_json::json!({"kind": d.kind, "n_verts": d.n_verts, "dim": d.dim, "scales": d.scales}),
            )?,
        ),
        Artifact::Samples(s) => write_atomic(
            &path("json"),
            &json(
                serde_json::json!({"vertices": s.vertices, "distance": format!("{:?}", s.distance), "radius": s.radius}),
            )?,
        ),
        Artifact::Votes(v) => write_atomic(
            &path("json"),
            &json(
                serde_json::json!({"eps": v.eps, "diameter": v.diameter, "candidates": v.candidates.len(),
                "groups": v.groups.iter().map(|g| serde_json::json!({"global": g.global, "support": g.support, "pairs": g.pairs})).collect::<Vec<_>>()}),
            )?,
        ),
        Artifact::Symmetries(s) => write_atomic(
            &path("json"),
            &json(
                serde_json::json!({"n_verts": s.n_verts, "symmetries": s.maps.iter().map(|m| serde_json::json!({"kind": format!("{:?}", m.kind), "support": m.support, "k": m.k, "pairs": m.pairs, "notes": m.notes})).collect::<Vec<_>>()}),
            )?,
        ),
        Artifact::Report(r) => {
            warn_if_unsure(item, r);
            write_report(dir, item, source, r)
        }
    }
}

/// A warning on stderr when symmetry 0's confidence is below
/// [`symflow_stages::characterize::LOW_CONFIDENCE`].
fn warn_if_unsure(item: &str, r: &SymmetryReport) {
    use symflow_stages::characterize::LOW_CONFIDENCE;
    if let Some(s) = r
        .symmetries
        .first()
        .filter(|s| s.confidence < LOW_CONFIDENCE)
    {
        let margin = s
            .margin
            .map_or(String::new(), |m| format!(", margin to its rival {m:.2}"));
        tracing::warn!(
            "{item}: symmetry 0 has a low confidence {:.2} (< {LOW_CONFIDENCE}: distortion \
             {:.4}, closure error {:.4}{margin}); check it, or compare the other symmetries",
            s.confidence,
            s.distortion,
            s.closure_error
        );
    }
}

/// Writes the outputs of an item's sink nodes into `dir`.
pub fn write_item_outputs(
    dir: &Path,
    item: &Item,
    plan: &Plan,
    outputs: &[Option<Arc<Record>>],
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    crate::store::sweep_stale_temps(dir)?;
    for i in plan.sinks() {
        let Some(record) = &outputs[i] else { continue };
        let id = &plan.nodes[i].id;
        for (port, artifact) in plan.nodes[i].stage.outputs().iter().zip(&record.outputs) {
            write_artifact(dir, &item.name, &item.location(), id, port.name, artifact)?;
        }
    }
    Ok(())
}

/// An item folder's `symmetries.json` (schema 1).
///
/// # Errors
/// The file is missing (the item failed), not JSON, or of another schema: a message naming it.
pub fn read_symmetries(item_dir: &Path) -> Result<serde_json::Value, String> {
    let json_path = item_dir.join("symmetries.json");
    let text = std::fs::read_to_string(&json_path).map_err(|e| {
        format!(
            "cannot read {} (did the item fail?): {e}",
            json_path.display()
        )
    })?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not JSON: {e}", json_path.display()))?;
    if doc["schema"] != 1 {
        return Err(format!(
            "{}: schema {} (this symflow reads schema 1)",
            json_path.display(),
            doc["schema"]
        ));
    }
    Ok(doc)
}

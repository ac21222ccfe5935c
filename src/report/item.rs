//! One item of a run folder as the report draws it: its mesh (loaded again from the item's
//! source with the run's load params), its `symmetries.json` and each symmetry's vertex map
//! and functional map, with the maps carried from the source file's numbering to the loaded
//! mesh's.

use std::path::Path;

use symflow_stages::mesh::{Mesh, ReadOptions};

use crate::eval::{clean_options, read_symmetries};
use crate::input::load_mesh;

/// A symmetry of an item.
#[derive(Clone, Debug)]
pub struct SymmetryView {
    /// Its entry in `symmetries.json` (id, kind, scores, notes, …).
    pub json: serde_json::Value,
    /// `map[v]`: the image of loaded vertex `v`, `None` outside the symmetry's region.
    pub map: Vec<Option<u32>>,
    /// The functional map `(k, k)`, row-major, when its file reads.
    pub fmap: Option<Vec<Vec<f64>>>,
}

impl SymmetryView {
    /// `symmetries.json`'s `id`.
    pub fn id(&self) -> u64 {
        self.json["id"].as_u64().unwrap_or(0)
    }

    /// `global` or `partial`.
    pub fn kind(&self) -> &str {
        self.json["kind"].as_str().unwrap_or("?")
    }
}

/// An item ready to draw.
#[derive(Clone, Debug)]
pub struct ItemView {
    /// The item's name.
    pub name: String,
    /// The loaded (cleaned) mesh.
    pub mesh: Mesh,
    /// The whole `symmetries.json`.
    pub doc: serde_json::Value,
    /// Every symmetry, in file order.
    pub symmetries: Vec<SymmetryView>,
}

/// Reads item `name` (source `source`, load params `load` as in `run.json`) of `run_dir`.
///
/// # Errors
/// A message naming the file: `symmetries.json` missing (the item failed) or corrupt, the
/// source mesh gone, a map of the wrong length.
pub fn load_item(run_dir: &Path, name: &str, source: &str, load: &str) -> Result<ItemView, String> {
    let dir = run_dir.join(name);
    let doc = read_symmetries(&dir)?;
    let clean = clean_options(load)?;
    let loaded = load_mesh(source, &ReadOptions::default(), &clean).map_err(|e| e.to_string())?;
    let kept = &loaded.report.kept_vertices;
    let mut of_source = vec![None; loaded.report.source_vertices];
    for (v, &s) in kept.iter().enumerate() {
        of_source[s as usize] = Some(v as u32);
    }
    let mut symmetries = Vec::new();
    for s in doc["symmetries"].as_array().cloned().unwrap_or_default() {
        let map_path = dir.join(s["map_file"].as_str().unwrap_or("?"));
        let text = std::fs::read_to_string(&map_path)
            .map_err(|e| format!("cannot read {}: {e}", map_path.display()))?;
        let source_map: Vec<i64> = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                l.trim()
                    .parse()
                    .map_err(|_| format!("{}:{}: not a vertex number", map_path.display(), i + 1))
            })
            .collect::<Result<_, _>>()?;
        if source_map.len() != of_source.len() {
            return Err(format!(
                "{}: {} lines for a mesh of {} vertices",
                map_path.display(),
                source_map.len(),
                of_source.len()
            ));
        }
        let map = kept
            .iter()
            .map(|&s| {
                let t = source_map[s as usize];
                usize::try_from(t)
                    .ok()
                    .and_then(|t| of_source.get(t).copied().flatten())
            })
            .collect();
        let fmap = s["fmap_file"]
            .as_str()
            .and_then(|f| std::fs::read_to_string(dir.join(f)).ok())
            .map(|t| {
                t.lines()
                    .map(|l| {
                        l.split_whitespace()
                            .filter_map(|x| x.parse().ok())
                            .collect()
                    })
                    .collect()
            });
        symmetries.push(SymmetryView { json: s, map, fmap });
    }
    Ok(ItemView {
        name: name.to_string(),
        mesh: loaded.mesh,
        doc,
        symmetries,
    })
}

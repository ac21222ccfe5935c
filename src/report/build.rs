//! Writes a run's report folder: `index.html`, `items/<item>.html` with its renders and
//! heatmaps, `thumbs/`, the interactive viewer `viewer.js` and each item's data script.
//! Items are drawn in parallel; an item that cannot be drawn (it failed, its files are
//! missing or corrupt, its source mesh is gone) gets its row and page with the reason, and
//! the rest is still written.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use faer::Par;
use rayon::prelude::*;

use super::colour::{heat, symmetry_colours};
use super::html::{self, IndexRow, SpacePoint, SymmetrySection};
use super::item::{load_item, ItemView};
use super::raster::{render, RenderOptions, View};
use crate::eval::summarize;
use crate::eval::ScoreOptions;
use crate::eval::{evaluate_item, run_items, Calibration, DatasetSummary, ItemEval, TruthSource};

/// The interactive view (plain WebGL), copied into every report.
const VIEWER_JS: &str = include_str!("viewer.js");

/// Options of [`write_report`].
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// Side of each render in pixels.
    pub render_px: usize,
    /// Side of the index's thumbnails in pixels.
    pub thumb_px: usize,
    /// Score the items against ground truth found beside their sources when the run folder
    /// has no `eval.json` (which `symflow eval` writes and the report reads first).
    pub eval: bool,
    /// Write each item's data script for the interactive view.
    pub viewer: bool,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            render_px: 400,
            thumb_px: 160,
            eval: false,
            viewer: true,
        }
    }
}

/// A report that could not be written at all.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder is no run folder.
    #[error("{path} is not a run folder (no readable run.json): {msg}")]
    NotARun {
        /// The folder.
        path: PathBuf,
        /// What was wrong.
        msg: String,
    },
    /// Writing failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|source| ReportError::Write {
            path: d.to_path_buf(),
            source,
        })?;
    }
    std::fs::write(path, bytes).map_err(|source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// What the report says of the run: items drawn and not.
#[derive(Clone, Debug, Default)]
pub struct ReportSummary {
    /// Items drawn.
    pub drawn: usize,
    /// Items marked with the reason they were not drawn: `(item, reason)`.
    pub not_drawn: Vec<(String, String)>,
    /// The index file.
    pub index: PathBuf,
}

/// The |C| heatmap of a `(k, k)` functional map, `cell` pixels per entry, scaled by the
/// largest magnitude.
fn heatmap(fmap: &[Vec<f64>], cell: usize) -> super::raster::Image {
    let k = fmap.len();
    let max = fmap.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let side = k * cell;
    let mut rgb = vec![255u8; side * side * 3];
    for (i, row) in fmap.iter().enumerate() {
        for (j, x) in row.iter().enumerate().take(k) {
            let c = heat(if max > 0.0 { x.abs() / max } else { 0.0 });
            for y in i * cell..(i + 1) * cell {
                for xx in j * cell..(j + 1) * cell {
                    rgb[3 * (y * side + xx)..3 * (y * side + xx) + 3].copy_from_slice(&c);
                }
            }
        }
    }
    super::raster::Image {
        width: side,
        height: side,
        rgb,
    }
}

/// The viewer's data for one item: positions, faces and each symmetry's map, as a script
/// that sets `window.SYMFLOW_ITEM` (a `file://` page may load scripts, not fetch JSON).
fn viewer_data(v: &ItemView) -> String {
    let mut s = String::from("window.SYMFLOW_ITEM={positions:[");
    for p in &v.mesh.positions {
        let _ = write!(s, "{:.5},{:.5},{:.5},", p[0], p[1], p[2]);
    }
    s.push_str("],faces:[");
    for f in &v.mesh.faces {
        let _ = write!(s, "{},{},{},", f[0], f[1], f[2]);
    }
    // The side view of the renders, so that the interactive view starts as they do.
    let [side, _] = View::principal(&v.mesh.positions);
    let _ = write!(
        s,
        "],view:{{dir:[{},{},{}],up:[{},{},{}]}}",
        side.dir[0], side.dir[1], side.dir[2], side.up[0], side.up[1], side.up[2]
    );
    s.push_str(",symmetries:[");
    for sym in &v.symmetries {
        let _ = write!(s, "{{id:{},kind:\"{}\",map:[", sym.id(), sym.kind());
        for t in &sym.map {
            let _ = write!(s, "{},", t.map_or(-1, i64::from));
        }
        s.push_str("]},");
    }
    s.push_str("]};\n");
    s
}

/// Draws one item: its page, renders, heatmaps, thumbnail and viewer data. Returns its
/// index row's drawn part.
fn draw_item(
    out: &Path,
    v: &ItemView,
    opts: &ReportOptions,
) -> Result<(bool, Vec<SymmetrySection>), ReportError> {
    let dir = out.join("items").join(&v.name);
    // One render of the mesh in `colours` seen along `view`, `px` square, as PNG bytes.
    let png = |colours: &[[u8; 3]], view: View, px: usize| {
        let opts = RenderOptions {
            size: (px, px),
            ..RenderOptions::default()
        };
        let img = render(&v.mesh.positions, &v.mesh.faces, colours, view, &opts);
        img.png().expect("png of a well-formed image")
    };
    let [side, three_quarter] = View::principal(&v.mesh.positions);
    let mut sections = Vec::new();
    for s in &v.symmetries {
        let colours = symmetry_colours(&v.mesh.positions, &s.map, 0.01);
        let mut renders = Vec::new();
        for (tag, view) in [("side", side), ("three-quarter", three_quarter)] {
            let file = format!("s{}-{tag}.png", s.id());
            write(&dir.join(&file), &png(&colours, view, opts.render_px))?;
            renders.push(format!("{}/{file}", v.name));
        }
        let heatmap_file = match &s.fmap {
            Some(c) if !c.is_empty() => {
                let file = format!("s{}-fmap.png", s.id());
                let cell = (200 / c.len()).max(1);
                write(&dir.join(&file), &heatmap(c, cell).png().expect("png"))?;
                Some(format!("{}/{file}", v.name))
            }
            _ => None,
        };
        sections.push(SymmetrySection {
            json: s.json.clone(),
            renders,
            heatmap: heatmap_file,
        });
    }
    let grey = vec![super::colour::OUTSIDE; v.mesh.n_verts()];
    let thumb_colours = v
        .symmetries
        .first()
        .map_or(grey, |s| symmetry_colours(&v.mesh.positions, &s.map, 0.01));
    write(
        &out.join("thumbs").join(format!("{}.png", v.name)),
        &png(&thumb_colours, three_quarter, opts.thumb_px),
    )?;
    if opts.viewer {
        write(&dir.join("data.js"), viewer_data(v).as_bytes())?;
    }
    Ok((true, sections))
}

/// Per item of `run.json`: the nodes' wall seconds, cache hits and nodes, and the first
/// failed node's error.
fn run_facts(run_dir: &Path) -> BTreeMap<String, (f64, usize, usize, Option<String>)> {
    let json = crate::engine::manifest::read_run(run_dir).unwrap_or_default();
    let mut out = BTreeMap::new();
    for it in json["items"].as_array().into_iter().flatten() {
        let name = it["item"].as_str().unwrap_or("?").to_string();
        let nodes: Vec<&serde_json::Value> = it["nodes"]
            .as_object()
            .map(|m| m.values().collect())
            .unwrap_or_default();
        let wall = nodes.iter().filter_map(|n| n["wall_s"].as_f64()).sum();
        let hits = nodes.iter().filter(|n| n["cache_hit"] == true).count();
        let error = nodes
            .iter()
            .find_map(|n| n["error"].as_str().map(String::from));
        out.insert(name, (wall, hits, nodes.len(), error));
    }
    out
}

/// What `symflow eval` kept in `run_dir/eval.json`: symmetry 0's mean error per scored item
/// and the per-dataset summaries (`None` without a readable file).
fn saved_eval(run_dir: &Path) -> Option<(BTreeMap<String, f64>, Vec<DatasetSummary>)> {
    let json: serde_json::Value = serde_json::from_slice(
        &std::fs::read(run_dir.join(crate::commands::eval::EVAL_FILE)).ok()?,
    )
    .ok()?;
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let means = json["items"]
        .as_array()?
        .iter()
        .filter(|i| i["status"] == "scored")
        .filter_map(|i| {
            Some((
                i["item"].as_str()?.to_string(),
                f(&i["symmetry0"]["score"]["mean"]),
            ))
        })
        .collect();
    let pairs = |v: &serde_json::Value| -> Vec<(f64, f64)> {
        v.as_array()
            .into_iter()
            .flatten()
            .map(|p| (f(&p[0]), f(&p[1])))
            .collect()
    };
    let datasets = json["datasets"]
        .as_array()?
        .iter()
        .map(|d| DatasetSummary {
            dataset: d["dataset"].as_str().unwrap_or("?").to_string(),
            items: d["items"].as_u64().unwrap_or(0) as usize,
            scored: d["scored"].as_u64().unwrap_or(0) as usize,
            no_ground_truth: d["no_ground_truth"].as_u64().unwrap_or(0) as usize,
            failed: d["failed"].as_u64().unwrap_or(0) as usize,
            mean_error: f(&d["mean_error"]),
            best_mean_error: f(&d["best_mean_error"]),
            // Older evaluations have no tear check: their mean is the only one.
            mean_error_untorn: d
                .get("mean_error_untorn")
                .map_or_else(|| f(&d["mean_error"]), f),
            truth_torn: d["truth_torn"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|p| {
                    (
                        p[0].as_str().unwrap_or("?").to_string(),
                        p[1].as_u64().unwrap_or(0) as usize,
                    )
                })
                .collect(),
            failed_shapes: d["failed_shapes"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|p| (p[0].as_str().unwrap_or("?").to_string(), f(&p[1])))
                .collect(),
            curve: pairs(&d["curve"]),
            orbit_landmarks: [0, 1, 2]
                .map(|i| d["orbit_landmarks"][i].as_u64().unwrap_or(0) as usize),
            // Older evaluations have no calibration.
            confidence: Calibration {
                auc: d["confidence"]["auc"].as_f64(),
                failed: [0, 1].map(|i| d["confidence"]["failed"][i].as_u64().unwrap_or(0) as usize),
                passed: [0, 1].map(|i| d["confidence"]["passed"][i].as_u64().unwrap_or(0) as usize),
            },
        })
        .collect();
    Some((means, datasets))
}

/// Node → (runs, total seconds) from `trace.tsv` (missing: empty).
fn stage_timings(run_dir: &Path) -> Vec<(String, usize, f64, f64)> {
    let text = std::fs::read_to_string(run_dir.join("trace.tsv")).unwrap_or_default();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split('\t').collect();
    let (Some(node), Some(wall)) = (
        header.iter().position(|&h| h == "node"),
        header.iter().position(|&h| h == "wall_s"),
    ) else {
        return Vec::new();
    };
    let mut by: Vec<(String, usize, f64)> = Vec::new();
    for l in lines {
        let c: Vec<&str> = l.split('\t').collect();
        let (Some(n), Some(s)) = (c.get(node), c.get(wall).and_then(|w| w.parse::<f64>().ok()))
        else {
            continue;
        };
        match by.iter_mut().find(|(m, _, _)| m == n) {
            Some(e) => {
                e.1 += 1;
                e.2 += s;
            }
            None => by.push((n.to_string(), 1, s)),
        }
    }
    by.into_iter()
        .map(|(n, k, t)| (n, k, t, t / k as f64))
        .collect()
}

/// Writes the report of `run_dir` into `out`; `progress(done, total, item)` is called as
/// items finish.
///
/// # Errors
/// `run_dir` is no run folder, or a file cannot be written.
pub fn write_report(
    run_dir: &Path,
    out: &Path,
    opts: &ReportOptions,
    par: Par,
    progress: &(dyn Fn(usize, usize, &str) + Sync),
) -> Result<ReportSummary, ReportError> {
    let items = run_items(run_dir).map_err(|e| ReportError::NotARun {
        path: run_dir.to_path_buf(),
        msg: e.to_string(),
    })?;
    let facts = run_facts(run_dir);
    let saved = saved_eval(run_dir);
    let compute_eval = opts.eval && saved.is_none();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let drawn: Vec<(IndexRow, Vec<SpacePoint>, Option<ItemEval>)> = items
        .par_iter()
        .map(|entry| {
            let (name, source, load) = entry;
            let (wall_s, hits, nodes, error) = facts.get(name).cloned().unwrap_or_default();
            let mut row = IndexRow {
                item: name.clone(),
                wall_s,
                hits: (hits, nodes),
                ..IndexRow::default()
            };
            let mut space = Vec::new();
            let loaded = match &error {
                Some(e) => Err(format!("the item failed: {e}")),
                None => load_item(run_dir, name, source, load),
            };
            let page = match loaded {
                Ok(v) => {
                    row.vertices = v.doc["n_vertices"].as_u64();
                    let g = v
                        .symmetries
                        .iter()
                        .filter(|s| s.kind() != "partial")
                        .count();
                    row.kinds = (g, v.symmetries.len() - g);
                    row.symmetry0 = v.symmetries.first().map(|s| {
                        (
                            s.json["offdiag_score"].as_f64().unwrap_or(f64::NAN),
                            s.json["distortion"].as_f64().unwrap_or(f64::NAN),
                        )
                    });
                    for s in &v.symmetries {
                        space.push((
                            name.clone(),
                            s.id(),
                            s.kind().to_string(),
                            s.json["offdiag_score"].as_f64().unwrap_or(0.0),
                            s.json["cluster"].as_u64().unwrap_or(0),
                        ));
                    }
                    match draw_item(out, &v, opts) {
                        Ok((thumb, sections)) => {
                            row.thumbnail = thumb;
                            row.status = "ok".into();
                            let data = opts.viewer.then(|| format!("{}/data.js", v.name));
                            Ok(html::item_page(
                                name,
                                &v.doc,
                                &sections,
                                None,
                                data.as_deref(),
                            ))
                        }
                        Err(e) => Err(e),
                    }
                }
                Err(reason) => {
                    row.status = reason.clone();
                    Ok(html::item_page(
                        name,
                        &serde_json::Value::Null,
                        &[],
                        Some(&reason),
                        None,
                    ))
                }
            };
            let result = page.and_then(|p| {
                write(
                    &out.join("items").join(format!("{name}.html")),
                    p.as_bytes(),
                )
            });
            if let Err(e) = result {
                row.status = e.to_string();
            }
            let eval = (compute_eval && row.status == "ok").then(|| {
                evaluate_item(
                    run_dir,
                    entry,
                    &TruthSource::Beside,
                    &ScoreOptions::default(),
                    par,
                )
            });
            if let Some(e) = &eval {
                row.eval_mean = e
                    .symmetry0
                    .as_ref()
                    .map(|s| s.score.mean)
                    .filter(|_| e.status == "scored");
            } else if let Some((means, _)) = &saved {
                row.eval_mean = means.get(name).copied();
            }
            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(k, items.len(), name);
            (row, space, eval)
        })
        .collect();
    let mut rows = Vec::new();
    let mut space = Vec::new();
    let mut evals = Vec::new();
    for (r, s, e) in drawn {
        rows.push(r);
        space.extend(s);
        evals.extend(e.filter(|e| e.status == "scored"));
    }
    let datasets = match saved {
        Some((_, d)) => d,
        None if !evals.is_empty() => summarize(&evals),
        None => Vec::new(),
    };
    let index = out.join("index.html");
    let page = html::index(
        &run_dir.display().to_string(),
        &rows,
        &space,
        &datasets,
        &stage_timings(run_dir),
    );
    write(&index, page.as_bytes())?;
    write(&out.join("viewer.js"), VIEWER_JS.as_bytes())?;
    let not_drawn: Vec<(String, String)> = rows
        .iter()
        .filter(|r| r.status != "ok")
        .map(|r| (r.item.clone(), r.status.clone()))
        .collect();
    Ok(ReportSummary {
        drawn: rows.len() - not_drawn.len(),
        not_drawn,
        index,
    })
}

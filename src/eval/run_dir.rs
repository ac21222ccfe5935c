//! Evaluating a run folder (what `symflow run` wrote) against ground truth: for each item,
//! symmetry 0 and the best matching symmetry, the cumulative error curve, and for rotation
//! orbits whether a symmetry sends each landmark to another member of its orbit.

use std::path::{Path, PathBuf};

use faer::Par;
use serde::Serialize;
use symflow_stages::adapters::LoadParams;
use symflow_stages::mesh::{CleanOptions, ReadOptions};

use super::score::{Score, ScoreOptions, Scorer};
use super::truth::{full_map_truth, ground_truth_beside, ground_truth_in, GroundTruth};
use crate::input::load_mesh;

/// Where the ground truth comes from.
#[derive(Clone, Debug)]
pub enum TruthSource {
    /// Beside each item's source mesh (`shared/data` layout).
    Beside,
    /// A ground-truth folder laid out like `corres/`, looked up by each item's stem.
    Folder(PathBuf),
    /// One per-vertex map for every item, with index base 0 or 1 (`None`: detected).
    File(PathBuf, Option<i64>),
}

/// A failure of one item's evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The run folder has no readable `run.json`.
    #[error("{path}: {msg}")]
    Run {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        msg: String,
    },
}

/// Symmetry 0's or the best symmetry's score.
#[derive(Clone, Debug, Serialize)]
pub struct SymScore {
    /// The symmetry's id in `symmetries.json`.
    pub id: usize,
    /// Its kind (`global` or `partial`).
    pub kind: String,
    /// Its `confidence` in `symmetries.json` (absent in outputs older than it).
    pub confidence: Option<f64>,
    /// The score.
    pub score: Score,
}

/// One symmetry's score in brief.
#[derive(Clone, Debug, Serialize)]
pub struct SymSummary {
    /// The symmetry's id in `symmetries.json`.
    pub id: usize,
    /// Mean error over every pair (unmapped ones count as in [`Score::mean`]).
    pub mean: f64,
    /// Fraction of pairs under 0.25.
    pub under_025: f64,
}

/// Rotation-orbit results of one item.
#[derive(Clone, Debug, Serialize)]
pub struct OrbitEval {
    /// Landmarks in rotation orbits.
    pub landmarks: usize,
    /// Landmarks symmetry 0 sends to another member of their orbit.
    pub by_symmetry0: usize,
    /// Landmarks some detected symmetry sends to another member of their orbit.
    pub by_any: usize,
    /// Per symmetry id, how many it sends to another member.
    pub per_symmetry: Vec<usize>,
}

/// The evaluation of one item.
#[derive(Clone, Debug, Serialize)]
pub struct ItemEval {
    /// The item (its output folder's name).
    pub item: String,
    /// The dataset: the folder holding `meshes/` (or the mesh's own folder).
    pub dataset: String,
    /// The source mesh.
    pub source: String,
    /// `scored`, `no_ground_truth` or `failed`.
    pub status: String,
    /// Why it failed.
    pub error: Option<String>,
    /// Ground-truth files and format.
    pub truth_files: Vec<String>,
    /// Ground-truth pairs (before the `max_pairs` thinning), dropped ones excluded.
    pub truth_pairs: usize,
    /// Ground-truth pairs whose vertices the cleaning dropped.
    pub truth_pairs_dropped: usize,
    /// Symmetries in the output.
    pub symmetries: usize,
    /// Symmetry 0.
    pub symmetry0: Option<SymScore>,
    /// The symmetry with the largest fraction of pairs under 0.25 (ties: the lowest mean
    /// over mapped pairs).
    pub best: Option<SymScore>,
    /// Every symmetry's mean error and fraction of pairs under 0.25, in id order (empty
    /// when the ground truth has no pairs): what a change to the choice of symmetry 0 would
    /// give, without a rerun.
    pub per_symmetry: Vec<SymSummary>,
    /// Rotation orbits, when the ground truth has any.
    pub orbits: Option<OrbitEval>,
}

impl ItemEval {
    fn new(item: &str, dataset: String, source: &str) -> Self {
        Self {
            item: item.to_string(),
            dataset,
            source: source.to_string(),
            status: "failed".into(),
            error: None,
            truth_files: Vec::new(),
            truth_pairs: 0,
            truth_pairs_dropped: 0,
            symmetries: 0,
            symmetry0: None,
            best: None,
            per_symmetry: Vec::new(),
            orbits: None,
        }
    }
}

/// The dataset of a source path: `<set>` of `<set>/meshes/<file>`, else the file's folder.
pub fn dataset_of(source: &str) -> String {
    if source.starts_with("builtin:") {
        return "builtin".into();
    }
    let p = Path::new(source);
    let parent = p.parent().unwrap_or(Path::new(""));
    let set = if parent.file_name().is_some_and(|n| n == "meshes") {
        parent.parent().unwrap_or(parent)
    } else {
        parent
    };
    set.file_name()
        .map_or_else(|| ".".into(), |n| n.to_string_lossy().into_owned())
}

/// Reads a map file: one integer per line, `(n,)`.
fn read_map(path: &Path) -> Result<Vec<i32>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            l.trim()
                .parse::<i32>()
                .map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))
        })
        .collect()
}

/// Items of a run folder: `(item, source, load params)` from its `run.json` (gathered from
/// the part manifests first on a sharded run).
///
/// # Errors
/// `run.json` is missing, malformed, or older than the `source` field.
pub fn run_items(run_dir: &Path) -> Result<Vec<(String, String, String)>, EvalError> {
    let path = run_dir.join("run.json");
    let err = |msg: String| EvalError::Run {
        path: path.clone(),
        msg,
    };
    let json = crate::engine::manifest::read_run(run_dir).map_err(|e| err(e.to_string()))?;
    let items = json["items"]
        .as_array()
        .ok_or_else(|| err("no `items` list".into()))?;
    items
        .iter()
        .map(|it| {
            let name = it["item"]
                .as_str()
                .ok_or_else(|| err("an item without a name".into()))?;
            let source = it["source"].as_str().ok_or_else(|| {
                err(format!(
                    "item {name} has no `source` (written by an older symflow: run it again)"
                ))
            })?;
            let load = it["nodes"]
                .as_object()
                .and_then(|nodes| nodes.values().find(|n| n["kind"] == "load"))
                .and_then(|n| n["params"].as_str())
                .unwrap_or("()")
                .to_string();
            Ok((name.to_string(), source.to_string(), load))
        })
        .collect()
}

/// Evaluates one item of `run_dir`.
pub fn evaluate_item(
    run_dir: &Path,
    (item, source, load): &(String, String, String),
    truth: &TruthSource,
    opts: &ScoreOptions,
    par: Par,
) -> ItemEval {
    let mut out = ItemEval::new(item, dataset_of(source), source);
    if let Err(e) = evaluate_into(&mut out, run_dir, load, truth, opts, par) {
        out.status = "failed".into();
        out.error = Some(e);
    }
    out
}

pub use crate::engine::outputs::read_symmetries;

/// The cleaning a run's `load` node applied, from its params as `run.json` records them, so
/// that a mesh loaded again is numbered as the run's was.
///
/// # Errors
/// The params do not parse.
pub fn clean_options(load: &str) -> Result<CleanOptions, String> {
    let params: LoadParams = ron::from_str(load)
        .map_err(|e| format!("the run's load params `{load}` do not parse: {e}"))?;
    let mut clean = CleanOptions {
        components: params.components,
        ..Default::default()
    };
    if let Some(r) = params.degenerate_ratio {
        clean.degenerate_ratio = r;
    }
    Ok(clean)
}

fn evaluate_into(
    out: &mut ItemEval,
    run_dir: &Path,
    load: &str,
    truth: &TruthSource,
    opts: &ScoreOptions,
    par: Par,
) -> Result<(), String> {
    let dir = run_dir.join(&out.item);
    let doc = read_symmetries(&dir)?;
    let syms = doc["symmetries"].as_array().cloned().unwrap_or_default();
    out.symmetries = syms.len();
    let clean = clean_options(load)?;
    let loaded =
        load_mesh(&out.source, &ReadOptions::default(), &clean).map_err(|e| e.to_string())?;
    let n_source = loaded.report.source_vertices;
    let found: Option<GroundTruth> = match truth {
        TruthSource::Beside => ground_truth_beside(Path::new(&out.source)),
        TruthSource::Folder(d) => ground_truth_in(d, Path::new(&out.source)),
        TruthSource::File(f, base) => {
            let base = match base {
                Some(b) => *b,
                None => super::truth::detect_base(f, n_source)
                    .map_err(|e| e.to_string())?
                    .ok_or_else(|| {
                        format!(
                            "{}: cannot tell whether it is 0- or 1-based; give --gt-base",
                            f.display()
                        )
                    })?,
            };
            full_map_truth(f, base).map(Some)
        }
    }
    .map_err(|e| e.to_string())?;
    let Some(gt) = found else {
        out.status = "no_ground_truth".into();
        return Ok(());
    };
    out.truth_files = gt.files.iter().map(|f| f.display().to_string()).collect();
    // A vertex the source mesh does not have means the file numbers another mesh (a class's
    // landmarks on a pose remeshed apart from the class template): none of its pairs can be
    // trusted, so the shape is not scored rather than scored on the pairs that fit.
    let named = gt.pairs.iter().flat_map(|&(a, b)| [a, b]);
    if let Some(v) = named.chain(gt.orbits.iter().flatten().copied()).max() {
        if v as usize >= n_source {
            return Err(format!(
                "the ground truth ({}) names vertex {v} (0-based) but the mesh has {n_source} \
                 vertices: it numbers another mesh, so the shape is not scored",
                out.truth_files.join(", ")
            ));
        }
    }
    // Source numbering → processed numbering.
    let kept = &loaded.report.kept_vertices;
    let mut to_proc = vec![u32::MAX; n_source];
    for (v, &s) in kept.iter().enumerate() {
        to_proc[s as usize] = v as u32;
    }
    let proc = |s: u32| to_proc.get(s as usize).copied().filter(|&v| v != u32::MAX);
    let mut pairs = Vec::with_capacity(gt.pairs.len());
    for &(a, b) in &gt.pairs {
        match (proc(a), proc(b)) {
            (Some(a), Some(b)) => pairs.push((a, b)),
            _ => out.truth_pairs_dropped += 1,
        }
    }
    out.truth_pairs = pairs.len();
    let orbits: Vec<Vec<u32>> = gt
        .orbits
        .iter()
        .map(|o| o.iter().filter_map(|&v| proc(v)).collect::<Vec<_>>())
        .filter(|o| o.len() >= 2)
        .collect();
    if pairs.is_empty() && orbits.is_empty() {
        return Err("the ground truth has no pair and no rotation orbit".into());
    }
    let scorer =
        Scorer::new(&loaded.mesh, &pairs, &orbits, opts, par).map_err(|e| e.to_string())?;
    let mut best: Option<SymScore> = None;
    let mut orbit_eval = (!orbits.is_empty()).then(|| OrbitEval {
        landmarks: scorer.orbit_landmarks(),
        by_symmetry0: 0,
        by_any: 0,
        per_symmetry: Vec::new(),
    });
    let mut any_hit = vec![false; scorer.orbit_landmarks()];
    for (i, s) in syms.iter().enumerate() {
        let file = s["map_file"]
            .as_str()
            .map_or_else(|| format!("symmetry-{i}.map"), str::to_string);
        let src_map = read_map(&dir.join(&file))?;
        if src_map.len() != n_source {
            return Err(format!(
                "{}: {} lines for a mesh of {n_source} vertices",
                dir.join(&file).display(),
                src_map.len()
            ));
        }
        let map: Vec<i32> = kept
            .iter()
            .map(|&s| match src_map[s as usize] {
                t if t < 0 => -1,
                t => proc(t as u32).map_or(-1, |v| v as i32),
            })
            .collect();
        let kind = s["kind"].as_str().unwrap_or("?").to_string();
        let id = s["id"].as_u64().map_or(i, |v| v as usize);
        if !pairs.is_empty() {
            let score = scorer.score(&map);
            out.per_symmetry.push(SymSummary {
                id,
                mean: score.mean,
                under_025: score.fraction_under(0.25),
            });
            let this = SymScore {
                id,
                kind,
                confidence: s["confidence"].as_f64(),
                score,
            };
            if i == 0 {
                out.symmetry0 = Some(this.clone());
            }
            let better = best.as_ref().is_none_or(|b| {
                let (f, g) = (
                    this.score.fraction_under(0.25),
                    b.score.fraction_under(0.25),
                );
                f > g || (f == g && this.score.mean_mapped < b.score.mean_mapped)
            });
            if better {
                best = Some(this);
            }
        }
        if let Some(o) = orbit_eval.as_mut() {
            let hits = scorer.orbit_images(&map);
            let count = hits.iter().filter(|h| h.is_some()).count();
            if i == 0 {
                o.by_symmetry0 = count;
            }
            o.per_symmetry.push(count);
            for (a, h) in any_hit.iter_mut().zip(&hits) {
                *a |= h.is_some();
            }
        }
    }
    if let Some(o) = orbit_eval.as_mut() {
        o.by_any = any_hit.iter().filter(|&&h| h).count();
    }
    out.best = best;
    out.orbits = orbit_eval;
    out.status = "scored".into();
    Ok(())
}

//! Run manifests, in one place: what `symflow run` records about a run (`run.json`, one entry
//! per item with every node's status, key, params and input digests; `trace.tsv`, one row per
//! finished (item, node)), how a sharded or claimed run records its part
//! (`run.shard-I.json` / `trace.shard-I.tsv`, `run.claim-W.json` / `trace.claim-W.tsv`), how
//! `symflow merge` gathers the parts into one `run.json` and `trace.tsv` plus the batch-level
//! outputs, and how `eval`, `report`, `export` and `plan` read a run back.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use super::exec::{Item, NodeOutcome, Status};
use super::plan::Plan;
use super::shard::Shard;

/// The manifest of a whole run.
pub const RUN_JSON: &str = "run.json";
/// The trace of a whole run.
pub const TRACE_TSV: &str = "trace.tsv";
/// The batch-level symmetry space (every item's symmetries, clustered together).
pub const SPACE_JSON: &str = "symmetry-space.json";
/// Version of the manifest schema. 2 added `index` and `finished_at` per item and `part`.
pub const MANIFEST_SCHEMA: u32 = 2;

/// The columns of `trace.tsv`.
pub const TRACE_HEADER: &str =
    "item\tnode\tkind\tstatus\tcache_hit\tkey\twall_s\tattempts\tpeak_rss_mb\terror";

/// Which part of a run a process writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Part {
    /// Every item: `run.json`, `trace.tsv`.
    Whole,
    /// A static shard: `run.shard-I.json`, `trace.shard-I.tsv`.
    Shard(Shard),
    /// The items one process claimed: `run.claim-W.json`, `trace.claim-W.tsv`.
    Claim(String),
}

impl Part {
    /// The manifest's file name.
    pub fn manifest_name(&self) -> String {
        match self {
            Part::Whole => RUN_JSON.into(),
            Part::Shard(s) => format!("run.shard-{}.json", s.index),
            Part::Claim(w) => format!("run.claim-{w}.json"),
        }
    }

    /// The trace's file name.
    pub fn trace_name(&self) -> String {
        match self {
            Part::Whole => TRACE_TSV.into(),
            Part::Shard(s) => format!("trace.shard-{}.tsv", s.index),
            Part::Claim(w) => format!("trace.claim-{w}.tsv"),
        }
    }

    fn json(&self) -> serde_json::Value {
        match self {
            Part::Whole => serde_json::json!({"schedule": "whole"}),
            Part::Shard(s) => {
                serde_json::json!({"schedule": "shard", "index": s.index, "count": s.count})
            }
            Part::Claim(w) => serde_json::json!({"schedule": "claim", "worker": w}),
        }
    }
}

/// A status as the manifest and the trace spell it.
pub fn status_word(s: &Status) -> &'static str {
    match s {
        Status::Hit => "cached",
        Status::Computed => "computed",
        Status::Failed(_) => "failed",
        Status::Skipped => "skipped",
        Status::Cancelled => "cancelled",
    }
}

/// Seconds since the epoch.
pub fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// What one process knows of its items while it runs: the outcomes of the items it finished
/// and when, and which items it runs at all (its shard, its claims, or all).
pub struct Ledger<'a> {
    plan: &'a Plan,
    profile: serde_json::Value,
    items: &'a [Item],
    part: Part,
    /// `(items,)`: whether this process runs the item (a static shard knows in advance; a
    /// claimed item is added when claimed).
    mine: Vec<bool>,
    results: Vec<Option<(Vec<NodeOutcome>, f64)>>,
    inputs_digest: String,
}

impl<'a> Ledger<'a> {
    /// A ledger for `part` of the run of `plan` over `items`; `mine` marks the items this
    /// process is known to run from the start.
    pub fn new(
        plan: &'a Plan,
        profile: serde_json::Value,
        items: &'a [Item],
        part: Part,
        mine: Vec<bool>,
    ) -> Self {
        let mut h = blake3::Hasher::new();
        for it in items {
            h.update(it.name.as_bytes())
                .update(b"\0")
                .update(it.digest.as_bytes())
                .update(b"\n");
        }
        Self {
            plan,
            profile,
            items,
            part,
            mine,
            results: vec![None; items.len()],
            inputs_digest: h.finalize().to_hex().to_string(),
        }
    }

    /// Records item `i`'s outcomes.
    pub fn finish(&mut self, i: usize, outcomes: Vec<NodeOutcome>) {
        self.mine[i] = true;
        self.results[i] = Some((outcomes, unix_now()));
    }

    /// Outcomes of the finished items, `(items,)`.
    pub fn results(&self) -> impl Iterator<Item = Option<&Vec<NodeOutcome>>> {
        self.results.iter().map(|r| r.as_ref().map(|r| &r.0))
    }

    /// Which part this is.
    pub fn part(&self) -> &Part {
        &self.part
    }

    /// The manifest as JSON: the items this process runs, in input order (unfinished ones as
    /// `pending`).
    pub fn to_json(&self) -> serde_json::Value {
        let items_json: Vec<serde_json::Value> = (0..self.items.len())
            .filter(|&i| self.mine[i])
            .map(|i| self.item_json(i))
            .collect();
        serde_json::json!({
            "schema": MANIFEST_SCHEMA,
            "pipeline": self.plan.source.name,
            "pipeline_digest": self.plan.digest,
            "profile": self.profile,
            "part": self.part.json(),
            "n_inputs": self.items.len(),
            "inputs_digest": self.inputs_digest,
            "items": items_json,
        })
    }

    fn item_json(&self, i: usize) -> serde_json::Value {
        let item = &self.items[i];
        let r = self.results[i].as_ref();
        let nodes: serde_json::Map<String, serde_json::Value> = self
            .plan
            .nodes
            .iter()
            .enumerate()
            .map(|(ni, n)| {
                let v = match r.map(|r| &r.0[ni]) {
                    Some(o) => serde_json::json!({
                        "status": status_word(&o.status),
                        "cache_hit": o.status == Status::Hit,
                        "key": o.key,
                        "kind": n.stage.kind(),
                        "stage_version": n.stage.version(),
                        "params": n.stage.canonical_params(),
                        "input_digests": o.input_digests,
                        "wall_s": o.wall_s,
                        "attempts": o.attempts,
                        "miss_reason": o.miss_reason,
                        "error": match &o.status { Status::Failed(e) => Some(e.clone()), _ => None },
                    }),
                    None => serde_json::json!({"status": "pending"}),
                };
                (n.id.clone(), v)
            })
            .collect();
        serde_json::json!({
            "item": item.name,
            "index": i,
            "source": item.location(),
            "source_digest": item.digest,
            "finished_at": r.map(|r| r.1),
            "nodes": nodes,
        })
    }

    /// Writes the manifest into `out` atomically.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write(&self, out: &Path) -> std::io::Result<()> {
        let json = serde_json::to_vec_pretty(&self.to_json()).map_err(std::io::Error::other)?;
        crate::store::write_atomic(&out.join(self.part.manifest_name()), &json)
    }
}

/// The trace file of one process: one row per finished (item, node), flushed per item.
pub struct Trace {
    w: std::io::BufWriter<std::fs::File>,
}

impl Trace {
    /// Creates (truncating) the trace file at `path`, with its header.
    ///
    /// # Errors
    /// I/O errors.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(w, "{TRACE_HEADER}")?;
        Ok(Self { w })
    }

    /// One row; the peak RSS is the process's so far.
    pub fn row(&mut self, item: &str, node: &str, kind: &str, o: &NodeOutcome) {
        let peak = crate::rss::peak_rss_bytes()
            .map_or(String::new(), |b| format!("{:.0}", b as f64 / 1048576.0));
        let err = match &o.status {
            Status::Failed(e) => e.replace(['\t', '\n'], " "),
            _ => String::new(),
        };
        let _ = writeln!(
            self.w,
            "{item}\t{node}\t{kind}\t{}\t{}\t{}\t{:.4}\t{}\t{peak}\t{err}",
            status_word(&o.status),
            o.status == Status::Hit,
            o.key.as_deref().unwrap_or(""),
            o.wall_s,
            o.attempts,
        );
    }

    /// Flushes to the file.
    ///
    /// # Errors
    /// I/O errors.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}

/// Errors reading or gathering manifests.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// A manifest cannot be read.
    #[error("{path} is not a run folder's manifest: {msg}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        msg: String,
    },
    /// Parts that cannot be gathered into one run (a usage error: exit code 2).
    #[error("cannot merge {dir}: {msg}")]
    Mismatch {
        /// The run folder.
        dir: PathBuf,
        /// What differs.
        msg: String,
    },
    /// Parts are missing: some items have not run yet.
    #[error("cannot merge {dir}: {msg}")]
    Incomplete {
        /// The run folder.
        dir: PathBuf,
        /// Which parts or items.
        msg: String,
    },
    /// Writing the gathered files failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

fn read_json(path: &Path) -> Result<serde_json::Value, ManifestError> {
    let err = |msg: String| ManifestError::Read {
        path: path.to_path_buf(),
        msg,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    let v: serde_json::Value =
        serde_json::from_slice(&bytes).map_err(|e| err(format!("not JSON: {e}")))?;
    if !v["items"].is_array() {
        return Err(err("no `items` list".into()));
    }
    Ok(v)
}

/// The part manifests (`run.shard-*.json`, `run.claim-*.json`) in `dir`, sorted by name.
pub fn part_manifests(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                (n.starts_with("run.shard-") || n.starts_with("run.claim-")) && n.ends_with(".json")
            })
        })
        .collect();
    out.sort();
    out
}

/// Reads `dir/run.json`, gathering the parts first when the run is sharded or claimed and
/// `run.json` is missing or older than a part (logged), so that `eval`, `report` and
/// `export` work on a sharded run as on any other.
///
/// # Errors
/// No readable manifest, or parts that do not gather.
pub fn read_run(dir: &Path) -> Result<serde_json::Value, ManifestError> {
    let run = dir.join(RUN_JSON);
    let parts = part_manifests(dir);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let stale = match modified(&run) {
        None => !parts.is_empty(),
        Some(t) => parts.iter().any(|p| modified(p).is_some_and(|pt| pt > t)),
    };
    if stale {
        tracing::info!(
            "{} holds {} part manifests newer than run.json: gathering them (as `symflow merge`)",
            dir.display(),
            parts.len()
        );
        merge(dir)?;
    }
    read_json(&run)
}

/// Reads `dir/run.json` as it is, without gathering parts (for `plan`, which writes nothing).
///
/// # Errors
/// No readable manifest.
pub fn read_run_as_is(dir: &Path) -> Result<serde_json::Value, ManifestError> {
    read_json(&dir.join(RUN_JSON))
}

/// What [`merge`] gathered.
#[derive(Debug)]
pub struct Merged {
    /// Part manifests read.
    pub parts: usize,
    /// Items in the gathered manifest.
    pub items: usize,
    /// Items that failed in their part.
    pub failed: usize,
    /// Symmetries in the batch-level symmetry space.
    pub symmetries: usize,
}

/// `symflow merge`: gathers the part manifests of `dir` into one `run.json` and one
/// `trace.tsv` (the parts' rows, part by part) and writes the batch-level outputs
/// ([`SPACE_JSON`]). Parts must come from one pipeline (same digest, hence same params) over
/// the same inputs, and every shard of a sharded run (every input of a claimed one) must be
/// present. Nothing is written when a check fails.
///
/// # Errors
/// [`ManifestError::Mismatch`] for parts of different pipelines, inputs, shard counts or
/// schedules; [`ManifestError::Incomplete`] for missing shards or items; read/write errors.
pub fn merge(dir: &Path) -> Result<Merged, ManifestError> {
    let paths = part_manifests(dir);
    let mismatch = |msg: String| ManifestError::Mismatch {
        dir: dir.to_path_buf(),
        msg,
    };
    if paths.is_empty() {
        return Err(ManifestError::Read {
            path: dir.to_path_buf(),
            msg: "no part manifests (run.shard-*.json, run.claim-*.json) to merge".into(),
        });
    }
    let parts: Vec<serde_json::Value> = paths
        .iter()
        .map(|p| read_json(p))
        .collect::<Result<_, _>>()?;
    let name = |i: usize| {
        paths[i]
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string()
    };
    for (i, p) in parts.iter().enumerate().skip(1) {
        for field in ["pipeline_digest", "inputs_digest", "n_inputs"] {
            if p[field] != parts[0][field] {
                let what = match field {
                    "pipeline_digest" => "different pipelines or params",
                    _ => "different inputs",
                };
                return Err(mismatch(format!(
                    "{} and {} come from {what} ({field} {} vs {}): merge the parts of one run only (remove the other run's run.shard-*/run.claim-* files, or give each run its own --out)",
                    name(0),
                    name(i),
                    parts[0][field],
                    p[field]
                )));
            }
        }
        if p["part"]["schedule"] != parts[0]["part"]["schedule"]
            || p["part"]["count"] != parts[0]["part"]["count"]
        {
            return Err(mismatch(format!(
                "{} ({}) and {} ({}) are parts of different schedules or shard counts: remove the other run's parts, or give each run its own --out",
                name(0),
                parts[0]["part"],
                name(i),
                p["part"]
            )));
        }
    }
    let n_inputs = parts[0]["n_inputs"].as_u64().unwrap_or(0) as usize;
    if parts[0]["part"]["schedule"] == "shard" {
        let count = parts[0]["part"]["count"].as_u64().unwrap_or(0) as usize;
        let have: Vec<usize> = parts
            .iter()
            .filter_map(|p| p["part"]["index"].as_u64())
            .map(|i| i as usize)
            .collect();
        let missing: Vec<String> = (0..count)
            .filter(|i| !have.contains(i))
            .map(|i| format!("{i}/{count}"))
            .collect();
        if !missing.is_empty() {
            return Err(ManifestError::Incomplete {
                dir: dir.to_path_buf(),
                msg: format!(
                    "shard {} has no manifest: run `symflow run … --shard I/{count}` for it",
                    missing.join(", ")
                ),
            });
        }
    }
    // Per input index: the finished entry (latest `finished_at` among finished ones).
    let mut best: Vec<Option<(serde_json::Value, f64)>> = vec![None; n_inputs];
    for p in &parts {
        for it in p["items"].as_array().into_iter().flatten() {
            let Some(i) = it["index"]
                .as_u64()
                .map(|i| i as usize)
                .filter(|&i| i < n_inputs)
            else {
                continue;
            };
            let Some(t) = it["finished_at"].as_f64() else {
                continue;
            };
            if best[i].as_ref().is_none_or(|(_, bt)| t > *bt) {
                best[i] = Some((it.clone(), t));
            }
        }
    }
    let missing = best.iter().filter(|b| b.is_none()).count();
    if missing > 0 {
        return Err(ManifestError::Incomplete {
            dir: dir.to_path_buf(),
            msg: format!(
                "{missing} of {n_inputs} items are in no part manifest (a part still running, killed or not started): run it again, then merge"
            ),
        });
    }
    let items: Vec<serde_json::Value> = best.into_iter().map(|b| b.expect("checked").0).collect();
    let failed = items
        .iter()
        .filter(|it| {
            it["nodes"].as_object().is_some_and(|n| {
                n.values()
                    .any(|v| !matches!(v["status"].as_str(), Some("cached" | "computed")))
            })
        })
        .count();
    let mut run = parts[0].clone();
    run["part"] = serde_json::json!({"schedule": "merged", "from": paths.iter().map(|p| p.file_name().unwrap_or_default().to_string_lossy().to_string()).collect::<Vec<_>>()});
    run["items"] = serde_json::Value::Array(items);
    // The trace: every part's rows (a part's trace is named like its manifest).
    let mut trace = format!("{TRACE_HEADER}\n");
    for p in &paths {
        let t = p.with_file_name(
            p.file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .replacen("run.", "trace.", 1)
                .replace(".json", ".tsv"),
        );
        let text = std::fs::read_to_string(&t).unwrap_or_default();
        for l in text.lines().skip(1) {
            trace.push_str(l);
            trace.push('\n');
        }
    }
    let space = symmetry_space(dir, &run);
    let symmetries = space["symmetries"].as_array().map_or(0, Vec::len);
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        crate::store::write_atomic(&path, bytes)
            .map_err(|source| ManifestError::Write { path, source })
    };
    write(TRACE_TSV, trace.as_bytes())?;
    write(
        SPACE_JSON,
        &serde_json::to_vec_pretty(&space).expect("json"),
    )?;
    write(RUN_JSON, &serde_json::to_vec_pretty(&run).expect("json"))?;
    Ok(Merged {
        parts: parts.len(),
        items: run["items"].as_array().map_or(0, Vec::len),
        failed,
        symmetries,
    })
}

/// The batch-level symmetry space (paper §5, Fig. 3, over the whole batch): every symmetry of
/// every finished item at its off-diagonality score, clustered together by the same
/// single-linkage cut the `characterize` node uses per shape (its `cluster_gap`, from the
/// manifest's params), so that alike symmetries of different shapes share a cluster.
pub fn symmetry_space(dir: &Path, run: &serde_json::Value) -> serde_json::Value {
    let gap = run["items"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|it| it["nodes"].as_object().into_iter().flat_map(|n| n.values()))
        .find(|n| n["kind"] == "characterize")
        .and_then(|n| n["params"].as_str())
        .and_then(|p| {
            super::plan::split_struct(p)?
                .into_iter()
                .find(|(k, _)| k == "cluster_gap")
                .and_then(|(_, v)| v.parse::<f64>().ok())
        });
    let mut points = Vec::new();
    for it in run["items"].as_array().into_iter().flatten() {
        let Some(item) = it["item"].as_str() else {
            continue;
        };
        let Some(doc) = std::fs::read(dir.join(item).join("symmetries.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        else {
            continue;
        };
        for s in doc["symmetries"].as_array().into_iter().flatten() {
            if let Some(score) = s["offdiag_score"].as_f64() {
                points.push((item.to_string(), s["id"].clone(), s["kind"].clone(), score));
            }
        }
    }
    let scores: Vec<f64> = points.iter().map(|p| p.3).collect();
    let clusters = gap.map(|g| symflow_stages::characterize::cluster_1d(&scores, g));
    serde_json::json!({
        "cluster_gap": gap,
        "symmetries": points.iter().enumerate().map(|(i, (item, id, kind, score))| serde_json::json!({
            "item": item, "id": id, "kind": kind, "offdiag_score": score,
            "batch_cluster": clusters.as_ref().map(|c| c[i]),
        })).collect::<Vec<_>>(),
    })
}

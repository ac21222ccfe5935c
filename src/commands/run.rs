//! `symflow run`, `plan`, `validate`, `stages`, `dag`: the pipeline commands.

use std::collections::HashSet;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;

use crate::engine::exec::{execute, Event, ExecOptions, Item, NodeOutcome, Status};
use crate::engine::items::collect_items;
use crate::engine::plan::{plan, split_struct, Override, Plan};
use crate::engine::spec::Source;
use crate::profile::Profile;
use crate::store::{node_key, Miss, Record, Store};
use crate::usage::PlanUsage;

/// The default pipeline, embedded so that `symflow run` works from any folder.
pub const DEFAULT_PIPELINE: &str = include_str!("../../pipelines/symmetry.ron");

/// Arguments shared by `run` and `plan`.
#[derive(Clone, Debug, clap::Args)]
pub struct PipelineArgs {
    /// The pipeline file (RON); `default` is the built-in `pipelines/symmetry.ron`.
    pub pipeline: String,
    /// Inputs: mesh files, folders (searched recursively for .off/.obj/.ply), list files
    /// (.txt/.list, one path per line) or built-in shapes such as `builtin:creature`.
    #[arg(required = true)]
    pub inputs: Vec<String>,
    /// Output folder: one sub-folder per item, plus run.json and trace.tsv.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Checkpoint folder (default: the profile's, else $SYMFLOW_CACHE, else ~/.cache/symflow).
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Override a parameter: `--set spec.k=50` (checked like the file).
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    pub set: Vec<String>,
    /// Recompute this node even when its checkpoint is valid (repeatable).
    #[arg(long)]
    pub force: Vec<String>,
    /// Items in flight at once (default: the profile's).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Memory budget for the items in flight (e.g. 8G): items wait while their estimated
    /// peaks (about 8 KiB per vertex plus 56 MiB for the default pipeline) would exceed it.
    #[arg(long, value_parser = super::cache::parse_size, value_name = "SIZE")]
    pub max_memory: Option<u64>,
    /// A run profile (RON), see configs/.
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Do not read or write checkpoints.
    #[arg(long)]
    pub no_cache: bool,
    /// On a failure, go on with the other items (every node's error_strategy becomes
    /// keep_going); the run still exits with 1 and lists the failures at the end.
    #[arg(long)]
    pub keep_going: bool,
    /// At the end of the run, write its visual report to OUT/report (as `symflow report`;
    /// off by default; `plan` ignores it).
    #[arg(long)]
    pub report: bool,
}

/// Loads and checks a pipeline (`default` = the embedded one).
///
/// # Errors
/// Unreadable file or plan errors (with file:line:column).
pub fn load_plan(pipeline: &str, set: &[String], workers: usize) -> anyhow::Result<Plan> {
    let source = if pipeline == "default" {
        Source {
            name: "pipelines/symmetry.ron (built in)".into(),
            text: DEFAULT_PIPELINE.into(),
        }
    } else {
        let text = std::fs::read_to_string(pipeline)
            .with_context(|| format!("cannot read pipeline {pipeline}"))?;
        Source {
            name: pipeline.into(),
            text,
        }
    };
    let overrides = set
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| anyhow::anyhow!(PlanUsage(e)))?;
    plan(source, &overrides, workers).map_err(|e| anyhow::anyhow!(PlanUsage(e.to_string())))
}

fn status_word(s: &Status) -> &'static str {
    match s {
        Status::Hit => "cached",
        Status::Computed => "computed",
        Status::Failed(_) => "failed",
        Status::Skipped => "skipped",
        Status::Cancelled => "cancelled",
    }
}

/// Writes the outputs of an item's sink nodes into `dir`.
fn write_item_outputs(
    dir: &Path,
    item: &Item,
    plan: &Plan,
    outputs: &[Option<Arc<Record>>],
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    super::outputs::sweep_stale_temps(dir)?;
    for i in plan.sinks() {
        let Some(record) = &outputs[i] else { continue };
        let id = &plan.nodes[i].id;
        for (port, artifact) in plan.nodes[i].stage.outputs().iter().zip(&record.outputs) {
            super::outputs::write_artifact(
                dir,
                &item.name,
                &item.location(),
                id,
                port.name,
                artifact,
            )?;
        }
    }
    Ok(())
}

fn manifest(
    plan: &Plan,
    profile: &Profile,
    items: &[Item],
    results: &[Option<Vec<NodeOutcome>>],
) -> serde_json::Value {
    let items_json: Vec<serde_json::Value> = items
        .iter()
        .zip(results)
        .map(|(item, r)| {
            let nodes: serde_json::Map<String, serde_json::Value> = plan
                .nodes
                .iter()
                .enumerate()
                .map(|(ni, n)| {
                    let v = match r.as_ref().map(|r| &r[ni]) {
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
            serde_json::json!({"item": item.name, "source": item.location(), "source_digest": item.digest, "nodes": nodes})
        })
        .collect();
    serde_json::json!({
        "schema": 1,
        "pipeline": plan.source.name,
        "pipeline_digest": plan.digest,
        "profile": profile,
        "items": items_json,
    })
}

/// Runs `symflow run`. Returns whether every item succeeded.
///
/// # Errors
/// Plan errors, unusable cache or output folder.
pub fn run(
    args: &PipelineArgs,
    threads: usize,
    par: faer::Par,
    quiet: bool,
) -> anyhow::Result<bool> {
    let profile = Profile::load(args.profile.as_deref())?;
    let jobs = args.jobs.unwrap_or(profile.jobs).max(1);
    let mut plan = load_plan(&args.pipeline, &args.set, profile.workers_for(jobs))?;
    if args.keep_going {
        for n in &mut plan.nodes {
            n.error_strategy = crate::engine::spec::ErrorStrategy::KeepGoing;
        }
    }
    for f in &args.force {
        if !plan.nodes.iter().any(|n| &n.id == f) {
            anyhow::bail!(PlanUsage(format!(
                "--force {f}: no such node (nodes: {})",
                plan.nodes
                    .iter()
                    .map(|n| n.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    let items = collect_items(&args.inputs, profile.max_file_bytes)
        .map_err(|e| anyhow::anyhow!(PlanUsage(e)))?;
    let store = if args.no_cache {
        None
    } else {
        Some(Store::open(&profile.cache_dir(args.cache.as_deref())).map_err(anyhow::Error::msg)?)
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    super::outputs::sweep_stale_temps(&args.out)
        .with_context(|| format!("cannot clean the output folder {}", args.out.display()))?;
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        let _ = ctrlc::set_handler(move || {
            if c.swap(true, std::sync::atomic::Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!(
                "symflow: interrupted; finishing the running stages (Ctrl-C again to quit now)"
            );
        });
    }
    let opts = ExecOptions {
        jobs: args.jobs.unwrap_or(profile.jobs).max(1),
        par,
        force: args.force.iter().cloned().collect::<HashSet<_>>(),
        cancel,
        max_memory: args.max_memory.or(profile.max_memory),
        estimates: if args.max_memory.or(profile.max_memory).is_some() {
            crate::engine::memory::estimates(&items)
        } else {
            Vec::new()
        },
    };
    let mut trace = std::io::BufWriter::new(std::fs::File::create(args.out.join("trace.tsv"))?);
    writeln!(
        trace,
        "item\tnode\tkind\tstatus\tcache_hit\tkey\twall_s\tattempts\tpeak_rss_mb\terror"
    )?;
    let mut results: Vec<Option<Vec<NodeOutcome>>> = vec![None; items.len()];
    let progress = crate::progress::Progress::new(
        items.len(),
        &plan,
        quiet || !std::io::stderr().is_terminal(),
        quiet,
    );
    let t0 = Instant::now();
    let mut write_error: Option<anyhow::Error> = None;
    let mut last_manifest = Instant::now() - std::time::Duration::from_secs(2);
    tracing::info!(
        threads,
        jobs = opts.jobs,
        items = items.len(),
        "run started"
    );
    execute(&plan, &items, store.as_ref(), &opts, &mut |e| match e {
        Event::Started { item, node } => progress.started(&items[item].name, &plan.nodes[node].id),
        Event::Finished {
            item,
            node,
            outcome,
        } => {
            let peak = crate::rss::peak_rss_bytes()
                .map_or(String::new(), |b| format!("{:.0}", b as f64 / 1048576.0));
            let err = match &outcome.status {
                Status::Failed(e) => e.replace(['\t', '\n'], " "),
                _ => String::new(),
            };
            let _ = writeln!(
                trace,
                "{}\t{}\t{}\t{}\t{}\t{}\t{:.4}\t{}\t{}\t{}",
                items[item].name,
                plan.nodes[node].id,
                plan.nodes[node].stage.kind(),
                status_word(&outcome.status),
                outcome.status == Status::Hit,
                outcome.key.as_deref().unwrap_or(""),
                outcome.wall_s,
                outcome.attempts,
                peak,
                err
            );
            progress.finished(
                &items[item].name,
                &plan.nodes[node].id,
                status_word(&outcome.status),
            );
        }
        Event::ItemDone {
            item,
            outcomes,
            outputs,
        } => {
            if outcomes
                .iter()
                .all(|o| matches!(o.status, Status::Hit | Status::Computed))
            {
                if let Err(e) = write_item_outputs(
                    &args.out.join(&items[item].name),
                    &items[item],
                    &plan,
                    &outputs,
                ) {
                    write_error.get_or_insert(anyhow::anyhow!(
                        "cannot write the outputs of {}: {e}",
                        items[item].name
                    ));
                }
            }
            results[item] = Some(outcomes);
            let _ = trace.flush();
            // The manifest is rewritten at most once a second (and at the end): rewriting it
            // per item would cost O(items²) on large batches.
            if last_manifest.elapsed().as_secs_f64() >= 1.0 {
                let json = serde_json::to_vec_pretty(&manifest(&plan, &profile, &items, &results))
                    .expect("json");
                let _ = super::outputs::write_atomic(&args.out.join("run.json"), &json);
                last_manifest = Instant::now();
            }
            progress.item_done(&items[item].name);
        }
    });
    progress.finish();
    trace.flush()?;
    let json =
        serde_json::to_vec_pretty(&manifest(&plan, &profile, &items, &results)).expect("json");
    super::outputs::write_atomic(&args.out.join("run.json"), &json)
        .with_context(|| format!("cannot write {}", args.out.join("run.json").display()))?;
    if let Some(e) = write_error {
        return Err(e);
    }
    // Summary on stderr.
    let mut failed = Vec::new();
    let (mut hits, mut computed) = (0, 0);
    for (item, r) in items.iter().zip(&results) {
        for o in r.iter().flatten() {
            match &o.status {
                Status::Hit => hits += 1,
                Status::Computed => computed += 1,
                Status::Failed(e) => failed.push(e.clone()),
                Status::Cancelled | Status::Skipped => {}
            }
        }
        let _ = item;
    }
    let ok_items = results
        .iter()
        .filter(|r| {
            r.as_ref().is_some_and(|r| {
                r.iter()
                    .all(|o| matches!(o.status, Status::Hit | Status::Computed))
            })
        })
        .count();
    if !quiet {
        eprintln!(
            "symflow: {ok_items} of {} items done in {:.2}s ({computed} computed, {hits} from checkpoints); outputs in {}",
            items.len(),
            t0.elapsed().as_secs_f64(),
            args.out.display()
        );
    }
    for f in &failed {
        eprintln!("symflow: error: {f}");
    }
    if args.report {
        let opts = crate::report::ReportOptions::default();
        crate::commands::report::report(&args.out, &args.out.join("report"), &opts, par, quiet)?;
    }
    Ok(ok_items == items.len())
}

/// `symflow plan`: for each (item, node), hit or miss and why, without running anything.
///
/// # Errors
/// As [`run`].
pub fn explain(args: &PipelineArgs) -> anyhow::Result<()> {
    let profile = Profile::load(args.profile.as_deref())?;
    let plan = load_plan(&args.pipeline, &args.set, profile.workers)?;
    let items = collect_items(&args.inputs, profile.max_file_bytes)
        .map_err(|e| anyhow::anyhow!(PlanUsage(e)))?;
    let store =
        Store::open(&profile.cache_dir(args.cache.as_deref())).map_err(anyhow::Error::msg)?;
    let previous: Option<serde_json::Value> = std::fs::read(args.out.join("run.json"))
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok());
    let force: HashSet<&String> = args.force.iter().collect();
    let mut out = std::io::stdout().lock();
    writeln!(out, "item\tnode\tkind\tdecision\treason")?;
    for item in &items {
        let prev_nodes = previous.as_ref().and_then(|p| {
            p["items"]
                .as_array()?
                .iter()
                .find(|i| i["item"] == item.name.as_str())
                .map(|i| i["nodes"].clone())
        });
        let mut digests: Vec<Option<Vec<String>>> = vec![None; plan.nodes.len()];
        for (ni, node) in plan.nodes.iter().enumerate() {
            let st = &node.stage;
            let inputs: Option<Vec<String>> = if node.inputs.is_empty() {
                Some(vec![item.digest.clone()])
            } else {
                node.inputs
                    .iter()
                    .map(|&(p, o)| digests[p].as_ref().map(|d| d[o].clone()))
                    .collect()
            };
            let (decision, reason) = match &inputs {
                None => {
                    let up: Vec<&str> = node
                        .inputs
                        .iter()
                        .filter(|&&(p, _)| digests[p].is_none())
                        .map(|&(p, _)| plan.nodes[p].id.as_str())
                        .collect();
                    ("run", format!("upstream {} will run first", up.join(", ")))
                }
                Some(inputs) => {
                    let key = node_key(st.kind(), st.version(), st.canonical_params(), inputs);
                    match store.get(st.kind(), st.version(), &key) {
                        Ok(r) if !force.contains(&node.id) => {
                            digests[ni] = Some(r.digests);
                            ("hit", "valid checkpoint".to_string())
                        }
                        Ok(_) => ("run", "forced (--force)".to_string()),
                        Err(Miss::Invalid(why)) => ("run", format!("checkpoint invalid: {why}")),
                        Err(Miss::Absent) => (
                            "run",
                            why_changed(
                                prev_nodes.as_ref().map(|p| &p[&node.id]),
                                st.version(),
                                st.canonical_params(),
                                inputs,
                                &key,
                            ),
                        ),
                    }
                }
            };
            writeln!(
                out,
                "{}\t{}\t{}\t{decision}\t{reason}",
                item.name,
                node.id,
                st.kind()
            )?;
        }
    }
    Ok(())
}

/// Which part of the key differs from the previous run's record.
fn why_changed(
    prev: Option<&serde_json::Value>,
    version: u32,
    params: &str,
    inputs: &[String],
    key: &str,
) -> String {
    let Some(prev) = prev.filter(|p| p["key"].is_string()) else {
        return "no checkpoint (not run before into this --out)".into();
    };
    if prev["key"] == key {
        return "no checkpoint (it was removed from the cache)".into();
    }
    let mut why = Vec::new();
    if prev["stage_version"].as_u64() != Some(version as u64) {
        why.push(format!(
            "stage version changed ({} -> {version})",
            prev["stage_version"]
        ));
    }
    if let Some(old) = prev["params"].as_str().filter(|&old| old != params) {
        let (a, b) = (
            split_struct(old).unwrap_or_default(),
            split_struct(params).unwrap_or_default(),
        );
        let mut changes: Vec<String> = b
            .iter()
            .filter_map(|(k, v)| match a.iter().find(|(ka, _)| ka == k) {
                Some((_, va)) if va == v => None,
                Some((_, va)) => Some(format!("{k}: {va} -> {v}")),
                None => Some(format!("{k}: (new) {v}")),
            })
            .collect();
        changes.extend(
            a.iter()
                .filter(|(k, _)| !b.iter().any(|(kb, _)| kb == k))
                .map(|(k, _)| format!("{k}: removed")),
        );
        why.push(format!("params changed ({})", changes.join(", ")));
    }
    let prev_inputs: Vec<String> = prev["input_digests"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    if prev_inputs != inputs {
        why.push("an input changed (upstream output or source file content)".into());
    }
    if why.is_empty() {
        why.push("store format changed".into());
    }
    why.join("; ")
}

/// `symflow dag`: the plan as Graphviz dot or Mermaid.
pub fn dag(plan: &Plan, mermaid: bool) -> String {
    let mut s = String::new();
    if mermaid {
        s.push_str("flowchart LR\n");
        for n in &plan.nodes {
            s.push_str(&format!("  {}[\"{} ({})\"]\n", n.id, n.id, n.stage.kind()));
        }
        for n in &plan.nodes {
            for (port, &(p, o)) in n.stage.inputs().iter().zip(&n.inputs) {
                s.push_str(&format!(
                    "  {} -- \"{} → {}\" --> {}\n",
                    plan.nodes[p].id,
                    plan.nodes[p].stage.outputs()[o].name,
                    port.name,
                    n.id
                ));
            }
        }
    } else {
        s.push_str("digraph pipeline {\n  rankdir=LR;\n");
        for n in &plan.nodes {
            s.push_str(&format!(
                "  \"{}\" [label=\"{}\\n({})\"];\n",
                n.id,
                n.id,
                n.stage.kind()
            ));
        }
        for n in &plan.nodes {
            for (port, &(p, o)) in n.stage.inputs().iter().zip(&n.inputs) {
                s.push_str(&format!(
                    "  \"{}\" -> \"{}\" [label=\"{} → {}\"];\n",
                    plan.nodes[p].id,
                    n.id,
                    plan.nodes[p].stage.outputs()[o].name,
                    port.name
                ));
            }
        }
        s.push_str("}\n");
    }
    s
}

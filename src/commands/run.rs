//! `symflow run`, `plan`, `validate`, `stages`, `dag`: the pipeline commands.

use std::collections::HashSet;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;

use crate::engine::claims::{ClaimOptions, Claims};
use crate::engine::exec::{execute, Event, ExecOptions, Item, Status};
use crate::engine::feed::{Feed, InOrder};
use crate::engine::items::collect_items;
use crate::engine::manifest::{self, status_word, Ledger, Part, Trace};
use crate::engine::plan::{plan, split_struct, Override, Plan};
use crate::engine::shard::{Shard, ShardError};
use crate::engine::spec::Source;
use crate::profile::Profile;
use crate::store::{node_key, Miss, Store, StoreError};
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
    /// peaks (about 11 KiB per vertex plus 76 MiB for the default pipeline) would exceed it.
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

/// How the items of a run are split among processes (`run` only).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ScaleArgs {
    /// Run only static shard I of N (0-based): the items whose source content hash falls in
    /// it, so renaming or reordering inputs moves nothing. `auto` reads the shard from a Slurm
    /// job array (SLURM_ARRAY_TASK_ID of --shards N; without N, the array itself: ID − MIN
    /// of SLURM_ARRAY_TASK_COUNT) or a Kubernetes Indexed Job (JOB_COMPLETION_INDEX of
    /// --shards N). A shard writes run.shard-I.json and trace.shard-I.tsv; `symflow merge OUT`
    /// gathers the shards.
    #[arg(long, value_name = "I/N|auto", conflicts_with = "schedule")]
    pub shard: Option<String>,
    /// With `--shard auto`: the number of shards (a Kubernetes Indexed Job's completions;
    /// on Slurm, lets `--array=I` rerun shard I alone); also read from SYMFLOW_SHARDS.
    #[arg(long, value_name = "N", requires = "shard")]
    pub shards: Option<usize>,
    /// `claim`: take items one at a time through claim files in OUT/claims, shared with
    /// every other process of the run (for uneven items); writes run.claim-W.json.
    #[arg(long, value_enum, value_name = "HOW")]
    pub schedule: Option<Schedule>,
    /// With `--schedule claim`: a claim not renewed for this long belongs to a dead process
    /// and is taken over (renewed every quarter of it while the item runs).
    #[arg(long, value_parser = parse_duration, default_value = "120s", value_name = "DURATION")]
    pub lease: std::time::Duration,
    /// With `--schedule claim`: this process's name in its manifest (default: host-pid;
    /// a rerun with the same name replaces that manifest).
    #[arg(long, value_name = "NAME")]
    pub worker: Option<String>,
}

/// How a process picks its items.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Schedule {
    /// Claim the next unclaimed item (dynamic, with leases).
    Claim,
}

/// Parses `90s`, `2m`, `500ms` or a number of seconds.
///
/// # Errors
/// Anything else, or a zero duration.
pub fn parse_duration(s: &str) -> Result<std::time::Duration, String> {
    let t = s.trim();
    let (num, unit) = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .map_or((t, "s"), |i| t.split_at(i));
    let x: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a duration (e.g. 90s, 2m, 500ms)"))?;
    let secs = match unit {
        "ms" => x / 1000.0,
        "s" => x,
        "m" => x * 60.0,
        "h" => x * 3600.0,
        _ => return Err(format!("`{s}`: unknown unit {unit} (ms, s, m, h)")),
    };
    if !(secs > 0.0) || !secs.is_finite() {
        return Err(format!("`{s}`: a duration must be positive"));
    }
    Ok(std::time::Duration::from_secs_f64(secs))
}

/// The part of the run this process does, and the items it knows it runs from the start.
fn choose_part(scale: &ScaleArgs, items: &[Item]) -> anyhow::Result<(Part, Vec<bool>)> {
    let usage = |e: String| anyhow::anyhow!(PlanUsage(e));
    if scale.schedule == Some(Schedule::Claim) {
        let worker = match &scale.worker {
            Some(w) => crate::engine::items::safe_name(w),
            None => format!("{}-{}", crate::provenance::hostname(), std::process::id()),
        };
        return Ok((Part::Claim(worker), vec![false; items.len()]));
    }
    if scale.worker.is_some() {
        return Err(usage("--worker names a process of --schedule claim".into()));
    }
    let shard = match scale.shard.as_deref() {
        None => return Ok((Part::Whole, vec![true; items.len()])),
        Some("auto") => Shard::from_env(&|k| std::env::var(k).ok(), scale.shards),
        Some(s) if scale.shards.is_some() => Err(ShardError::Syntax(format!(
            "{s} with --shards (give --shard auto, or I/N alone)"
        ))),
        Some(s) => Shard::parse(s),
    }
    .map_err(|e| usage(e.to_string()))?;
    let mine: Vec<bool> = items.iter().map(|i| shard.contains(&i.digest)).collect();
    tracing::info!(
        shard = %format!("{}/{}", shard.index, shard.count),
        items = mine.iter().filter(|&&m| m).count(),
        of = items.len(),
        "running one shard"
    );
    Ok((Part::Shard(shard), mine))
}

/// Stops the run on Ctrl-C (at the second, at once).
fn cancel_on_ctrl_c() -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let c = cancel.clone();
    let _ = ctrlc::set_handler(move || {
        if c.swap(true, std::sync::atomic::Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("symflow: interrupted; finishing the running stages (Ctrl-C again to quit now)");
    });
    cancel
}

/// Opens the run's store (none with `--no-cache`); a store where renames are not atomic is
/// a usage error.
fn open_store(args: &PipelineArgs, profile: &Profile) -> anyhow::Result<Option<Store>> {
    if args.no_cache {
        return Ok(None);
    }
    match Store::open(&profile.cache_dir(args.cache.as_deref())) {
        Ok(s) => Ok(Some(s)),
        Err(e @ StoreError::NoAtomicRename { .. }) => {
            Err(anyhow::anyhow!(PlanUsage(e.to_string())))
        }
        Err(e) => Err(anyhow::Error::msg(e)),
    }
}

/// The checked plan of `run`: `--keep-going` applied, every `--force` naming a node.
fn run_plan(args: &PipelineArgs, profile: &Profile, jobs: usize) -> anyhow::Result<Plan> {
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
    Ok(plan)
}

/// The executor's knobs of `run`.
fn exec_options(
    args: &PipelineArgs,
    profile: &Profile,
    jobs: usize,
    par: faer::Par,
    items: &[Item],
) -> ExecOptions {
    let max_memory = args.max_memory.or(profile.max_memory);
    ExecOptions {
        jobs,
        par,
        force: args.force.iter().cloned().collect::<HashSet<_>>(),
        cancel: cancel_on_ctrl_c(),
        max_memory,
        estimates: if max_memory.is_some() {
            crate::engine::memory::estimates(items)
        } else {
            Vec::new()
        },
    }
}

/// What a process records while its items run: the trace, the manifest (rewritten at most
/// once a second, at idle moments, and at the end: rewriting it per item would cost
/// O(items²) on large batches), the item outputs, and the progress display. Claims are marked
/// done only once a manifest listing their items is on disk.
struct Recorder<'a> {
    out: &'a std::path::Path,
    plan: &'a Plan,
    items: &'a [Item],
    trace: Trace,
    ledger: Ledger<'a>,
    progress: crate::progress::Progress,
    committer: Option<crate::engine::claims::Committer>,
    write_error: Option<anyhow::Error>,
    last_manifest: Instant,
    unsaved: bool,
}

impl Recorder<'_> {
    fn save(&mut self) {
        if self.ledger.write(self.out).is_ok() {
            if let Some(c) = &self.committer {
                c.commit();
            }
            self.unsaved = false;
        }
        self.last_manifest = Instant::now();
    }

    fn on_event(&mut self, e: Event) {
        let items = self.items;
        match e {
            Event::Idle if self.unsaved => self.save(),
            Event::Idle => {}
            Event::Started { item, node } => self
                .progress
                .started(&items[item].name, &self.plan.nodes[node].id),
            Event::Finished {
                item,
                node,
                outcome,
            } => {
                let n = &self.plan.nodes[node];
                self.trace
                    .row(&items[item].name, &n.id, n.stage.kind(), &outcome);
                self.progress
                    .finished(&items[item].name, &n.id, status_word(&outcome.status));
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
                    if let Err(e) = crate::engine::outputs::write_item_outputs(
                        &self.out.join(&items[item].name),
                        &items[item],
                        self.plan,
                        &outputs,
                    ) {
                        self.write_error.get_or_insert(anyhow::anyhow!(
                            "cannot write the outputs of {}: {e}",
                            items[item].name
                        ));
                    }
                }
                self.ledger.finish(item, outcomes);
                let _ = self.trace.flush();
                self.unsaved = true;
                if self.last_manifest.elapsed().as_secs_f64() >= 1.0 {
                    self.save();
                }
                self.progress.item_done(&items[item].name);
            }
        }
    }

    /// The final manifest and trace; the claims of the last items marked done.
    fn finish(&mut self) -> anyhow::Result<()> {
        self.progress.finish();
        self.trace.flush()?;
        let path = self.out.join(self.ledger.part().manifest_name());
        self.ledger
            .write(self.out)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if let Some(c) = &self.committer {
            c.commit();
        }
        match self.write_error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Runs `symflow run`. Returns whether every item this process ran succeeded.
///
/// # Errors
/// Plan errors, bad shard or schedule options, an unusable cache or output folder.
pub fn run(
    args: &PipelineArgs,
    scale: &ScaleArgs,
    threads: usize,
    par: faer::Par,
    quiet: bool,
) -> anyhow::Result<bool> {
    let profile = Profile::load(args.profile.as_deref())?;
    let jobs = args.jobs.unwrap_or(profile.jobs).max(1);
    let plan = run_plan(args, &profile, jobs)?;
    let items = collect_items(&args.inputs, profile.max_file_bytes)
        .map_err(|e| anyhow::anyhow!(PlanUsage(e)))?;
    let (part, mine) = choose_part(scale, &items)?;
    let store = open_store(args, &profile)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    crate::store::sweep_stale_temps(&args.out)
        .with_context(|| format!("cannot clean the output folder {}", args.out.display()))?;
    let opts = exec_options(args, &profile, jobs, par, &items);
    let mut claims = match &part {
        Part::Claim(_) => {
            let o = ClaimOptions {
                out: args.out.clone(),
                lease: scale.lease,
                plan_digest: plan.digest.clone(),
            };
            Some(Claims::new(&items, o).map_err(anyhow::Error::msg)?)
        }
        _ => None,
    };
    let trace_path = args.out.join(part.trace_name());
    let trace = Trace::create(&trace_path)
        .with_context(|| format!("cannot write {}", trace_path.display()))?;
    let whole = part == Part::Whole;
    // A claiming process does not know its items in advance: its bar counts the batch.
    let n_mine = match &claims {
        Some(_) => items.len(),
        None => mine.iter().filter(|&&m| m).count(),
    };
    // The store this run used, resolved (flag, profile or default), so `export` and `report`
    // find the checkpoints without being told `--cache` again.
    let mut recorded = profile.clone();
    let store_dir = profile.cache_dir(args.cache.as_deref());
    recorded.cache_dir = Some(std::path::absolute(&store_dir).unwrap_or(store_dir));
    let profile_json = serde_json::to_value(&recorded).expect("json");
    let mut rec = Recorder {
        out: &args.out,
        plan: &plan,
        items: &items,
        trace,
        ledger: Ledger::new(&plan, profile_json, &items, part, mine.clone()),
        progress: crate::progress::Progress::new(
            n_mine,
            &plan,
            quiet || !std::io::stderr().is_terminal(),
            quiet,
        ),
        committer: claims.as_ref().map(Claims::committer),
        write_error: None,
        last_manifest: Instant::now() - std::time::Duration::from_secs(2),
        unsaved: false,
    };
    let t0 = Instant::now();
    tracing::info!(
        threads,
        jobs = opts.jobs,
        items = items.len(),
        "run started"
    );
    let renewer = claims.as_ref().map(Claims::renew_in_background);
    let mut in_order = InOrder::new((0..items.len()).filter(|&i| mine[i]).collect());
    let feed: &mut dyn Feed = match claims.as_mut() {
        Some(c) => c,
        None => &mut in_order,
    };
    execute(&plan, &items, store.as_ref(), &opts, feed, &mut |e| {
        rec.on_event(e)
    });
    let finished = rec.finish();
    drop(claims);
    if let Some(r) = renewer {
        let _ = r.join();
    }
    finished?;
    if whole {
        let space = manifest::symmetry_space(&args.out, &rec.ledger.to_json());
        crate::store::write_atomic(
            &args.out.join(manifest::SPACE_JSON),
            &serde_json::to_vec_pretty(&space).expect("json"),
        )?;
    }
    let done = summarize(&rec.ledger, t0, args, quiet);
    if args.report && !whole {
        tracing::warn!(
            "--report on one part of a run: skipped (run `symflow report` after `symflow merge`)"
        );
    } else if args.report {
        let opts = crate::report::ReportOptions::default();
        crate::commands::report::report(&args.out, &args.out.join("report"), &opts, par, quiet)?;
    }
    Ok(done)
}

/// Prints the summary line and the failures; whether every item this process ran succeeded.
fn summarize(ledger: &Ledger<'_>, t0: Instant, args: &PipelineArgs, quiet: bool) -> bool {
    let mut failed = Vec::new();
    let (mut hits, mut computed, mut ran, mut ok_items) = (0, 0, 0, 0);
    for r in ledger.results().flatten() {
        ran += 1;
        let mut ok = true;
        for o in r {
            match &o.status {
                Status::Hit => hits += 1,
                Status::Computed => computed += 1,
                Status::Failed(e) => {
                    failed.push(e.clone());
                    ok = false;
                }
                Status::Cancelled | Status::Skipped => ok = false,
            }
        }
        ok_items += usize::from(ok);
    }
    if !quiet {
        eprintln!(
            "symflow: {ok_items} of {ran} items done in {:.2}s ({computed} computed, {hits} from checkpoints); outputs in {}",
            t0.elapsed().as_secs_f64(),
            args.out.display()
        );
    }
    for f in &failed {
        eprintln!("symflow: error: {f}");
    }
    ok_items == ran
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
    let previous = crate::engine::manifest::read_run_as_is(&args.out).ok();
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

//! The streaming executor: each node runs as `workers` threads fed by a bounded crossbeam
//! channel; one coordinator joins inputs by item, dispatches ready work, and admits new items
//! while fewer than `jobs` are in flight, so different meshes are in different stages at once.
//! Workers look checkpoints up before running and write them after.

use std::collections::HashSet;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crossbeam_channel::{bounded, unbounded, Receiver, Sender};
use symflow_stages::stage::{Artifact, ItemSource, StageCtx};

use super::feed::{Feed, Next};
use super::plan::Plan;
use super::spec::{ErrorStrategy, Keep};
use crate::store::{node_key, Miss, Record, Store};

/// One input of a run.
#[derive(Clone, Debug)]
pub struct Item {
    /// Unique, path-safe name (the output folder).
    pub name: String,
    /// Where the mesh comes from.
    pub source: ItemSource,
    /// Content digest of the source (file bytes, or the built-in name).
    pub digest: String,
}

impl Item {
    /// Where the item comes from, as recorded in the outputs: the file's absolute path (as
    /// given when it cannot be resolved), or `builtin:NAME`.
    pub fn location(&self) -> String {
        match &self.source {
            ItemSource::File { path, .. } => std::fs::canonicalize(path)
                .map_or_else(|_| path.clone(), |p| p.display().to_string()),
            ItemSource::Builtin(name) => name.clone(),
        }
    }
}

/// How one node fared on one item.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Valid checkpoint used.
    Hit,
    /// Computed (and checkpointed unless `keep` said otherwise).
    Computed,
    /// Failed; the message names the node and item.
    Failed(String),
    /// Not run because an upstream node failed.
    Skipped,
    /// Not run because the run was cancelled.
    Cancelled,
}

/// The outcome of one (item, node).
#[derive(Clone, Debug)]
pub struct NodeOutcome {
    /// What happened.
    pub status: Status,
    /// The cache key (absent when an input was missing).
    pub key: Option<String>,
    /// Digests of the inputs, in port order.
    pub input_digests: Vec<String>,
    /// Wall time in seconds.
    pub wall_s: f64,
    /// Why a checkpoint was not used (absent, invalid: reason, forced).
    pub miss_reason: Option<String>,
    /// Attempts made (retries + 1).
    pub attempts: u32,
}

/// Events for reporters (progress bars, manifests). Workers never draw anything.
#[derive(Clone, Debug)]
pub enum Event {
    /// A node started on an item.
    Started { item: usize, node: usize },
    /// A node finished on an item.
    Finished {
        item: usize,
        node: usize,
        outcome: NodeOutcome,
    },
    /// The feed has nothing to start for now (items held by other processes): a moment to
    /// save what is pending (manifests, claims).
    Idle,
    /// Every node of an item is resolved; `outputs[node]` holds what a sink produced (the
    /// outputs of other nodes are released as soon as all their consumers have started, so
    /// an item holds only the artifacts still to be read).
    ItemDone {
        item: usize,
        outcomes: Vec<NodeOutcome>,
        outputs: Vec<Option<Arc<Record>>>,
    },
}

/// Runtime knobs (never part of a cache key).
#[derive(Clone)]
pub struct ExecOptions {
    /// Items in flight at once.
    pub jobs: usize,
    /// Parallelism for the numerics of each stage.
    pub par: faer::Par,
    /// Node ids to recompute even with a valid checkpoint.
    pub force: HashSet<String>,
    /// Set to stop admitting items (Ctrl-C, or the first failure under `terminate`).
    pub cancel: Arc<AtomicBool>,
    /// Memory budget in bytes: an item is admitted only while the estimates of the items in
    /// flight plus its own fit (one item is always admitted, so a lone large item runs by
    /// itself, with a warning).
    pub max_memory: Option<u64>,
    /// Estimated peak bytes per item (`(items,)`; empty: no admission by memory).
    pub estimates: Vec<u64>,
}

struct Job {
    item: usize,
    node: usize,
    inputs: Vec<Arc<Record>>,
    ports: Vec<usize>,
}

enum Msg {
    Started(usize, usize),
    Done {
        item: usize,
        node: usize,
        outcome: NodeOutcome,
        record: Option<Arc<Record>>,
    },
}

struct ItemState {
    outcomes: Vec<Option<NodeOutcome>>,
    records: Vec<Option<Arc<Record>>>,
    /// Nodes whose job has been sent (they hold their inputs themselves).
    dispatched: Vec<bool>,
    resolved: usize,
}

/// Runs `plan` over the items of `items` that `feed` hands out, calling `on_event` from the
/// coordinator thread (in order). Returns when the feed has ended and every started item is
/// resolved, or on cancellation.
pub fn execute(
    plan: &Plan,
    items: &[Item],
    store: Option<&Store>,
    opts: &ExecOptions,
    feed: &mut dyn Feed,
    on_event: &mut dyn FnMut(Event),
) {
    let n_nodes = plan.nodes.len();
    let sinks: HashSet<usize> = plan.sinks().into_iter().collect();
    // Consumers of each node: a non-sink's record is dropped once they all have started.
    let consumers: Vec<Vec<usize>> = (0..n_nodes)
        .map(|p| {
            (0..n_nodes)
                .filter(|&c| plan.nodes[c].inputs.iter().any(|&(q, _)| q == p))
                .collect()
        })
        .collect();
    let (done_tx, done_rx) = unbounded::<Msg>();
    let mut job_txs: Vec<Sender<Job>> = Vec::new();
    let mut job_rxs: Vec<Receiver<Job>> = Vec::new();
    for _ in 0..n_nodes {
        let (tx, rx) = bounded::<Job>(opts.jobs.max(1));
        job_txs.push(tx);
        job_rxs.push(rx);
    }
    std::thread::scope(|scope| {
        for (ni, node) in plan.nodes.iter().enumerate() {
            for _ in 0..node.workers {
                let rx = job_rxs[ni].clone();
                let done = done_tx.clone();
                let is_sink = sinks.contains(&ni);
                scope.spawn(move || {
                    for job in rx.iter() {
                        let _ = done.send(Msg::Started(job.item, job.node));
                        let (outcome, record) = run_job(plan, items, store, opts, &job, is_sink);
                        let _ = done.send(Msg::Done {
                            item: job.item,
                            node: job.node,
                            outcome,
                            record,
                        });
                    }
                });
            }
        }
        drop(done_tx);
        drop(job_rxs);

        let mut states: Vec<Option<ItemState>> = (0..items.len()).map(|_| None).collect();
        // An item the feed gave that waits for memory to be admitted.
        let mut held: Option<usize> = None;
        let mut ended = false;
        let mut in_flight = 0;
        let mut reserved: u64 = 0;
        let sources: Vec<usize> = (0..n_nodes)
            .filter(|&i| plan.nodes[i].inputs.is_empty())
            .collect();
        let admit = |states: &mut Vec<Option<ItemState>>, i: usize| {
            states[i] = Some(ItemState {
                outcomes: vec![None; n_nodes],
                records: vec![None; n_nodes],
                dispatched: vec![false; n_nodes],
                resolved: 0,
            });
            for &s in &sources {
                let _ = job_txs[s].send(Job {
                    item: i,
                    node: s,
                    inputs: vec![],
                    ports: vec![],
                });
            }
        };
        loop {
            let mut wait = None;
            while !ended && in_flight < opts.jobs.max(1) && !opts.cancel.load(Ordering::Relaxed) {
                let next = match held.take() {
                    Some(i) => i,
                    None => match feed.next() {
                        Next::Item(i) => i,
                        Next::Wait(d) => {
                            wait = Some(d);
                            break;
                        }
                        Next::End => {
                            ended = true;
                            break;
                        }
                    },
                };
                let need = opts.estimates.get(next).copied().unwrap_or(0);
                if let Some(max) = opts.max_memory {
                    if in_flight > 0 && reserved + need > max {
                        tracing::debug!(
                            "holding back {} ({} MB estimated, {} MB of --max-memory {} MB in use)",
                            items[next].name,
                            need >> 20,
                            reserved >> 20,
                            max >> 20
                        );
                        held = Some(next);
                        break;
                    }
                    if need > max {
                        tracing::warn!(
                            "{} needs about {} MB, more than --max-memory {} MB: running it alone",
                            items[next].name,
                            need >> 20,
                            max >> 20
                        );
                    }
                }
                admit(&mut states, next);
                reserved += need;
                in_flight += 1;
            }
            if opts.cancel.load(Ordering::Relaxed) && in_flight == 0 {
                // Items never admitted are reported as cancelled.
                let rest: Vec<usize> = held.take().into_iter().chain(feed.abandon()).collect();
                for i in rest {
                    let outcomes: Vec<NodeOutcome> =
                        (0..n_nodes).map(|_| cancelled(Status::Cancelled)).collect();
                    on_event(Event::ItemDone {
                        item: i,
                        outcomes,
                        outputs: vec![None; n_nodes],
                    });
                }
                break;
            }
            if wait.is_some() {
                on_event(Event::Idle);
            }
            if in_flight == 0 {
                match wait {
                    Some(d) => {
                        std::thread::sleep(d);
                        continue;
                    }
                    None if ended => break,
                    None => {}
                }
            }
            let msg = match wait {
                Some(d) => match done_rx.recv_timeout(d) {
                    Ok(m) => m,
                    Err(crossbeam_channel::RecvTimeoutError::Timeout) => continue,
                    Err(crossbeam_channel::RecvTimeoutError::Disconnected) => break,
                },
                None => match done_rx.recv() {
                    Ok(m) => m,
                    Err(_) => break,
                },
            };
            let (item, node, outcome, record) = match msg {
                Msg::Started(item, node) => {
                    on_event(Event::Started { item, node });
                    continue;
                }
                Msg::Done {
                    item,
                    node,
                    outcome,
                    record,
                } => (item, node, outcome, record),
            };
            if let Status::Failed(_) = outcome.status {
                if plan.nodes[node].error_strategy != ErrorStrategy::KeepGoing {
                    opts.cancel.store(true, Ordering::Relaxed);
                }
            }
            on_event(Event::Finished {
                item,
                node,
                outcome: outcome.clone(),
            });
            let state = states[item].as_mut().expect("admitted item");
            state.outcomes[node] = Some(outcome);
            state.records[node] = record;
            state.resolved += 1;
            // Dispatch or skip consumers whose inputs are now all resolved.
            let mut stack = vec![node];
            while let Some(done_node) = stack.pop() {
                for (ci, c) in plan.nodes.iter().enumerate() {
                    if state.outcomes[ci].is_some()
                        || !c.inputs.iter().any(|&(p, _)| p == done_node)
                    {
                        continue;
                    }
                    if !c.inputs.iter().all(|&(p, _)| state.outcomes[p].is_some()) {
                        continue;
                    }
                    let all_ok = c.inputs.iter().all(|&(p, _)| state.records[p].is_some());
                    if all_ok {
                        let inputs = c
                            .inputs
                            .iter()
                            .map(|&(p, _)| state.records[p].clone().expect("checked"))
                            .collect();
                        let ports = c.inputs.iter().map(|&(_, o)| o).collect();
                        state.dispatched[ci] = true;
                        let _ = job_txs[ci].send(Job {
                            item,
                            node: ci,
                            inputs,
                            ports,
                        });
                    } else {
                        let upstream_cancelled = c.inputs.iter().any(|&(p, _)| {
                            matches!(
                                state.outcomes[p].as_ref().map(|o| &o.status),
                                Some(Status::Cancelled)
                            )
                        });
                        let o = cancelled(if upstream_cancelled {
                            Status::Cancelled
                        } else {
                            Status::Skipped
                        });
                        on_event(Event::Finished {
                            item,
                            node: ci,
                            outcome: o.clone(),
                        });
                        state.outcomes[ci] = Some(o);
                        state.resolved += 1;
                        stack.push(ci);
                    }
                }
            }
            // Release what no one will read: outputs of non-sinks whose consumers have all
            // started (their jobs hold the inputs they need) or were skipped.
            for (p, cs) in consumers.iter().enumerate() {
                if !cs.is_empty()
                    && cs
                        .iter()
                        .all(|&c| state.dispatched[c] || state.outcomes[c].is_some())
                {
                    state.records[p] = None;
                }
            }
            if state.resolved == n_nodes {
                let st = states[item].take().expect("state");
                let outcomes: Vec<NodeOutcome> = st
                    .outcomes
                    .into_iter()
                    .map(|o| o.expect("resolved"))
                    .collect();
                let ok = outcomes
                    .iter()
                    .all(|o| matches!(o.status, Status::Hit | Status::Computed));
                // The feed first: a manifest saved while handling `ItemDone` lists the item,
                // and marks its claim done only if the feed already knows it finished (told
                // after, a process that saved then and went on waiting kept the claim
                // running, renewed, for ever: two claiming processes could wait on each
                // other's finished items).
                feed.finished(item, ok);
                on_event(Event::ItemDone {
                    item,
                    outcomes,
                    outputs: st.records,
                });
                in_flight -= 1;
                reserved -= opts.estimates.get(item).copied().unwrap_or(0);
            }
        }
        drop(job_txs);
    });
}

fn cancelled(status: Status) -> NodeOutcome {
    NodeOutcome {
        status,
        key: None,
        input_digests: vec![],
        wall_s: 0.0,
        miss_reason: None,
        attempts: 0,
    }
}

fn run_job(
    plan: &Plan,
    items: &[Item],
    store: Option<&Store>,
    opts: &ExecOptions,
    job: &Job,
    is_sink: bool,
) -> (NodeOutcome, Option<Arc<Record>>) {
    let t0 = Instant::now();
    let node = &plan.nodes[job.node];
    let item = &items[job.item];
    let _span = tracing::info_span!("stage", node = %node.id, item = %item.name).entered();
    let stage = &node.stage;
    let input_digests: Vec<String> = if job.inputs.is_empty() {
        vec![item.digest.clone()]
    } else {
        job.inputs
            .iter()
            .zip(&job.ports)
            .map(|(r, &o)| r.digests[o].clone())
            .collect()
    };
    let key = node_key(
        stage.kind(),
        stage.version(),
        stage.canonical_params(),
        &input_digests,
    );
    let mut outcome = NodeOutcome {
        status: Status::Cancelled,
        key: Some(key.clone()),
        input_digests,
        wall_s: 0.0,
        miss_reason: None,
        attempts: 0,
    };
    if opts.cancel.load(Ordering::Relaxed) {
        return (outcome, None);
    }
    let checkpoint =
        store.filter(|_| node.keep == Keep::All || (node.keep == Keep::Final && is_sink));
    if opts.force.contains(&node.id) {
        outcome.miss_reason = Some("forced (--force)".into());
    } else if let Some(store) = checkpoint {
        match store.get(stage.kind(), stage.version(), &key) {
            Ok(record) => {
                outcome.status = Status::Hit;
                outcome.wall_s = t0.elapsed().as_secs_f64();
                return (outcome, Some(Arc::new(record)));
            }
            Err(Miss::Absent) => outcome.miss_reason = Some("no checkpoint".into()),
            Err(Miss::Invalid(why)) => {
                tracing::warn!(node = %node.id, item = %item.name, "checkpoint {} is invalid ({why}); recomputing", store.path(stage.kind(), &key).display());
                outcome.miss_reason = Some(format!("invalid checkpoint: {why}"));
            }
        }
    } else {
        outcome.miss_reason = Some("not checkpointed (keep)".into());
    }
    let attempts = match node.error_strategy {
        ErrorStrategy::Retry(n) => n + 1,
        _ => 1,
    };
    let refs: Vec<&Artifact> = job
        .inputs
        .iter()
        .zip(&job.ports)
        .map(|(r, &o)| &r.outputs[o])
        .collect();
    let cx = StageCtx {
        item: &item.name,
        cancel: &opts.cancel,
        source: job.inputs.is_empty().then_some(&item.source),
        par: opts.par,
    };
    let mut last_err = String::new();
    for attempt in 1..=attempts {
        outcome.attempts = attempt;
        let result = std::panic::catch_unwind(AssertUnwindSafe(|| stage.run(&refs, &cx)));
        let outputs = match result {
            Ok(Ok(outputs)) => outputs,
            Ok(Err(symflow_stages::stage::StageError::Cancelled)) => {
                outcome.status = Status::Cancelled;
                return (outcome, None);
            }
            Ok(Err(e)) => {
                last_err = e.to_string();
                continue;
            }
            Err(panic) => {
                let msg = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                last_err = format!("the stage panicked: {msg}");
                continue;
            }
        };
        let record = match Record::new(outputs) {
            Ok(r) => r,
            Err(e) => {
                last_err = format!("cannot encode outputs: {e}");
                continue;
            }
        };
        if let Some(store) = checkpoint {
            if let Err(e) = store.put(stage.kind(), stage.version(), &key, &record) {
                last_err = e;
                continue;
            }
        }
        outcome.status = Status::Computed;
        outcome.wall_s = t0.elapsed().as_secs_f64();
        return (outcome, Some(Arc::new(record)));
    }
    outcome.status = Status::Failed(format!(
        "failed to run node `{}` ({}) on item `{}`: {last_err}",
        node.id,
        stage.kind(),
        item.name
    ));
    outcome.wall_s = t0.elapsed().as_secs_f64();
    (outcome, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::plan::PlanNode;
    use crate::engine::registry::DynStage;
    use crate::engine::spec::{Pos, Source};
    use symflow_stages::stage::{Artifact, ArtifactKind, LoadedMesh, Port, StageError};

    const MESH: &[Port] = &[Port::new("mesh", ArtifactKind::Mesh)];

    /// Test stages over meshes: `PanicOnBoom`, a source that panics on item `boom` and yields
    /// an empty mesh otherwise; `PassMesh`, which passes its input mesh on.
    enum MeshStage {
        PanicOnBoom,
        PassMesh,
    }
    use MeshStage::{PanicOnBoom, PassMesh};

    impl DynStage for MeshStage {
        fn kind(&self) -> &'static str {
            match self {
                PanicOnBoom => "test_panic",
                PassMesh => "test_pass",
            }
        }
        fn version(&self) -> u32 {
            1
        }
        fn inputs(&self) -> &'static [Port] {
            match self {
                PanicOnBoom => &[],
                PassMesh => MESH,
            }
        }
        fn outputs(&self) -> &'static [Port] {
            MESH
        }
        fn canonical_params(&self) -> &str {
            "()"
        }
        fn run(
            &self,
            inputs: &[&Artifact],
            cx: &StageCtx<'_>,
        ) -> Result<Vec<Artifact>, StageError> {
            match self {
                PanicOnBoom => {
                    assert!(cx.item != "boom", "boom");
                    Ok(vec![Artifact::Mesh(LoadedMesh {
                        mesh: Default::default(),
                        report: Default::default(),
                    })])
                }
                PassMesh => Ok(vec![inputs[0].clone()]),
            }
        }
    }

    /// Every item of `items` through `plan`, `jobs` at a time, without a store.
    fn run_all(plan: &Plan, items: &[Item], jobs: usize, on_event: &mut dyn FnMut(Event)) {
        let opts = ExecOptions {
            jobs,
            par: faer::Par::Seq,
            force: Default::default(),
            cancel: Arc::new(AtomicBool::new(false)),
            max_memory: None,
            estimates: Vec::new(),
        };
        let mut feed = super::super::feed::InOrder::all(items.len());
        execute(plan, items, None, &opts, &mut feed, on_event);
    }

    fn node(
        id: &str,
        stage: Box<dyn DynStage>,
        inputs: Vec<(usize, usize)>,
        error_strategy: ErrorStrategy,
    ) -> PlanNode {
        PlanNode {
            id: id.into(),
            stage,
            inputs,
            workers: 1,
            error_strategy,
            keep: Keep::None,
            pos: Pos::default(),
        }
    }

    fn item(name: &str) -> Item {
        Item {
            name: name.into(),
            source: ItemSource::Builtin(name.into()),
            digest: name.into(),
        }
    }

    #[test]
    fn a_panicking_stage_becomes_an_error_naming_node_and_item() {
        for strategy in [ErrorStrategy::KeepGoing, ErrorStrategy::Terminate] {
            let plan = Plan {
                source: Source {
                    name: "test".into(),
                    text: String::new(),
                },
                nodes: vec![node("src", Box::new(PanicOnBoom), vec![], strategy)],
                digest: String::new(),
            };
            let items = [item("boom"), item("fine")];
            let mut done = Vec::new();
            run_all(&plan, &items, 1, &mut |e| {
                if let Event::ItemDone { item, outcomes, .. } = e {
                    done.push((item, outcomes[0].status.clone()));
                }
            });
            done.sort_by_key(|d| d.0);
            assert_eq!(done.len(), 2, "{strategy:?}: {done:?}");
            assert_eq!(done[0].1, Status::Failed("failed to run node `src` (test_panic) on item `boom`: the stage panicked: boom".into()));
            let expected = if strategy == ErrorStrategy::KeepGoing {
                Status::Computed
            } else {
                Status::Cancelled
            };
            assert_eq!(done[1].1, expected, "{strategy:?}");
        }
    }

    /// Records the items it is told finished, in a list the run's events can see.
    struct Recording {
        inner: super::super::feed::InOrder,
        finished: std::rc::Rc<std::cell::RefCell<Vec<usize>>>,
    }

    impl Feed for Recording {
        fn next(&mut self) -> super::super::feed::Next {
            self.inner.next()
        }
        fn finished(&mut self, item: usize, _ok: bool) {
            self.finished.borrow_mut().push(item);
        }
        fn abandon(&mut self) -> Vec<usize> {
            self.inner.abandon()
        }
    }

    #[test]
    fn the_feed_knows_an_item_finished_before_its_item_done_is_handled() {
        // A claiming feed marks an item's claim done when the manifest saved in the
        // `ItemDone` handling is written: it must know the item finished by then.
        let plan = Plan {
            source: Source {
                name: "test".into(),
                text: String::new(),
            },
            nodes: vec![node(
                "src",
                Box::new(PanicOnBoom),
                vec![],
                ErrorStrategy::Terminate,
            )],
            digest: String::new(),
        };
        let items = [item("one"), item("two"), item("three")];
        let finished = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
        let mut feed = Recording {
            inner: super::super::feed::InOrder::all(items.len()),
            finished: finished.clone(),
        };
        let opts = ExecOptions {
            jobs: 2,
            par: faer::Par::Seq,
            force: Default::default(),
            cancel: Arc::new(AtomicBool::new(false)),
            max_memory: None,
            estimates: Vec::new(),
        };
        let mut done = 0;
        execute(&plan, &items, None, &opts, &mut feed, &mut |e| {
            if let Event::ItemDone { item, .. } = e {
                assert!(
                    finished.borrow().contains(&item),
                    "item {item} not yet told finished"
                );
                done += 1;
            }
        });
        assert_eq!(done, 3);
    }

    #[test]
    fn intermediate_outputs_are_released_and_sinks_kept() {
        // src → a → b, and src → b's sibling c: src is released once a and c have started, a
        // once b has; b and c are sinks.
        let plan = Plan {
            source: Source {
                name: "test".into(),
                text: String::new(),
            },
            nodes: [
                ("src", PanicOnBoom, vec![]),
                ("a", PassMesh, vec![(0, 0)]),
                ("b", PassMesh, vec![(1, 0)]),
                ("c", PassMesh, vec![(0, 0)]),
            ]
            .into_iter()
            .map(|(id, stage, inputs)| node(id, Box::new(stage), inputs, ErrorStrategy::Terminate))
            .collect(),
            digest: String::new(),
        };
        let items = [item("one"), item("two")];
        let mut seen = 0;
        run_all(&plan, &items, 2, &mut |e| {
            if let Event::ItemDone {
                outcomes, outputs, ..
            } = e
            {
                seen += 1;
                assert!(outcomes.iter().all(|o| o.status == Status::Computed));
                let kept: Vec<bool> = outputs.iter().map(Option::is_some).collect();
                assert_eq!(kept, [false, false, true, true]);
            }
        });
        assert_eq!(seen, 2);
    }
}

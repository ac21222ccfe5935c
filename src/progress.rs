//! Progress: an indicatif bar (items done / in flight, a line per busy node, ETA) on a
//! terminal; plain log lines otherwise. Only this module draws; the engine emits events.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::engine::plan::Plan;

/// Reports a run's progress.
pub struct Progress {
    bars: Option<(MultiProgress, ProgressBar, BTreeMap<String, ProgressBar>)>,
    busy: Mutex<BTreeMap<String, Vec<String>>>,
    total: usize,
    done: Mutex<usize>,
    quiet: bool,
    t0: Instant,
}

impl Progress {
    /// Bars when `plain` is false (stderr is a terminal), log lines otherwise; nothing if quiet.
    pub fn new(total: usize, plan: &Plan, plain: bool, quiet: bool) -> Self {
        let bars = (!plain).then(|| {
            let mp = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
            let main = mp.add(ProgressBar::new(total as u64));
            main.set_style(
                ProgressStyle::with_template(
                    "{prefix:>10} [{bar:30}] {pos}/{len} items, {msg} (eta {eta})",
                )
                .expect("template")
                .progress_chars("=> "),
            );
            main.set_prefix("symflow");
            let mut nodes = BTreeMap::new();
            for n in &plan.nodes {
                let b = mp.add(ProgressBar::new_spinner());
                b.set_style(ProgressStyle::with_template("{prefix:>10} {msg}").expect("template"));
                b.set_prefix(n.id.clone());
                nodes.insert(n.id.clone(), b);
            }
            (mp, main, nodes)
        });
        Self {
            bars,
            busy: Mutex::new(BTreeMap::new()),
            total,
            done: Mutex::new(0),
            quiet,
            t0: Instant::now(),
        }
    }

    fn redraw(&self, node: &str) {
        if let Some((_, main, nodes)) = &self.bars {
            let busy = self.busy.lock().expect("progress lock");
            let items = busy.get(node).cloned().unwrap_or_default();
            if let Some(b) = nodes.get(node) {
                b.set_message(if items.is_empty() {
                    "idle".to_string()
                } else {
                    format!("running on {}", items.join(", "))
                });
            }
            let in_flight: usize = busy.values().map(Vec::len).sum();
            main.set_message(format!("{in_flight} stages running"));
        }
    }

    /// A node started on an item.
    pub fn started(&self, item: &str, node: &str) {
        self.busy
            .lock()
            .expect("progress lock")
            .entry(node.to_string())
            .or_default()
            .push(item.to_string());
        self.redraw(node);
    }

    /// A node finished on an item.
    pub fn finished(&self, item: &str, node: &str, status: &str) {
        if let Some(v) = self.busy.lock().expect("progress lock").get_mut(node) {
            v.retain(|i| i != item);
        }
        self.redraw(node);
        if self.bars.is_none() && !self.quiet {
            eprintln!(
                "[{:>7.2}s] {item} {node}: {status}",
                self.t0.elapsed().as_secs_f64()
            );
        }
    }

    /// Every node of an item is resolved.
    pub fn item_done(&self, item: &str) {
        let mut done = self.done.lock().expect("progress lock");
        *done += 1;
        match &self.bars {
            Some((_, main, _)) => main.set_position(*done as u64),
            None if !self.quiet => eprintln!(
                "[{:>7.2}s] item {item} done ({}/{})",
                self.t0.elapsed().as_secs_f64(),
                *done,
                self.total
            ),
            None => {}
        }
    }

    /// Clears the bars.
    pub fn finish(&self) {
        if let Some((mp, main, nodes)) = &self.bars {
            main.finish_and_clear();
            for b in nodes.values() {
                b.finish_and_clear();
            }
            let _ = mp.clear();
        }
    }
}

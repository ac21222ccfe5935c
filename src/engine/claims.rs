//! Dynamic claims (`--schedule claim`): every process of a run takes the next item nobody
//! holds, through a claim file `OUT/claims/<item>.claim` in the run's output folder (which all
//! processes share, like the store). The claim holds a lease the holder renews every
//! `lease / 4` while the item runs; a claim whose lease has run out belongs to a process that
//! died, and the next process to look takes it over. An item is marked done in its claim only
//! after the process's manifest that lists it is on disk, so a process killed in between
//! leaves a stale claim and the item is run again (from its checkpoints).
//!
//! What this assumes of the filesystem (NFS, Lustre, a Kubernetes volume all qualify):
//! `link(2)` fails when the target exists (a claim is created by linking a complete temp file
//! to its name, so no one reads half a claim), `rename(2)` within a folder is atomic, and the
//! machines' clocks agree to well under the lease (leases are compared with the local clock).
//! Two processes that both judge a lease stale race on `rename` of the claim away; one wins.
//! A holder whose claim was taken (it was stalled past its lease) logs a warning and finishes
//! the item anyway: the outputs are content-addressed, so the worst case is work done twice.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::exec::Item;
use super::feed::{Feed, Next};
use super::manifest::unix_now as now;

/// The folder of claim files inside a run's output folder.
pub const CLAIMS_DIR: &str = "claims";

/// What a claim file holds (JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The holder: `host-pid-nanos`, unique per process.
    pub owner: String,
    /// The pipeline's digest: a claim of another pipeline is stale.
    pub plan_digest: String,
    /// The item's source content key: a claim of other content is stale.
    pub item_digest: String,
    /// `running`, `done` or `failed`.
    pub state: String,
    /// When the lease was last renewed (or the state last changed), seconds since the epoch.
    pub renewed: f64,
    /// Lease length in seconds.
    pub lease_s: f64,
}

/// The process's claim identity and lease.
#[derive(Clone, Debug)]
pub struct ClaimOptions {
    /// The run's output folder (claims go to `out/claims/`).
    pub out: PathBuf,
    /// Lease length: a running claim not renewed for this long is stale.
    pub lease: Duration,
    /// The pipeline's digest.
    pub plan_digest: String,
}

/// Claims shared by the feed and the renewer thread.
struct Held {
    /// item → claim body, for the items this process holds and runs.
    running: HashMap<usize, Claim>,
}

/// What the feed, its renewer and its committer share.
struct Shared {
    dir: PathBuf,
    opts: ClaimOptions,
    owner: String,
    started: f64,
    /// `(name, source digest)` per item.
    items: Vec<(String, String)>,
    held: Mutex<Held>,
    /// Items finished here whose claims are marked done at the next [`Committer::commit`].
    finished: Mutex<Vec<(usize, bool)>>,
    stop: AtomicBool,
}

/// The claim feed: hands out the items this process managed to claim.
pub struct Claims {
    shared: Arc<Shared>,
    pos: usize,
    /// Items held by other live processes, to look at again when the first pass is over.
    elsewhere: Vec<usize>,
}

/// Marks finished items' claims done; cloned out of the feed for the run's event handler.
#[derive(Clone)]
pub struct Committer(Arc<Shared>);

static TMP: AtomicU64 = AtomicU64::new(0);

/// Claim errors: the claims folder cannot be used (I/O, with the path).
#[derive(Debug, thiserror::Error)]
#[error("claim file {path}: {source}")]
pub struct ClaimError {
    /// The file or folder.
    pub path: PathBuf,
    /// The I/O error.
    #[source]
    pub source: std::io::Error,
}

enum Look {
    Mine,
    Done,
    Elsewhere,
}

impl Claims {
    /// A claim feed over `items`; creates `out/claims/`.
    ///
    /// # Errors
    /// The folder cannot be created.
    pub fn new(items: &[Item], opts: ClaimOptions) -> Result<Self, ClaimError> {
        let dir = opts.out.join(CLAIMS_DIR);
        std::fs::create_dir_all(&dir).map_err(|source| ClaimError {
            path: dir.clone(),
            source,
        })?;
        let _ = crate::store::sweep_stale_temps(&dir);
        let started = now();
        let owner = format!(
            "{}-{}-{}",
            crate::provenance::hostname(),
            std::process::id(),
            (started * 1e9) as u64 % 1_000_000_000
        );
        Ok(Self {
            shared: Arc::new(Shared {
                dir,
                owner,
                started,
                opts,
                items: items
                    .iter()
                    .map(|i| (i.name.clone(), i.digest.clone()))
                    .collect(),
                held: Mutex::new(Held {
                    running: HashMap::new(),
                }),
                finished: Mutex::new(Vec::new()),
                stop: AtomicBool::new(false),
            }),
            pos: 0,
            elsewhere: Vec::new(),
        })
    }

    /// A handle that marks finished items done (see [`Committer::commit`]).
    pub fn committer(&self) -> Committer {
        Committer(self.shared.clone())
    }

    /// This process's owner id, as written in its claims.
    pub fn owner(&self) -> &str {
        &self.shared.owner
    }

    /// Marks the claims of items finished since the last call done (or failed).
    pub fn commit(&self) {
        self.committer().commit();
    }
}

impl Shared {
    fn path(&self, item: usize) -> PathBuf {
        self.dir.join(format!("{}.claim", self.items[item].0))
    }

    fn body(&self, item: usize, state: &str) -> Claim {
        Claim {
            owner: self.owner.clone(),
            plan_digest: self.opts.plan_digest.clone(),
            item_digest: self.items[item].1.clone(),
            state: state.into(),
            renewed: now(),
            lease_s: self.opts.lease.as_secs_f64(),
        }
    }

    /// Whether `c` (read from the claim of `item`) still stands for this run's item.
    fn stale(&self, item: usize, c: &Claim) -> bool {
        c.plan_digest != self.opts.plan_digest
            || c.item_digest != self.items[item].1
            || match c.state.as_str() {
                "running" => now() > c.renewed + c.lease_s,
                // A failure is tried again by processes started after it was recorded.
                "failed" => c.renewed < self.started,
                "done" => false,
                _ => true,
            }
    }

    fn commit(&self) {
        let finished: Vec<(usize, bool)> =
            std::mem::take(&mut *self.finished.lock().expect("claims"));
        for (item, ok) in finished {
            let body = self.body(item, if ok { "done" } else { "failed" });
            self.held.lock().expect("claims").running.remove(&item);
            let path = self.path(item);
            match read_claim(&path) {
                Some(c) if c.owner == self.owner => {
                    if let Err(e) = replace(&path, &body) {
                        tracing::warn!("cannot mark {} done: {e}", path.display());
                    }
                }
                other => tracing::warn!(
                    item = %self.items[item].0,
                    "finished an item whose claim {} holds now (the lease ran out while it ran)",
                    other.map_or("nobody".to_string(), |c| c.owner)
                ),
            }
        }
    }

    /// Tries to take `item`.
    fn look(&self, item: usize) -> Look {
        let path = self.path(item);
        for _ in 0..3 {
            let body = self.body(item, "running");
            match create_exclusive(&path, &body) {
                Ok(true) => {
                    self.held.lock().expect("claims").running.insert(item, body);
                    return Look::Mine;
                }
                Ok(false) => {}
                Err(e) => {
                    tracing::warn!(
                        "cannot claim {}: {e}; leaving it to the others",
                        path.display()
                    );
                    return Look::Elsewhere;
                }
            }
            let Some(current) = read_claim(&path) else {
                // Removed between our link and our read (a takeover in progress): look again.
                continue;
            };
            if !self.stale(item, &current) {
                return if current.state == "running" {
                    Look::Elsewhere
                } else {
                    Look::Done
                };
            }
            // Take over: move the stale claim aside (one process wins this rename), check that
            // what we moved is what we judged stale, and try to create ours.
            let aside = self.dir.join(format!(
                ".{}.stale-{}-{}",
                self.items[item].0,
                self.owner,
                TMP.fetch_add(1, Ordering::Relaxed)
            ));
            if std::fs::rename(&path, &aside).is_err() {
                continue; // another process moved it first
            }
            match read_claim(&aside) {
                Some(moved) if moved == current => {
                    tracing::warn!(
                        item = %self.items[item].0,
                        "taking over the claim of {} (state {}, last renewed {:.0} s ago, lease {} s)",
                        current.owner,
                        current.state,
                        now() - current.renewed,
                        current.lease_s
                    );
                    let _ = std::fs::remove_file(&aside);
                    // Its checkpoint writes may have left temp files in folders this
                    // process has swept already.
                    crate::store::note_dead_writer();
                }
                _ => {
                    // It was renewed in between: put it back unless someone else claimed.
                    let _ = std::fs::hard_link(&aside, &path);
                    let _ = std::fs::remove_file(&aside);
                }
            }
        }
        Look::Elsewhere
    }
}

impl Committer {
    /// Marks the claims of items finished since the last call done (or failed). Call it
    /// after the manifest that lists those items was written.
    pub fn commit(&self) {
        self.0.commit();
    }
}

impl Claims {
    /// Starts the thread that renews this process's running claims every `lease / 4`; it
    /// stops when the feed is dropped.
    pub fn renew_in_background(&self) -> std::thread::JoinHandle<()> {
        let shared = self.shared.clone();
        std::thread::spawn(move || {
            let Shared {
                held,
                stop,
                dir,
                items,
                owner,
                opts,
                ..
            } = &*shared;
            let period = opts.lease / 4;
            let step = Duration::from_millis(50).min(period);
            let mut since = Duration::ZERO;
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(step);
                since += step;
                if since < period {
                    continue;
                }
                since = Duration::ZERO;
                let mut held = held.lock().expect("claims");
                let mut lost = Vec::new();
                for (&item, body) in held.running.iter_mut() {
                    let path = dir.join(format!("{}.claim", items[item].0));
                    match read_claim(&path) {
                        Some(c) if c.owner == *owner => {
                            body.renewed = now();
                            if let Err(e) = replace(&path, body) {
                                tracing::warn!("cannot renew {}: {e}", path.display());
                            }
                        }
                        _ => {
                            tracing::warn!(
                                item = %items[item].0,
                                "the claim was taken over by another process (this one was stalled past its lease); finishing the item anyway"
                            );
                            lost.push(item);
                        }
                    }
                }
                held.running.retain(|i, _| !lost.contains(i));
            }
        })
    }

    /// How often a process with nothing to start looks at the others' running claims: often
    /// enough that the last process does not linger after the batch is done (a look reads
    /// one small file per such claim), and at least four times per lease.
    fn poll(&self) -> Duration {
        (self.shared.opts.lease / 4).clamp(Duration::from_millis(20), Duration::from_millis(250))
    }
}

impl Drop for Claims {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        // Temp claim files of processes killed while writing one, and their manifests' in
        // the run folder (swept once at the start of the run, maybe before they died).
        let _ = crate::store::sweep_stale_temps(&self.shared.dir);
        let _ = crate::store::sweep_stale_temps(&self.shared.opts.out);
    }
}

impl Feed for Claims {
    fn next(&mut self) -> Next {
        while self.pos < self.shared.items.len() {
            let i = self.pos;
            self.pos += 1;
            match self.shared.look(i) {
                Look::Mine => return Next::Item(i),
                Look::Done => {}
                Look::Elsewhere => self.elsewhere.push(i),
            }
        }
        // Every item was looked at: wait for the others' items, taking over the stale ones.
        let mut k = 0;
        while k < self.elsewhere.len() {
            let i = self.elsewhere[k];
            match self.shared.look(i) {
                Look::Mine => {
                    self.elsewhere.swap_remove(k);
                    return Next::Item(i);
                }
                Look::Done => {
                    self.elsewhere.swap_remove(k);
                }
                Look::Elsewhere => k += 1,
            }
        }
        if self.elsewhere.is_empty() {
            Next::End
        } else {
            Next::Wait(self.poll())
        }
    }

    fn finished(&mut self, item: usize, ok: bool) {
        self.shared
            .finished
            .lock()
            .expect("claims")
            .push((item, ok));
    }

    fn abandon(&mut self) -> Vec<usize> {
        // Unclaimed items are not this process's; its running claims go stale and are taken.
        self.pos = self.shared.items.len();
        self.elsewhere.clear();
        Vec::new()
    }
}

/// A claim file's content, or `None` when it is missing or not a claim.
pub fn read_claim(path: &Path) -> Option<Claim> {
    serde_json::from_slice(&std::fs::read(path).ok()?).ok()
}

fn temp_beside(path: &Path) -> PathBuf {
    path.with_file_name(format!(
        ".{}.tmp-{}-{}@{}",
        path.file_name()
            .map_or("claim".into(), |n| n.to_string_lossy()),
        std::process::id(),
        TMP.fetch_add(1, Ordering::Relaxed),
        crate::provenance::hostname()
    ))
}

fn write_temp(path: &Path, c: &Claim) -> std::io::Result<PathBuf> {
    use std::io::Write as _;
    let tmp = temp_beside(path);
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(&serde_json::to_vec(c).map_err(std::io::Error::other)?)?;
    f.sync_all()?;
    Ok(tmp)
}

/// Creates `path` holding `c` unless it exists: `Ok(false)` when it does.
fn create_exclusive(path: &Path, c: &Claim) -> std::io::Result<bool> {
    let tmp = write_temp(path, c)?;
    let r = std::fs::hard_link(&tmp, path);
    let _ = std::fs::remove_file(&tmp);
    match r {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(e),
    }
}

/// Replaces `path` by a file holding `c` (temp + rename).
fn replace(path: &Path, c: &Claim) -> std::io::Result<()> {
    let tmp = write_temp(path, c)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use symflow_stages::stage::ItemSource;

    fn items(n: usize) -> Vec<Item> {
        (0..n)
            .map(|i| Item {
                name: format!("m{i}"),
                source: ItemSource::Builtin(format!("builtin:torus:{}", 20 + i)),
                digest: format!("d{i}"),
            })
            .collect()
    }

    fn feed(out: &Path, items: &[Item], lease_ms: u64) -> Claims {
        Claims::new(
            items,
            ClaimOptions {
                out: out.to_path_buf(),
                lease: Duration::from_millis(lease_ms),
                plan_digest: "p".into(),
            },
        )
        .expect("claims")
    }

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("symflow-claims-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn two_feeds_split_the_items_and_wait_for_each_other() {
        let out = scratch("split");
        let its = items(4);
        let (mut a, mut b) = (feed(&out, &its, 60_000), feed(&out, &its, 60_000));
        assert_eq!(a.next(), Next::Item(0));
        assert_eq!(b.next(), Next::Item(1), "b skips a's item");
        assert_eq!(a.next(), Next::Item(2));
        assert_eq!(b.next(), Next::Item(3));
        assert!(matches!(a.next(), Next::Wait(_)), "b's items are live");
        for i in [1, 3] {
            b.finished(i, true);
        }
        b.commit();
        assert_eq!(b.next(), Next::Wait(b.poll()), "a's items are live");
        a.finished(0, true);
        a.finished(2, false);
        a.commit();
        assert_eq!(a.next(), Next::End);
        assert_eq!(
            b.next(),
            Next::End,
            "a failure is not retried by a process started before it"
        );
        let c = feed(&out, &its, 60_000);
        let mut c = c;
        assert_eq!(
            c.next(),
            Next::Item(2),
            "a later process retries the failure"
        );
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn a_stale_lease_is_taken_over_and_another_pipelines_claim_is_ignored() {
        // Leases of 1.5 s: a loaded machine (the other tests, a build beside them) can stall
        // a thread for a good part of a second, and a shorter lease then runs out between
        // the first two claims (seen with 200 ms in a CI run).
        let lease = 1500;
        let out = scratch("stale");
        let its = items(1);
        let mut dead = feed(&out, &its, lease);
        assert_eq!(dead.next(), Next::Item(0));
        let mut live = feed(&out, &its, lease);
        assert!(matches!(live.next(), Next::Wait(_)));
        std::thread::sleep(Duration::from_millis(lease + 300));
        assert_eq!(live.next(), Next::Item(0), "the lease ran out");
        let claim = read_claim(&out.join(CLAIMS_DIR).join("m0.claim")).expect("claim");
        assert_eq!(claim.owner, live.owner());
        // A renewed lease is not taken.
        let _renewer = live.renew_in_background();
        std::thread::sleep(Duration::from_millis(2 * lease));
        let mut third = feed(&out, &its, lease);
        assert!(
            matches!(third.next(), Next::Wait(_)),
            "renewed every lease/4"
        );
        // Another pipeline's done claim does not count as done.
        live.finished(0, true);
        live.commit();
        let mut other = Claims::new(
            &its,
            ClaimOptions {
                out: out.clone(),
                lease: Duration::from_secs(60),
                plan_digest: "q".into(),
            },
        )
        .expect("claims");
        assert_eq!(other.next(), Next::Item(0));
        let _ = std::fs::remove_dir_all(&out);
    }
}

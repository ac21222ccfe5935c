//! Content-addressed checkpoints: `<cache>/<kind>/<key[..2]>/<key>.bin`, written to a temp
//! file in the same folder, fsynced and renamed, so a reader sees a whole file or none; read
//! back only after the header and the payload checksum agree. Anything else is a logged miss.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};
use symflow_stages::stage::Artifact;

use super::codec::{decode, encode};

/// Age past which a temp file (of a checkpoint or an item output) cannot belong to a write
/// that is still running, where the writer's process cannot be looked up.
pub const STALE_TEMP_AGE: std::time::Duration = std::time::Duration::from_secs(3600);

/// Store format version. Changelog:
/// - 1: header `{format, kind, stage_version, key, artifact kinds, payload_len, checksum}` after
///   the magic, bincode payload `Vec<Artifact>` plus per-output digests.
pub const STORE_FORMAT: u32 = 1;

const MAGIC: &[u8; 8] = b"SYMFLOWC";

#[derive(Debug, Serialize, Deserialize)]
struct Header {
    format: u32,
    kind: String,
    stage_version: u32,
    key: String,
    artifacts: Vec<String>,
    payload_len: u64,
    checksum: [u8; 32],
}

/// A node's outputs for one item, with the content digest of each (the downstream keys use
/// the digests: early cutoff).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Outputs in port order.
    pub outputs: Vec<Artifact>,
    /// blake3 of each output's encoding, hex.
    pub digests: Vec<String>,
}

impl Record {
    /// Builds a record, computing the digests.
    ///
    /// # Errors
    /// Encoding failures.
    pub fn new(outputs: Vec<Artifact>) -> Result<Self, String> {
        let digests = outputs
            .iter()
            .map(|a| encode(a).map(|b| blake3::hash(&b).to_hex().to_string()))
            .collect::<Result<_, _>>()?;
        Ok(Self { outputs, digests })
    }
}

/// Why a checkpoint was not used.
#[derive(Debug, PartialEq, Eq)]
pub enum Miss {
    /// No file.
    Absent,
    /// A file that failed a check (the reason is logged; the file will be replaced).
    Invalid(String),
}

/// Filesystem types (as `/proc/self/mountinfo` names them) that emulate `rename` by copying
/// and deleting, or do not have it: object stores mounted through FUSE. A store there could
/// hand a reader half a checkpoint, so [`Store::open`] refuses them.
pub const NON_ATOMIC_RENAME: &[&str] = &[
    "fuse.s3fs",
    "fuse.gcsfuse",
    "fuse.goofys",
    "fuse.mountpoint-s3",
    "fuse.rclone",
    "fuse.blobfuse",
    "fuse.blobfuse2",
];

/// Why a store cannot be opened.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The folder cannot be created.
    #[error("cannot create the cache folder {}: {msg}", root.display())]
    Create {
        /// The store's root.
        root: PathBuf,
        /// The I/O error.
        msg: String,
    },
    /// The folder cannot be written.
    #[error("the cache folder {} is not writable: {msg}", root.display())]
    NotWritable {
        /// The store's root.
        root: PathBuf,
        /// The I/O error.
        msg: String,
    },
    /// Renames in the folder are not atomic (a usage error: exit code 2).
    #[error("the cache folder {} cannot hold checkpoints safely: {why}; the store needs atomic rename within a folder (local disks, NFS, Lustre, most Kubernetes volumes have it): choose another --cache", root.display())]
    NoAtomicRename {
        /// The store's root.
        root: PathBuf,
        /// What the check found.
        why: String,
    },
}

/// The filesystem type of the mount holding `path` (absolute), from the text of
/// `/proc/self/mountinfo`: the longest mount point that is a prefix of `path`.
pub fn filesystem_of(mountinfo: &str, path: &Path) -> Option<String> {
    let unescape = |s: &str| {
        s.replace("\\040", " ")
            .replace("\\011", "\t")
            .replace("\\134", "\\")
    };
    mountinfo
        .lines()
        .filter_map(|l| {
            let (pre, post) = l.split_once(" - ")?;
            let mount = unescape(pre.split(' ').nth(4)?);
            let fs = post.split(' ').next()?.to_string();
            path.starts_with(&mount).then_some((mount.len(), fs))
        })
        .max_by_key(|(len, _)| *len)
        .map(|(_, fs)| fs)
}

/// The checkpoint store rooted at a cache folder.
#[derive(Clone, Debug)]
pub struct Store {
    root: PathBuf,
    /// Folders whose dead writers' temp files this process has already removed, with the
    /// [`WRITERS_DIED`] count at the time.
    swept: std::sync::Arc<std::sync::Mutex<std::collections::HashMap<PathBuf, u64>>>,
}

/// Writers this process has learnt are gone (a claim taken over from a killed process): a
/// folder swept before such news is swept again at its next write, so a temp file the dead
/// writer left there after the first sweep is not left behind.
static WRITERS_DIED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Tells the stores of this process that a writer died (see [`WRITERS_DIED`]).
pub fn note_dead_writer() {
    WRITERS_DIED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

/// The writer of a checkpoint temp file name: `.tmp-<pid>-<n>@<host>-<key>` (host given) or the
/// earlier `.tmp-<pid>-<n>-<key>`, with `<key>` 64 hex digits.
fn checkpoint_temp_writer(name: &str) -> Option<(u32, Option<String>)> {
    let rest = name.strip_prefix(".tmp-")?;
    let cut = rest.len().checked_sub(65)?;
    let (head, key) = rest.split_at(cut);
    if !key.starts_with('-') || !key[1..].bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let (ids, host) = match head.split_once('@') {
        Some((ids, h)) if !h.is_empty() => (ids, Some(h.to_string())),
        Some(_) => return None,
        None => (head, None),
    };
    let (pid, n) = ids.split_once('-')?;
    n.parse::<u64>().ok()?;
    Some((pid.parse().ok()?, host))
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

impl Store {
    /// Opens (creating) the store at `root`, after checking that it can be shared: the folder
    /// is writable, a rename over an existing file replaces it (the probe), and the filesystem
    /// is not one known to emulate rename by copy and delete ([`NON_ATOMIC_RENAME`]), where a
    /// reader could see half a checkpoint.
    ///
    /// # Errors
    /// The folder cannot be created or written, or renames in it are not atomic.
    pub fn open(root: &Path) -> Result<Self, StoreError> {
        std::fs::create_dir_all(root).map_err(|e| StoreError::Create {
            root: root.to_path_buf(),
            msg: e.to_string(),
        })?;
        let not_writable = |e: std::io::Error| StoreError::NotWritable {
            root: root.to_path_buf(),
            msg: e.to_string(),
        };
        let host = crate::provenance::hostname();
        let (a, b) = (
            root.join(format!(".probe-{}@{host}-a", std::process::id())),
            root.join(format!(".probe-{}@{host}-b", std::process::id())),
        );
        std::fs::write(&a, b"new").map_err(not_writable)?;
        let probe = std::fs::write(&b, b"old")
            .and_then(|()| std::fs::rename(&a, &b))
            .and_then(|()| std::fs::read(&b));
        let _ = std::fs::remove_file(&a);
        let _ = std::fs::remove_file(&b);
        match probe {
            Ok(bytes) if bytes == b"new" => {}
            Ok(_) => {
                return Err(StoreError::NoAtomicRename {
                    root: root.to_path_buf(),
                    why: "a rename over an existing file did not replace it".into(),
                })
            }
            Err(e) => {
                return Err(StoreError::NoAtomicRename {
                    root: root.to_path_buf(),
                    why: format!("a rename over an existing file failed ({e})"),
                })
            }
        }
        if let Some(fs) = std::fs::read_to_string("/proc/self/mountinfo")
            .ok()
            .and_then(|m| {
                filesystem_of(
                    &m,
                    &std::fs::canonicalize(root).unwrap_or(root.to_path_buf()),
                )
            })
        {
            if NON_ATOMIC_RENAME.contains(&fs.as_str()) {
                return Err(StoreError::NoAtomicRename {
                    root: root.to_path_buf(),
                    why: format!("it is on a {fs} mount, which renames by copy and delete"),
                });
            }
        }
        Ok(Self {
            root: root.to_path_buf(),
            swept: Default::default(),
        })
    }

    /// The store's root.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the checkpoint of `key` for `kind` lives.
    pub fn path(&self, kind: &str, key: &str) -> PathBuf {
        self.root
            .join(kind)
            .join(&key[..2])
            .join(format!("{key}.bin"))
    }

    /// Reads and verifies a checkpoint.
    ///
    /// # Errors
    /// [`Miss::Absent`] without a file; [`Miss::Invalid`] for a file that fails any check.
    pub fn get(&self, kind: &str, stage_version: u32, key: &str) -> Result<Record, Miss> {
        let path = self.path(kind, key);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Miss::Absent),
            Err(e) => return Err(Miss::Invalid(format!("cannot read: {e}"))),
        };
        decode_checkpoint(&bytes, kind, stage_version, key)
    }

    /// Removes, the first time this process writes into `dir` (and again after news of a
    /// dead writer, [`note_dead_writer`]), the checkpoint temp files there of writers that
    /// are gone (a run killed mid-write); see [`super::atomic`] for how a writer on another
    /// machine is told apart. Failures are logged, never fatal.
    fn sweep_once(&self, dir: &Path) {
        let epoch = WRITERS_DIED.load(std::sync::atomic::Ordering::Relaxed);
        let before = self
            .swept
            .lock()
            .expect("store")
            .insert(dir.to_path_buf(), epoch);
        if before == Some(epoch) {
            return;
        }
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            let Some((pid, host)) = checkpoint_temp_writer(&name.to_string_lossy()) else {
                continue;
            };
            let Ok(modified) = e.metadata().and_then(|m| m.modified()) else {
                continue;
            };
            if super::atomic::writer_gone(pid, host.as_deref(), modified) {
                match std::fs::remove_file(e.path()) {
                    Ok(()) => {
                        tracing::info!(file = %e.path().display(), pid, "removed a checkpoint temp file of a killed run")
                    }
                    Err(err) => tracing::warn!("cannot remove {}: {err}", e.path().display()),
                }
            }
        }
    }

    /// Writes a checkpoint atomically (temp file, fsync, rename). Concurrent writers of the same
    /// key write identical content; the last rename wins.
    ///
    /// # Errors
    /// I/O errors (a full disk, a read-only folder), with the path.
    pub fn put(
        &self,
        kind: &str,
        stage_version: u32,
        key: &str,
        record: &Record,
    ) -> Result<u64, String> {
        let path = self.path(kind, key);
        let dir = path.parent().expect("checkpoint has a folder");
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let bytes = encode_checkpoint(kind, stage_version, key, record)?;
        self.sweep_once(dir);
        let tmp = dir.join(format!(
            ".tmp-{}-{}@{}-{key}",
            std::process::id(),
            TMP_COUNTER.fetch_add(1, Ordering::Relaxed),
            crate::provenance::hostname()
        ));
        let write = || -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            f.sync_all()?;
            std::fs::rename(&tmp, &path)?;
            Ok(())
        };
        write().map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("cannot write checkpoint {}: {e}", path.display())
        })?;
        Ok(bytes.len() as u64)
    }
}

/// Verifies and decodes the bytes of a checkpoint file expected to hold `kind` at
/// `stage_version` under `key`: magic, header, store format, kind, version, key, payload
/// length and blake3 checksum, then the payload. Never panics on hostile bytes (fuzzed).
///
/// # Errors
/// [`Miss::Invalid`] naming the first check that failed.
pub fn decode_checkpoint(
    bytes: &[u8],
    kind: &str,
    stage_version: u32,
    key: &str,
) -> Result<Record, Miss> {
    let bad = |why: String| Miss::Invalid(why);
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(bad("not a symflow checkpoint (bad magic)".into()));
    }
    let hlen = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")) as usize;
    let header_bytes = bytes
        .get(12..12 + hlen)
        .ok_or_else(|| bad("truncated header".into()))?;
    let header: Header = decode(header_bytes).map_err(|e| bad(format!("bad header: {e}")))?;
    if header.format != STORE_FORMAT {
        return Err(bad(format!(
            "store format {} (this symflow writes {STORE_FORMAT})",
            header.format
        )));
    }
    if header.kind != kind || header.stage_version != stage_version || header.key != key {
        return Err(bad("header does not match its key".into()));
    }
    let payload = &bytes[12 + hlen..];
    if payload.len() as u64 != header.payload_len {
        return Err(bad(format!(
            "payload is {} bytes, header says {}",
            payload.len(),
            header.payload_len
        )));
    }
    if blake3::hash(payload).as_bytes() != &header.checksum {
        return Err(bad("payload checksum mismatch".into()));
    }
    decode(payload).map_err(|e| bad(format!("bad payload: {e}")))
}

/// The bytes of a checkpoint file for `record` (magic, header length, header, payload), as
/// [`Store::put`] writes them.
///
/// # Errors
/// Encoding failures.
pub fn encode_checkpoint(
    kind: &str,
    stage_version: u32,
    key: &str,
    record: &Record,
) -> Result<Vec<u8>, String> {
    let payload = encode(record)?;
    let header = Header {
        format: STORE_FORMAT,
        kind: kind.to_string(),
        stage_version,
        key: key.to_string(),
        artifacts: record
            .outputs
            .iter()
            .map(|a| a.kind().to_string())
            .collect(),
        payload_len: payload.len() as u64,
        checksum: *blake3::hash(&payload).as_bytes(),
    };
    let hb = encode(&header)?;
    let mut out = Vec::with_capacity(12 + hb.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(hb.len() as u32).to_le_bytes());
    out.extend_from_slice(&hb);
    out.extend_from_slice(&payload);
    Ok(out)
}

/// The key of a node run: blake3 over the store format, kind, stage version, canonical params
/// and the digests of the inputs in port order.
pub fn node_key(
    kind: &str,
    stage_version: u32,
    canonical_params: &str,
    input_digests: &[String],
) -> String {
    let mut h = blake3::Hasher::new();
    h.update(b"symflow-node-key\0");
    h.update(&STORE_FORMAT.to_le_bytes());
    for part in [kind, &stage_version.to_string(), canonical_params] {
        h.update(part.as_bytes());
        h.update(b"\0");
    }
    for d in input_digests {
        h.update(d.as_bytes());
        h.update(b"\0");
    }
    h.finalize().to_hex().to_string()
}

/// Decodes a checkpoint payload (what follows the header) into a record, without the
/// checksum: for tools and fuzzing; the store itself reads through [`decode_checkpoint`].
///
/// # Errors
/// Malformed or trailing bytes.
pub fn decode_record(bytes: &[u8]) -> Result<Record, String> {
    decode(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unhex(s: &str) -> Vec<u8> {
        (0..s.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
            .collect()
    }

    #[test]
    fn the_fuzzers_out_of_memory_input_is_rejected_without_allocating() {
        // fuzz/artifacts/checkpoint/oom-1f510c05…: a payload whose string length prefix
        // asked bincode for 4.2 GB.
        let bytes = unhex(
            "53000000000000000000000000000000005300000000000000000000000000000000000000000000\
             fcfcfcfcfcfcfcfcfcfcfcfc0000000000000000000000000000000000000000000000000000530000\
             000000000000000000000000000000000000000000000000007a00000000000000000000000000000\
             0000000003b59233d",
        );
        assert_eq!(bytes.len(), 130);
        // Refused by the decoder's cap before any allocation (unbounded, the decoder would
        // first allocate the 4.2 GB and then fail on the missing bytes).
        let e = decode_record(&bytes).unwrap_err();
        assert!(e.to_lowercase().contains("limit"), "{e}");
        assert!(decode_checkpoint(&bytes, "eigs", 1, "k").is_err());
    }
}

#[cfg(test)]
mod fs_tests {
    use super::*;

    const MOUNTINFO: &str = "22 1 8:1 / / rw,relatime shared:1 - ext4 /dev/sda1 rw\n\
        40 22 0:35 / /mnt/s3 rw,nosuid shared:20 - fuse.s3fs s3fs rw,user_id=0\n\
        41 22 0:36 / /mnt/nfs\\040home rw shared:21 - nfs4 srv:/home rw,vers=4.2\n";

    #[test]
    fn the_mount_of_a_path_is_its_longest_mount_point() {
        assert_eq!(
            filesystem_of(MOUNTINFO, Path::new("/mnt/s3/cache")).as_deref(),
            Some("fuse.s3fs")
        );
        assert_eq!(
            filesystem_of(MOUNTINFO, Path::new("/mnt/nfs home/c")).as_deref(),
            Some("nfs4")
        );
        assert_eq!(
            filesystem_of(MOUNTINFO, Path::new("/mnt/s3x")).as_deref(),
            Some("ext4"),
            "a component, not a string prefix"
        );
        assert!(NON_ATOMIC_RENAME.contains(&"fuse.s3fs") && !NON_ATOMIC_RENAME.contains(&"nfs4"));
    }

    #[test]
    fn checkpoint_temp_names_name_their_writer() {
        let key = "ab".repeat(32);
        assert_eq!(
            checkpoint_temp_writer(&format!(".tmp-12-3@node-7-{key}")),
            Some((12, Some("node-7".into())))
        );
        assert_eq!(
            checkpoint_temp_writer(&format!(".tmp-12-3-{key}")),
            Some((12, None))
        );
        assert_eq!(
            checkpoint_temp_writer(".tmp-99999-0-stale"),
            None,
            "not a key"
        );
        assert_eq!(checkpoint_temp_writer(&format!("{key}.bin")), None);
    }

    #[test]
    fn a_local_store_passes_the_rename_probe_and_leaves_no_probe_behind() {
        let root = std::env::temp_dir().join(format!("symflow-probe-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        Store::open(&root).expect("a local folder is fine");
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 0);
        let _ = std::fs::remove_dir_all(&root);
    }
}

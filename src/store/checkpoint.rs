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

/// The checkpoint store rooted at a cache folder.
#[derive(Clone, Debug)]
pub struct Store {
    root: PathBuf,
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

impl Store {
    /// Opens (creating) the store at `root`.
    ///
    /// # Errors
    /// The folder cannot be created or is not writable (checked by writing a probe file).
    pub fn open(root: &Path) -> Result<Self, String> {
        std::fs::create_dir_all(root)
            .map_err(|e| format!("cannot create the cache folder {}: {e}", root.display()))?;
        let probe = root.join(format!(".probe-{}", std::process::id()));
        std::fs::write(&probe, b"")
            .map_err(|e| format!("the cache folder {} is not writable: {e}", root.display()))?;
        let _ = std::fs::remove_file(probe);
        Ok(Self {
            root: root.to_path_buf(),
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
        let tmp = dir.join(format!(
            ".tmp-{}-{}-{key}",
            std::process::id(),
            TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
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

//! Writing files so that a reader sees the old content or the new, never half: a temp file
//! beside the target, then a rename within the folder (atomic on every POSIX filesystem,
//! NFS and Lustre included). Temp names carry the writer's pid and host, so that a sweep on
//! one machine of a shared folder never removes the temp file of a live writer on another.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temp file `.<name>.tmp-<pid>-<n>@<host>` beside it and a
/// rename; the temp file is removed when the write fails. A process killed between the two
/// leaves the temp file behind: [`sweep_stale_temps`] collects it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other(format!("{} names no file", path.display())))?;
    let tmp = path.with_file_name(format!(
        ".{}.tmp-{}-{}@{}",
        name.to_string_lossy(),
        std::process::id(),
        TMP_COUNTER.fetch_add(1, Ordering::Relaxed),
        crate::provenance::hostname()
    ));
    let r = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// The writer of a temp file name of [`write_atomic`]: `(pid, Some(host))` for
/// `.<name>.tmp-<pid>-<n>@<host>`, `(pid, None)` for the earlier forms `.<name>.tmp-<pid>-<n>`
/// and `<stem>.tmp-<pid>`; `None` for any other name.
fn temp_writer(file_name: &str) -> Option<(u32, Option<&str>)> {
    let number = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
    let (_, tail) = file_name.rsplit_once(".tmp-")?;
    let (tail, host) = match tail.split_once('@') {
        Some((t, h)) if file_name.starts_with('.') && !h.is_empty() => (t, Some(h)),
        Some(_) => return None,
        None => (tail, None),
    };
    let pid = match tail.split_once('-') {
        Some((pid, n)) if file_name.starts_with('.') && number(n) => pid,
        Some(_) => return None,
        None if host.is_none() => tail,
        None => return None,
    };
    let pid = number(pid).then(|| pid.parse().ok()).flatten()?;
    Some((pid, host))
}

/// Whether the writer `pid` on `host` (`None`: this machine, as the earlier names assumed) of
/// a temp file modified at `modified` is gone: never for this process; by `/proc` for a
/// process of this machine where there is one; else (another machine's writer, no `/proc`)
/// when the file is over [`crate::store::STALE_TEMP_AGE`] old (as `cache gc`).
pub(super) fn writer_gone(pid: u32, host: Option<&str>, modified: std::time::SystemTime) -> bool {
    let here = host.is_none_or(|h| h == crate::provenance::hostname());
    if here && pid == std::process::id() {
        return false;
    }
    if here && Path::new("/proc/self").exists() {
        return !Path::new("/proc").join(pid.to_string()).exists();
    }
    modified
        .elapsed()
        .is_ok_and(|age| age > crate::store::STALE_TEMP_AGE)
}

/// Removes from `dir` the temp files of [`write_atomic`] left by processes that are gone (a
/// run killed between a write and its rename); temp files of live writers stay. Returns how
/// many were removed; each is logged. A missing `dir` removes none.
///
/// # Errors
/// I/O errors reading `dir` or removing a file.
pub fn sweep_stale_temps(dir: &Path) -> std::io::Result<usize> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let mut removed = 0;
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let Some((pid, host)) = temp_writer(&name) else {
            continue;
        };
        let meta = entry.metadata()?;
        if meta.is_file() && writer_gone(pid, host, meta.modified()?) {
            std::fs::remove_file(entry.path())?;
            tracing::info!(file = %entry.path().display(), pid, "removed a temp file of a killed run");
            removed += 1;
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_carry_their_writer_and_other_hosts_live_writers_are_left_alone() {
        assert_eq!(
            temp_writer(".run.json.tmp-12-3@node7"),
            Some((12, Some("node7")))
        );
        assert_eq!(temp_writer(".run.json.tmp-12-3"), Some((12, None)));
        assert_eq!(temp_writer("a.tmp-12"), Some((12, None)));
        for not in [
            "run.json",
            ".a.tmp-x-1",
            ".a.tmp-12@h",
            "a.tmp-1-2@h",
            ".a.tmp-1-2@",
        ] {
            assert_eq!(temp_writer(not), None, "{not}");
        }
        let fresh = std::time::SystemTime::now();
        // A pid that cannot be live here, on another host: only age decides.
        assert!(!writer_gone(u32::MAX, Some("another-host-zz"), fresh));
        assert!(writer_gone(u32::MAX, None, fresh), "a dead local writer");
        let old = fresh - crate::store::STALE_TEMP_AGE - std::time::Duration::from_secs(1);
        assert!(writer_gone(u32::MAX, Some("another-host-zz"), old));
        let dir = std::env::temp_dir().join(format!("symflow-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_atomic(&dir.join("f.json"), b"x").unwrap();
        std::fs::write(dir.join(".f.json.tmp-4294967295-0@another-host-zz"), b"").unwrap();
        std::fs::write(
            dir.join(format!(
                ".f.json.tmp-4294967295-0@{}",
                crate::provenance::hostname()
            )),
            b"",
        )
        .unwrap();
        assert_eq!(
            sweep_stale_temps(&dir).unwrap(),
            1,
            "only this host's dead writer's file"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

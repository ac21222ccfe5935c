//! `symflow cache ls | gc | rm`: look at and trim the checkpoint store, so it never grows
//! without bound. Removal is by whole checkpoint files; a run that needs a removed one
//! recomputes it.

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use anyhow::Context;

/// `symflow cache` subcommands.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum CacheCommand {
    /// Checkpoints per stage kind: count, size, oldest and newest.
    Ls,
    /// Removes checkpoints not used recently and/or the least recently used ones beyond a size,
    /// and temp files left by killed runs.
    Gc {
        /// Keep at most this much (e.g. 500M, 20G); least recently used go first.
        #[arg(long, value_parser = parse_size)]
        max_size: Option<u64>,
        /// Remove checkpoints last used longer ago than this (e.g. 30d, 12h).
        #[arg(long, value_parser = parse_age)]
        older_than: Option<Duration>,
    },
    /// Removes every checkpoint of one stage kind (e.g. `eigs`).
    Rm {
        /// The stage kind.
        #[arg(long)]
        kind: String,
    },
}

/// Parses `500M`, `20G`, `1024` (bytes).
pub fn parse_size(s: &str) -> Result<u64, String> {
    let (num, mult) = match s.trim().to_ascii_uppercase().chars().last() {
        Some('K') => (&s[..s.len() - 1], 1u64 << 10),
        Some('M') => (&s[..s.len() - 1], 1 << 20),
        Some('G') => (&s[..s.len() - 1], 1 << 30),
        Some('T') => (&s[..s.len() - 1], 1 << 40),
        _ => (s, 1),
    };
    num.trim()
        .parse::<f64>()
        .map(|v| (v * mult as f64) as u64)
        .map_err(|_| format!("`{s}` is not a size like 500M or 20G"))
}

/// Parses `30d`, `12h`, `45m`, `10s`.
pub fn parse_age(s: &str) -> Result<Duration, String> {
    let t = s.trim();
    let (num, unit) = t.split_at(t.len().saturating_sub(1));
    let secs = match unit {
        "d" => 86400.0,
        "h" => 3600.0,
        "m" => 60.0,
        "s" => 1.0,
        _ => return Err(format!("`{s}` is not an age like 30d, 12h, 45m or 10s")),
    };
    num.parse::<f64>()
        .map(|v| Duration::from_secs_f64(v * secs))
        .map_err(|_| format!("`{s}` is not an age like 30d or 12h"))
}

struct Entry {
    kind: String,
    path: PathBuf,
    size: u64,
    /// Last use: reads refresh nothing on most file systems, so this is the write time, and
    /// a hit in a run re-touches the file (see `Store::get`).
    used: SystemTime,
    temp: bool,
}

fn scan(root: &Path) -> anyhow::Result<Vec<Entry>> {
    let mut out = Vec::new();
    let Ok(kinds) = std::fs::read_dir(root) else {
        return Ok(out);
    };
    for kind in kinds {
        let kind = kind?;
        if !kind.file_type()?.is_dir() {
            continue;
        }
        let kname = kind.file_name().to_string_lossy().to_string();
        for shard in std::fs::read_dir(kind.path())? {
            let shard = shard?;
            if !shard.file_type()?.is_dir() {
                continue;
            }
            for f in std::fs::read_dir(shard.path())? {
                let f = f?;
                let meta = f.metadata()?;
                let name = f.file_name().to_string_lossy().to_string();
                out.push(Entry {
                    kind: kname.clone(),
                    path: f.path(),
                    size: meta.len(),
                    used: meta.modified().unwrap_or(SystemTime::UNIX_EPOCH),
                    temp: name.starts_with(".tmp-"),
                });
            }
        }
    }
    Ok(out)
}

fn human(b: u64) -> String {
    match b {
        b if b >= 1 << 30 => format!("{:.1}G", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 20 => format!("{:.1}M", b as f64 / (1u64 << 20) as f64),
        b if b >= 1 << 10 => format!("{:.1}K", b as f64 / 1024.0),
        b => format!("{b}B"),
    }
}

/// Runs a cache subcommand on the store at `root`.
///
/// # Errors
/// I/O errors with the path.
pub fn run(cmd: &CacheCommand, root: &Path) -> anyhow::Result<()> {
    let entries =
        scan(root).with_context(|| format!("cannot read the cache {}", root.display()))?;
    match cmd {
        CacheCommand::Ls => {
            println!("cache {}", root.display());
            let mut kinds: Vec<&str> = entries
                .iter()
                .filter(|e| !e.temp)
                .map(|e| e.kind.as_str())
                .collect();
            kinds.sort_unstable();
            kinds.dedup();
            println!("{:<14} {:>8} {:>10}", "kind", "files", "size");
            let mut total = 0;
            for k in kinds {
                let (n, size) = entries
                    .iter()
                    .filter(|e| !e.temp && e.kind == k)
                    .fold((0, 0), |(n, s), e| (n + 1, s + e.size));
                total += size;
                println!("{k:<14} {n:>8} {:>10}", human(size));
            }
            let temps = entries.iter().filter(|e| e.temp).count();
            println!(
                "{:<14} {:>8} {:>10}",
                "total",
                entries.len() - temps,
                human(total)
            );
            if temps > 0 {
                println!("({temps} temp files from interrupted writes; `symflow cache gc` removes those older than an hour)");
            }
        }
        CacheCommand::Gc {
            max_size,
            older_than,
        } => {
            let now = SystemTime::now();
            let mut removed = (0usize, 0u64);
            let remove = |e: &Entry, removed: &mut (usize, u64)| -> anyhow::Result<()> {
                match std::fs::remove_file(&e.path) {
                    Ok(()) => {
                        removed.0 += 1;
                        removed.1 += e.size;
                        Ok(())
                    }
                    Err(err) if err.kind() == std::io::ErrorKind::NotFound => Ok(()),
                    Err(err) => Err(anyhow::anyhow!("cannot remove {}: {err}", e.path.display())),
                }
            };
            let age = |e: &Entry| now.duration_since(e.used).unwrap_or_default();
            let mut live = Vec::new();
            for e in entries {
                // Temp files of writes that cannot still be running (older than an hour).
                if e.temp && age(&e) > crate::store::STALE_TEMP_AGE
                    || older_than.is_some_and(|t| !e.temp && age(&e) > t)
                {
                    remove(&e, &mut removed)?;
                } else if !e.temp {
                    live.push(e);
                }
            }
            if let Some(max) = max_size {
                live.sort_by_key(|e| std::cmp::Reverse(e.used));
                let mut kept = 0u64;
                for e in &live {
                    kept += e.size;
                    if kept > *max {
                        remove(e, &mut removed)?;
                    }
                }
            }
            println!("removed {} files, {}", removed.0, human(removed.1));
        }
        CacheCommand::Rm { kind } => {
            let dir = root.join(kind);
            let n = entries.iter().filter(|e| &e.kind == kind).count();
            if n == 0 {
                anyhow::bail!("no checkpoints of kind `{kind}` in {}", root.display());
            }
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("cannot remove {}", dir.display()))?;
            println!("removed {n} checkpoints of kind `{kind}`");
        }
    }
    Ok(())
}

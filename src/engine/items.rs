//! Batch inputs: files, folders (recursive), list files and built-in shapes, in a
//! deterministic order, with unique, path-safe item names.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use symflow_stages::mesh::MESH_EXTENSIONS;
use symflow_stages::stage::ItemSource;

use super::exec::Item;

/// Expands the command-line inputs into items.
///
/// # Errors
/// A missing path, an unreadable file or list, or no mesh found.
pub fn collect_items(inputs: &[String], max_file_bytes: u64) -> Result<Vec<Item>, String> {
    let mut sources: Vec<(String, Option<PathBuf>)> = Vec::new();
    for arg in inputs {
        if arg.starts_with("builtin:") {
            sources.push((arg.clone(), None));
            continue;
        }
        let p = PathBuf::from(arg);
        if p.is_dir() {
            let mut found = Vec::new();
            walk(&p, &mut found).map_err(|e| format!("cannot read folder {}: {e}", p.display()))?;
            found.sort();
            if found.is_empty() {
                return Err(format!(
                    "folder {} holds no .off, .obj or .ply file",
                    p.display()
                ));
            }
            sources.extend(
                found
                    .into_iter()
                    .map(|f| (f.display().to_string(), Some(f))),
            );
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("txt" | "list")) {
            let text = std::fs::read_to_string(&p)
                .map_err(|e| format!("cannot read list {}: {e}", p.display()))?;
            let base = p.parent().unwrap_or(Path::new("."));
            for line in text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
            {
                if line.starts_with("builtin:") {
                    sources.push((line.to_string(), None));
                } else {
                    let f = base.join(line);
                    sources.push((f.display().to_string(), Some(f)));
                }
            }
        } else if p.exists() {
            sources.push((arg.clone(), Some(p)));
        } else {
            return Err(format!(
                "input {arg} does not exist (give mesh files, folders, list files or builtin:NAME)"
            ));
        }
    }
    // The run's own files live beside the item folders: no item may take their names.
    let mut taken: HashSet<String> = RESERVED.iter().map(|r| r.to_string()).collect();
    let mut items = Vec::with_capacity(sources.len());
    for (label, path) in sources {
        let stem = match &path {
            Some(p) => p
                .file_stem()
                .map_or("mesh".to_string(), |s| s.to_string_lossy().to_string()),
            None => label.trim_start_matches("builtin:").replace(':', "-"),
        };
        let mut base = safe_name(&stem);
        // The parts of a sharded run are `run.shard-I.json`, `trace.claim-W.tsv`, …
        if base.starts_with("run.") || base.starts_with("trace.") {
            base = safe_name(&format!("item-{base}"));
        }
        let name = unique_name(&base, &mut taken);
        let (source, digest) = match path {
            Some(p) => {
                let size = std::fs::metadata(&p)
                    .map_err(|e| format!("cannot read {}: {e}", p.display()))?
                    .len();
                if size > max_file_bytes {
                    return Err(format!("{}: the file has {size} bytes, more than max_file_bytes = {max_file_bytes}", p.display()));
                }
                let bytes =
                    std::fs::read(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
                let ext = p
                    .extension()
                    .and_then(|e| e.to_str())
                    .unwrap_or("")
                    .to_ascii_lowercase();
                // The extension picks the parser, so it is part of the content's identity.
                let digest = blake3::Hasher::new()
                    .update(ext.as_bytes())
                    .update(b"\0")
                    .update(&bytes)
                    .finalize()
                    .to_hex()
                    .to_string();
                (
                    ItemSource::File {
                        path: p.display().to_string(),
                        bytes: Arc::new(bytes),
                    },
                    digest,
                )
            }
            None => (
                ItemSource::Builtin(label.clone()),
                blake3::hash(label.as_bytes()).to_hex().to_string(),
            ),
        };
        items.push(Item {
            name,
            source,
            digest,
        });
    }
    if items.is_empty() {
        return Err("no inputs: give mesh files, folders, list files or builtin:NAME".into());
    }
    Ok(items)
}

/// The mesh files under `dir`, recursively. A symbolic link to a file counts as the file
/// (a folder of links into a dataset is a batch); links to folders are not followed, so a
/// link cycle cannot loop, and a dangling link is skipped.
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let p = entry.path();
        let ft = entry.file_type()?;
        if ft.is_dir() {
            walk(&p, out)?;
        } else if (ft.is_file() || (ft.is_symlink() && p.is_file()))
            && p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| MESH_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
        {
            out.push(p);
        }
    }
    Ok(())
}

/// Names of what a run, `symflow eval` and `run --report` write beside the item folders in
/// `--out`: no item takes them.
pub const RESERVED: &[&str] = &[
    "run.json",
    "trace.tsv",
    "eval.json",
    "report",
    "symmetry-space.json",
    "claims",
];

/// The longest item name, in bytes (the README's promise).
pub const MAX_NAME_BYTES: usize = 100;

/// Keeps `[A-Za-z0-9._-]`, replaces the rest with `_`, never starts with `.`, at most
/// [`MAX_NAME_BYTES`].
pub fn safe_name(stem: &str) -> String {
    let mut s: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    while s.starts_with('.') {
        s.replace_range(..1, "_");
    }
    s.truncate(MAX_NAME_BYTES);
    if s.is_empty() {
        s = "mesh".into();
    }
    s
}

/// Appends `-2`, `-3`, … until the name is unique ignoring case (case-insensitive file
/// systems), cutting `base` (ASCII, from [`safe_name`]) so that the name stays within
/// [`MAX_NAME_BYTES`].
pub fn unique_name(base: &str, taken: &mut HashSet<String>) -> String {
    let mut name = base.to_string();
    let mut n = 2;
    while !taken.insert(name.to_ascii_lowercase()) {
        let suffix = format!("-{n}");
        let keep = base.len().min(MAX_NAME_BYTES - suffix.len());
        name = format!("{}{suffix}", &base[..keep]);
        n += 1;
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_safe_and_unique() {
        assert_eq!(safe_name("../../etc/passwd"), "_._.._etc_passwd");
        assert_eq!(safe_name("a\u{7}b c"), "a_b_c");
        assert_eq!(safe_name(""), "mesh");
        assert_eq!(safe_name(&"x".repeat(300)).len(), 100);
        let mut taken = HashSet::new();
        let long = safe_name(&"x".repeat(300));
        assert_eq!(unique_name(&long, &mut taken), long);
        let second = unique_name(&long, &mut taken);
        assert_eq!((second.len(), &second[97..]), (100, "x-2"));
        let mut taken = HashSet::new();
        assert_eq!(unique_name("cat", &mut taken), "cat");
        assert_eq!(unique_name("CAT", &mut taken), "CAT-2");
        assert_eq!(unique_name("cat", &mut taken), "cat-3");
    }

    #[cfg(unix)]
    #[test]
    fn a_folder_of_links_to_meshes_is_a_batch_and_folder_links_and_dangling_links_are_not_followed()
    {
        let dir = std::env::temp_dir().join(format!("symflow-items-links-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (data, batch) = (dir.join("data"), dir.join("batch"));
        std::fs::create_dir_all(&data).unwrap();
        std::fs::create_dir_all(&batch).unwrap();
        std::fs::write(data.join("a.off"), "OFF\n0 0 0\n").unwrap();
        std::os::unix::fs::symlink(data.join("a.off"), batch.join("a.off")).unwrap();
        std::os::unix::fs::symlink(data.join("gone.off"), batch.join("gone.off")).unwrap();
        std::os::unix::fs::symlink(&batch, batch.join("loop")).unwrap();
        let mut found = Vec::new();
        walk(&batch, &mut found).unwrap();
        assert_eq!(found, vec![batch.join("a.off")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! Ground-truth symmetry pairs of the shared benchmark meshes (formats and index bases as in
//! `shared/data/README.md`), as 0-based vertex pairs `(a, b)`: the symmetry maps `a` to `b`.

use std::path::{Path, PathBuf};

/// Ground truth of one mesh, in the source file's 0-based vertex numbering.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundTruth {
    /// Where it was read from.
    pub files: Vec<PathBuf>,
    /// Which kind of file it came from.
    pub format: TruthFormat,
    /// Pairs `(a, b)` with `a ≠ b`: the reflection maps `a` to `b` (on-axis points are left
    /// out: the identity satisfies them).
    pub pairs: Vec<(u32, u32)>,
    /// On-axis points left out.
    pub fixed: usize,
    /// Orbits of a rotational symmetry (3 or more landmarks each, as vertex ids; SHREC'07
    /// table and octopus). Compared as sets: the order inside an orbit is not reliable.
    pub orbits: Vec<Vec<u32>>,
}

/// The ground-truth formats of `shared/data`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TruthFormat {
    /// `<name>.vts` + `<name>.sym.vts`, 1-based: sample k ↦ vertex, and its mirror image.
    Dense,
    /// Landmark vertex ids (`.pid`, or SHREC'07 `<id>.vts`, 0-based) + `.sym.info` orbits.
    Landmarks,
    /// One line per vertex: its mirror vertex.
    FullMap,
}

/// The ground truth could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TruthError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line did not parse.
    #[error("{path}:{line}: {msg}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What was wrong.
        msg: String,
    },
}

fn read(path: &Path) -> Result<String, TruthError> {
    std::fs::read_to_string(path).map_err(|source| TruthError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// First integer of every non-empty line.
fn first_ints(path: &Path) -> Result<Vec<i64>, TruthError> {
    read(path)?
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let tok = l.split_whitespace().next().unwrap_or("");
            tok.parse::<i64>().map_err(|e| TruthError::Parse {
                path: path.to_path_buf(),
                line: i + 1,
                msg: format!("expected an integer, found `{tok}` ({e})"),
            })
        })
        .collect()
}

/// Orbits of a `.sym.info` file: one `Vec` of landmark numbers per non-empty line.
fn orbits(path: &Path) -> Result<Vec<Vec<usize>>, TruthError> {
    read(path)?
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            l.split_whitespace()
                .map(|t| {
                    t.parse::<usize>().map_err(|e| TruthError::Parse {
                        path: path.to_path_buf(),
                        line: i + 1,
                        msg: format!("expected a landmark number, found `{t}` ({e})"),
                    })
                })
                .collect()
        })
        .collect()
}

fn from_landmarks(
    vids: &[i64],
    sym: &Path,
    files: Vec<PathBuf>,
) -> Result<GroundTruth, TruthError> {
    let mut pairs = Vec::new();
    let mut fixed = 0;
    let mut rotations = Vec::new();
    for (line, orbit) in orbits(sym)?.into_iter().enumerate() {
        let vid = |k: usize| -> Result<u32, TruthError> {
            vids.get(k)
                .map(|&v| v as u32)
                .ok_or_else(|| TruthError::Parse {
                    path: sym.to_path_buf(),
                    line: line + 1,
                    msg: format!(
                        "landmark {k} not in the landmark file ({} landmarks)",
                        vids.len()
                    ),
                })
        };
        match orbit.as_slice() {
            [f] => {
                vid(*f)?;
                fixed += 1;
            }
            [a, b] => {
                let (va, vb) = (vid(*a)?, vid(*b)?);
                pairs.push((va, vb));
                pairs.push((vb, va));
            }
            many => rotations.push(many.iter().map(|&k| vid(k)).collect::<Result<_, _>>()?),
        }
    }
    Ok(GroundTruth {
        files,
        format: TruthFormat::Landmarks,
        pairs,
        fixed,
        orbits: rotations,
    })
}

/// A per-vertex map file (`lines[i]` = the mirror of vertex `i`) with index base `base`.
fn from_full_map(path: &Path, base: i64) -> Result<GroundTruth, TruthError> {
    let m = first_ints(path)?;
    let n = m.len() as i64;
    let mut pairs = Vec::new();
    let mut fixed = 0;
    for (i, &j) in m.iter().enumerate() {
        let j = j - base;
        if !(0..n).contains(&j) {
            return Err(TruthError::Parse {
                path: path.to_path_buf(),
                line: i + 1,
                msg: format!(
                    "vertex {} out of range for {n} vertices (index base {base})",
                    j + base
                ),
            });
        }
        if j == i as i64 {
            fixed += 1;
        } else {
            pairs.push((i as u32, j as u32));
        }
    }
    Ok(GroundTruth {
        files: vec![path.to_path_buf()],
        format: TruthFormat::FullMap,
        pairs,
        fixed,
        orbits: Vec::new(),
    })
}

/// Index base of a per-vertex map file of a mesh with `n_verts` vertices: 0 when some line
/// is 0, 1 when some line is `n_verts`; `None` when the file does not tell.
///
/// # Errors
/// The file cannot be read or a line is not an integer.
pub fn detect_base(path: &Path, n_verts: usize) -> Result<Option<i64>, TruthError> {
    let m = first_ints(path)?;
    let (zero, top) = (m.contains(&0), m.contains(&(n_verts as i64)));
    Ok(match (zero, top) {
        (true, false) => Some(0),
        (false, true) => Some(1),
        _ => None,
    })
}

/// Reads a per-vertex symmetry map given with `--gt FILE`: line `i` (counting non-empty
/// lines) is the mirror vertex of vertex `i`, with index base `base` (0 or 1).
///
/// # Errors
/// The file is missing, malformed or has an index out of range.
pub fn full_map_truth(path: &Path, base: i64) -> Result<GroundTruth, TruthError> {
    from_full_map(path, base)
}

/// The ground truth of `mesh` found in the ground-truth folder `dir` (a `corres/` or
/// `corrs/` folder laid out as in `shared/data`), by the mesh's file stem:
/// - `<stem>.sym.vts` with `<stem>.vts`: dense, 1-based (TOSCA and FAUST 5k);
/// - `<stem>.vts` with `<class>.sym.info`, class `(id − 1) / 20 + 1` of a numeric stem:
///   SHREC'07 landmarks, 0-based, with rotation orbits;
/// - `<prefix>.pid` with `<prefix>.sym.info`, the prefix being the stem's leading letters
///   (`cat4` → `cat`), or the folder's only `.pid` (SCAPE's `1.pid`): landmarks, 0-based;
/// - `<stem>_symmetry.txt` or `<stem>.sym.txt`: a per-vertex map, 1-based (the face model).
///
/// `None` when none of these is there.
///
/// # Errors
/// A ground-truth file is malformed.
pub fn ground_truth_in(dir: &Path, mesh: &Path) -> Result<Option<GroundTruth>, TruthError> {
    let stem = mesh.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let (vts, sym_vts) = (
        dir.join(format!("{stem}.vts")),
        dir.join(format!("{stem}.sym.vts")),
    );
    if sym_vts.is_file() && vts.is_file() {
        let (a, b) = (first_ints(&vts)?, first_ints(&sym_vts)?);
        let mut pairs = Vec::new();
        let mut fixed = 0;
        for (x, y) in a.iter().zip(&b) {
            if x == y {
                fixed += 1;
            } else if *x >= 1 && *y >= 1 {
                pairs.push(((x - 1) as u32, (y - 1) as u32));
            }
        }
        return Ok(Some(GroundTruth {
            files: vec![vts, sym_vts],
            format: TruthFormat::Dense,
            pairs,
            fixed,
            orbits: Vec::new(),
        }));
    }
    if let (true, Ok(id)) = (vts.is_file(), stem.parse::<u32>()) {
        let class = id.saturating_sub(1) / 20 + 1;
        let sym = dir.join(format!("{class}.sym.info"));
        if sym.is_file() {
            return from_landmarks(&first_ints(&vts)?, &sym, vec![vts, sym.clone()]).map(Some);
        }
    }
    let prefix: String = stem.chars().take_while(|c| c.is_alphabetic()).collect();
    let mut pid = dir.join(format!("{prefix}.pid"));
    if prefix.is_empty() || !pid.is_file() {
        let pids: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|source| TruthError::Io {
                path: dir.to_path_buf(),
                source,
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "pid"))
            .collect();
        if let [only] = pids.as_slice() {
            pid = only.clone();
        }
    }
    if pid.is_file() {
        let sym = pid.with_extension("sym.info");
        if sym.is_file() {
            return from_landmarks(&first_ints(&pid)?, &sym, vec![pid.clone(), sym.clone()])
                .map(Some);
        }
    }
    for name in [format!("{stem}_symmetry.txt"), format!("{stem}.sym.txt")] {
        let f = dir.join(name);
        if f.is_file() {
            return from_full_map(&f, 1).map(Some);
        }
    }
    Ok(None)
}

/// The ground truth beside `mesh` when its folders follow the layout of `shared/data`:
/// `<set>/meshes/<mesh>` with `<set>/corres/` or `<set>/corrs/`, or a per-vertex map file
/// next to the mesh (`<stem>_symmetry.txt`). `None` when there is none.
///
/// # Errors
/// A ground-truth file is malformed.
pub fn ground_truth_beside(mesh: &Path) -> Result<Option<GroundTruth>, TruthError> {
    let Some(parent) = mesh.parent() else {
        return Ok(None);
    };
    if parent.file_name().is_some_and(|n| n == "meshes") {
        if let Some(set) = parent.parent() {
            for name in ["corres", "corrs"] {
                let dir = set.join(name);
                if dir.is_dir() {
                    if let Some(gt) = ground_truth_in(&dir, mesh)? {
                        return Ok(Some(gt));
                    }
                }
            }
        }
    }
    let dir = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    let stem = mesh.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    for name in [format!("{stem}_symmetry.txt"), format!("{stem}.sym.txt")] {
        let f = dir.join(name);
        if f.is_file() {
            return from_full_map(&f, 1).map(Some);
        }
    }
    Ok(None)
}

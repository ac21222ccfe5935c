//! Ground-truth symmetry pairs of the shared benchmark meshes (formats and index bases as in
//! `shared/data/README.md`), as 0-based vertex pairs `(a, b)`: the symmetry maps `a` to `b`.

use std::path::{Path, PathBuf};

/// Ground truth of one mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundTruth {
    /// Where it was read from.
    pub files: Vec<PathBuf>,
    /// Pairs `(a, b)` with `a ≠ b` (on-axis points are left out: the identity satisfies them).
    pub pairs: Vec<(u32, u32)>,
    /// On-axis points left out.
    pub fixed: usize,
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
    for (line, orbit) in orbits(sym)?.into_iter().enumerate() {
        let bad = |k: usize| TruthError::Parse {
            path: sym.to_path_buf(),
            line: line + 1,
            msg: format!(
                "landmark {k} not in the landmark file ({} landmarks)",
                vids.len()
            ),
        };
        match orbit.as_slice() {
            [f] => {
                vids.get(*f).ok_or_else(|| bad(*f))?;
                fixed += 1;
            }
            [a, b] => {
                let (va, vb) = (
                    *vids.get(*a).ok_or_else(|| bad(*a))?,
                    *vids.get(*b).ok_or_else(|| bad(*b))?,
                );
                pairs.push((va as u32, vb as u32));
                pairs.push((vb as u32, va as u32));
            }
            _ => {} // rotation orbits: not a reflection pair
        }
    }
    Ok(GroundTruth {
        files,
        pairs,
        fixed,
    })
}

/// The ground truth of the mesh at `mesh` inside the shared data folder `data`, by its
/// collection; `None` when the collection has no symmetry ground truth.
///
/// # Errors
/// A ground-truth file is missing or malformed.
pub fn ground_truth_for(data: &Path, mesh: &Path) -> Result<Option<GroundTruth>, TruthError> {
    let stem = mesh.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let collection = mesh
        .parent()
        .and_then(Path::parent)
        .and_then(|p| p.file_name())
        .and_then(|s| s.to_str())
        .unwrap_or("");
    let parent_name = mesh
        .parent()
        .and_then(|p| p.file_name())
        .and_then(|s| s.to_str())
        .unwrap_or("");
    match (collection, parent_name) {
        ("tosca_5k" | "faust_5k" | "tosca_noniso_5k", _) => {
            let dir = data.join(collection).join("corres");
            let (v, s) = (
                dir.join(format!("{stem}.vts")),
                dir.join(format!("{stem}.sym.vts")),
            );
            let (a, b) = (first_ints(&v)?, first_ints(&s)?);
            let mut pairs = Vec::new();
            let mut fixed = 0;
            for (x, y) in a.iter().zip(&b) {
                if x == y {
                    fixed += 1;
                } else {
                    pairs.push(((x - 1) as u32, (y - 1) as u32));
                }
            }
            Ok(Some(GroundTruth {
                files: vec![v, s],
                pairs,
                fixed,
            }))
        }
        ("tosca_hires", _) => {
            let class: String = stem.chars().take_while(|c| c.is_alphabetic()).collect();
            let dir = data.join("tosca_hires/corrs");
            let (pid, sym) = (
                dir.join(format!("{class}.pid")),
                dir.join(format!("{class}.sym.info")),
            );
            from_landmarks(&first_ints(&pid)?, &sym, vec![pid.clone(), sym.clone()]).map(Some)
        }
        ("scape", _) => {
            let dir = data.join("scape/corrs");
            let (pid, sym) = (dir.join("1.pid"), dir.join("1.sym.info"));
            from_landmarks(&first_ints(&pid)?, &sym, vec![pid.clone(), sym.clone()]).map(Some)
        }
        ("shrec07_watertight", _) => {
            let Ok(id) = stem.parse::<u32>() else {
                return Ok(None);
            };
            let class = (id - 1) / 20 + 1;
            let dir = data.join("shrec07_watertight/corrs");
            let (vts, sym) = (
                dir.join(format!("{id}.vts")),
                dir.join(format!("{class}.sym.info")),
            );
            from_landmarks(&first_ints(&vts)?, &sym, vec![vts.clone(), sym.clone()]).map(Some)
        }
        (_, "face_sfm") => {
            let path = data.join("face_sfm/sfm_reference_symmetry.txt");
            let m = first_ints(&path)?;
            let mut pairs = Vec::new();
            let mut fixed = 0;
            for (i, &j) in m.iter().enumerate() {
                if j - 1 == i as i64 {
                    fixed += 1;
                } else {
                    pairs.push((i as u32, (j - 1) as u32));
                }
            }
            Ok(Some(GroundTruth {
                files: vec![path],
                pairs,
                fixed,
            }))
        }
        _ => Ok(None),
    }
}

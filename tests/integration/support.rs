//! Shared helpers: the shared-data location and its skip/require policy, fixtures, asserts.

use std::path::{Path, PathBuf};

use symflow::stages::eigs::{eigs, EigsOptions, Spectrum};
use symflow::stages::laplacian::{cotan_laplacian, LaplacianOptions, Operators};
use symflow::stages::mesh::Mesh;
use symflow::stages::shapes;

/// `../shared/data` beside the checkout (or `SYMFLOW_DATA`). `None` (with a visible message)
/// when absent; a panic when absent under `SYMFLOW_REQUIRE_DATA=1`.
pub fn data_dir(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("SYMFLOW_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    if dir.join("README.md").exists() {
        return Some(dir);
    }
    if std::env::var("SYMFLOW_REQUIRE_DATA").as_deref() == Ok("1") {
        panic!(
            "{test}: shared data not found at {} and SYMFLOW_REQUIRE_DATA=1",
            dir.display()
        );
    }
    eprintln!(
        "SKIPPED {test}: shared data not found at {} (set SYMFLOW_DATA)",
        dir.display()
    );
    None
}

/// Every mesh file under the shared data, sorted.
pub fn shared_meshes(dir: &std::path::Path) -> Vec<PathBuf> {
    fn walk(d: &std::path::Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("off" | "obj" | "ply")
            ) {
                out.push(p);
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, &mut v);
    v.sort();
    v
}

/// Small generated fixtures with a name.
pub fn fixtures() -> Vec<(&'static str, Mesh)> {
    vec![
        ("icosphere3", shapes::icosphere(3)),
        ("torus", shapes::torus(1.0, 0.4, 40, 20)),
        ("capsule", shapes::capsule(0.5, 1.0, 32, 8, 16)),
        ("patch", shapes::square_patch(24)),
        ("creature", shapes::creature(0.035).mesh),
    ]
}

pub fn ops(mesh: &Mesh, normalize: bool) -> Operators {
    cotan_laplacian(
        mesh,
        &LaplacianOptions {
            normalize_area: normalize,
            ..Default::default()
        },
    )
    .unwrap()
}

pub fn spectrum(ops: &Operators, k: usize) -> Spectrum {
    eigs(
        ops,
        &EigsOptions {
            k,
            ..Default::default()
        },
        faer::Par::Seq,
    )
    .unwrap()
}

/// Relative difference of eigenvalue lists, with the first non-zero eigenvalue as the floor
/// for zero modes.
pub fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let floor = b.iter().copied().find(|&l| l > 1e-8).unwrap_or(1.0);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(floor))
        .fold(0.0, f64::max)
}

/// Checks the solver's contract: ascending, M-orthonormal to 1e-8, residuals < 1e-8·max(1, λ).
pub fn assert_spectrum_contract(name: &str, ops: &Operators, s: &Spectrum) {
    assert!(
        s.evals.windows(2).all(|w| w[0] <= w[1]),
        "{name}: not ascending"
    );
    assert!(
        s.evals[0].abs() < 1e-8 * s.evals[s.k - 1].max(1.0),
        "{name}: λ0 = {}",
        s.evals[0]
    );
    for (i, (&r, &l)) in s.residuals.iter().zip(&s.evals).enumerate() {
        assert!(
            r < 1e-8 * l.abs().max(1.0),
            "{name}: residual {r:e} of pair {i} (λ = {l})"
        );
    }
    let mut worst: f64 = 0.0;
    for i in 0..s.k {
        for j in 0..=i {
            let g: f64 = s
                .evec(i)
                .iter()
                .zip(s.evec(j))
                .zip(&ops.mass)
                .map(|((a, b), m)| a * m * b)
                .sum();
            worst = worst.max((g - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    assert!(worst < 1e-8, "{name}: ΦᵀMΦ − I = {worst:e}");
}

/// A fresh, empty scratch folder for one test: `<tmp>/symflow-<suite>-<pid>-<name>`.
///
/// The folder is removed when the guard drops, so a passing suite leaves nothing in the temp
/// dir (a full run writes a few GiB of checkpoints); a failing test keeps its folder and says
/// where, for inspection.
pub fn scratch(suite: &str, name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("symflow-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// A test's scratch folder (see [`scratch`]); derefs to its path.
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept the failing test's folder {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// The smallest real pipeline (load → laplacian → eigs with `k` eigenpairs), as RON text.
pub fn eigs_pipeline(k: usize) -> String {
    format!(
        r#"Pipeline(
    version: 1,
    nodes: [
        (id: "mesh", kind: "load"),
        (id: "ops", kind: "laplacian", inputs: {{"mesh": "mesh.mesh"}}),
        (id: "spec", kind: "eigs", inputs: {{"operators": "ops.operators"}}, params: (k: {k})),
    ],
)
"#
    )
}

/// Every file in the item folders of a run's output (not the run's own `run.json` and
/// `trace.tsv`, which hold timings), as (path under `out`, bytes), sorted.
pub fn item_outputs(out: &std::path::Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v = Vec::new();
    for item in std::fs::read_dir(out).unwrap() {
        let item = item.unwrap().path();
        if item.is_dir() {
            for f in std::fs::read_dir(&item).unwrap() {
                let f = f.unwrap().path();
                v.push((
                    f.strip_prefix(out).unwrap().to_path_buf(),
                    std::fs::read(&f).unwrap(),
                ));
            }
        }
    }
    v.sort();
    v
}

/// The `symflow` binary under test, with no `RUST_LOG` of the caller's.
pub fn symflow() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_symflow"));
    c.env_remove("RUST_LOG");
    c
}

/// Runs `cmd` to its end and returns its output; fails the test, with the command line and
/// its stderr, unless it exited 0.
pub fn succeed(cmd: &mut std::process::Command) -> std::process::Output {
    let o = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(
        o.status.success(),
        "{cmd:?} failed ({}):\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// `symflow run PIPE ITEMS… --out OUT --cache CACHE`, to which a test adds its flags.
pub fn run_cmd(pipe: &Path, items: &[&str], out: &Path, cache: &Path) -> std::process::Command {
    let mut c = symflow();
    c.arg("run")
        .arg(pipe)
        .args(items)
        .arg("--out")
        .arg(out)
        .arg("--cache")
        .arg(cache);
    c
}

/// The members of the JSON array `v`, each read by `f` (a test failure when `v` is no array
/// or a member does not read).
pub fn json_vec<'a, T>(
    v: &'a serde_json::Value,
    f: impl Fn(&'a serde_json::Value) -> Option<T>,
) -> Vec<T> {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    a.iter()
        .map(|x| f(x).unwrap_or_else(|| panic!("unexpected member {x} in {v}")))
        .collect()
}

/// Every file below `dir` (folders descended into, not listed; a missing `dir` has none).
pub fn files_below(dir: &Path) -> Vec<PathBuf> {
    paths_below(dir, false)
}

/// Every path below `dir`: files, and the folders too when `folders`.
pub fn paths_below(dir: &Path, folders: bool) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(paths_below(&p, folders));
            if !folders {
                continue;
            }
        }
        out.push(p);
    }
    out
}

/// `symflow --threads 2 eval RUN --format json`, parsed (a test failure unless it succeeds).
pub fn eval_json(run: &Path) -> serde_json::Value {
    let o = succeed(
        symflow()
            .args(["--threads", "2", "eval"])
            .arg(run)
            .args(["--format", "json"]),
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `(item, node, status, key)` for every node of every item of a manifest (`run.json` or a
/// part's), the key empty where there is none.
pub fn node_records(m: &serde_json::Value) -> Vec<(String, String, String, String)> {
    let mut v = Vec::new();
    for it in m["items"].as_array().unwrap() {
        for (node, n) in it["nodes"].as_object().unwrap() {
            v.push((
                it["item"].as_str().unwrap().to_string(),
                node.clone(),
                n["status"].as_str().unwrap().to_string(),
                n["key"].as_str().unwrap_or("").to_string(),
            ));
        }
    }
    v
}

//! Degenerate geometry through the whole default pipeline: each mesh either processes
//! correctly or fails with a clear error naming the item and the problem, never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use symflow::stages::mesh::{write_off, Mesh};
use symflow::stages::shapes;

fn tempdir(tag: &str) -> crate::support::Scratch {
    crate::support::scratch("degen", tag)
}

fn write(dir: &Path, name: &str, mesh: &Mesh) -> PathBuf {
    let p = dir.join(name);
    let mut f = std::fs::File::create(&p).unwrap();
    write_off(mesh, &mut f).unwrap();
    p
}

fn run(mesh: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_symflow"))
        .args(["--threads", "2", "run", "default"])
        .arg(mesh)
        .arg("--out")
        .arg(out)
        .arg("--no-cache")
        .output()
        .unwrap()
}

/// The run failed cleanly: exit code 1, no panic, and the message names the item and
/// contains `what`.
fn assert_clear_failure(o: &Output, item: &str, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{item}: expected exit 1, stderr:\n{err}"
    );
    assert!(!err.contains("panicked"), "{item} panicked:\n{err}");
    assert!(
        err.contains(item),
        "{item}: the error does not name the item:\n{err}"
    );
    assert!(
        err.to_lowercase().contains(&what.to_lowercase()),
        "{item}: the error does not say `{what}`:\n{err}"
    );
}

fn symmetry0(out: &Path, item: &str) -> Vec<i64> {
    symmetry_map(out, item, 0)
}

/// The vertex map of symmetry `id` of `item` (`symmetry-<id>.map`).
fn symmetry_map(out: &Path, item: &str, id: u64) -> Vec<i64> {
    let path = out.join(item).join(format!("symmetry-{id}.map"));
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| l.parse().unwrap())
        .collect()
}

/// The run succeeded with the eigensolver's logged fallback to fewer eigenpairs, and wrote a
/// valid report of at least `min_symmetries` symmetries, each with its own valid map.
fn assert_processed_with_fewer_modes(o: &Output, out: &Path, item: &str, min_symmetries: usize) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{item}: {err}");
    assert!(
        err.contains("exceeds the"),
        "{item}: the k fallback is logged: {err}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join(item).join("symmetries.json")).unwrap())
            .unwrap();
    assert_eq!(json["schema"], 1);
    let n = json["n_vertices"].as_i64().unwrap();
    let symmetries = json["symmetries"].as_array().unwrap();
    assert!(
        symmetries.len() >= min_symmetries,
        "{item}: {} symmetries reported",
        symmetries.len()
    );
    for s in symmetries {
        let map = symmetry_map(out, item, s["id"].as_u64().unwrap());
        assert_eq!(map.len() as i64, n, "{item}: {s}");
        assert!(map.iter().all(|&t| (-1..n).contains(&t)), "{item}: {s}");
    }
}

#[test]
fn tiny_meshes_process_and_flat_ones_fail_with_a_clear_error() {
    let dir = tempdir("tiny");
    let tri = Mesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    );
    let o = run(&write(&dir, "triangle.off", &tri), &dir.join("o1"));
    // A lone triangle has nothing to vote on: a valid, possibly empty, report.
    assert_processed_with_fewer_modes(&o, &dir.join("o1"), "triangle", 0);
    // 42 vertices, fewer than the default k = 100 eigenpairs.
    let o = run(
        &write(&dir, "small.off", &shapes::icosphere(1)),
        &dir.join("o2"),
    );
    // The icosahedral sphere has many isometries: some are found from its 42 modes.
    assert_processed_with_fewer_modes(&o, &dir.join("o2"), "small", 1);
    // Every point on a line: every face has zero area.
    let line = Mesh::new(
        (0..30)
            .map(|i| [f64::from(i), 2.0 * f64::from(i), 0.0])
            .collect(),
        (0..28).map(|i| [i, i + 1, i + 2]).collect(),
    );
    let o = run(&write(&dir, "line.off", &line), &dir.join("o3"));
    assert_clear_failure(&o, "line", "face");
    // Every vertex at one point: zero total area.
    let point = Mesh::new(
        vec![[1.0, 1.0, 1.0]; 200],
        (0..198).map(|i| [i, i + 1, i + 2]).collect(),
    );
    let o = run(&write(&dir, "point.off", &point), &dir.join("o4"));
    assert_clear_failure(&o, "point", "face");
}

/// Mean distance between each vertex's image under `map` and its known mirror image, over
/// the bounding-box diagonal (unmapped vertices count as 1).
fn mirror_error(c: &shapes::Creature, map: &[i64]) -> f64 {
    let p = &c.mesh.positions;
    let (lo, hi) = p.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), q| {
            (
                [0, 1, 2].map(|d| lo[d].min(q[d])),
                [0, 1, 2].map(|d| hi[d].max(q[d])),
            )
        },
    );
    let diag = (0..3).map(|d| (hi[d] - lo[d]).powi(2)).sum::<f64>().sqrt();
    let dist = |a: [f64; 3], b: [f64; 3]| (0..3).map(|d| (a[d] - b[d]).powi(2)).sum::<f64>().sqrt();
    let sum: f64 = (0..p.len())
        .map(|v| match map[v] {
            t if t < 0 => 1.0,
            t => dist(p[t as usize], p[c.mirror[v] as usize]) / diag,
        })
        .sum();
    sum / p.len() as f64
}

#[test]
fn huge_and_tiny_coordinates_give_the_same_symmetry() {
    let dir = tempdir("scale");
    let c = shapes::creature(0.04);
    let base = run(&write(&dir, "unit.off", &c.mesh), &dir.join("o"));
    assert!(
        base.status.success(),
        "{}",
        String::from_utf8_lossy(&base.stderr)
    );
    let unit = mirror_error(&c, &symmetry0(&dir.join("o"), "unit"));
    assert!(
        unit < 0.01,
        "unit scale: mean distance to the mirror image {unit}"
    );
    for (name, s) in [("tiny", 1e-12), ("huge", 1e12)] {
        let m = c.mesh.transformed(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [0.0; 3],
            s,
        );
        let out = dir.join(format!("o-{name}"));
        let o = run(&write(&dir, &format!("{name}.off"), &m), &out);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let e = mirror_error(&c, &symmetry0(&out, name));
        assert!(
            e < 0.01,
            "{name}: mean distance of symmetry 0 from the known mirror {e} (unit scale: {unit})"
        );
    }
}

#[test]
fn many_components_keep_the_largest_and_boundary_only_meshes_process() {
    let dir = tempdir("components");
    // The creature plus 40 small spheres around it.
    let c = shapes::creature(0.04);
    let mut positions = c.mesh.positions.clone();
    let mut faces = c.mesh.faces.clone();
    let ball = shapes::icosphere(1);
    for k in 0..40 {
        let off = positions.len() as u32;
        let centre = [3.0 + f64::from(k % 8), 3.0 + f64::from(k / 8), 0.0];
        positions.extend(ball.positions.iter().map(|p| {
            [
                0.1 * p[0] + centre[0],
                0.1 * p[1] + centre[1],
                0.1 * p[2] + centre[2],
            ]
        }));
        faces.extend(ball.faces.iter().map(|f| f.map(|v| v + off)));
    }
    let many = Mesh::new(positions, faces);
    let out = dir.join("o1");
    let o = run(&write(&dir, "many.off", &many), &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("41 connected components"),
        "the drop is reported: {err}"
    );
    let map = symmetry0(&out, "many");
    assert_eq!(map.len(), many.n_verts());
    assert!(
        map[c.mesh.n_verts()..].iter().all(|&t| t == -1),
        "dropped spheres are unmapped"
    );
    let e = mirror_error(&c, &map[..c.mesh.n_verts()]);
    assert!(
        e < 0.01,
        "mean distance of symmetry 0 from the known mirror {e}"
    );
    // A long ribbon two vertices wide: every vertex on the boundary.
    let n = 400u32;
    let ribbon = Mesh::new(
        (0..n)
            .flat_map(|i| {
                [
                    [f64::from(i) * 0.05, 0.0, 0.0],
                    [f64::from(i) * 0.05, 0.05, 0.0],
                ]
            })
            .collect(),
        (0..n - 1)
            .flat_map(|i| {
                [
                    [2 * i, 2 * i + 2, 2 * i + 1],
                    [2 * i + 1, 2 * i + 2, 2 * i + 3],
                ]
            })
            .collect(),
    );
    let out = dir.join("o2");
    let o = run(&write(&dir, "ribbon.off", &ribbon), &out);
    assert!(
        o.status.success(),
        "ribbon: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let map = symmetry0(&out, "ribbon");
    // The ribbon's isometries: the end-to-end flip (column i → n − 1 − i) and the side swap
    // (same column, other row). One edge wide, the two rows are not told apart along the
    // flip, so a vertex counts when its image's column is within 3 of the flip's, or when it
    // goes to the other row of its own column. The identity is neither.
    let good = (0..2 * n as usize)
        .filter(|&v| {
            let (c, t) = (v as i64 / 2, map[v]);
            t >= 0 && ((t / 2 - (i64::from(n) - 1 - c)).abs() <= 3 || t == (v as i64 ^ 1))
        })
        .count();
    assert!(
        good as f64 >= 0.9 * f64::from(2 * n),
        "symmetry 0 is a non-trivial isometry of the ribbon on {good} of {} vertices",
        2 * n
    );
}

//! `symflow eval` on hand-made run folders with known errors (identity, exact mirror, a map
//! shifted by a known geodesic amount), the rotation-orbit logic on 4- and 8-fold fixtures,
//! the heat method against exact distances, and an end-to-end run whose mesh cleaning
//! renumbers vertices.

use crate::support::json_vec;

use crate::support::succeed;

use std::path::Path;
use std::process::Command;

use symflow::stages::geodesic::{HeatGeodesics, HeatOptions};
use symflow::stages::mesh::{write_off, Mesh};
use symflow::stages::shapes;

fn tempdir(tag: &str) -> crate::support::Scratch {
    crate::support::scratch("eval", tag)
}

fn write_mesh(path: &Path, mesh: &Mesh) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let mut f = std::fs::File::create(path).unwrap();
    write_off(mesh, &mut f).unwrap();
}

/// A run folder as `symflow run` writes it, with the given maps for one item.
fn fake_run(run: &Path, item: &str, source: &Path, maps: &[Vec<i32>]) {
    let dir = run.join(item);
    std::fs::create_dir_all(&dir).unwrap();
    let syms: Vec<serde_json::Value> = maps
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let text: String = m.iter().map(|t| format!("{t}\n")).collect();
            std::fs::write(dir.join(format!("symmetry-{i}.map")), text).unwrap();
            serde_json::json!({"id": i, "kind": if i == 0 { "global" } else { "partial" },
                "map_file": format!("symmetry-{i}.map"), "confidence": 0.3})
        })
        .collect();
    let n = maps[0].len();
    std::fs::write(
        dir.join("symmetries.json"),
        serde_json::to_vec(
            &serde_json::json!({"schema": 1, "mesh": item, "n_vertices": n, "symmetries": syms}),
        )
        .unwrap(),
    )
    .unwrap();
    std::fs::write(
        run.join("run.json"),
        serde_json::to_vec(&serde_json::json!({"schema": 1, "items": [{"item": item,
            "source": source.display().to_string(),
            "nodes": {"load": {"kind": "load", "params": "(components:Largest,degenerate_ratio:None)"}}}]}))
        .unwrap(),
    )
    .unwrap();
}

fn eval_json(run: &Path, extra: &[&str]) -> serde_json::Value {
    let out = succeed(
        Command::new(env!("CARGO_BIN_EXE_symflow"))
            .args(["--threads", "2", "eval"])
            .arg(run)
            .args(["--format", "json"])
            .args(extra),
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn eval_scores_identity_mirror_and_shifted_maps_on_a_flat_patch() {
    // The unit square as a 40 × 40 grid; mirror x → 1 − x. A pair (a, b) of the ground truth
    // is a point and its mirror image.
    let n = 40u32;
    let mesh = shapes::square_patch(n);
    let id = |i: u32, j: u32| (j * (n + 1) + i) as i32;
    let root = tempdir("patch");
    let src = root.join("set/meshes/patch.off");
    write_mesh(&src, &mesh);
    let mirror: Vec<i32> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| (i, j)))
        .map(|(i, j)| id(n - i, j))
        .collect();
    let gt: String = mirror.iter().map(|t| format!("{}\n", t + 1)).collect();
    std::fs::create_dir_all(root.join("set/corres")).unwrap();
    std::fs::write(root.join("set/corres/patch_symmetry.txt"), gt).unwrap();
    // Shifted: the mirror image moved 3 rows up (clamped at the top edge), a known Euclidean
    // (= geodesic) error of 3/40 below the top rows.
    let shift = 3;
    let shifted: Vec<i32> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| (i, j)))
        .map(|(i, j)| id(n - i, (j + shift).min(n)))
        .collect();
    let identity: Vec<i32> = (0..mesh.n_verts() as i32).collect();
    let run = root.join("run");
    fake_run(&run, "patch", &src, &[mirror.clone(), identity, shifted]);
    let j = eval_json(&run, &["--max-pairs", "5000"]);
    // The JSON says how its distances were measured (figures of another scorer differ).
    assert_eq!(
        j["geodesic"],
        symflow::eval::ScoreOptions::default().geodesic()
    );
    let item = &j["items"][0];
    assert_eq!(item["status"], "scored", "{item}");
    let s0 = &item["symmetry0"]["score"];
    assert!(s0["mean"].as_f64().unwrap() < 1e-9, "exact mirror: {s0}");
    // The exact mirror passes, and its confidence (0.3) is under the warning line: one
    // passing shape warned on, none failed, so no AUC.
    let c = &j["datasets"][0]["confidence"];
    assert_eq!(
        (&c["passed"], &c["failed"], &c["auc"]),
        (
            &serde_json::json!([1, 1]),
            &serde_json::json!([0, 0]),
            &serde_json::Value::Null
        ),
        "{c}"
    );
    assert_eq!(item["best"]["id"], 0);
    // Identity: the error of (x, y) is |1 − 2x| (area 1, so √area = 1). Scored pairs leave
    // out the axis column x = 1/2.
    let score_of = |map: Vec<i32>| {
        fake_run(&run, "patch", &src, &[map]);
        eval_json(&run, &["--max-pairs", "5000"])["items"][0]["symmetry0"]["score"].clone()
    };
    let ident = score_of((0..mesh.n_verts() as i32).collect());
    let truth: f64 = {
        let xs: Vec<f64> = (0..=n)
            .filter(|&i| 2 * i != n)
            .map(|i| (1.0 - 2.0 * f64::from(i) / f64::from(n)).abs())
            .collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    let m = ident["mean"].as_f64().unwrap();
    assert!(
        (m - truth).abs() < 0.05 * truth,
        "identity: mean {m} against {truth}"
    );
    let shifted = score_of(
        (0..=n)
            .flat_map(|j| (0..=n).map(move |i| (i, j)))
            .map(|(i, j)| id(n - i, (j + shift).min(n)))
            .collect(),
    );
    let med = shifted["median"].as_f64().unwrap();
    let want = f64::from(shift) / f64::from(n);
    assert!(
        (med - want).abs() < 0.1 * want,
        "shifted: median {med}, want {want}"
    );
    // The cumulative curve is monotone and ends at the fraction under 0.25.
    let curve: Vec<f64> = json_vec(&shifted["under"], |p| p[1].as_f64());
    assert_eq!(curve.len(), 26);
    assert!(curve.windows(2).all(|w| w[0] <= w[1]));
    assert!(curve[5] < 0.2 && curve[10] == 1.0, "curve {curve:?}");
}

/// Landmarks that name a vertex the mesh does not have belong to another mesh (a class's
/// landmarks on a pose remeshed apart from its template): the shape is not scored, with the
/// file and the vertex named, rather than scored on the pairs that happen to fit.
#[test]
fn eval_refuses_landmarks_numbered_for_another_mesh() {
    let n = 20u32;
    let mesh = shapes::square_patch(n);
    let nv = mesh.n_verts() as u32;
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let root = tempdir("foreign");
    let src = root.join("set/meshes/patch.off");
    write_mesh(&src, &mesh);
    let mirror: Vec<i32> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| (i, j)))
        .map(|(i, j)| id(n - i, j) as i32)
        .collect();
    let run = root.join("run");
    fake_run(&run, "patch", &src, &[mirror]);
    std::fs::create_dir_all(root.join("set/corrs")).unwrap();
    std::fs::write(root.join("set/corrs/patch.sym.info"), "0 1\n2 3\n").unwrap();
    // Control: every landmark on the mesh, the exact mirror scores 0 on both pairs.
    let pid = [id(2, 5), id(n - 2, 5), id(4, 9), id(n - 4, 9)];
    let text: String = pid.iter().map(|v| format!("{v} 0 0 0\n")).collect();
    std::fs::write(root.join("set/corrs/patch.pid"), text).unwrap();
    let fits = eval_json(&run, &[]);
    let item = &fits["items"][0];
    assert_eq!(item["status"], "scored", "{item}");
    assert_eq!(item["truth_pairs"], 4, "{item}");
    assert!(item["symmetry0"]["score"]["mean"].as_f64().unwrap() < 1e-9);
    // One landmark past the last vertex: not scored at all, the pair that fits included,
    // and `eval` exits 1 (an item failed) with the report on stdout.
    std::fs::write(
        root.join("set/corrs/patch.pid"),
        [id(2, 5), id(n - 2, 5), id(4, 9), nv + 7]
            .iter()
            .map(|v| format!("{v} 0 0 0\n"))
            .collect::<String>(),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_symflow"))
        .args(["--threads", "2", "eval"])
        .arg(&run)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let foreign: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let item = &foreign["items"][0];
    assert_eq!(item["status"], "failed", "{item}");
    let err = item["error"].as_str().unwrap();
    assert!(
        err.contains(&format!("vertex {}", nv + 7))
            && err.contains("patch.pid")
            && err.contains("numbers another mesh"),
        "{err}"
    );
    assert!(item["symmetry0"].is_null(), "{item}");
    let ds = &foreign["datasets"][0];
    assert_eq!(
        (&ds["scored"], &ds["failed"]),
        (&0.into(), &1.into()),
        "{ds}"
    );
}

/// A flat `m`-armed star with a hole in the middle (an annulus whose outer radius swells
/// into arms), `s` angular steps per arm and `rings` rings spaced geometrically so that cells
/// are near-square. Vertex `(r, a)` (ring `r` in `0..rings`, angle index `a`) is
/// `r·m·s + a`; rotation by one arm sends `a` to `a + s`, an isometry of the star.
fn star(m: u32, s: u32, rings: u32) -> (Mesh, impl Fn(u32, u32) -> u32) {
    let na = m * s;
    let v = move |r: u32, a: u32| r * na + a % na;
    let q = 1.0 + std::f64::consts::TAU / f64::from(na);
    let mut positions = Vec::new();
    for r in 0..rings {
        for a in 0..na {
            let t = std::f64::consts::TAU * f64::from(a) / f64::from(na);
            let arm = 1.0 + 0.8 * (f64::from(m) * t).cos().max(0.0);
            // Inner rim at radius q^−rings; the outer at 1 (between arms) to 1.8 (tips).
            let base = q.powi(r as i32 - rings as i32 + 1);
            let radius = base * (1.0 + (arm - 1.0) * f64::from(r) / f64::from(rings - 1));
            positions.push([radius * t.cos(), radius * t.sin(), 0.0]);
        }
    }
    let mut faces = Vec::new();
    for r in 0..rings - 1 {
        for a in 0..na {
            faces.push([v(r, a), v(r + 1, a), v(r + 1, a + 1)]);
            faces.push([v(r, a), v(r + 1, a + 1), v(r, a + 1)]);
        }
    }
    (Mesh::new(positions, faces), v)
}

#[test]
fn rotation_orbits_count_landmarks_sent_to_another_member() {
    for (m, id, class) in [(4u32, 142u32, 8u32), (8, 121, 7)] {
        let (s, rings) = (12, 14);
        let (mesh, v) = star(m, s, rings);
        let root = tempdir(&format!("star{m}"));
        let src = root.join(format!("shrec/meshes/{id}.off"));
        write_mesh(&src, &mesh);
        // Landmarks: the arm tips (one orbit), the points between arms on a middle ring
        // (another), and one more (a lone landmark, "fixed"). SHREC'07 layout: <id>.vts
        // `vid x y z`, <class>.sym.info.
        let mut lm: Vec<u32> = (0..m).map(|k| v(rings - 1, k * s)).collect();
        lm.extend((0..m).map(|k| v(rings / 2, k * s + s / 2)));
        lm.push(v(0, 0));
        let corrs = root.join("shrec/corrs");
        std::fs::create_dir_all(&corrs).unwrap();
        let vts: String = lm
            .iter()
            .map(|&x| {
                let p = mesh.positions[x as usize];
                format!("{x} {} {} {}\n", p[0], p[1], p[2])
            })
            .collect();
        std::fs::write(corrs.join(format!("{id}.vts")), vts).unwrap();
        let orbit = |o: u32| {
            (0..m)
                .map(|k| (o * m + k).to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        std::fs::write(
            corrs.join(format!("{class}.sym.info")),
            format!("{}\n{}\n\n{}\n", orbit(0), orbit(1), 2 * m),
        )
        .unwrap();
        let nv = mesh.n_verts() as u32;
        let remap = |f: &dyn Fn(u32, u32) -> (u32, u32)| -> Vec<i32> {
            let mut map = vec![0i32; nv as usize];
            for r in 0..rings {
                for a in 0..m * s {
                    let (r2, a2) = f(r, a);
                    map[v(r, a) as usize] = v(r2, a2) as i32;
                }
            }
            map
        };
        let rotate = remap(&|r, a| (r, a + s));
        let reflect = remap(&|r, a| (r, (m * s - a) % (m * s)));
        let identity: Vec<i32> = (0..nv as i32).collect();
        let run = root.join("run");
        fake_run(&run, &id.to_string(), &src, &[identity, reflect, rotate]);
        let j = eval_json(&run, &[]);
        let o = &j["items"][0]["orbits"];
        let total = 2 * m as u64;
        assert_eq!(o["landmarks"], total, "{m}-fold: {o}");
        assert_eq!(
            o["by_symmetry0"], 0,
            "the identity sends no landmark elsewhere: {o}"
        );
        // The reflection a → −a fixes the tips at a = 0 and a = m·s/2; the in-between points
        // (a = k·s + s/2) have no fixed member.
        let per: Vec<u64> = json_vec(&o["per_symmetry"], |x| x.as_u64());
        assert_eq!(per, vec![0, total - 2, total], "{m}-fold: {o}");
        assert_eq!(o["by_any"], total);
    }
}

#[test]
fn heat_method_geodesics_match_euclidean_distances_on_a_flat_patch() {
    let n = 40;
    let mesh = shapes::square_patch(n);
    let heat = HeatGeodesics::new(&mesh, &HeatOptions::default(), faer::Par::Seq).unwrap();
    // Sources: the centre, and a boundary midpoint. Neumann boundary conditions bend the
    // level sets near the boundary (Crane et al. 2013, §3.2.3), so the worst error of a
    // boundary source is larger: measured 0.022 and 0.053 of the side.
    let centre = (n / 2) * (n + 1) + n / 2;
    let edge = n / 2;
    for (src, worst_bound) in [(centre, 0.03), (edge, 0.06)] {
        let d = heat.distances(&[src]).pop().unwrap();
        let p = mesh.positions[src as usize];
        let (mut sum, mut worst) = (0.0, 0.0_f64);
        for (v, q) in mesh.positions.iter().enumerate() {
            let e = (d[v] - ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()).abs();
            sum += e;
            worst = worst.max(e);
        }
        let mean = sum / mesh.n_verts() as f64;
        eprintln!(
            "flat patch 41×41, source {src}: mean error {mean:.5}, worst {worst:.5} (side 1)"
        );
        assert!(mean < 0.01, "mean error {mean}");
        assert!(worst < worst_bound, "worst error {worst}");
    }
}

#[test]
fn eval_reads_maps_in_the_source_numbering_when_cleaning_drops_vertices() {
    // The creature after a stray triangle (a second component) placed first in the file, so
    // that cleaning renumbers every vertex; the ground truth is the known mirror in the
    // file's numbering (stray vertices fixed).
    let c = shapes::creature(0.035);
    let stray = [[5.0, 5.0, 5.0], [5.1, 5.0, 5.0], [5.0, 5.1, 5.0]];
    let mut positions = stray.to_vec();
    positions.extend(&c.mesh.positions);
    let mut faces = vec![[0, 1, 2]];
    faces.extend(c.mesh.faces.iter().map(|f| f.map(|v| v + 3)));
    let mesh = Mesh::new(positions, faces);
    let root = tempdir("renumber");
    let src = root.join("set/meshes/stray.off");
    write_mesh(&src, &mesh);
    let mut gt = String::from("1\n2\n3\n");
    for &t in &c.mirror {
        gt.push_str(&format!("{}\n", t + 4));
    }
    std::fs::create_dir_all(root.join("set/corres")).unwrap();
    std::fs::write(root.join("set/corres/stray_symmetry.txt"), gt).unwrap();
    let run = root.join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_symflow"))
        .args(["--threads", "2", "run", "default"])
        .arg(&src)
        .arg("--out")
        .arg(&run)
        .args(["--no-cache", "-q"])
        .status()
        .unwrap();
    assert!(status.success());
    let map0 = std::fs::read_to_string(run.join("stray/symmetry-0.map")).unwrap();
    let lines: Vec<i64> = map0.lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(
        lines.len(),
        mesh.n_verts(),
        "one line per vertex of the file"
    );
    assert_eq!(&lines[..3], &[-1, -1, -1], "dropped vertices are unmapped");
    let exact = lines[3..]
        .iter()
        .zip(&c.mirror)
        .filter(|(&t, &m)| t == i64::from(m) + 3)
        .count();
    assert!(
        exact as f64 >= 0.95 * c.mirror.len() as f64,
        "{exact} exact"
    );
    let j = eval_json(&run, &[]);
    let s0 = &j["items"][0]["symmetry0"]["score"];
    assert!(s0["under"][25][1].as_f64().unwrap() >= 0.99, "{s0}");
    assert!(s0["mean"].as_f64().unwrap() < 0.01, "{s0}");
    assert_eq!(j["items"][0]["truth_pairs_dropped"], 0);
}

#[test]
fn eval_writes_png_and_svg_plots_and_curves_csv() {
    let n = 20u32;
    let mesh = shapes::square_patch(n);
    let root = tempdir("plots");
    let src = root.join("set/meshes/patch.off");
    write_mesh(&src, &mesh);
    let id = |i: u32, j: u32| (j * (n + 1) + i) as i32;
    let mirror: Vec<i32> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| id(n - i, j)))
        .collect();
    let gt: String = mirror.iter().map(|t| format!("{}\n", t + 1)).collect();
    std::fs::create_dir_all(root.join("set/corres")).unwrap();
    std::fs::write(root.join("set/corres/patch_symmetry.txt"), gt).unwrap();
    let run = root.join("run");
    fake_run(&run, "patch", &src, &[mirror]);
    let (plots, curves) = (root.join("plots"), root.join("curves.csv"));
    let out = Command::new(env!("CARGO_BIN_EXE_symflow"))
        .arg("eval")
        .arg(&run)
        .arg("--plot")
        .arg(&plots)
        .arg("--curves")
        .arg(&curves)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    if err.contains("no TrueType font")
        && std::env::var("SYMFLOW_REQUIRE_FONT").as_deref() != Ok("1")
    {
        eprintln!("SKIPPED plot check: {err}");
        return;
    }
    assert!(out.status.success(), "{err}");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("patch") && table.contains("set"), "{table}");
    for (name, legend) in [("error-curves", "set (mean"), ("error-curves-set", "patch")] {
        let png = std::fs::read(plots.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is a PNG");
        let svg = std::fs::read_to_string(plots.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains(legend),
            "{name}.svg has its legend"
        );
    }
    let csv = std::fs::read_to_string(&curves).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2 * 26,
        "header + two curves of 26 thresholds"
    );
}

//! Developer harness: runs the default chain on mesh files (or `builtin:` shapes) and scores
//! symmetry 0 against the shared ground truth, with each stage's time.
//! `cargo run --release --example detect -- ../shared/data MESH...`
//! Overrides for experiments (environment): NS (n_sample), KI, KF, MU, STEP, DENSE (ZoomOut;
//! DENSE a comma list of the dense iterations' sizes),
//! SA (selection size), SM (switch margin), ZS (ZoomOut samples), ORTH (0: no
//! orthogonal projection), LR (vote link radius), MAXS (max symmetries), EK (eigenpairs),
//! GONLY (global symmetry only). Diagnostics: GTDIST (ground truth's distortion beside ours),
//! ERRS (error quantiles, heat vs Dijkstra scorer), ORACLE (the ground truth fitted as a
//! size-k functional map, scored before and after 5 orthogonal dense iterations: the floor
//! of band-limited maps and where ZoomOut drifts from the annotated map).

use std::path::PathBuf;

use faer::Par;
use symflow::eval::{ground_truth_beside, score_map, ScoreOptions};
use symflow::stages::detect::{detect_symmetries, DetectOptions};
use symflow::stages::mesh::{clean, read_mesh, CleanOptions, ReadOptions};
use symflow::stages::shapes;

fn options() -> DetectOptions {
    let env = |k: &str| std::env::var(k).ok().and_then(|s| s.parse::<f64>().ok());
    let mut o = DetectOptions::default();
    if let Some(x) = env("NS") {
        o.sample.n_sample = x as usize;
    }
    let z = &mut o.fmap.zoomout;
    if let Some(x) = env("KI") {
        z.k_init = vec![x as usize];
    }
    if let Some(x) = env("KF") {
        z.k_final = x as usize;
    }
    if let Some(x) = env("MU") {
        z.mu = x;
    }
    if let Some(x) = env("STEP") {
        z.step = x as usize;
    }
    if let Some(x) = env("SM") {
        z.switch_margin = x;
    }
    if let Some(x) = env("SA") {
        z.select_at = x as usize;
    }
    if let Some(x) = env("ZS") {
        z.samples = x as usize;
    }
    if let Ok(r) = std::env::var("DENSE") {
        z.dense_sizes = r.split(',').filter_map(|x| x.parse().ok()).collect();
    }
    if let Some(x) = env("ORTH") {
        z.orthogonal = x != 0.0;
    }
    if let Some(x) = env("LR") {
        o.vote.link_radius = x;
    }
    if let Some(x) = env("MAXS") {
        o.vote.max_symmetries = x as usize;
    }
    if let Some(x) = env("EK") {
        o.eigs.k = x as usize;
    }
    if env("GONLY").is_some() {
        o.vote.max_symmetries = 1;
    }
    o
}

/// Leg-tip vertices (front left, back left, back right, front right) of a TOSCA four-legged
/// animal from its landmark file, or nothing.
fn leg_tips(data: &std::path::Path, mesh: &std::path::Path) -> Vec<u32> {
    let stem = mesh.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let class: String = stem.chars().take_while(|c| c.is_alphabetic()).collect();
    if !mesh.to_string_lossy().contains("tosca_hires")
        || !["cat", "dog", "wolf"].contains(&class.as_str())
    {
        return Vec::new();
    }
    let pid = std::fs::read_to_string(data.join(format!("tosca_hires/corrs/{class}.pid"))).unwrap();
    let v: Vec<u32> = pid
        .lines()
        .filter_map(|l| l.split_whitespace().next()?.parse().ok())
        .collect();
    [5, 7, 9, 11].iter().map(|&k| v[k]).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((data, meshes)) = args.split_first() else {
        eprintln!("usage: detect DATA_DIR MESH...");
        std::process::exit(2);
    };
    let data = PathBuf::from(data);
    let par = Par::rayon(2);
    let opts = options();
    for m in meshes {
        let path = PathBuf::from(m);
        let raw = if m.starts_with("builtin:") {
            shapes::builtin(m).unwrap().mesh
        } else {
            read_mesh(&path, &ReadOptions::default()).unwrap()
        };
        let (mesh, _) = clean(&raw, m, &CleanOptions::default()).unwrap();
        let d = detect_symmetries(&mesh, &opts, par).unwrap();
        let times: Vec<String> = d
            .timings
            .iter()
            .map(|(s, t)| format!("{s} {t:.2}"))
            .collect();
        print!(
            "{m}\tn={}\t{}\tgroups {}",
            mesh.n_verts(),
            times.join(" "),
            d.votes.groups.len()
        );
        let s0 = &d.report.symmetries[0];
        let e = &d.embedding;
        let viol: f64 = s0
            .pairs
            .iter()
            .map(|p| {
                (e.dist(s0.map[p[0] as usize] as usize, p[1] as usize)
                    + e.dist(s0.map[p[1] as usize] as usize, p[0] as usize))
                    / 2.0
            })
            .sum::<f64>()
            / s0.pairs.len().max(1) as f64
            / e.diameter;
        print!("\tviol {viol:.4}\t{:?}", s0.notes);
        if let Ok(Some(gt)) = ground_truth_beside(&path) {
            if std::env::var("GTDIST").is_ok() {
                gt_distortion(&mesh, &s0.map, &gt.pairs, par);
            }
            if std::env::var("ORACLE").is_ok() {
                oracle(&mesh, &d.spectrum, &gt.pairs, par);
            }
            if std::env::var("ERRS").is_ok() {
                err_check(&mesh, &s0.map, &gt.pairs, par);
            }
            let sc = score_map(&mesh, &s0.map, &gt.pairs, &ScoreOptions::default(), par).unwrap();
            print!(
                "\tmean {:.4} med {:.4} <0.25 {:.3}",
                sc.mean,
                sc.median,
                sc.fraction_under(0.25)
            );
        }
        if let Some(c) = shapes::builtin(m).ok().and_then(|b| b.creature) {
            let ok = (0..c.mirror.len())
                .filter(|&v| s0.map[v] == c.mirror[v] as i32)
                .count();
            print!("\texact mirror {:.4}", ok as f64 / c.mirror.len() as f64);
        }
        println!();
        let tips = leg_tips(&data, &path);
        let heat = (!tips.is_empty()).then(|| {
            symflow::stages::geodesic::HeatGeodesics::new(&mesh, &Default::default(), par).unwrap()
        });
        let fields = heat.map(|h| h.distances(&tips)).unwrap_or_default();
        let scale = mesh.area().sqrt();
        for s in &d.report.symmetries {
            if !fields.is_empty() {
                let names = ["FL", "BL", "BR", "FR"];
                let moves: Vec<String> = tips
                    .iter()
                    .enumerate()
                    .filter(|&(_, &a)| s.map[a as usize] >= 0)
                    .map(|(i, &a)| {
                        let t = s.map[a as usize] as usize;
                        let (j, e) = (0..tips.len())
                            .map(|j| (j, fields[j][t] / scale))
                            .min_by(|x, y| x.1.total_cmp(&y.1))
                            .unwrap();
                        if e < 0.1 {
                            format!("{}→{}", names[i], names[j])
                        } else {
                            format!("{}→?", names[i])
                        }
                    })
                    .collect();
                print!("   legs [{}]", moves.join(" "));
            }
            println!(
                "   {:?} {} pairs cov {:.2} dist {:.3} off {:.3}",
                s.kind,
                s.pairs.len(),
                s.coverage,
                s.distortion,
                s.offdiag_score
            );
        }
    }
}

/// Isometric distortion (mean |d(a_i, a_j) − d(T a_i, T a_j)| over √area, heat geodesics) of
/// the ground-truth map and of ours on 100 evenly spaced ground-truth sources: when ours is
/// lower, the remaining error is the gap between the intrinsic symmetry and the annotated one.
fn gt_distortion(mesh: &symflow::stages::mesh::Mesh, map: &[i32], pairs: &[(u32, u32)], par: Par) {
    let m = 100.min(pairs.len());
    let pick: Vec<(u32, u32)> = (0..m).map(|i| pairs[i * pairs.len() / m]).collect();
    let a: Vec<u32> = pick.iter().map(|p| p.0).collect();
    let b: Vec<u32> = pick.iter().map(|p| p.1).collect();
    let t: Vec<u32> = a.iter().map(|&v| map[v as usize].max(0) as u32).collect();
    let heat =
        symflow::stages::geodesic::HeatGeodesics::new(mesh, &Default::default(), par).unwrap();
    let (fa, fb, ft) = (heat.distances(&a), heat.distances(&b), heat.distances(&t));
    let scale = mesh.area().sqrt();
    let dist = |f: &Vec<Vec<f64>>, img: &[u32]| {
        let mut s = 0.0;
        for i in 0..m {
            for j in 0..m {
                s += (fa[i][a[j] as usize] - f[i][img[j] as usize]).abs();
            }
        }
        s / (m * m) as f64 / scale
    };
    print!(
        "\tdistortion gt {:.4} ours {:.4}",
        dist(&fb, &b),
        dist(&ft, &t)
    );
}

/// Error quantiles of `map` on up to 1000 pairs, scored by the heat method and by Dijkstra
/// (an upper bound), with the fraction of exact hits and the mean edge length (over √area).
fn err_check(mesh: &symflow::stages::mesh::Mesh, map: &[i32], pairs: &[(u32, u32)], par: Par) {
    use symflow::stages::geodesic::{dijkstra, EdgeGraph};
    let m = 1000.min(pairs.len());
    let pick: Vec<(u32, u32)> = (0..m).map(|i| pairs[i * pairs.len() / m]).collect();
    let b: Vec<u32> = pick.iter().map(|p| p.1).collect();
    let heat =
        symflow::stages::geodesic::HeatGeodesics::new(mesh, &Default::default(), par).unwrap();
    let fh = heat.distances(&b);
    let g = EdgeGraph::new(mesh);
    let scale = mesh.area().sqrt();
    let mut eh = Vec::new();
    let mut ed = Vec::new();
    for (i, &(a, bb)) in pick.iter().enumerate() {
        let t = map[a as usize] as usize;
        eh.push(fh[i][t] / scale);
        ed.push(dijkstra(&g, &[bb])[t] / scale);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;

    let mut s = eh.clone();
    s.sort_by(f64::total_cmp);
    let q = |f: f64| s[((s.len() - 1) as f64 * f) as usize];
    let zero = eh.iter().filter(|&&e| e < 1e-9).count() as f64 / m as f64;
    let big: f64 = eh.iter().filter(|&&e| e > 0.05).sum::<f64>() / m as f64;
    let hb: f64 = fh
        .iter()
        .enumerate()
        .map(|(i, f)| f[b[i] as usize])
        .sum::<f64>()
        / m as f64
        / scale;
    let edge = {
        let mut t = 0.0;
        let mut c = 0;
        for f in &mesh.faces {
            for k in 0..3 {
                let (p, q2) = (
                    mesh.positions[f[k] as usize],
                    mesh.positions[f[(k + 1) % 3] as usize],
                );
                t += ((p[0] - q2[0]).powi(2) + (p[1] - q2[1]).powi(2) + (p[2] - q2[2]).powi(2))
                    .sqrt();
                c += 1;
            }
        }
        t / c as f64 / scale
    };
    print!("\theat {:.4} dijk {:.4} exact-hit {:.3} p50 {:.4} p90 {:.4} p99 {:.4} from>0.05 {:.4} h(b,b) {:.5} edge {:.4}",
        mean(&eh), mean(&ed), zero, q(0.5), q(0.9), q(0.99), big, hb, edge);
}

/// Band-limited ground truth: `C` fitted to the ground-truth pairs (both ways) at several k,
/// its nearest-neighbour map scored, then 5 orthogonal dense iterations from there.
fn oracle(
    mesh: &symflow::stages::mesh::Mesh,
    spec: &symflow::stages::eigs::Spectrum,
    pairs: &[(u32, u32)],
    par: Par,
) {
    use symflow::stages::fmap::{
        apply_rows, fit_rows, gather_rows, nearest_orthogonal, nearest_rows, vertex_areas,
    };
    let n = spec.n_verts;
    let sc = symflow::eval::Scorer::new(mesh, pairs, &[], &ScoreOptions::default(), par).unwrap();
    let mass = vertex_areas(mesh);
    let kmax = spec.k;
    for k in [30usize, 60, 100, 150, 200]
        .into_iter()
        .filter(|&k| k <= kmax)
    {
        let src: Vec<u32> = pairs.iter().flat_map(|p| [p.0, p.1]).collect();
        let dst: Vec<u32> = pairs.iter().flat_map(|p| [p.1, p.0]).collect();
        let a = gather_rows(&spec.evecs, n, k, Some(&src));
        let b = gather_rows(&spec.evecs, n, k, Some(&dst));
        let mut c = fit_rows(&a, &b, &vec![1.0; src.len()], &spec.evals[..k], k, 0.0);
        let x = gather_rows(&spec.evecs, n, k, None);
        let mut map = nearest_rows(&apply_rows(&x, &c, k), &x, k);
        let m0 = sc
            .score(&map.iter().map(|&t| t as i32).collect::<Vec<_>>())
            .mean;
        for _ in 0..5 {
            let bb = gather_rows(&spec.evecs, n, k, Some(&map));
            c = nearest_orthogonal(&fit_rows(&x, &bb, &mass, &spec.evals[..k], k, 0.0), k);
            map = nearest_rows(&apply_rows(&x, &c, k), &x, k);
        }
        let m5 = sc
            .score(&map.iter().map(|&t| t as i32).collect::<Vec<_>>())
            .mean;
        print!("\toracle k{k} {m0:.4} →zo5 {m5:.4}");
    }
}

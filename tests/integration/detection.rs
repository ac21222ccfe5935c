//! The detection stages end to end on generated shapes: the creature's known mirror and leg
//! maps, the paper's necessary conditions on voted pairs, descriptor invariances, exact versus
//! spectral biharmonic distance, heat-method geodesics, and the default pipeline's outputs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};

use symflow::stages::bdm::{biharmonic_embedding, exact_biharmonic_distances, BdmOptions};
use symflow::stages::characterize::SymmetryReport;
use symflow::stages::descriptors::{hks, relative_l1, wks, HksOptions, WksOptions};
use symflow::stages::detect::{detect_symmetries, DetectOptions, Detection};
use symflow::stages::eigs::{eigs, EigsOptions, SolverKind, Spectrum};
use symflow::stages::fmap::{Origin, SymmetryKind};
use symflow::stages::geodesic::{HeatGeodesics, HeatOptions};
use symflow::stages::mesh::Mesh;
use symflow::stages::shapes;
use symflow::stages::vote::{Criteria, VoteOptions};

use crate::support;

/// The default pipeline's chain with default parameters, on 2 threads.
pub fn detect(mesh: &Mesh) -> Detection {
    detect_symmetries(mesh, &DetectOptions::default(), faer::Par::rayon(2)).unwrap()
}

/// The symmetries [`detect`] finds on `mesh`, the shared mesh read from `path`, computed once
/// per test process: several tests read the same shared shapes (the accuracy targets, the
/// scorer check, the legs of TOSCA's four-legged animals, teddy 162), and detection is
/// deterministic. A second test asking for a shape being detected waits for it. Kept for
/// the process's life: the reports (each symmetry's map, pairs and `C`) and the meshes they
/// were detected on, not the spectra.
///
/// # Panics
/// When `mesh` is not the mesh an earlier call detected for `path` (read or cleaned with
/// other options): its report would not be this mesh's.
pub fn detected(path: &Path, mesh: &Mesh) -> Arc<SymmetryReport> {
    type Slot = Arc<OnceLock<(Mesh, Arc<SymmetryReport>)>>;
    static MEMO: OnceLock<Mutex<BTreeMap<PathBuf, Slot>>> = OnceLock::new();
    let slot = MEMO
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .entry(path.to_path_buf())
        .or_default()
        .clone();
    let (seen, report) = slot.get_or_init(|| (mesh.clone(), Arc::new(detect(mesh).report)));
    assert!(
        seen == mesh,
        "{}: detected before on a mesh with other positions or faces ({} vertices and {} \
         faces then, {} and {} now)",
        path.display(),
        seen.n_verts(),
        seen.faces.len(),
        mesh.n_verts(),
        mesh.faces.len()
    );
    report.clone()
}

#[test]
fn creature_global_map_is_the_known_mirror_and_legs_give_partial_symmetries() {
    let c = shapes::creature(0.03);
    let d = detect(&c.mesh);
    let s0 = &d.report.symmetries[0];
    assert_eq!(s0.kind, SymmetryKind::Global);
    let n = c.mesh.n_verts();
    let exact = (0..n).filter(|&v| s0.map[v] == c.mirror[v] as i32).count();
    assert!(
        exact as f64 >= 0.99 * n as f64,
        "global map equals the mirror on {exact} of {n} vertices"
    );
    assert!(s0.distortion < 0.01, "global distortion {}", s0.distortion);
    // Partial symmetries that map legs onto other legs (at least two voted pairs with both
    // ends on two different legs), each with a low distortion.
    let on_legs = d
        .report
        .symmetries
        .iter()
        .filter(|s| s.kind == SymmetryKind::Partial && s.distortion < 0.05)
        .filter(|s| {
            s.pairs
                .iter()
                .filter(|p| {
                    matches!((c.leg[p[0] as usize], c.leg[p[1] as usize]), (Some(a), Some(b)) if a != b)
                })
                .count()
                >= 2
        })
        .count();
    assert!(
        on_legs >= 3,
        "only {on_legs} leg-to-leg partial symmetries with distortion < 0.05"
    );
    // Ids: 0 is the global one, partial ones follow, clusters are assigned.
    assert!(d
        .report
        .symmetries
        .iter()
        .enumerate()
        .all(|(i, s)| s.id == i));
    assert!(d.report.symmetries[1..]
        .iter()
        .all(|s| s.kind == SymmetryKind::Partial));
}

/// With extrinsic seeds, the creature's mirror plane gives its voted mirror again (dropped,
/// noted on symmetry 0) and its other two principal planes, no mirrors of it, give no map:
/// the report is the default one with that note added.
#[test]
fn creature_extrinsic_seeds_repeat_the_mirror_and_add_nothing_false() {
    let c = shapes::creature(0.035);
    let plain = detect(&c.mesh);
    let mut opts = DetectOptions::default();
    opts.fmap.extrinsic_seeds = 3;
    let seeded = detect_symmetries(&c.mesh, &opts, faer::Par::rayon(2)).unwrap();
    let (a, b) = (&plain.report.symmetries, &seeded.report.symmetries);
    assert_eq!(a.len(), b.len(), "seeds added or removed symmetries");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.map, y.map, "symmetry {} changed", x.id);
        assert_eq!(y.origin, Origin::Vote);
    }
    assert!(
        b[0].notes
            .iter()
            .any(|n| n.contains("extrinsic seed") && n.contains("again")),
        "notes of symmetry 0: {:?}",
        b[0].notes
    );
}

#[test]
fn voted_pairs_meet_the_papers_necessary_conditions() {
    let c = shapes::creature(0.035);
    let d = detect(&c.mesh);
    let opts = VoteOptions::default();
    assert!(!d.votes.groups.is_empty());
    let crit = Criteria { eps: d.votes.eps };
    assert!((d.votes.eps - opts.eps * d.embedding.diameter).abs() < 1e-12);
    // Median of every sample's nearest descriptor distance: the scale of the WKS criterion.
    let s = &d.votes.samples;
    let mut nearest: Vec<f64> = s
        .iter()
        .map(|&a| {
            s.iter()
                .filter(|&&b| {
                    b != a
                        && d.embedding.dist(a as usize, b as usize)
                            >= opts.min_separation * d.embedding.diameter
                })
                .map(|&b| relative_l1(d.descriptor.row(a as usize), d.descriptor.row(b as usize)))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    let cut = opts.descriptor_threshold * nearest[nearest.len() / 2];
    let index = |v: u32| s.iter().position(|&x| x == v).unwrap() as u32;
    let dm = d.embedding.distance_matrix(s);
    for (gi, g) in d.votes.groups.iter().enumerate() {
        // Every group is pruned to `consistency`, except a further global candidate (a grown
        // group with the global pairs agreeing with half of it), which is not pruned.
        let bar = if g.global && gi > 0 {
            0.0
        } else {
            opts.consistency
        };
        for p in &g.pairs {
            // Local intrinsic geometry criterion: WKS(x) ≈ WKS(x′).
            let w = relative_l1(
                d.descriptor.row(p[0] as usize),
                d.descriptor.row(p[1] as usize),
            );
            // Pairs of grown groups are held to the looser cut of their parts.
            let wbar = if gi == 0 {
                cut
            } else {
                opts.partial_descriptor_factor * cut
            };
            assert!(w <= wbar, "pair {p:?}: WKS distance {w} above {wbar}");
            assert!(
                d.embedding.dist(p[0] as usize, p[1] as usize)
                    >= opts.min_separation * d.embedding.diameter
            );
            // Intrinsic distance criterion with most other pairs of the same symmetry, at the
            // grouping's own bar: the global extraction and the (default) seeded growth both
            // prune until every member agrees with `consistency` of the others.
            let agree = g
                .pairs
                .iter()
                .filter(|q| *q != p)
                .filter(|q| {
                    crit.consistent(
                        &dm,
                        s.len(),
                        (index(p[0]), index(p[1])),
                        (index(q[0]), index(q[1])),
                    )
                })
                .count();
            assert!(
                agree as f64 >= bar * (g.pairs.len() - 1) as f64,
                "pair {p:?} agrees with {agree} of {} others",
                g.pairs.len() - 1
            );
        }
    }
    // The global group's pairs are mirror images (within the sampling): their true mirror
    // partner is near the voted partner.
    let g0 = &d.votes.groups[0];
    let close = g0
        .pairs
        .iter()
        .filter(|p| {
            d.embedding
                .dist(c.mirror[p[0] as usize] as usize, p[1] as usize)
                < 0.05 * d.embedding.diameter
        })
        .count();
    assert!(
        close as f64 >= 0.9 * g0.pairs.len() as f64,
        "{close} of {} global pairs are mirror pairs",
        g0.pairs.len()
    );
}

#[test]
fn wks_and_hks_are_invariant_to_eigenvector_signs_and_vertex_order() {
    let mesh = shapes::creature(0.035).mesh;
    let n = mesh.n_verts();
    let spec = support::spectrum(&support::ops(&mesh, true), 40);
    let mut flipped = spec.clone();
    for i in (1..spec.k).step_by(2) {
        flipped.evecs[i * n..(i + 1) * n]
            .iter_mut()
            .for_each(|x| *x = -*x);
    }
    // A permutation: perm[old] = new.
    let perm: Vec<u32> = (0..n as u32).map(|i| (i * 7919 + 13) % n as u32).collect();
    let mut seen = vec![false; n];
    perm.iter().for_each(|&p| seen[p as usize] = true);
    assert!(
        seen.iter().all(|&s| s),
        "the test permutation is a bijection"
    );
    let pspec = support::spectrum(&support::ops(&mesh.permuted(&perm), true), 40);
    for which in ["wks", "hks"] {
        let f = |s: &Spectrum| match which {
            "wks" => wks(s, &WksOptions::default()).unwrap(),
            _ => hks(s, &HksOptions::default()).unwrap(),
        };
        let (a, b, p) = (f(&spec), f(&flipped), f(&pspec));
        assert_eq!(
            a.values, b.values,
            "{which}: sign flips changed the descriptor"
        );
        let mut worst = 0.0_f64;
        for (old, &new) in perm.iter().enumerate() {
            worst = worst.max(relative_l1(p.row(new as usize), a.row(old)));
        }
        assert!(worst < 1e-6, "{which}: permuted mesh differs by {worst}");
        // Per-energy (per-time) normalization: each column's M-weighted mean is 1.
        let ops = support::ops(&mesh, true);
        for j in [0, a.dim / 2, a.dim - 1] {
            let mean: f64 = (0..n).map(|v| a.values[v * a.dim + j] * ops.mass[v]).sum();
            assert!(
                (mean - 1.0).abs() < 1e-8,
                "{which}: column {j} has mean {mean}"
            );
        }
    }
}

#[test]
fn spectral_biharmonic_distance_converges_to_the_exact_greens_function() {
    let mesh = shapes::icosphere(2);
    let ops = support::ops(&mesh, true);
    let n = mesh.n_verts();
    let full = eigs(
        &ops,
        &EigsOptions {
            k: n,
            solver: SolverKind::Dense,
            ..Default::default()
        },
        faer::Par::Seq,
    )
    .unwrap();
    let verts: Vec<u32> = (0..n as u32).step_by(7).collect();
    let exact = exact_biharmonic_distances(&ops, &verts, full.evals[1], faer::Par::Seq).unwrap();
    let err = |k: usize| {
        let emb = biharmonic_embedding(
            &full,
            &BdmOptions {
                k: Some(k),
                ..Default::default()
            },
        )
        .unwrap();
        let spec = emb.distance_matrix(&verts);
        let scale = exact.iter().copied().fold(0.0, f64::max);
        spec.iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale
    };
    let (e_full, e_50, e_16) = (err(n), err(50), err(16));
    assert!(e_full < 1e-5, "all eigenpairs: error {e_full}");
    assert!(e_50 < 0.08, "k = 50: truncation error {e_50}");
    assert!(
        e_50 < e_16,
        "error must shrink with k: {e_16} (k = 16) vs {e_50} (k = 50)"
    );
}

#[test]
fn heat_method_geodesics_match_great_circles_on_the_sphere() {
    let mesh = shapes::icosphere(4);
    let heat = HeatGeodesics::new(&mesh, &HeatOptions::default(), faer::Par::Seq).unwrap();
    let src = (0..mesh.n_verts())
        .max_by(|&a, &b| mesh.positions[a][2].total_cmp(&mesh.positions[b][2]))
        .unwrap();
    let d = heat.distances(&[src as u32]).pop().unwrap();
    let p = mesh.positions[src];
    let (mut sum, mut worst) = (0.0, 0.0_f64);
    for (v, q) in mesh.positions.iter().enumerate() {
        let r = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        let cos = (p[0] * q[0] + p[1] * q[1] + p[2] * q[2]) / r;
        let truth = cos.clamp(-1.0, 1.0).acos();
        let e = (d[v] - truth).abs();
        sum += e;
        worst = worst.max(e);
    }
    let mean = sum / mesh.n_verts() as f64;
    assert!(mean < 0.01 * std::f64::consts::PI, "mean error {mean}");
    assert!(worst < 0.05 * std::f64::consts::PI, "worst error {worst}");
}

#[test]
fn default_pipeline_writes_symmetries_json_maps_and_fmaps() {
    let out = tempdir("detect-cli");
    let status = Command::new(env!("CARGO_BIN_EXE_symflow"))
        .args(["run", "default", "builtin:creature:0.035", "--out"])
        .arg(&out)
        .args(["--no-cache", "-q"])
        .status()
        .unwrap();
    assert!(status.success());
    let dir = out.join("creature_0.035");
    let dir = if dir.exists() {
        dir
    } else {
        std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.is_dir())
            .unwrap()
    };
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("symmetries.json")).unwrap()).unwrap();
    assert_eq!(json["schema"], 1);
    let n = json["n_vertices"].as_u64().unwrap() as usize;
    let syms = json["symmetries"].as_array().unwrap();
    assert!(!syms.is_empty());
    assert_eq!(syms[0]["kind"], "global");
    for (i, s) in syms.iter().enumerate() {
        assert_eq!(s["id"].as_u64().unwrap() as usize, i);
        for key in [
            "support",
            "coverage",
            "distortion",
            "offdiag_score",
            "cluster",
            "pairs",
        ] {
            assert!(!s[key].is_null(), "symmetry {i} lacks {key}");
        }
        let map = std::fs::read_to_string(dir.join(s["map_file"].as_str().unwrap())).unwrap();
        let lines: Vec<i64> = map.lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(lines.len(), n);
        assert!(lines.iter().all(|&t| t >= -1 && t < n as i64));
        if i == 0 {
            assert!(
                lines.iter().all(|&t| t >= 0),
                "the global map is defined everywhere"
            );
        }
        let k = s["k"].as_u64().unwrap() as usize;
        let fmap = std::fs::read_to_string(dir.join(s["fmap_file"].as_str().unwrap())).unwrap();
        assert_eq!(fmap.lines().count(), k);
        assert!(fmap.lines().all(|l| l.split_whitespace().count() == k));
    }
}

fn tempdir(tag: &str) -> crate::support::Scratch {
    crate::support::scratch("detect", tag)
}

//! The real meshes of `../shared/data`: every one loads, its topology matches the data README,
//! the operator and spectrum contracts hold, and eigenvalues match scipy's.

use std::collections::BTreeMap;
use std::path::Path;

use symflow::input::load_mesh;
use symflow::stages::mesh::{CleanOptions, ReadOptions};

use crate::operators::assert_operator_invariants;
use crate::support::*;

/// One row of the data README's per-file tables: `| `shared/data/<path>` | V | F | boundary
/// edges / loops | non-manifold edges / vertices | dup faces | Euler V-E+F |`.
#[derive(Debug, PartialEq)]
struct Documented {
    vertices: usize,
    faces: usize,
    boundary: (usize, usize),
    non_manifold: (usize, usize),
    duplicate_faces: usize,
    euler: i64,
}

/// The documented topology of every file the data README lists, by path under the data folder.
fn documented_topology(dir: &Path) -> BTreeMap<String, Documented> {
    let text = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let pair = |c: &str| {
        let (a, b) = c
            .split_once('/')
            .unwrap_or_else(|| panic!("`{c}` is not `a / b`"));
        (a.trim().parse().unwrap(), b.trim().parse().unwrap())
    };
    text.lines()
        .filter_map(|l| l.strip_prefix("| `shared/data/"))
        .map(|l| {
            let (path, rest) = l.split_once('`').unwrap();
            let c: Vec<&str> = rest.split('|').map(str::trim).skip(1).collect();
            let row = Documented {
                vertices: c[0].parse().unwrap(),
                faces: c[1].parse().unwrap(),
                boundary: pair(c[2]),
                non_manifold: pair(c[3]),
                duplicate_faces: c[4].parse().unwrap(),
                euler: c[5].replace('−', "-").parse().unwrap(),
            };
            (path.to_string(), row)
        })
        .collect()
}

#[test]
fn every_shared_mesh_loads_with_the_documented_topology() {
    let Some(dir) = data_dir("every_shared_mesh_loads") else {
        return;
    };
    let meshes = shared_meshes(&dir);
    assert!(meshes.len() >= 90, "found only {} meshes", meshes.len());
    let documented = documented_topology(&dir);
    // Every mesh is in the README's tables and every table row is a mesh.
    let rel: Vec<String> = meshes
        .iter()
        .map(|p| p.strip_prefix(&dir).unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        rel.iter().collect::<Vec<_>>(),
        documented.keys().collect::<Vec<_>>(),
        "the meshes on disk are the ones the data README lists"
    );
    for (path, key) in meshes.iter().zip(&rel) {
        let name = path.display().to_string();
        let l = load_mesh(&name, &ReadOptions::default(), &CleanOptions::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let r = &l.report;
        let got = Documented {
            vertices: r.source_vertices,
            faces: r.source_faces,
            boundary: (r.boundary_edges, r.boundary_loops),
            non_manifold: (r.non_manifold_edges, r.non_manifold_vertices),
            duplicate_faces: r.duplicate_faces,
            euler: r.euler_characteristic,
        };
        let want = &documented[key];
        // The README counts the file as it is; loading drops duplicate faces first, which
        // changes the boundary, the non-manifold counts and the Euler characteristic of
        // such a file (the camel poses).
        if want.duplicate_faces > 0 {
            assert_eq!(
                (got.vertices, got.faces, got.duplicate_faces),
                (want.vertices, want.faces, want.duplicate_faces),
                "{name}"
            );
        } else if want.non_manifold.0 > 0 {
            // Beside a non-manifold edge our fan count also names the edge's ends, which the
            // README's count of vertices (bowties only) leaves out.
            assert_eq!(got.non_manifold.0, want.non_manifold.0, "{name}");
            let got = Documented {
                non_manifold: want.non_manifold,
                ..got
            };
            assert_eq!(&got, want, "{name}");
        } else {
            assert_eq!(&got, want, "{name}");
        }
        assert_eq!(r.components, 1, "{name}");
        assert_eq!(
            l.mesh.n_verts() + r.unreferenced_vertices,
            r.source_vertices,
            "{name}"
        );
    }
}

#[test]
fn shared_meshes_keep_operator_and_spectrum_contracts() {
    let Some(dir) = data_dir("shared_meshes_keep_operator_and_spectrum_contracts") else {
        return;
    };
    for path in shared_meshes(&dir) {
        let name = path.display().to_string();
        let l = load_mesh(&name, &ReadOptions::default(), &CleanOptions::default()).unwrap();
        assert_operator_invariants(&name, &l.mesh);
        let ops = ops(&l.mesh, true);
        let s = spectrum(&ops, 30);
        assert_spectrum_contract(&name, &ops, &s);
    }
}

/// Reference eigenvalues computed with `../shared/bench/peer_eigs.py` (scipy eigsh, cotan,
/// lumped mass, no area normalization), stored in `tests/golden/`.
#[test]
fn eigenvalues_match_scipy_to_1e_6() {
    let Some(dir) = data_dir("eigenvalues_match_scipy") else {
        return;
    };
    for (mesh, golden) in [
        ("tosca_hires/meshes/wolf0.off", "wolf0_cotan_k100.txt"),
        ("scape/meshes/mesh000.off", "mesh000_cotan_k100.txt"),
    ] {
        let golden = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/golden")
            .join(golden);
        let reference: Vec<f64> = std::fs::read_to_string(&golden)
            .unwrap()
            .lines()
            .map(|l| l.trim().parse().unwrap())
            .collect();
        let l = load_mesh(
            &dir.join(mesh).display().to_string(),
            &ReadOptions::default(),
            &CleanOptions::default(),
        )
        .unwrap();
        let s = spectrum(&ops(&l.mesh, false), reference.len());
        let d = max_rel_diff(&s.evals, &reference);
        assert!(d < 1e-6, "{mesh}: max relative difference to scipy {d:e}");
    }
}

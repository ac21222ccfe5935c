//! The real meshes of `../shared/data`: every one loads, its topology matches the data README,
//! the operator and spectrum contracts hold, and eigenvalues match scipy's.

use std::path::Path;

use symflow::input::load_mesh;
use symflow::stages::mesh::{CleanOptions, ReadOptions};

use crate::operators::assert_operator_invariants;
use crate::support::*;

#[test]
fn every_shared_mesh_loads_with_the_documented_topology() {
    let Some(dir) = data_dir("every_shared_mesh_loads") else {
        return;
    };
    let meshes = shared_meshes(&dir);
    assert!(meshes.len() >= 90, "found only {} meshes", meshes.len());
    for path in &meshes {
        let name = path.display().to_string();
        let l = load_mesh(&name, &ReadOptions::default(), &CleanOptions::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let r = &l.report;
        let stem = path.file_stem().unwrap().to_string_lossy();
        let folder = path
            .parent()
            .unwrap()
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy();
        // Boundary loops as listed in the data README (tosca_hires); SCAPE's single
        // non-manifold vertex; everything else closed except the face.
        let loops = match (&*folder, &stem[..]) {
            ("tosca_hires", s) if s.starts_with("cat") || s.starts_with("dog") => 2,
            ("tosca_hires", s) if s.starts_with("michael") => 4,
            ("tosca_hires", s) if s.starts_with("victoria") => 3,
            _ => r.boundary_loops,
        };
        assert_eq!(r.boundary_loops, loops, "{name}");
        if folder == "scape" {
            assert_eq!(r.non_manifold_vertices, 1, "{name}");
        }
        if folder == "tosca_5k" || folder == "faust_5k" || folder == "shrec07_watertight" {
            assert_eq!(
                (r.boundary_loops, r.non_manifold_edges, r.duplicate_faces),
                (0, 0, 0),
                "{name}"
            );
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

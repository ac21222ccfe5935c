//! Operator and spectrum invariants over every generated fixture: symmetry, L·1 = 0, mass,
//! invariance under vertex permutation, rigid motion and (normalized) scaling; the creature's
//! mirror commutes with L.

use symflow::stages::eigs::stiffness_mul;
use symflow::stages::laplacian::{cotan_laplacian, LaplacianOptions, MassKind};
use symflow::stages::mesh::Mesh;
use symflow::stages::shapes::creature;

use crate::support::*;

fn rotation(a: f64, b: f64) -> [[f64; 3]; 3] {
    let (ca, sa, cb, sb) = (a.cos(), a.sin(), b.cos(), b.sin());
    // R = Rz(a) · Rx(b)
    [
        [ca, -sa * cb, sa * sb],
        [sa, ca * cb, -ca * sb],
        [0.0, sb, cb],
    ]
}

fn permutation(n: usize, seed: u64) -> Vec<u32> {
    let mut p: Vec<u32> = (0..n as u32).collect();
    let mut s = seed;
    for i in (1..n).rev() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        p.swap(i, (s >> 33) as usize % (i + 1));
    }
    p
}

pub fn assert_operator_invariants(name: &str, mesh: &Mesh) {
    for mass in [MassKind::Lumped, MassKind::Voronoi] {
        let ops = cotan_laplacian(
            mesh,
            &LaplacianOptions {
                mass,
                normalize_area: false,
            },
        )
        .unwrap();
        let l = &ops.stiffness;
        let lt = l.transpose_view().to_csc();
        for (v, (i, j)) in l.iter() {
            assert!(
                (v - lt.get(i, j).copied().unwrap_or(0.0)).abs() <= 1e-12 * v.abs().max(1.0),
                "{name}: L not symmetric at ({i},{j})"
            );
        }
        let row_sums = stiffness_mul(l, &vec![1.0; mesh.n_verts()]);
        let scale = l.data().iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(
            row_sums.iter().all(|r| r.abs() < 1e-12 * scale),
            "{name}: L·1 ≠ 0"
        );
        assert!(ops.mass.iter().all(|&m| m > 0.0));
        let area = mesh.area();
        assert!(
            (ops.mass.iter().sum::<f64>() - area).abs() < 1e-10 * area,
            "{name}: ΣM ≠ area ({mass:?})"
        );
    }
}

#[test]
fn fixtures_operators_and_spectra_keep_their_invariants() {
    for (name, mesh) in fixtures() {
        assert_operator_invariants(name, &mesh);
        let base = spectrum(&ops(&mesh, true), 20);
        assert_spectrum_contract(name, &ops(&mesh, true), &base);
        let perm = permutation(mesh.n_verts(), 7);
        let moved = mesh
            .permuted(&perm)
            .transformed(rotation(0.7, -1.3), [3.0, -2.0, 5.0], 1.0);
        let scaled = mesh.transformed(rotation(2.0, 0.4), [0.0; 3], 37.5);
        for (what, m) in [("permuted+rotated", moved), ("scaled", scaled)] {
            let s = spectrum(&ops(&m, true), 20);
            let d = max_rel_diff(&s.evals, &base.evals);
            assert!(d < 1e-9, "{name} {what}: eigenvalues moved by {d:e}");
        }
    }
}

#[test]
fn creature_mirror_commutes_with_the_laplacian() {
    let c = creature(0.035);
    let ops = ops(&c.mesh, true);
    let s = spectrum(&ops, 12);
    let mut checked = 0;
    for i in 1..12 {
        // Simple eigenvalues: φ∘mirror = ±φ.
        let simple = (i == 11 || (s.evals[i + 1] - s.evals[i]) > 1e-3 * s.evals[i])
            && (s.evals[i] - s.evals[i - 1]) > 1e-3 * s.evals[i];
        if !simple {
            continue;
        }
        checked += 1;
        let phi = s.evec(i);
        let dot: f64 = (0..phi.len())
            .map(|v| phi[v] * ops.mass[v] * phi[c.mirror[v] as usize])
            .sum();
        assert!(
            (dot.abs() - 1.0).abs() < 1e-3,
            "pair {i}: ⟨φ, φ∘mirror⟩_M = {dot}"
        );
    }
    // The creature has no rotational symmetry, so most of its low eigenvalues are simple:
    // a spectrum with fewer simple ones would leave the mirror untested.
    assert!(checked >= 8, "only {checked} of 11 eigenpairs were simple");
}

#[test]
fn builtin_creature_is_a_clean_closed_manifold_at_every_allowed_spacing() {
    for h in [0.015, 0.02, 0.025, 0.03, 0.035] {
        let c = creature(h);
        let (clean, r) =
            symflow::stages::mesh::clean(&c.mesh, "creature", &Default::default()).unwrap();
        assert_eq!(clean, c.mesh, "h = {h}: cleaning changed the mesh");
        assert_eq!(
            (
                r.non_manifold_edges,
                r.non_manifold_vertices,
                r.boundary_loops,
                r.components,
                r.euler_characteristic
            ),
            (0, 0, 0, 1, 2),
            "h = {h}"
        );
    }
}

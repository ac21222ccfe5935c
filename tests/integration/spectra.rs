//! The eigensolver against analytic spectra and its own contract.

use std::f64::consts::PI;

use symflow::stages::eigs::{eigs, EigsError, EigsOptions, SolverKind, SolverUsed};
use symflow::stages::mesh::Mesh;
use symflow::stages::shapes::{icosphere, square_patch};

use crate::support::*;

/// Unit sphere: λ = l(l+1) with multiplicity 2l+1 (l = 0..4, 25 pairs).
fn sphere_error(level: u32) -> f64 {
    let mesh = icosphere(level);
    let ops = ops(&mesh, false);
    let s = spectrum(&ops, 25);
    assert_spectrum_contract("sphere", &ops, &s);
    let mut worst: f64 = 0.0;
    let mut i = 0;
    for l in 0..5usize {
        let exact = (l * (l + 1)) as f64;
        for _ in 0..2 * l + 1 {
            let err = if l == 0 {
                s.evals[i].abs()
            } else {
                (s.evals[i] - exact).abs() / exact
            };
            worst = worst.max(err);
            i += 1;
        }
        if l > 0 {
            // The cluster is separated from its neighbours: multiplicity 2l+1 exactly.
            let gap_below = s.evals[i - 2 * l - 1] - s.evals[i - 2 * l - 2];
            assert!(
                gap_below > 0.5,
                "level {level}: cluster l={l} not separated ({gap_below})"
            );
        }
    }
    worst
}

#[test]
fn unit_sphere_spectrum_is_l_times_l_plus_1_and_converges_under_refinement() {
    let e3 = sphere_error(3);
    let e4 = sphere_error(4);
    let e5 = sphere_error(5); // 10 242 vertices
    assert!(e5 < 0.01, "relative error {e5} at level 5");
    assert!(e4 < e3 && e5 < e4, "error does not shrink: {e3} {e4} {e5}");
    // Second-order convergence: each level halves h, so the error drops about 4×.
    assert!(e3 / e5 > 8.0, "{e3} / {e5}");
}

#[test]
fn flat_square_free_boundary_spectrum_is_pi2_m2_plus_n2() {
    let mesh = square_patch(64);
    let ops = ops(&mesh, true);
    let s = spectrum(&ops, 12);
    assert_spectrum_contract("patch", &ops, &s);
    let mut exact: Vec<f64> = (0..6)
        .flat_map(|m| (0..6).map(move |n| PI * PI * (m * m + n * n) as f64))
        .collect();
    exact.sort_by(f64::total_cmp);
    for (i, (&got, &want)) in s.evals.iter().zip(&exact).enumerate().take(12).skip(1) {
        let rel = (got - want).abs() / want;
        assert!(rel < 0.01, "pair {i}: {got} vs {want} ({rel})");
    }
}

#[test]
fn dense_and_shift_invert_agree_and_are_deterministic() {
    let mesh = icosphere(3); // 642 vertices
    let ops = ops(&mesh, true);
    let run = |solver| {
        eigs(
            &ops,
            &EigsOptions {
                k: 40,
                solver,
                ..Default::default()
            },
            faer::Par::Seq,
        )
        .unwrap()
    };
    let (si, dense) = (run(SolverKind::ShiftInvert), run(SolverKind::Dense));
    assert!(
        matches!(si.solver, SolverUsed::ShiftInvert { .. }) && dense.solver == SolverUsed::Dense
    );
    assert!(max_rel_diff(&si.evals, &dense.evals) < 1e-9);
    assert_spectrum_contract("dense", &ops, &dense);
    let again = run(SolverKind::ShiftInvert);
    assert_eq!(si.evals, again.evals);
    assert_eq!(si.evecs, again.evecs);
}

#[test]
fn tiny_problems_fall_back_to_dense_and_say_so() {
    let ops = ops(&icosphere(1), true); // 42 vertices
    let s = spectrum(&ops, 60);
    assert_eq!(
        (s.k, s.k_requested, s.solver.clone()),
        (42, 60, SolverUsed::Dense)
    );
    assert_eq!(s.notes.len(), 2, "{:?}", s.notes);
    assert!(s.notes[0].contains("exceeds the 42 vertices"));
    assert!(s.notes[1].contains("using the dense solver"));
    assert_spectrum_contract("tiny", &ops, &s);
    let forced = eigs(
        &ops,
        &EigsOptions {
            k: 10,
            solver: SolverKind::ShiftInvert,
            ..Default::default()
        },
        faer::Par::Seq,
    );
    assert!(matches!(forced, Err(EigsError::TooSmall { .. })));
}

#[test]
fn several_components_give_a_repeated_zero_eigenvalue() {
    let a = icosphere(3);
    let b = a.transformed(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [3.0, 0.0, 0.0],
        1.0,
    );
    let n = a.n_verts() as u32;
    let mut both = Mesh::new([a.positions.clone(), b.positions].concat(), a.faces.clone());
    both.faces.extend(b.faces.iter().map(|f| f.map(|v| v + n)));
    let ops = ops(&both, false);
    let s = spectrum(&ops, 10);
    assert_spectrum_contract("two spheres", &ops, &s);
    assert!(
        s.evals[0].abs() < 1e-8 && s.evals[1].abs() < 1e-8,
        "{:?}",
        &s.evals[..3]
    );
    assert!((s.evals[2] - 2.0).abs() < 0.05 && (s.evals[7] - 2.0).abs() < 0.05 && s.evals[8] > 5.0);
}

#[test]
fn no_convergence_is_a_bounded_clear_error() {
    let ops = ops(&icosphere(4), true);
    let e = eigs(
        &ops,
        &EigsOptions {
            k: 50,
            max_restarts: 0,
            tol: 1e-15,
            ..Default::default()
        },
        faer::Par::Seq,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with("eigensolver converged ")
            && msg.contains("of 50 eigenpairs after 0 restarts"),
        "{msg}"
    );
}

#[test]
fn invalid_parameters_are_rejected() {
    let ops = ops(&icosphere(2), true);
    type Spoil = (&'static str, fn(&mut EigsOptions));
    let spoils: [Spoil; 4] = [
        ("k", |o| o.k = 0),
        ("shift", |o| o.shift = 0.1),
        ("tol", |o| o.tol = 0.0),
        ("block_size", |o| o.block_size = 0),
    ];
    for (field, spoil) in spoils {
        let mut opts = EigsOptions::default();
        spoil(&mut opts);
        match eigs(&ops, &opts, faer::Par::Seq) {
            Err(EigsError::Params { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn two_threads_keep_the_contract_and_the_eigenvalues_of_one() {
    // The threaded paths (Gram–Schmidt, CholQR2 and the restart rotation split by rows, the
    // solves split by columns) are only taken with more than one thread and 2·256 rows.
    let ops = ops(&icosphere(4), true); // 2562 vertices
    let run = |par| {
        eigs(
            &ops,
            &EigsOptions {
                k: 40,
                ..Default::default()
            },
            par,
        )
        .unwrap()
    };
    let (one, two) = (run(faer::Par::Seq), run(faer::Par::rayon(2)));
    assert_spectrum_contract("two threads", &ops, &two);
    let d = max_rel_diff(&two.evals, &one.evals);
    assert!(
        d < 1e-10,
        "eigenvalues differ by {d:e} between 1 and 2 threads"
    );
    let again = run(faer::Par::rayon(2));
    assert_eq!(two.evals, again.evals, "2 threads are deterministic");
}

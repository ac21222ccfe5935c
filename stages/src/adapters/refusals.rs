//! Plan-time refusals of every options-driven stage: each accepts its defaults and refuses
//! each spoiled copy, naming the spoiled field. One table per stage, one helper for all.

use super::{
    BdmStage, CharacterizeStage, EigsDenseStage, EigsStage, FmapStage, HksStage, VoteStage,
    WksStage,
};
use crate::bdm::BdmOptions;
use crate::characterize::CharacterizeOptions;
use crate::descriptors::{HksOptions, WksOptions};
use crate::eigs::{EigsOptions, SolverKind};
use crate::fmap::FmapOptions;
use crate::stage::Stage;
use crate::vote::VoteOptions;

/// A param's name and how to spoil it.
type Spoil<P> = (&'static str, fn(&mut P));

/// Asserts that `S` accepts its default params and refuses each spoiled copy of them, naming
/// the spoiled field.
fn assert_each_spoil_is_refused<S: Stage>(spoils: &[Spoil<S::Params>]) {
    if let Err(e) = S::new(S::Params::default()) {
        panic!("{}: the defaults were refused: {e}", S::KIND);
    }
    for (field, spoil) in spoils {
        let mut p = S::Params::default();
        spoil(&mut p);
        match S::new(p) {
            Err(e) => assert_eq!(e.field, *field, "{}: {e}", S::KIND),
            Ok(_) => panic!("{}.{field}: a bad value was accepted", S::KIND),
        }
    }
}

#[test]
fn bdm_refuses_every_bad_value_and_accepts_its_defaults() {
    let bad: [Spoil<BdmOptions>; 2] = [
        ("k", |o| o.k = Some(1)),
        ("zero_tol", |o| o.zero_tol = f64::NAN),
    ];
    assert_each_spoil_is_refused::<BdmStage>(&bad);
}

#[test]
fn characterize_refuses_every_bad_value_and_accepts_its_defaults() {
    let bad: [Spoil<CharacterizeOptions>; 15] = [
        ("cluster_gap", |o| o.cluster_gap = -1.0),
        ("distortion_probes", |o| o.distortion_probes = 1),
        ("fixed_radius", |o| o.fixed_radius = f64::INFINITY),
        ("max_fixed", |o| o.max_fixed = f64::NAN),
        ("near_distortion", |o| o.near_distortion = 0.5),
        ("near_distortion", |o| o.near_distortion = f64::NAN),
        ("repeat_agreement", |o| o.repeat_agreement = 1.5),
        ("repeat_agreement", |o| o.repeat_agreement = f64::NAN),
        ("confidence_margin", |o| o.confidence_margin = -1.0),
        ("confidence_margin", |o| o.confidence_margin = f64::INFINITY),
        ("own_side_far", |o| o.own_side_far = -0.1),
        ("own_side_far", |o| o.own_side_far = f64::NAN),
        ("own_side_merge", |o| o.own_side_merge = f64::INFINITY),
        ("max_own_side", |o| o.max_own_side = 1.5),
        ("max_own_side", |o| o.max_own_side = f64::NAN),
    ];
    assert_each_spoil_is_refused::<CharacterizeStage>(&bad);
}

#[test]
fn wks_and_hks_refuses_every_bad_value_and_accepts_its_defaults() {
    let wks: [Spoil<WksOptions>; 5] = [
        ("n_energies", |o| o.n_energies = 0),
        ("k", |o| o.k = Some(2)),
        ("variance", |o| o.variance = f64::INFINITY),
        ("zero_tol", |o| o.zero_tol = f64::NAN),
        ("zero_tol", |o| o.zero_tol = -1e-9),
    ];
    assert_each_spoil_is_refused::<WksStage>(&wks);
    let hks: [Spoil<HksOptions>; 3] = [
        ("n_times", |o| o.n_times = 0),
        ("k", |o| o.k = Some(0)),
        ("zero_tol", |o| o.zero_tol = 1.0),
    ];
    assert_each_spoil_is_refused::<HksStage>(&hks);
}

#[test]
fn eigs_refuses_every_bad_value_and_accepts_its_defaults() {
    let bad: [Spoil<EigsOptions>; 5] = [
        ("k", |o| o.k = 0),
        ("shift", |o| o.shift = 0.0),
        ("tol", |o| o.tol = f64::INFINITY),
        ("block_size", |o| o.block_size = 0),
        ("subspace", |o| o.subspace = o.k + o.block_size - 1),
    ];
    assert_each_spoil_is_refused::<EigsStage>(&bad);
}

#[test]
fn fmap_refuses_every_bad_value_and_accepts_its_defaults() {
    let bad: [Spoil<FmapOptions>; 16] = [
        ("zoomout.mu", |o| o.zoomout.mu = f64::NAN),
        ("zoomout.commute", |o| o.zoomout.commute = -1.0),
        ("zoomout.switch_margin", |o| {
            o.zoomout.switch_margin = f64::INFINITY
        }),
        ("zoomout.samples", |o| o.zoomout.samples = 0),
        ("zoomout", |o| o.zoomout.k_init = vec![]),
        ("partial.growth", |o| o.partial.growth = f64::NAN),
        ("partial.r0", |o| o.partial.r0 = 0.0),
        ("partial.max_distortion", |o| {
            o.partial.max_distortion = -0.1
        }),
        ("partial.probe", |o| o.partial.probe = 1),
        ("promote_coverage", |o| o.promote_coverage = 1.5),
        ("promote_ratio", |o| o.promote_ratio = f64::NAN),
        ("extrinsic_seeds", |o| o.extrinsic_seeds = 4),
        ("unsure_seeds", |o| o.unsure_seeds = 4),
        ("zoomout.tear_distortion", |o| {
            o.zoomout.tear_distortion = 1.5
        }),
        ("zoomout.flip_own_side", |o| o.zoomout.flip_own_side = 1.5),
        ("zoomout.flip_distortion", |o| {
            o.zoomout.flip_distortion = -1.0
        }),
    ];
    assert_each_spoil_is_refused::<FmapStage>(&bad);
}

#[test]
fn vote_refuses_every_bad_value_and_accepts_its_defaults() {
    let bad: [Spoil<VoteOptions>; 9] = [
        ("eps", |o| o.eps = 0.0),
        ("min_support", |o| o.min_support = f64::NAN),
        ("min_separation", |o| o.min_separation = 1.0),
        ("per_sample", |o| o.min_pairs = 1),
        ("partial_descriptor_factor", |o| {
            o.partial_descriptor_factor = f64::INFINITY
        }),
        ("reach", |o| o.reach = f64::NAN),
        ("descriptor_threshold", |o| {
            o.descriptor_threshold = f64::INFINITY
        }),
        ("merge_global", |o| o.merge_global = -0.1),
        ("second_global", |o| o.second_global = 1.5),
    ];
    assert_each_spoil_is_refused::<VoteStage>(&bad);
}

#[test]
fn a_small_subspace_is_no_error_where_the_dense_solver_runs() {
    let small = EigsOptions {
        subspace: 1,
        ..EigsOptions::default()
    };
    assert!(EigsStage::new(small.clone()).is_err());
    assert!(EigsDenseStage::new(small.clone()).is_ok());
    let dense = EigsOptions {
        solver: SolverKind::Dense,
        ..small
    };
    assert!(EigsStage::new(dense).is_ok());
}

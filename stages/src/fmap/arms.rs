//! Rotation seeds from a cycle of alike arms (an octopus' eight, a star's five).
//!
//! The vote pairs samples with alike descriptors whose distances agree; on an `n`-armed
//! shape with its arms posed differently it finds mirrors of parts and rarely a turn (on
//! SHREC'07 octopus 126 no voted global map keeps the orientation). The turn is in the
//! distances all the same. With the arms' tips `t_0 … t_{n−1}` in their cyclic order around
//! the body and `c` the body's centre, the turn by one arm `R` sends `t_j` to `t_{j+1}` and
//! each point to the one whose distances to the turned landmarks are its own:
//!
//! `R(x) = argmin_y (d(y, c) − d(x, c))² + Σ_j (d(y, t_{j+1}) − d(x, t_j))²`,
//!
//! `d` the biharmonic distance (Lipman et al. 2010), indices mod `n`. The landmarks' order
//! around the body gives the sense of the turn, so `R` keeps the orientation. The pairs
//! `(x, R(x))` of the samples seed one directed ZoomOut (`start::dense_map`); whether its
//! map is kept is decided in `symmetries.rs`.
//!
//! - **Centre**: the sample with the least sum of distances to the others (the medoid).
//! - **Tips**: samples farther from the centre than every other sample within
//!   [`TIP_RADIUS`] × the largest such distance: an arm's end, a head, a tail.
//! - **Alike arms**: the tips at least (1 − [`ARM_SPREAD`]) × as far from the centre as the
//!   farthest one, [`MIN_ARMS`] to [`MAX_ARMS`] of them.
//! - **Cyclic order**: the shortest closed tour through the tips (nearest neighbour, then
//!   2-opt): neighbouring arms meet on the body, so their tips are nearer each other than
//!   to the others'.

use crate::bdm::Embedding;

/// Distortion of seed pairs `(x, R(x))`: `partial::distortion` of the samples and their
/// images, a fraction of the diameter.
pub fn seed_distortion(emb: &Embedding, pairs: &[[u32; 2]]) -> f64 {
    let (x, y): (Vec<u32>, Vec<u32>) = pairs.iter().map(|p| (p[0], p[1])).unzip();
    super::partial::distortion(emb, &x, &y)
}

/// Fewest alike arms that make a cycle: two are a mirror pair, which the vote finds.
pub const MIN_ARMS: usize = 3;
/// Most arms: a turn of more does not return within `rotations::RETURN` after its order's
/// steps (`rotations::MAX_ORDER`).
pub const MAX_ARMS: usize = 12;
/// A tip is farther from the centre than every sample within this fraction of the largest
/// distance from the centre: two arms' tips are at least twice an arm's length apart, a
/// sample on the same arm is nearer the centre.
pub const TIP_RADIUS: f64 = 0.5;
/// Tips this close (relative) to the farthest one in distance from the centre are alike
/// arms: the arms of one shape have the same length up to an isometry (their poses do not
/// change it), while a head, a tail or an arm against a leg differ by more.
pub const ARM_SPREAD: f64 = 0.2;

/// A shape's alike arms.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmCycle {
    /// The body's centre (a sample).
    pub centre: u32,
    /// The arms' tips (samples), in cyclic order around the body.
    pub tips: Vec<u32>,
}

/// The alike arms among `samples` (vertex ids), or `None` when fewer than [`MIN_ARMS`] or
/// more than [`MAX_ARMS`] tips are alike.
pub fn arm_cycle(emb: &Embedding, samples: &[u32]) -> Option<ArmCycle> {
    let m = samples.len();
    if m < MIN_ARMS + 1 {
        return None;
    }
    let d = emb.distance_matrix(samples);
    let at = |i: usize, j: usize| d[i * m + j];
    let centre = (0..m)
        .map(|i| (i, (0..m).map(|j| at(i, j)).sum::<f64>()))
        .min_by(|a, b| a.1.total_cmp(&b.1))?
        .0;
    let r: Vec<f64> = (0..m).map(|i| at(centre, i)).collect();
    let r_max = r.iter().copied().fold(0.0, f64::max);
    if !(r_max > 0.0) {
        return None;
    }
    let tips: Vec<usize> = (0..m)
        .filter(|&i| (0..m).all(|j| j == i || at(i, j) >= TIP_RADIUS * r_max || r[j] < r[i]))
        .collect();
    let far = tips.iter().map(|&i| r[i]).fold(0.0, f64::max);
    let arms: Vec<usize> = tips
        .into_iter()
        .filter(|&i| r[i] >= (1.0 - ARM_SPREAD) * far)
        .collect();
    if !(MIN_ARMS..=MAX_ARMS).contains(&arms.len()) {
        return None;
    }
    let tour = shortest_tour(arms.len(), |a, b| at(arms[a], arms[b]));
    Some(ArmCycle {
        centre: samples[centre],
        tips: tour.into_iter().map(|i| samples[arms[i]]).collect(),
    })
}

/// A short closed tour through `n` points with distances `dist`: nearest neighbour from 0,
/// then 2-opt moves until none shortens it. Starts at 0.
fn shortest_tour(n: usize, dist: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let mut tour = vec![0];
    let mut left: Vec<usize> = (1..n).collect();
    while !left.is_empty() {
        let last = *tour.last().expect("the tour starts at 0");
        let (k, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| dist(last, *a.1).total_cmp(&dist(last, *b.1)))
            .expect("points are left");
        tour.push(left.swap_remove(k));
    }
    // 2-opt: reverse tour[i..=j] when that shortens the two edges it changes.
    let mut better = true;
    while better {
        better = false;
        for i in 1..n.saturating_sub(1) {
            for j in i + 1..n {
                let (a, b) = (tour[i - 1], tour[i]);
                let (c, e) = (tour[j], tour[(j + 1) % n]);
                if dist(a, c) + dist(b, e) < dist(a, b) + dist(c, e) - 1e-12 {
                    tour[i..=j].reverse();
                    better = true;
                }
            }
        }
    }
    tour
}

/// The turn by one arm as seed pairs `(x, R(x))`, one per sample (formula in the module
/// doc; `R(x)` over every vertex).
pub fn turn_pairs(emb: &Embedding, cycle: &ArmCycle, samples: &[u32]) -> Vec<[u32; 2]> {
    let n = cycle.tips.len();
    // Landmarks: the centre, then the tips; `turned[l]` is landmark `l`'s image under R.
    let marks: Vec<u32> = std::iter::once(cycle.centre)
        .chain(cycle.tips.iter().copied())
        .collect();
    let turned: Vec<usize> = std::iter::once(0)
        .chain((0..n).map(|j| 1 + (j + 1) % n))
        .collect();
    // `from[l][v] = d(v, landmark l)`, `(n + 1, n_verts)`.
    let from: Vec<Vec<f64>> = marks
        .iter()
        .map(|&l| emb.distances_from(l as usize))
        .collect();
    use rayon::prelude::*;
    samples
        .par_iter()
        .map(|&x| {
            let want: Vec<f64> = (0..=n).map(|l| from[l][x as usize]).collect();
            let best = (0..emb.n_verts)
                .map(|y| {
                    let e: f64 = (0..=n)
                        .map(|l| (from[turned[l]][y] - want[l]).powi(2))
                        .sum();
                    (y, e)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(x as usize, |b| b.0);
            [x, best as u32]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bdm::{biharmonic_embedding, BdmOptions};
    use crate::eigs::{eigs, EigsOptions};
    use crate::laplacian::{cotan_laplacian, LaplacianOptions};
    use crate::shapes::{creature, star, ARM_PHASE};

    fn embedding(mesh: &crate::mesh::Mesh) -> Embedding {
        let ops = cotan_laplacian(mesh, &LaplacianOptions::default()).unwrap();
        let opts = EigsOptions {
            k: 60,
            ..Default::default()
        };
        let spec = eigs(&ops, &opts, faer::Par::Seq).unwrap();
        biharmonic_embedding(&spec, &BdmOptions::default()).unwrap()
    }

    fn samples(n: usize) -> Vec<u32> {
        (0..n as u32).step_by(13).collect()
    }

    /// The arm a vertex of the star lies on (by its angle), or `None` on the body.
    fn arm_of(p: [f64; 3], arms: u32) -> Option<u32> {
        let r = (p[0] * p[0] + p[2] * p[2]).sqrt();
        let step = std::f64::consts::TAU / arms as f64;
        let a = (p[2].atan2(p[0]) - ARM_PHASE).rem_euclid(std::f64::consts::TAU);
        (r > 0.6).then(|| ((a / step).round() as u32) % arms)
    }

    #[test]
    fn a_stars_tips_are_found_in_their_order_around_the_body() {
        for arms in [5u32, 8] {
            let st = star(arms, 0.04);
            let emb = embedding(&st.mesh);
            let s = samples(st.mesh.n_verts());
            let c = arm_cycle(&emb, &s).expect("the star has a cycle of arms");
            let p = &st.mesh.positions;
            let centre = p[c.centre as usize];
            assert!(
                (centre[0].powi(2) + centre[2].powi(2)).sqrt() < 0.35,
                "centre at {centre:?}"
            );
            let on: Vec<u32> = c
                .tips
                .iter()
                .map(|&t| arm_of(p[t as usize], arms).expect("a tip on an arm"))
                .collect();
            assert_eq!(on.len(), arms as usize, "{arms} arms: tips on {on:?}");
            // One tip per arm, consecutive ones on neighbouring arms.
            let step = (on[1] + arms - on[0]) % arms;
            assert!(step == 1 || step == arms - 1, "{on:?}");
            for w in 0..arms as usize {
                let next = on[(w + 1) % arms as usize];
                assert_eq!(next, (on[w] + step) % arms, "{arms} arms: {on:?}");
            }
        }
    }

    #[test]
    fn the_turn_pairs_send_each_arm_to_the_next_one_in_the_tours_sense() {
        let arms = 5;
        let st = star(arms, 0.04);
        let emb = embedding(&st.mesh);
        let s = samples(st.mesh.n_verts());
        let c = arm_cycle(&emb, &s).unwrap();
        let p = &st.mesh.positions;
        let arm = |v: u32| arm_of(p[v as usize], arms);
        let step = (arm(c.tips[1]).unwrap() + arms - arm(c.tips[0]).unwrap()) % arms;
        let pairs = turn_pairs(&emb, &c, &s);
        assert_eq!(pairs.len(), s.len());
        let on_arms: Vec<(u32, u32)> = pairs
            .iter()
            .filter_map(|pr| Some((arm(pr[0])?, arm(pr[1])?)))
            .collect();
        let right = on_arms
            .iter()
            .filter(|&&(a, b)| b == (a + step) % arms)
            .count();
        assert!(
            right * 10 >= on_arms.len() * 9,
            "{right} of {} arm samples sent to the next arm",
            on_arms.len()
        );
    }

    #[test]
    fn the_creatures_legs_head_and_tail_make_a_cycle_whose_turn_is_far_from_an_isometry() {
        let c = creature(0.05);
        let emb = embedding(&c.mesh);
        let s = samples(c.mesh.n_verts());
        let cyc = arm_cycle(&emb, &s).expect("legs, head and tail are alike in length");
        let turn = seed_distortion(&emb, &turn_pairs(&emb, &cyc, &s));
        let mirror: Vec<[u32; 2]> = s.iter().map(|&v| [v, c.mirror[v as usize]]).collect();
        let mirror = seed_distortion(&emb, &mirror);
        let st = star(5, 0.04);
        let st_emb = embedding(&st.mesh);
        let st_s = samples(st.mesh.n_verts());
        let st_cyc = arm_cycle(&st_emb, &st_s).unwrap();
        let st_turn = seed_distortion(&st_emb, &turn_pairs(&st_emb, &st_cyc, &st_s));
        let st_true: Vec<[u32; 2]> = st_s.iter().map(|&v| [v, st.turn[v as usize]]).collect();
        let st_true = seed_distortion(&st_emb, &st_true);
        // The gate `symmetries.rs` puts on a seed: MEMBER_DISTORTION × the best global map's
        // distortion, at least DISTORTION_FLOOR. The creature's mirror sets it (0.02) and
        // its cycle of six (legs, head, tail) is far above; the star's turn is within it,
        // as near an isometry as the grid lets the exact turn be.
        use crate::fmap::rotations::{DISTORTION_FLOOR, MEMBER_DISTORTION};
        let gate = |best: f64| MEMBER_DISTORTION * best.max(DISTORTION_FLOOR);
        assert!(
            turn > 2.0 * gate(mirror),
            "creature: turn {turn}, mirror {mirror}"
        );
        assert!(
            st_turn < 0.5 * gate(st_true),
            "star: turn {st_turn}, exact {st_true}"
        );
        assert!(
            st_turn < 2.0 * st_true,
            "star: turn {st_turn}, exact {st_true}"
        );
    }

    #[test]
    fn the_shortest_tour_orders_points_on_a_circle() {
        // Twelve points on a circle, listed in a shuffled order.
        let order = [0usize, 7, 3, 10, 1, 5, 11, 8, 2, 6, 9, 4];
        let angle = |i: usize| std::f64::consts::TAU * order[i] as f64 / 12.0;
        let dist = |a: usize, b: usize| {
            let (x, y) = (angle(a), angle(b));
            ((x.cos() - y.cos()).powi(2) + (x.sin() - y.sin()).powi(2)).sqrt()
        };
        let tour = shortest_tour(12, dist);
        let around: Vec<usize> = tour.iter().map(|&i| order[i]).collect();
        let step = (around[1] + 12 - around[0]) % 12;
        assert!(step == 1 || step == 11, "{around:?}");
        for w in 0..12 {
            assert_eq!(around[(w + 1) % 12], (around[w] + step) % 12, "{around:?}");
        }
    }
}

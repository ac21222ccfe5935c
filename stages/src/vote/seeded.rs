//! Partial symmetries grown from pairs of extremities (paper §III-G and Fig. 4: the legs of a
//! four-legged shape are symmetric to one another in several overlapping ways).
//!
//! A part such as a leg ends in an *extremity*: a sample whose mean distance to all samples
//! is the largest within its neighbourhood. Every two extremities with alike signatures that
//! the global symmetry does not already swap seed a correspondence, which grows outward from
//! the two tips over the samples: each further sample within reach of the pairs found so far,
//! nearest a tip first, takes the partner on the other side that best keeps the distances to
//! those pairs (the paper's criterion, `d(y, x_i) ≈ d(y′, x′_i)` and `d(y, x′_i) ≈ d(y′, x_i)`),
//! and joins when it keeps them for `consistency` of the pairs and its signature is alike.
//! Growth stops by itself where the two parts stop being isometric.

use super::types::{VoteGroup, VoteOptions};
use crate::descriptors::{relative_l1, Descriptor};

/// What every seed shares. Distances are absolute (biharmonic units).
pub(crate) struct Seeding<'a> {
    /// Sample distances, `(m, m)` row-major.
    pub d: &'a [f64],
    /// Sample vertex ids, `(m,)`.
    pub samples: &'a [u32],
    /// Signatures of the vertices.
    pub desc: &'a Descriptor,
    /// Tolerance of the distance criterion.
    pub eps: f64,
    /// Largest descriptor distance (relative L1) of a pair.
    pub cut: f64,
    /// Pairs closer than this are near-identity.
    pub min_separation: f64,
    /// Fraction of the pairs so far that a joining pair must agree with.
    pub consistency: f64,
    /// A joining sample lies within this distance of a pair end.
    pub reach: f64,
}

impl Seeding<'_> {
    fn m(&self) -> usize {
        self.samples.len()
    }

    fn at(&self, i: usize, j: usize) -> f64 {
        self.d[i * self.m() + j]
    }

    /// Relative L1 distance of the signatures of samples `i` and `j`.
    pub fn descriptor_distance(&self, i: usize, j: usize) -> f64 {
        relative_l1(
            self.desc.row(self.samples[i] as usize),
            self.desc.row(self.samples[j] as usize),
        )
    }

    /// Whether `(p, p′)` and `(q, q′)`, both oriented, keep each other's distances.
    fn agree(&self, p: (usize, usize), q: (usize, usize)) -> bool {
        (self.at(p.0, q.0) - self.at(p.1, q.1)).abs() < self.eps
            && (self.at(p.0, q.1) - self.at(p.1, q.0)).abs() < self.eps
    }

    /// Samples (indices) whose mean distance to all samples is the largest within `radius`,
    /// most eccentric first.
    pub fn extremities(&self, radius: f64) -> Vec<usize> {
        let m = self.m();
        let ecc: Vec<f64> = (0..m)
            .map(|i| (0..m).map(|j| self.at(i, j)).sum::<f64>() / m as f64)
            .collect();
        let mut out: Vec<usize> = (0..m)
            .filter(|&i| (0..m).all(|j| j == i || self.at(i, j) >= radius || ecc[j] < ecc[i]))
            .collect();
        out.sort_by(|&a, &b| ecc[b].total_cmp(&ecc[a]).then(a.cmp(&b)));
        out
    }

    /// The correspondence grown from the seed `(a, b)`, pairs oriented `(a side, b side)`.
    pub fn grow(&self, a: usize, b: usize) -> Vec<(usize, usize)> {
        let m = self.m();
        let mut pairs = vec![(a, b)];
        let mut used = vec![false; m];
        used[a] = true;
        used[b] = true;
        let mut order: Vec<usize> = (0..m).filter(|&y| !used[y]).collect();
        let tip = |y: usize| self.at(y, a).min(self.at(y, b));
        order.sort_by(|&y, &z| tip(y).total_cmp(&tip(z)).then(y.cmp(&z)));
        let mut changed = true;
        while changed {
            changed = false;
            for &y in &order {
                if used[y] {
                    continue;
                }
                let reached = pairs
                    .iter()
                    .any(|&(x, x2)| self.at(y, x).min(self.at(y, x2)) < self.reach);
                if !reached {
                    continue;
                }
                if let Some(pair) = self.best_partner(y, a, b, &pairs, &used) {
                    used[pair.0] = true;
                    used[pair.1] = true;
                    pairs.push(pair);
                    changed = true;
                }
            }
        }
        self.prune(pairs)
    }

    /// The partner of `y` on the other side (nearer the other tip) that agrees with
    /// `consistency` of `pairs` with the least total distance error, if its signature is
    /// alike; returned oriented.
    fn best_partner(
        &self,
        y: usize,
        a: usize,
        b: usize,
        pairs: &[(usize, usize)],
        used: &[bool],
    ) -> Option<(usize, usize)> {
        let a_side = self.at(y, a) <= self.at(y, b);
        let need = self.consistency * pairs.len() as f64;
        let (z, _) = (0..self.m())
            .filter(|&z| !used[z] && z != y && self.at(y, z) >= self.min_separation)
            .filter(|&z| (self.at(z, b) < self.at(z, a)) == a_side)
            .filter_map(|z| {
                let p = if a_side { (y, z) } else { (z, y) };
                let agree = pairs.iter().filter(|&&q| self.agree(p, q)).count();
                if (agree as f64) < need {
                    return None;
                }
                let err: f64 = pairs
                    .iter()
                    .map(|&(x, x2)| {
                        (self.at(p.0, x) - self.at(p.1, x2)).abs()
                            + (self.at(p.0, x2) - self.at(p.1, x)).abs()
                    })
                    .sum();
                Some((z, err))
            })
            .min_by(|u, v| u.1.total_cmp(&v.1).then(u.0.cmp(&v.0)))?;
        (self.descriptor_distance(y, z) <= self.cut).then_some(if a_side { (y, z) } else { (z, y) })
    }

    /// Drops, one at a time, the pair agreeing with the fewest others until every pair agrees
    /// with `consistency` of the others (a pair was checked against the pairs present when it
    /// joined, not against later ones).
    fn prune(&self, mut pairs: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
        loop {
            let need = self.consistency * pairs.len().saturating_sub(1) as f64;
            let worst = pairs
                .iter()
                .enumerate()
                .map(|(i, &p)| {
                    let n = pairs
                        .iter()
                        .enumerate()
                        .filter(|&(j, &q)| j != i && self.agree(p, q))
                        .count();
                    (i, n)
                })
                .filter(|&(_, n)| (n as f64) < need)
                .min_by_key(|&(i, n)| (n, i));
            match worst {
                Some((i, _)) => {
                    pairs.remove(i);
                }
                None => return pairs,
            }
        }
    }
}

/// Sample-index pairs of `g`, dropping pairs of vertices that are not samples.
fn sample_pairs(s: &Seeding<'_>, g: &VoteGroup) -> Vec<(usize, usize)> {
    let index: std::collections::HashMap<u32, usize> =
        s.samples.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    g.pairs
        .iter()
        .filter_map(|p| Some((*index.get(&p[0])?, *index.get(&p[1])?)))
        .collect()
}

/// The partial groups, each grown group that at least `merge` of the `global` group's pairs
/// agree with (each with half of its pairs; at most `max_candidates` groups, those most of
/// the global pairs agree with first) replaced by a further global candidate: its pairs
/// and those global pairs (not pruned further: on SHREC'07 162 and TOSCA cat4 pruning them to
/// mutual agreement with half of the others lost the part that made the candidate right). A global
/// group that went wrong on some part (say, the identity on the arms) still agrees with a
/// group grown from the two hands on the parts it got right. Candidates come first.
pub(crate) fn global_candidates(
    s: &Seeding<'_>,
    global: &VoteGroup,
    partial: Vec<VoteGroup>,
    merge: f64,
    max_candidates: usize,
) -> Vec<VoteGroup> {
    let g0 = sample_pairs(s, global);
    let agrees = |p: (usize, usize), q: (usize, usize)| {
        p.0 != q.0 && p.0 != q.1 && p.1 != q.0 && p.1 != q.1 && s.agree(p, q)
    };
    // For every grown group, its pairs and the global pairs agreeing with half of them.
    let own: Vec<Vec<(usize, usize)>> = partial.iter().map(|g| sample_pairs(s, g)).collect();
    let kept: Vec<Vec<(usize, usize)>> = own
        .iter()
        .map(|pp| {
            g0.iter()
                .copied()
                .filter(|&q| {
                    let n = pp.iter().filter(|&&p| agrees(p, q)).count();
                    n as f64 >= 0.5 * pp.len() as f64
                })
                .collect()
        })
        .collect();
    let mut eligible: Vec<usize> = (0..partial.len())
        .filter(|&i| {
            merge > 0.0
                && !g0.is_empty()
                && kept[i].len() < g0.len()
                && kept[i].len() as f64 >= merge * g0.len() as f64
        })
        .collect();
    // The groups that most of the global pairs agree with first.
    eligible.sort_by_key(|&i| (std::cmp::Reverse(kept[i].len()), i));
    eligible.truncate(max_candidates);
    let (mut candidates, mut rest) = (Vec::new(), Vec::new());
    for (i, g) in partial.into_iter().enumerate() {
        if !eligible.contains(&i) {
            rest.push(g);
            continue;
        }
        let mut used = vec![false; s.m()];
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for &(a, b) in own[i].iter().chain(&kept[i]) {
            if !used[a] && !used[b] {
                used[a] = true;
                used[b] = true;
                pairs.push((a, b));
            }
        }
        tracing::debug!(
            pairs = pairs.len(),
            agreeing = kept[i].len(),
            global = g0.len(),
            "a grown group agrees with the global group: a further global candidate"
        );
        candidates.push(VoteGroup {
            global: true,
            support: global.support + g.support,
            pairs: pairs
                .iter()
                .map(|&(x, y)| [s.samples[x], s.samples[y]])
                .collect(),
        });
    }
    candidates.extend(rest);
    candidates
}

/// Median distance from a sample to its nearest other sample, `d` being `(m, m)`.
pub(crate) fn median_spacing(d: &[f64], m: usize) -> f64 {
    let mut nn: Vec<f64> = (0..m)
        .map(|i| {
            (0..m)
                .filter(|&j| j != i)
                .map(|j| d[i * m + j])
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|x| x.is_finite())
        .collect();
    if nn.is_empty() {
        return 0.0;
    }
    nn.sort_by(f64::total_cmp);
    nn[nn.len() / 2]
}

/// One group per pair of extremities that seeds at least `opts.min_pairs` pairs: the seed's
/// signatures alike, the seed not near-identity, not agreeing with `global_agreement` of the
/// `global` group's pairs, and not already a pair of an earlier group; and, with
/// `opts.split_seeds`, the [`seed_parts`] of each. Support: the number of agreeing (ordered)
/// pairs of pairs inside the group. Returns `(grown groups, their parts)`.
pub(crate) fn seeded_groups(
    s: &Seeding<'_>,
    global: &VoteGroup,
    opts: &VoteOptions,
    diameter: f64,
) -> (Vec<VoteGroup>, Vec<VoteGroup>) {
    let g0 = sample_pairs(s, global);
    let ext = s.extremities(opts.extremity_radius * diameter);
    let mut found: Vec<Vec<(usize, usize)>> = Vec::new();
    for (i, &a) in ext.iter().enumerate() {
        for &b in &ext[i + 1..] {
            if s.at(a, b) < s.min_separation || s.descriptor_distance(a, b) > s.cut {
                continue;
            }
            let agree = g0
                .iter()
                .filter(|&&q| q.0 != a && q.0 != b && q.1 != a && q.1 != b)
                .filter(|&&q| s.agree((a, b), q))
                .count();
            if agree as f64 >= opts.global_agreement * g0.len() as f64 {
                continue;
            }
            let covered = found
                .iter()
                .any(|g| g.iter().any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b)));
            if covered {
                continue;
            }
            let g = s.grow(a, b);
            if g.len() >= opts.min_pairs {
                found.push(g);
            }
        }
    }
    let parts: Vec<Vec<(usize, usize)>> = if opts.split_seeds {
        found
            .iter()
            .flat_map(|g| seed_parts(s, g, &ext, opts.min_pairs))
            .collect()
    } else {
        Vec::new()
    };
    let group = |g: Vec<(usize, usize)>| {
        let support = g
            .iter()
            .map(|&p| g.iter().filter(|&&q| q != p && s.agree(p, q)).count())
            .sum::<usize>();
        VoteGroup {
            global: false,
            support: support as u32,
            pairs: g
                .iter()
                .map(|&(x, y)| [s.samples[x], s.samples[y]])
                .collect(),
        }
    };
    (
        found.into_iter().map(group).collect(),
        parts.into_iter().map(group).collect(),
    )
}

/// The parts of a grown group `g` (oriented sample-index pairs) that holds two seeds or more
/// (pairs of extremities `ext`), one per seed: every pair goes to the seed nearest to it
/// (`d(x, e) + d(y, e′)`, either orientation), parts of at least `min_pairs` pairs. A group
/// grown from the front and back left legs of a cat may run on through the body into the
/// right legs: the same correspondence relates two leg pairs at once, and each of its parts
/// is a partial symmetry of its own (overlapping the whole). Empty for a group of one seed.
pub(crate) fn seed_parts(
    s: &Seeding<'_>,
    g: &[(usize, usize)],
    ext: &[usize],
    min_pairs: usize,
) -> Vec<Vec<(usize, usize)>> {
    let seeds: Vec<(usize, usize)> = g
        .iter()
        .copied()
        .filter(|&(x, y)| ext.contains(&x) && ext.contains(&y))
        .collect();
    if seeds.len() < 2 {
        return Vec::new();
    }
    let cost = |p: (usize, usize), e: (usize, usize)| {
        (s.at(p.0, e.0) + s.at(p.1, e.1)).min(s.at(p.0, e.1) + s.at(p.1, e.0))
    };
    let mut parts = vec![Vec::new(); seeds.len()];
    for &p in g {
        let nearest = (0..seeds.len())
            .min_by(|&i, &j| cost(p, seeds[i]).total_cmp(&cost(p, seeds[j])))
            .expect("two seeds at least");
        parts[nearest].push(p);
    }
    parts.retain(|p| p.len() >= min_pairs);
    parts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A star of four unit legs from a centre, samples at 0.25, 0.5, 0.75 and 1 (the tips)
    /// along each, plus the centre; distances along the star; all signatures alike.
    struct Star {
        d: Vec<f64>,
        leg: Vec<Option<usize>>,
        t: Vec<f64>,
        samples: Vec<u32>,
        desc: Descriptor,
    }

    impl Star {
        fn new() -> Self {
            let mut leg = vec![None];
            let mut t: Vec<f64> = vec![0.0];
            for l in 0..4 {
                for s in [0.25, 0.5, 0.75, 1.0] {
                    leg.push(Some(l));
                    t.push(s);
                }
            }
            let m = leg.len();
            let mut d = vec![0.0; m * m];
            for i in 0..m {
                for j in 0..m {
                    d[i * m + j] = match (leg[i], leg[j]) {
                        (Some(a), Some(b)) if a == b => (t[i] - t[j]).abs(),
                        _ => t[i] + t[j],
                    };
                }
            }
            let desc = Descriptor {
                kind: "wks".into(),
                n_verts: m,
                dim: 1,
                values: vec![1.0; m],
                scales: vec![0.0],
            };
            let samples = (0..m as u32).collect();
            Self {
                d,
                leg,
                t,
                samples,
                desc,
            }
        }

        /// Exact distances: ε 1e-9.
        fn seeding(&self) -> Seeding<'_> {
            Seeding {
                d: &self.d,
                samples: &self.samples,
                desc: &self.desc,
                eps: 1e-9,
                cut: 0.1,
                min_separation: 0.1,
                consistency: 0.8,
                reach: 0.3,
            }
        }

        /// The sample at height `x` of leg `l`.
        fn at(&self, l: usize, x: f64) -> u32 {
            (0..self.leg.len())
                .find(|&i| self.leg[i] == Some(l) && self.t[i] == x)
                .unwrap() as u32
        }
    }

    #[test]
    fn every_pair_of_legs_not_swapped_by_the_global_symmetry_grows_into_an_exact_partial_one() {
        let star = Star::new();
        let s = star.seeding();
        let (d, leg, t) = (&star.d, &star.leg, &star.t);
        let m = leg.len();
        let tips: Vec<usize> = (0..m).filter(|&i| t[i] == 1.0).collect();
        let mut ext = s.extremities(0.6);
        ext.sort_unstable();
        assert_eq!(ext, tips, "the extremities are the four tips");
        // The global symmetry swaps legs 0 ↔ 1 and 2 ↔ 3.
        let global = VoteGroup {
            global: true,
            support: 0,
            pairs: [0.25, 0.5, 0.75, 1.0]
                .iter()
                .flat_map(|&x| [(0, 1), (2, 3)].map(|(a, b)| [star.at(a, x), star.at(b, x)]))
                .collect(),
        };
        // Extremities within 0.3 × the diameter (2): the tips only.
        let opts = VoteOptions {
            extremity_radius: 0.3,
            ..VoteOptions::default()
        };
        let (groups, parts) = seeded_groups(&s, &global, &opts, 2.0);
        assert!(parts.is_empty(), "one seed per grown group: {parts:?}");
        let mut related: Vec<(usize, usize)> = Vec::new();
        for g in &groups {
            // Exact: every pair keeps every other pair's distances, and pairs join samples at
            // the same height of two different legs.
            for p in &g.pairs {
                let (a, b) = (p[0] as usize, p[1] as usize);
                assert_eq!(t[a], t[b], "pair {p:?} joins different heights");
                assert_ne!(leg[a], leg[b]);
                for q in &g.pairs {
                    let (x, y) = (q[0] as usize, q[1] as usize);
                    assert!((d[a * m + x] - d[b * m + y]).abs() < 1e-12);
                    assert!((d[a * m + y] - d[b * m + x]).abs() < 1e-12);
                }
                if t[a] == 1.0 {
                    let (la, lb) = (leg[a].unwrap(), leg[b].unwrap());
                    related.push((la.min(lb), la.max(lb)));
                }
            }
        }
        related.sort_unstable();
        related.dedup();
        // Tips swapped by the global symmetry never seed; the four other leg pairs are found.
        assert_eq!(
            related,
            vec![(0, 2), (0, 3), (1, 2), (1, 3)],
            "groups {groups:?}"
        );
    }

    #[test]
    fn a_grown_group_agreeing_with_most_of_a_wrong_global_group_becomes_a_global_candidate() {
        let star = Star::new();
        let s = star.seeding();
        // The reflection swaps legs 0 and 1 and legs 2 and 3. The global group has it on legs
        // 0 and 1, and one wrong pair on leg 2 (a slide along it).
        let global = VoteGroup {
            global: true,
            support: 10,
            pairs: vec![
                [star.at(0, 1.0), star.at(1, 1.0)],
                [star.at(0, 0.75), star.at(1, 0.75)],
                [star.at(0, 0.5), star.at(1, 0.5)],
                [star.at(2, 0.25), star.at(2, 1.0)],
            ],
        };
        // Grown from the tips of legs 2 and 3: the reflection there.
        let reflection = VoteGroup {
            global: false,
            support: 5,
            pairs: [0.5, 0.75, 1.0]
                .map(|x| [star.at(2, x), star.at(3, x)])
                .to_vec(),
        };
        // Grown from the tips of legs 0 and 2: another symmetry, left partial.
        let other = VoteGroup {
            global: false,
            support: 4,
            pairs: [0.75, 1.0].map(|x| [star.at(0, x), star.at(2, x)]).to_vec(),
        };
        let out = global_candidates(&s, &global, vec![other.clone(), reflection.clone()], 0.5, 2);
        assert_eq!(out.len(), 2);
        let cand = &out[0];
        assert!(cand.global);
        assert_eq!(cand.support, 15);
        let mut want: Vec<[u32; 2]> = reflection.pairs.clone();
        want.extend_from_slice(&global.pairs[..3]);
        let mut got = cand.pairs.clone();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want, "the wrong pair is left out, the rest merged");
        assert_eq!(out[1], other);
        // Off, or no candidate allowed: nothing merges.
        let off = global_candidates(&s, &global, vec![reflection.clone()], 0.0, 2);
        assert_eq!(off, vec![reflection.clone()]);
        let none = global_candidates(&s, &global, vec![reflection.clone()], 0.5, 0);
        assert_eq!(none, vec![reflection]);
    }

    #[test]
    fn a_group_holding_two_seeds_splits_into_one_part_per_seed() {
        let star = Star::new();
        let s = star.seeding();
        let tips: Vec<usize> = (0..star.leg.len()).filter(|&i| star.t[i] == 1.0).collect();
        let at = |l: usize, x: f64| star.at(l, x) as usize;
        // One correspondence relating legs 0 ↔ 2 and 1 ↔ 3 at once (an exact isometry of the
        // star), with both tip pairs: two seeds.
        let heights = [0.25, 0.5, 0.75, 1.0];
        let g: Vec<(usize, usize)> = heights
            .iter()
            .flat_map(|&x| [(at(0, x), at(2, x)), (at(1, x), at(3, x))])
            .collect();
        let mut parts = seed_parts(&s, &g, &tips, 3);
        assert_eq!(parts.len(), 2, "{parts:?}");
        for p in &mut parts {
            p.sort_unstable();
        }
        parts.sort_unstable();
        let leg_pair = |l: usize, m: usize| -> Vec<(usize, usize)> {
            let mut v: Vec<_> = heights.iter().map(|&x| (at(l, x), at(m, x))).collect();
            v.sort_unstable();
            v
        };
        let mut want = vec![leg_pair(0, 2), leg_pair(1, 3)];
        want.sort_unstable();
        assert_eq!(parts, want, "each pair goes to the leg pair it lies on");
        // Parts smaller than min_pairs are dropped; a group of one seed has no parts.
        assert!(seed_parts(&s, &g, &tips, 5).is_empty());
        assert!(seed_parts(&s, &leg_pair(0, 2), &tips, 1).is_empty());
    }
}

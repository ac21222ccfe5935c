//! The order of the report, and so symmetry 0: the one rule, in one place.
//!
//! Symmetry 0 is the symmetry a person names first. The rule, branch by branch (each decides
//! only when the ones above tie):
//!
//! 1. **Whole before part.** Global maps come before partial ones.
//! 2. **A reflection moves the whole shape.** A global map that fixes more than `max_fixed`
//!    of the area comes after those fixing less: a mirror fixes the thin band along its
//!    plane, while a map that fell into the identity on some limbs fixes those limbs.
//! 3. **Mirror before turn.** A global map that reverses the orientation (`reversed` ≥ ½,
//!    no order: a reflection, the symmetry a person sees first on an animal, a human, a
//!    face) comes before one that keeps it (a rotation, whether its order was found or not);
//!    rotations follow, the whole group of them.
//! 4. **Found before derived.** Maps found from evidence, the vote's pairs or a mirror plane
//!    in space, come before the turn seeded by a cycle of arms, then compositions of other
//!    maps: a derived map is reported for completeness, not to replace what was found.
//! 5. **About as isometric.** A global map within `near_distortion` (3) × the least
//!    distortion of those tied with it so far (at least `DISTORTION_FLOOR`, 0.01) comes
//!    before those farther.
//! 6. **Across its fixed curve.** Among those, a reflection that leaves more than
//!    `max_own_side` (¾) of its probes on their own side of its fixed curve (`own_side`,
//!    `own_side.rs`) comes after those that leave fewer: a mirror takes every point across
//!    to the other half, while a map that flips the body's parts onto themselves keeps them
//!    where they are, however isometric it is.
//! 7. **Its own inverse.** Among those, the one closest to returning each point after `n`
//!    steps (`closure_error`, `n` = 2 for a reflection: a mirror applied twice is the
//!    identity): a map that is only nearly isometric is rarely also an involution.
//! 8. **The most isometric.** Lowest distortion first.
//!
//! Partial symmetries follow, by decreasing support. Measured alternatives and each branch's
//! effect on the shared data are in `docs/sensitivity.md` § Symmetry 0.

use std::cmp::Ordering;

use super::report::{CharacterizeOptions, CharacterizedSymmetry};
use crate::fmap::{Origin, SymmetryKind};

// Below `DISTORTION_FLOOR` two global maps count as equally isometric: the floor of the
// symmetry group's bounds.
use crate::fmap::rotations::DISTORTION_FLOOR;

/// A reflection, as branch 3 reads it: a global map with no order that reverses the
/// orientation on half the area or more.
pub(crate) fn is_reflection(s: &CharacterizedSymmetry) -> bool {
    s.kind == SymmetryKind::Global && s.order.is_none() && s.reversed >= 0.5
}

/// Branches 1–4 of the rule: what decides before the distortion is looked at.
fn found_key(s: &CharacterizedSymmetry, opts: &CharacterizeOptions) -> [bool; 3] {
    let global = s.kind == SymmetryKind::Global;
    [
        !global,
        !(global && s.fixed <= opts.max_fixed),
        !is_reflection(s),
    ]
}

/// The rank of branch 4 (global maps only): found, seeded by arms, composed.
fn found_rank(s: &CharacterizedSymmetry) -> u8 {
    match s.origin {
        Origin::Vote | Origin::Extrinsic => 0,
        Origin::Arms => 1,
        Origin::Composition => 2,
    }
}

/// One symmetry with the least distortion among the global maps tied with it on branches
/// 1–4 (`least`; itself included), which branch 5 measures it against.
#[derive(Clone, Copy, Debug)]
pub struct Ranked<'a> {
    /// The symmetry.
    pub sym: &'a CharacterizedSymmetry,
    /// The least distortion of its tie class.
    pub least: f64,
}

/// What branches 1–4 look at: two symmetries of one tie class are ordered by branches 5–8
/// (distortion, own side, closure), so they are rivals for the same place.
pub fn tie_class(s: &CharacterizedSymmetry, opts: &CharacterizeOptions) -> ([bool; 3], Option<u8>) {
    (
        found_key(s, opts),
        (s.kind == SymmetryKind::Global).then(|| found_rank(s)),
    )
}

/// Each symmetry of `syms` with the least distortion of its tie class on branches 1–4.
pub fn ranked<'a>(
    syms: &'a [CharacterizedSymmetry],
    opts: &CharacterizeOptions,
) -> Vec<Ranked<'a>> {
    let class = |s: &CharacterizedSymmetry| tie_class(s, opts);
    syms.iter()
        .map(|s| Ranked {
            sym: s,
            least: syms
                .iter()
                .filter(|t| class(t) == class(s))
                .map(|t| t.distortion)
                .fold(f64::INFINITY, f64::min),
        })
        .collect()
}

/// The branch of the rule that orders `a` before or after `b`, or `None` when they tie.
pub fn deciding_branch(
    a: Ranked<'_>,
    b: Ranked<'_>,
    opts: &CharacterizeOptions,
) -> Option<(u8, Ordering)> {
    let (x, y) = (a.sym, b.sym);
    let global = x.kind == SymmetryKind::Global;
    let (kx, ky) = (found_key(x, opts), found_key(y, opts));
    // Beyond `near_distortion` × its class's least distortion: ordered after the near ones.
    let beyond =
        |r: Ranked<'_>| r.sym.distortion > opts.near_distortion * r.least.max(DISTORTION_FLOOR);
    // More than `max_own_side` of its probes on their own side: no mirror of the whole.
    let own_side = |s: &CharacterizedSymmetry| s.own_side.is_some_and(|o| o > opts.max_own_side);
    let steps: [(u8, Ordering); 8] = [
        (1, kx[0].cmp(&ky[0])),
        (2, kx[1].cmp(&ky[1])),
        (3, kx[2].cmp(&ky[2])),
        (
            4,
            if global {
                found_rank(x).cmp(&found_rank(y))
            } else {
                Ordering::Equal
            },
        ),
        (
            5,
            if global {
                beyond(a).cmp(&beyond(b))
            } else {
                Ordering::Equal
            },
        ),
        (
            6,
            if global {
                own_side(x).cmp(&own_side(y))
            } else {
                Ordering::Equal
            },
        ),
        (
            7,
            if global {
                x.closure_error.total_cmp(&y.closure_error)
            } else {
                Ordering::Equal
            },
        ),
        (
            8,
            if global {
                x.distortion.total_cmp(&y.distortion)
            } else {
                y.support.cmp(&x.support)
            },
        ),
    ];
    steps.into_iter().find(|s| s.1 != Ordering::Equal)
}

/// Orders `syms` by the rule (stable: ties keep the fmap stage's order).
pub fn order_symmetries(syms: &mut Vec<CharacterizedSymmetry>, opts: &CharacterizeOptions) {
    let order: Vec<usize> = {
        let r = ranked(syms, opts);
        let mut idx: Vec<usize> = (0..syms.len()).collect();
        idx.sort_by(|&i, &j| deciding_branch(r[i], r[j], opts).map_or(Ordering::Equal, |d| d.1));
        idx
    };
    let mut old: Vec<Option<CharacterizedSymmetry>> = syms.drain(..).map(Some).collect();
    syms.extend(
        order
            .into_iter()
            .map(|i| old[i].take().expect("each index once")),
    );
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::fmap::Origin;

    /// A symmetry of `kind` fixing `fixed`, of rotation `order` (a reflection: `None`), from
    /// `origin`, with distortion `d` and no closure error.
    pub(in crate::characterize) fn sym(
        kind: SymmetryKind,
        fixed: f64,
        order: Option<u32>,
        origin: Origin,
        d: f64,
    ) -> CharacterizedSymmetry {
        CharacterizedSymmetry {
            id: 0,
            kind,
            origin,
            support: 10,
            coverage: 1.0,
            distortion: d,
            fixed,
            reversed: if order.is_some() { 0.0 } else { 1.0 },
            order,
            displacement: 0.3,
            involution_error: 0.0,
            closure_error: 0.0,
            offdiag_score: 0.0,
            cluster: 0,
            confidence: 1.0,
            margin: None,
            own_side: None,
            pairs: Vec::new(),
            k: 0,
            fmap: Vec::new(),
            map: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// `first` before `second` by `branch`, both ways and sorted, measured within the pair.
    fn decides(branch: u8, first: &CharacterizedSymmetry, second: &CharacterizedSymmetry) {
        let opts = CharacterizeOptions::default();
        let both = [first.clone(), second.clone()];
        let r = ranked(&both, &opts);
        assert_eq!(
            deciding_branch(r[0], r[1], &opts),
            Some((branch, Ordering::Less)),
            "branch {branch}"
        );
        assert_eq!(
            deciding_branch(r[1], r[0], &opts),
            Some((branch, Ordering::Greater)),
            "branch {branch}, swapped"
        );
        let mut v = vec![second.clone(), first.clone()];
        order_symmetries(&mut v, &opts);
        assert_eq!(&v[0], first, "branch {branch}: sorted");
    }

    /// Each branch decides between two symmetries that the branches below would order the
    /// other way: the rule is a precedence, not a sum.
    #[test]
    fn every_branch_decides_in_its_turn() {
        use Origin::*;
        use SymmetryKind::*;
        // 1: a global map before a far less distorted partial one.
        decides(
            1,
            &sym(Global, 0.0, None, Vote, 0.3),
            &sym(Partial, 0.0, None, Vote, 0.01),
        );
        // 2: a map fixing 5 % before a less distorted one fixing 40 %.
        decides(
            2,
            &sym(Global, 0.05, None, Vote, 0.05),
            &sym(Global, 0.4, None, Vote, 0.01),
        );
        // 3: a reflection before a less distorted rotation found by the vote; and before a
        // map with no order found that keeps the orientation (a turn all the same).
        decides(
            3,
            &sym(Global, 0.0, None, Arms, 0.05),
            &sym(Global, 0.0, Some(4), Vote, 0.01),
        );
        let mut turn = sym(Global, 0.0, None, Vote, 0.01);
        turn.reversed = 0.2;
        decides(3, &sym(Global, 0.0, None, Composition, 0.05), &turn);
        // 4: a found map (voted or seeded by a plane) before a less distorted composition,
        // an arms-seeded turn before a composition.
        decides(
            4,
            &sym(Global, 0.0, None, Vote, 0.05),
            &sym(Global, 0.0, None, Composition, 0.01),
        );
        decides(
            4,
            &sym(Global, 0.0, None, Extrinsic, 0.05),
            &sym(Global, 0.0, None, Arms, 0.01),
        );
        let (r4, c4) = (
            sym(Global, 0.0, Some(4), Arms, 0.05),
            sym(Global, 0.0, Some(4), Composition, 0.01),
        );
        decides(4, &r4, &c4);
        // 5: within 3 × the least distortion before a more involutive map beyond it.
        let (mut near, mut far) = (
            sym(Global, 0.0, None, Vote, 0.024),
            sym(Global, 0.0, None, Extrinsic, 0.08),
        );
        (near.closure_error, far.closure_error) = (0.03, 0.0);
        decides(5, &near, &far);
        // The bound is measured from the least distortion of the tie class: 0.08 is near
        // 0.03 alone, and beyond 3 × 0.024 once that map is there.
        let mut mid = sym(Global, 0.0, None, Vote, 0.03);
        mid.closure_error = 0.01;
        let mut v = vec![mid.clone(), far.clone()];
        order_symmetries(&mut v, &CharacterizeOptions::default());
        assert_eq!(
            v[0], far,
            "0.08 is within 3 × 0.03: the more involutive first"
        );
        let mut v = vec![far.clone(), mid.clone(), near.clone()];
        order_symmetries(&mut v, &CharacterizeOptions::default());
        assert_eq!(v[2], far, "0.08 is beyond 3 × 0.024: last");
        // 6: a mirror before a more involutive, less distorted reflection that keeps more
        // than ¾ of its probes on their own side; at exactly ¾, the involution decides.
        let (mut across, mut stays) = (
            sym(Global, 0.0, None, Vote, 0.02),
            sym(Global, 0.0, None, Vote, 0.012),
        );
        (across.closure_error, stays.closure_error) = (0.01, 0.002);
        (across.own_side, stays.own_side) = (Some(0.05), Some(0.8));
        decides(6, &across, &stays);
        stays.own_side = Some(0.75);
        decides(7, &stays, &across);
        // A map not measured (a turn, another genus) is not held back: as one that crosses.
        stays.own_side = None;
        decides(7, &stays, &across);
        // 7: the more involutive of two about as isometric maps, a seeded one before a voted.
        let (mut inv, mut less) = (
            sym(Global, 0.0, None, Extrinsic, 0.04),
            sym(Global, 0.0, None, Vote, 0.024),
        );
        (inv.closure_error, less.closure_error) = (0.007, 0.016);
        decides(7, &inv, &less);
        // 8: the less distorted of two voted reflections.
        decides(
            8,
            &sym(Global, 0.0, None, Vote, 0.01),
            &sym(Global, 0.0, None, Vote, 0.02),
        );
        // Below the floor, two maps are equally isometric: 0.015 is near 0.004.
        let mut a = sym(Global, 0.0, None, Vote, 0.015);
        a.closure_error = 0.001;
        let mut b = sym(Global, 0.0, None, Vote, 0.004);
        b.closure_error = 0.002;
        decides(7, &a, &b);
        // Partial maps: by support, their distortion and origin aside.
        let (mut p, mut q) = (
            sym(Partial, 0.0, None, Vote, 0.3),
            sym(Partial, 0.0, None, Vote, 0.01),
        );
        (p.support, q.support) = (20, 10);
        decides(8, &p, &q);
        q.support = 20;
        let opts = CharacterizeOptions::default();
        let both = [p.clone(), q.clone()];
        let r = ranked(&both, &opts);
        assert_eq!(deciding_branch(r[0], r[1], &opts), None);
    }
}

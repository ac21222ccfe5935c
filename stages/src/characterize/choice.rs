//! The order of the report, and so symmetry 0: the one rule, in one place.
//!
//! Symmetry 0 is the symmetry a person names first. The rule, branch by branch (each decides
//! only when the ones above tie):
//!
//! 1. **Whole before part.** Global maps come before partial ones.
//! 2. **A reflection moves the whole shape.** A global map that fixes more than `max_fixed`
//!    of the area comes after those fixing less: a mirror fixes the thin band along its
//!    plane, while a map that fell into the identity on some limbs fixes those limbs.
//! 3. **Mirror before turn.** A global map that reverses the orientation (a reflection, the
//!    symmetry a person sees first on an animal, a human, a face) comes before one that
//!    keeps it (a rotation, `order` set); rotations follow, the whole group of them.
//! 4. **Found before derived.** Voted maps come before those seeded by a mirror plane in
//!    space, then the turn seeded by a cycle of arms, then compositions of other maps
//!    (`Origin`'s order): a derived map is reported for completeness, not to replace what
//!    the vote found.
//! 5. **The most isometric.** Lowest distortion first.
//!
//! Partial symmetries follow, by decreasing support. Measured alternatives (an extrinsic
//! tie-break between reflections of similar distortion) are in `docs/sensitivity.md`.

use std::cmp::Ordering;

use super::report::{CharacterizeOptions, CharacterizedSymmetry};
use crate::fmap::SymmetryKind;

/// The branch of the rule that orders `a` before or after `b`, or `None` when they tie.
pub fn deciding_branch(
    a: &CharacterizedSymmetry,
    b: &CharacterizedSymmetry,
    opts: &CharacterizeOptions,
) -> Option<(u8, Ordering)> {
    let global = |s: &CharacterizedSymmetry| s.kind == SymmetryKind::Global;
    let steps: [(u8, Ordering); 5] = [
        (1, global(b).cmp(&global(a))),
        (2, {
            let moves = |s: &CharacterizedSymmetry| global(s) && s.fixed <= opts.max_fixed;
            moves(b).cmp(&moves(a))
        }),
        (3, {
            let mirror = |s: &CharacterizedSymmetry| global(s) && s.order.is_none();
            mirror(b).cmp(&mirror(a))
        }),
        (4, {
            if global(a) {
                a.origin.cmp(&b.origin)
            } else {
                Ordering::Equal
            }
        }),
        (5, {
            if global(a) {
                a.distortion.total_cmp(&b.distortion)
            } else {
                b.support.cmp(&a.support)
            }
        }),
    ];
    steps.into_iter().find(|s| s.1 != Ordering::Equal)
}

/// Orders `syms` by the rule (stable: ties keep the fmap stage's order).
pub fn order_symmetries(syms: &mut [CharacterizedSymmetry], opts: &CharacterizeOptions) {
    syms.sort_by(|a, b| deciding_branch(a, b, opts).map_or(Ordering::Equal, |d| d.1));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::Origin;

    fn sym(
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
            involution_error: 0.0,
            closure_error: 0.0,
            offdiag_score: 0.0,
            cluster: 0,
            confidence: 1.0,
            pairs: Vec::new(),
            k: 0,
            fmap: Vec::new(),
            map: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Each branch decides between two symmetries that the branches below would order the
    /// other way: the rule is a precedence, not a sum.
    #[test]
    fn every_branch_decides_in_its_turn() {
        use Origin::*;
        use SymmetryKind::*;
        let opts = CharacterizeOptions::default();
        let cases = [
            // 1: a global map before a far less distorted partial one.
            (
                1,
                sym(Global, 0.0, None, Vote, 0.3),
                sym(Partial, 0.0, None, Vote, 0.01),
            ),
            // 2: a map fixing 5 % before a less distorted one fixing 40 %.
            (
                2,
                sym(Global, 0.05, None, Vote, 0.05),
                sym(Global, 0.4, None, Vote, 0.01),
            ),
            // 3: a reflection before a less distorted rotation found by the vote.
            (
                3,
                sym(Global, 0.0, None, Extrinsic, 0.05),
                sym(Global, 0.0, Some(4), Vote, 0.01),
            ),
            // 4: a voted map before a less distorted seeded one, a seeded before a composed.
            (
                4,
                sym(Global, 0.0, None, Vote, 0.05),
                sym(Global, 0.0, None, Extrinsic, 0.01),
            ),
            (
                4,
                sym(Global, 0.0, None, Extrinsic, 0.05),
                sym(Global, 0.0, None, Composition, 0.01),
            ),
            // 5: the less distorted of two voted reflections.
            (
                5,
                sym(Global, 0.0, None, Vote, 0.01),
                sym(Global, 0.0, None, Vote, 0.02),
            ),
        ];
        for (branch, first, second) in &cases {
            assert_eq!(
                deciding_branch(first, second, &opts),
                Some((*branch, Ordering::Less)),
                "branch {branch}"
            );
            assert_eq!(
                deciding_branch(second, first, &opts),
                Some((*branch, Ordering::Greater)),
                "branch {branch}, swapped"
            );
            let mut v = vec![second.clone(), first.clone()];
            order_symmetries(&mut v, &opts);
            assert_eq!(&v[0], first, "branch {branch}: sorted");
        }
        // Partial maps: by support, their distortion and origin aside.
        let (mut p, mut q) = (
            sym(Partial, 0.0, None, Vote, 0.3),
            sym(Partial, 0.0, None, Vote, 0.01),
        );
        (p.support, q.support) = (20, 10);
        assert_eq!(deciding_branch(&p, &q, &opts), Some((5, Ordering::Less)));
        q.support = 20;
        assert_eq!(deciding_branch(&p, &q, &opts), None);
    }
}

//! How far a symmetry can be trusted, from what symflow has without ground truth.
//!
//! `confidence = exp(−(distortion + closure_error) / SCALE)`, in (0, 1], for every symmetry;
//! symmetry 0's is then scaled by how clearly it won (its margin, below):
//! - `distortion`: how far the map is from an isometry (mean change of biharmonic distance
//!   between probe pairs, over the diameter);
//! - `closure_error`: how far `Tⁿ` is from the identity, `n` the map's order (2 for a
//!   reflection: the involution error ‖T∘T − id‖), over the diameter.
//!
//! **Symmetry 0's margin.** Its rival is the first symmetry after it in the report that
//! branches 1–4 of the rule tied with it (`choice::tie_class`): the map the rule had to tell
//! apart from it by distortion and closure alone. The margin `m` is the rival's
//! `distortion + closure_error` over symmetry 0's, and symmetry 0's confidence is multiplied
//! by `min(1, m / confidence_margin)` (`CharacterizeOptions`, 2): a rival as good as the
//! chosen map halves it, one twice as bad or worse leaves it. Two mirrors of about equal
//! quality (a bearing's, a mechanical part's) are a choice the shape does not settle, and
//! the annotation may name either. With no rival, or a partial symmetry 0, `margin` is
//! `None` and nothing is scaled.
//!
//! **Own side.** Symmetry 0's confidence is then multiplied by `1 − own_side` when it is a
//! reflection of a genus-0 mesh: the fraction of probes it leaves on their own side of its
//! fixed curve, which a mirror leaves none of and a map that flips a limb onto itself does
//! (`own_side.rs`; its distortion does not show it).
//!
//! An exact symmetry has 1. Both terms are fractions of the diameter, so one scale serves
//! both and every mesh size: [`SCALE`] is the 5 % of the diameter at which two maps are said
//! to agree (`fmap::symmetries::NEAR`). Below [`LOW`] `symflow run` warns.
//!
//! Calibration on the shared data (`docs/sensitivity.md` § Confidence): when a shape's
//! symmetry 0 failed (SHREC'07 teddy 162 on its voted turn, 0.14), it was below every shape
//! that passes (lowest 0.48, teddy 177, warned on). Since mirror planes seed more maps where
//! the vote found no reflection to trust (`fmap.unsure_seeds`, the same line of 0.5), no
//! shape fails; 162's seeded mirror has 0.38 and is warned on. Other quantities were measured
//! and left out: the support (high on the failures too) and the orientation measure (0.99 on
//! teddy 177). The margin was first measured as the distortion margin to the next global map
//! alone (1.00 on teddy 177, whose runner-up was a near copy of it, since dropped as a
//! repeat: `report.rs`). The margin above also counts the closure error, as the rule's
//! branch 7 does, and is measured on the held-out shapes (`docs/sensitivity.md` § Confidence,
//! the margin).

use super::choice::tie_class;
use super::report::{CharacterizeOptions, CharacterizedSymmetry};
use crate::fmap::SymmetryKind;

/// The scale of [`confidence`]: 5 % of the diameter.
pub const SCALE: f64 = 0.05;
/// Below this, symmetry 0 is reported as unsure (a warning on `symflow run`).
pub const LOW: f64 = 0.5;

/// `exp(−(distortion + closure_error) / SCALE)`; 0 for a non-finite input.
pub fn confidence(distortion: f64, closure_error: f64) -> f64 {
    let x = (distortion + closure_error) / SCALE;
    if x.is_finite() {
        (-x.max(0.0)).exp()
    } else {
        0.0
    }
}

/// Symmetry 0's margin over its rival, `syms` in the rule's order: the rival's
/// `distortion + closure_error` over symmetry 0's (module doc). `None` when symmetry 0 is
/// not global or has no rival.
pub fn rival_margin(syms: &[CharacterizedSymmetry], opts: &CharacterizeOptions) -> Option<f64> {
    let first = syms.first().filter(|s| s.kind == SymmetryKind::Global)?;
    let class = tie_class(first, opts);
    let rival = syms[1..].iter().find(|s| tie_class(s, opts) == class)?;
    let error = |s: &CharacterizedSymmetry| s.distortion + s.closure_error;
    let m = error(rival) / error(first).max(f64::MIN_POSITIVE);
    Some(if m.is_nan() { 0.0 } else { m })
}

/// `min(1, m / scale)`: the factor of symmetry 0's confidence for margin `m`; 1 without a
/// margin or with `scale` 0 (off).
pub fn margin_factor(margin: Option<f64>, scale: f64) -> f64 {
    match margin {
        Some(m) if scale > 0.0 => (m / scale).clamp(0.0, 1.0),
        _ => 1.0,
    }
}

/// Sets every symmetry's `confidence`, `syms` in the rule's order, and symmetry 0's
/// `margin`; a scaled confidence is noted on symmetry 0.
pub fn set_confidence(syms: &mut [CharacterizedSymmetry], opts: &CharacterizeOptions) {
    for s in syms.iter_mut() {
        s.confidence = confidence(s.distortion, s.closure_error);
        s.margin = None;
    }
    let margin = rival_margin(syms, opts);
    let factor = margin_factor(margin, opts.confidence_margin);
    if let Some(s) = syms.first_mut() {
        s.margin = margin;
        if factor < 1.0 {
            let note = format!(
                "confidence {:.2} × {factor:.2}: a rival within {} × its distortion + \
                 closure error (margin {:.2}, confidence_margin {})",
                s.confidence,
                opts.confidence_margin,
                margin.unwrap_or(0.0),
                opts.confidence_margin
            );
            s.confidence *= factor;
            s.notes.push(note);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confidence_is_one_for_an_exact_map_and_falls_with_either_error() {
        assert_eq!(confidence(0.0, 0.0), 1.0);
        let a = confidence(0.01, 0.0);
        assert!((a - (-0.2f64).exp()).abs() < 1e-15);
        // Either term lowers it the same way; more of both lowers it more.
        assert_eq!(confidence(0.0, 0.01), a);
        assert!(confidence(0.02, 0.01) < a);
        // The warning line: distortion and closure adding up to ln 2 × SCALE.
        let edge = std::f64::consts::LN_2 * SCALE;
        assert!((confidence(edge, 0.0) - LOW).abs() < 1e-12);
        assert_eq!(confidence(f64::NAN, 0.0), 0.0);
        assert_eq!(confidence(f64::INFINITY, 0.0), 0.0);
    }

    /// Symmetry 0's confidence is scaled by its margin over its rival, the next map of its
    /// tie class on branches 1–4; maps of other classes are no rivals, and the other
    /// symmetries keep their own confidence.
    #[test]
    fn symmetry_0_is_scaled_by_its_margin_over_the_next_map_of_its_tie_class_only() {
        use crate::characterize::choice::tests::sym;
        use crate::fmap::Origin::*;
        use SymmetryKind::*;
        let opts = CharacterizeOptions::default();
        let mut first = sym(Global, 0.0, None, Vote, 0.01);
        first.closure_error = 0.002;
        // A turn and a partial map, far better, are of other classes; the seeded mirror
        // (voted and seeded are one class) at 1.5 × the error is the rival, not the less
        // distorted mirror after it.
        let turn = sym(Global, 0.0, Some(4), Vote, 0.001);
        let part = sym(Partial, 0.0, None, Vote, 0.001);
        let mut rival = sym(Global, 0.0, None, Extrinsic, 0.016);
        rival.closure_error = 0.002;
        let later = sym(Global, 0.0, None, Vote, 0.012);
        // In the rule's order: reflections, then the turn, then the partial map.
        let mut v = vec![first.clone(), rival.clone(), later, turn, part];
        let m = rival_margin(&v, &opts).expect("a rival");
        assert!((m - 1.5).abs() < 1e-12, "{m}");
        set_confidence(&mut v, &opts);
        let own = confidence(0.01, 0.002);
        assert!((v[0].confidence - own * 0.75).abs() < 1e-12);
        assert_eq!(v[0].margin, Some(m));
        assert!(v[0].notes.iter().any(|n| n.contains("a rival within 2")));
        assert_eq!(v[1].confidence, confidence(0.016, 0.002));
        assert!(v[1..]
            .iter()
            .all(|s| s.margin.is_none() && s.notes.is_empty()));
        // A rival twice as bad or worse leaves it; off leaves it.
        v[1].distortion = 0.022;
        set_confidence(&mut v, &opts);
        assert_eq!(v[0].confidence, own);
        assert!(v[0].margin.unwrap() >= 2.0);
        v[1].distortion = 0.0;
        let off = CharacterizeOptions {
            confidence_margin: 0.0,
            ..opts.clone()
        };
        set_confidence(&mut v, &off);
        assert_eq!(v[0].confidence, own);
        // As good a rival halves an exact map's, below the warning line.
        v[1].distortion = 0.01;
        set_confidence(&mut v, &opts);
        assert!((v[0].confidence - own * 0.5).abs() < 1e-12 && v[0].confidence < LOW);
        // No rival, or a partial symmetry 0: no margin.
        let mut alone = vec![first.clone(), sym(Global, 0.0, Some(2), Vote, 0.001)];
        set_confidence(&mut alone, &opts);
        assert_eq!((alone[0].margin, alone[0].confidence), (None, own));
        let parts = vec![part_with(0.01), part_with(0.01)];
        assert_eq!(rival_margin(&parts, &opts), None);
    }

    fn part_with(d: f64) -> CharacterizedSymmetry {
        crate::characterize::choice::tests::sym(
            SymmetryKind::Partial,
            0.0,
            None,
            crate::fmap::Origin::Vote,
            d,
        )
    }
}

//! How far a symmetry can be trusted, from what symflow has without ground truth.
//!
//! `confidence = exp(−(distortion + closure_error) / SCALE)`, in (0, 1]:
//! - `distortion`: how far the map is from an isometry (mean change of biharmonic distance
//!   between probe pairs, over the diameter);
//! - `closure_error`: how far `Tⁿ` is from the identity, `n` the map's order (2 for a
//!   reflection: the involution error ‖T∘T − id‖), over the diameter.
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
//! and left out: the support (high on the failures too), the distortion margin to the next
//! global map (1.00 on teddy 177, whose runner-up was a near copy of it, now dropped as a
//! repeat: `report.rs`) and the orientation
//! measure (0.99 on teddy 177).

use super::report::CharacterizedSymmetry;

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

/// Sets every symmetry's `confidence`.
pub fn set_confidence(syms: &mut [CharacterizedSymmetry]) {
    for s in syms {
        s.confidence = confidence(s.distortion, s.closure_error);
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
}

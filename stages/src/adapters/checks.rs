//! Plan-time checks of numeric params, shared by the adapters.
//!
//! Each is written so that NaN fails it (`!(x > 0.0)` rather than `x <= 0.0`), and each names
//! the field and the value in its error: `params.eps must be in (0, 1], got NaN`.

use crate::stage::ParamsError;

/// `Ok` when `ok`, else the error "must be {rule}, got {x}" for `field`.
fn require(field: &'static str, ok: bool, rule: &str, x: f64) -> Result<(), ParamsError> {
    if ok {
        Ok(())
    } else {
        Err(ParamsError::invalid(
            field,
            format!("must be {rule}, got {x}"),
        ))
    }
}

/// `Ok` when `ok`, else the error `reason` for `field` (for counts and other non-float rules).
pub(super) fn ensure(field: &'static str, ok: bool, reason: &str) -> Result<(), ParamsError> {
    if ok {
        Ok(())
    } else {
        Err(ParamsError::invalid(field, reason))
    }
}

/// `x ∈ (0, 1]`.
pub(super) fn fraction(field: &'static str, x: f64) -> Result<(), ParamsError> {
    require(field, x > 0.0 && x <= 1.0, "in (0, 1]", x)
}

/// `x ∈ [0, 1]`.
pub(super) fn share(field: &'static str, x: f64) -> Result<(), ParamsError> {
    require(field, (0.0..=1.0).contains(&x), "in [0, 1]", x)
}

/// `x ∈ [0, 1)`: a relative tolerance (the zero-mode threshold `λ ≤ tol · λ_max`) or a fraction
/// of a whole that must stay below it.
pub(super) fn tolerance(field: &'static str, x: f64) -> Result<(), ParamsError> {
    require(field, (0.0..1.0).contains(&x), "in [0, 1)", x)
}

/// `x` finite and `≥ 0`.
pub(super) fn non_negative(field: &'static str, x: f64) -> Result<(), ParamsError> {
    require(field, x >= 0.0 && x.is_finite(), "finite and ≥ 0", x)
}

/// `x` finite and `> low`.
pub(super) fn above(field: &'static str, x: f64, low: f64) -> Result<(), ParamsError> {
    require(
        field,
        x > low && x.is_finite(),
        &format!("finite and > {low}"),
        x,
    )
}

#[cfg(test)]
mod tests {
    use super::{above, fraction, non_negative, share, tolerance};

    #[test]
    fn nan_and_infinity_fail_every_check_and_the_bounds_are_as_named() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(fraction("f", x).is_err());
            assert!(share("f", x).is_err());
            assert!(tolerance("f", x).is_err());
            assert!(non_negative("f", x).is_err());
            assert!(above("f", x, 0.0).is_err());
        }
        assert!(fraction("f", 1.0).is_ok() && fraction("f", 0.0).is_err());
        assert!(share("f", 0.0).is_ok() && share("f", 1.0).is_ok() && share("f", 1.5).is_err());
        assert!(tolerance("f", 0.0).is_ok() && tolerance("f", 1.0).is_err());
        assert!(non_negative("f", 0.0).is_ok() && non_negative("f", -0.0).is_ok());
        assert!(non_negative("f", -1e-300).is_err());
        assert!(above("f", 1.0, 1.0).is_err() && above("f", 1.5, 1.0).is_ok());
        let e = fraction("eps", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "params.eps must be in (0, 1], got NaN");
    }
}

//! The one convention behind every inequality of a certificate.
//!
//! The bounds are evaluated in floating point, not with outward-rounded interval
//! arithmetic. Each inequality behind a proof holds with a relative margin of [`MARGIN`]:
//! the few dozen operations behind any one of them round by a few units of `2^-52`
//! relative, seven orders of magnitude below it (and the conditions under which the
//! roundings could grow, an ill-conditioned `A`, are refused where they are used).

/// Relative margin required of every floating-point inequality of a certificate.
pub(super) const MARGIN: f64 = 1e-9;

/// Samples found above a proven bound by more than rounding, in this process.
static CONTRADICTIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// A proven upper bound `upper` of a measure against a value `value` a sample attains: the
/// larger where the sample exceeds the bound by rounding alone (at most [`MARGIN`] relative);
/// infinity, no bound, where it exceeds it by more. That is a contradiction, a proof gone
/// wrong, never repaired: it is counted ([`contradictions`]), and the tests require none.
#[inline]
pub(crate) fn at_least(upper: f64, value: f64) -> f64 {
    if value > upper + MARGIN * upper.abs().max(value.abs()) {
        CONTRADICTIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        return f64::INFINITY;
    }
    upper.max(value)
}

/// How many samples this process found above a proven bound by more than rounding
/// ([`at_least`]): zero unless a certificate is wrong.
pub fn contradictions() -> u64 {
    CONTRADICTIONS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Units of the last place, `2^-53`, the evaluation of a pixel's value may round by per unit
/// of its sensitivity (see [`rounding`]): a few dozen operations from the T&T angles to the
/// measure, each rounding by at most one unit, with room to spare.
const ROUNDING_ULPS: f64 = 64.0;

/// A bound on the rounding of a measure's value `value` (radians) at joint offsets of the box
/// `[-eps, eps]^3`, evaluated in `f64`, against the same kinematics evaluated exactly: the
/// nominal's orientation, the axes of symmetry and the measure round by a few units of
/// `u = 2^-53` absolute; the nominal's intermediate axes by that over `leg_product`, the smallest
/// leg product at the nominal (the IK's sensitivity); the perturbed axes by a few units. The DK
/// carries the axes' errors to the measure as it carries joint errors, to first order by the
/// measure's gradient, whose norm is at most `value / eps` at the box's maximum (the box holds
/// the ball of radius `eps`, where a linear function reaches its gradient's norm times `eps`).
/// So `ROUNDING_ULPS u (1 + (1 + 1 / leg_product) value / eps)`. An argument, as [`MARGIN`]'s,
/// not interval arithmetic; the tests check it against double-double evaluations.
pub(crate) fn rounding(value: f64, eps: f64, leg_product: f64) -> f64 {
    let u = f64::EPSILON / 2.0;
    ROUNDING_ULPS * u * (1.0 + (1.0 + 1.0 / leg_product) * value.abs() / eps)
}

/// Raises every finite upper bound of `pixel` by the rounding of the value it bounds
/// ([`rounding`]), so that it bounds the exact kinematics' maximum, not only its
/// floating-point value.
#[inline]
pub(crate) fn add_rounding(pixel: &mut crate::sweep::PixelMax, eps: f64, leg_product: f64) {
    for e in [&mut pixel.alpha, &mut pixel.beta] {
        if let Some(upper) = e.upper.filter(|u| u.is_finite()) {
            e.upper = Some(upper + rounding(upper.max(e.value), eps, leg_product));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_above_a_bound_by_more_than_rounding_is_a_contradiction() {
        let before = contradictions();
        // Rounding: the larger, no contradiction.
        assert_eq!(at_least(1.0, 1.0 + 1e-12), 1.0 + 1e-12);
        assert_eq!(at_least(2.0, 1.0), 2.0);
        assert!(contradictions() >= before);
        // Beyond the margin: no bound, counted.
        let counted = contradictions();
        assert_eq!(at_least(1.0, 1.0 + 1e-6), f64::INFINITY);
        assert!(contradictions() > counted);
    }
}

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

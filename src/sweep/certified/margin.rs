//! The one convention behind every inequality of a certificate.
//!
//! The bounds are evaluated in floating point, not with outward-rounded interval
//! arithmetic. Each inequality behind a proof holds with a relative margin of [`MARGIN`]:
//! the few dozen operations behind any one of them round by a few units of `2^-52`
//! relative, seven orders of magnitude below it (and the conditions under which the
//! roundings could grow, an ill-conditioned `A`, are refused where they are used).

/// Relative margin required of every floating-point inequality of a certificate.
pub(super) const MARGIN: f64 = 1e-9;

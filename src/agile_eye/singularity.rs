//! The six singularity curves of the Agile Eye in T&T coordinates.
//!
//! Type 1 and Type 2 singularities coincide and occur only where some `v_i = +-u_i`: six
//! curves, each a circle of rotations about one `u_i`, `C_i+` where `v_i = u_i` and `C_i-`
//! where `v_i = -u_i`; each passes through the two trivial orientations (`v_j = s_j u_j`,
//! `s1 s2 s3 = 1`) with `s_i = +1`, resp. `-1`. With `eta_i = 0, 120, 240 deg` (the azimuths
//! of `u_i` in the T&T frame) and `sigma0 = 60 deg`, with the parameter `t = phi - eta_i`:
//!
//! * `C_i+`: `tan(theta/2) = sqrt2 cos t`, `sigma = sigma0 + 60 deg + 2t`, `t in [-90, 90] deg`;
//! * `C_i-`: `cot(theta/2) = -sqrt2 cos t`, `sigma = sigma0 + 60 deg`, `t in [90, 270] deg`
//!   (where `cos t <= 0`, so that `theta` stays in `[2 acot sqrt2, 180 deg]`; the other half of
//!   the circle of `t` gives the same orientations again, at `(phi + 180 deg, 360 deg - theta)`).
//!
//! A slice of constant sigma meets each `C_i+` in one point, and contains the three `C_i-`
//! curves whole where `sigma = sigma0 + 60 deg (mod 360)`.

use super::SIGMA0;
use crate::tilt_torsion::{TiltTorsion, wrap_pi};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, PI, SQRT_2};

/// Which of the two curves of a leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Branch {
    /// `C_i+`, whose torsion varies along it.
    Plus,
    /// `C_i-`, at constant torsion `sigma0 + 60 deg`.
    Minus,
}

/// One of the six curves: leg index `leg` (0, 1, 2 for `u1, u2, u3`) and branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SingularityCurve {
    /// 0-based leg whose base axis `u_i` the curve rotates about.
    pub leg: usize,
    /// `+` or `-`.
    pub branch: Branch,
}

/// The torsion `sigma0 + 60 deg = 120 deg` of the `C-` curves.
pub const MINUS_TORSION: f64 = SIGMA0 + FRAC_PI_3;

impl SingularityCurve {
    /// `C1+, C2+, C3+, C1-, C2-, C3-`.
    pub fn all() -> [SingularityCurve; 6] {
        std::array::from_fn(|k| SingularityCurve {
            leg: k % 3,
            branch: if k < 3 { Branch::Plus } else { Branch::Minus },
        })
    }

    /// `"C1+"` etc.
    pub fn name(&self) -> String {
        let b = match self.branch {
            Branch::Plus => '+',
            Branch::Minus => '-',
        };
        format!("C{}{b}", self.leg + 1)
    }

    /// `eta_i`, the azimuth of `u_i` in the T&T frame.
    pub fn eta(&self) -> f64 {
        self.leg as f64 * 2.0 * FRAC_PI_3
    }

    /// The parameter range of `t = phi - eta_i`: `[-pi/2, pi/2]` for `C+`, `[pi/2, 3 pi/2]` for
    /// `C-`. Both ends are one orientation, at `theta = 0` for `C+` and `theta = pi` for `C-`
    /// (where `phi` and `phi + pi` coincide): the curves are closed.
    pub fn parameter_range(&self) -> (f64, f64) {
        match self.branch {
            Branch::Plus => (-FRAC_PI_2, FRAC_PI_2),
            Branch::Minus => (FRAC_PI_2, 3.0 * FRAC_PI_2),
        }
    }

    /// The point at parameter `t` (radians), with `phi` and `sigma` wrapped to `(-pi, pi]`.
    pub fn point(&self, t: f64) -> TiltTorsion {
        let phi = wrap_pi(self.eta() + t);
        match self.branch {
            Branch::Plus => {
                // cos t >= 0 on the range; clamp rounding so theta stays in [0, pi].
                let theta = 2.0 * (SQRT_2 * t.cos().max(0.0)).atan();
                TiltTorsion::new(phi, theta, wrap_pi(MINUS_TORSION + 2.0 * t))
            }
            Branch::Minus => {
                // cos t <= 0 on the range; clamp the rounding at its ends to theta <= pi.
                let theta = (2.0 * 1f64.atan2(-SQRT_2 * t.cos())).min(PI);
                TiltTorsion::new(phi, theta, wrap_pi(MINUS_TORSION))
            }
        }
    }

    /// `n >= 2` points evenly spaced in the parameter, ends included (a closed polyline).
    pub fn sample(&self, n: usize) -> Vec<TiltTorsion> {
        let (a, b) = self.parameter_range();
        let n = n.max(2);
        (0..n).map(|k| self.point(a + (b - a) * k as f64 / (n - 1) as f64)).collect()
    }

    /// Where the curve meets the slice of torsion `sigma`: for `C+` the one point with
    /// `t = wrap(sigma - 120 deg) / 2`; for `C-` nothing (its slice contains it whole, see
    /// [`SingularityCurve::lies_in_slice`]).
    pub fn slice_point(&self, sigma: f64) -> Option<TiltTorsion> {
        match self.branch {
            Branch::Plus => Some(self.point(wrap_pi(sigma - MINUS_TORSION) / 2.0)),
            Branch::Minus => None,
        }
    }

    /// Whether the whole curve lies in the slice of torsion `sigma` (`C-` at 120 deg mod 360,
    /// to within `1e-12` rad).
    pub fn lies_in_slice(&self, sigma: f64) -> bool {
        self.branch == Branch::Minus && wrap_pi(sigma - MINUS_TORSION).abs() < 1e-12
    }
}

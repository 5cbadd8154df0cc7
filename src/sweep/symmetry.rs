//! The maps against the robot's symmetries, measured.
//!
//! * **Three-fold symmetry.** The rotation by 120 deg about (1,1,1) takes leg i to leg i+1 and,
//!   in T&T angles, `phi` to `phi + 120 deg` at the same `theta` and `sigma`; it fixes the
//!   camera axis, so alpha and beta are unchanged: the map of mode `m` at `phi + 120 deg`
//!   equals the map of mode `m.rotated()` at `phi`.
//! * **Working modes.** Changing the sign of leg i turns `w_i` into `-w_i` (`q_i + 180 deg`):
//!   the closure equations `w_i . v_i = 0`, the direct kinematics and `J = A^-1 B` (row i of
//!   `A` and `B_ii` both change sign) are unchanged. So on the Agile Eye the maps of all eight
//!   working modes are the same map, and with the first point every map is 120-deg periodic.
//! * **Mirror between slices.** Measured, not derived here: the map of the slice `sigma` at
//!   `-phi` equals the map of the slice `240 deg - sigma` at `phi`. Only the slice
//!   `sigma = 120 deg` (and `-60 deg`) is mirror-symmetric itself; the others are periodic but
//!   not symmetric, as the paper notes. The paper attributes that to the working mode, which
//!   the second point rules out for this robot.

use super::{Maximizer, nominal_at};
use crate::robot::WorkingMode;
use crate::tilt_torsion::TiltTorsion;
use std::f64::consts::PI;

/// Largest relative differences in alpha_max or beta_max between poses that a symmetry
/// would relate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SymmetryCheck {
    /// `map(m, phi + 120 deg)` against `map(m, phi)`.
    pub turned: f64,
    /// `map(m, phi)` against `map(+++, phi)`.
    pub across_modes: f64,
    /// `map(m, -phi)` against `map(m, phi)` in the same slice.
    pub mirror: f64,
    /// `map(m, -phi)` in the slice `240 deg - sigma` against `map(m, phi)` in `sigma`.
    pub mirror_slice: f64,
    /// Poses compared.
    pub poses: usize,
}

/// The 40 `(phi, theta)` points at which `--mode all` checks the symmetries of a slice of the
/// disc `theta <= theta_max`: azimuths `0.37 + 0.71 k` rad, which wrap around the circle
/// without repeating, and tilts from 5 % to 94.7 % of `theta_max` (`k = 0..40`).
pub fn poses(theta_max: f64) -> Vec<(f64, f64)> {
    (0..40).map(|k| (0.37 + 0.71 * k as f64, theta_max * (0.05 + 0.023 * k as f64))).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// Compares `method`'s maxima at the `(phi, theta)` points `poses` of the slice `sigma`
/// (radians) for working mode `mode`.
pub fn check(poses: &[(f64, f64)], sigma: f64, eps: f64, mode: WorkingMode, method: &dyn Maximizer) -> SymmetryCheck {
    let value_in = |phi: f64, theta: f64, sigma: f64, m: WorkingMode| {
        nominal_at(TiltTorsion::new(phi, theta, sigma), eps, m)
            .and_then(|n| method.maximize(&n).ok())
            .map(|x| (x.alpha.value, x.beta.value))
    };
    let value = |phi: f64, theta: f64, m: WorkingMode| value_in(phi, theta, sigma, m);
    let mut out = SymmetryCheck { turned: 0.0, across_modes: 0.0, mirror: 0.0, mirror_slice: 0.0, poses: 0 };
    let d = |a: (f64, f64), b: (f64, f64)| rel(a.0, b.0).max(rel(a.1, b.1));
    for &(phi, theta) in poses {
        let (Some(own), Some(turned), Some(home), Some(mirrored), Some(other)) = (
            value(phi, theta, mode),
            value(phi + 2.0 * PI / 3.0, theta, mode),
            value(phi, theta, WorkingMode::HOME),
            value(-phi, theta, mode),
            value_in(-phi, theta, 4.0 * PI / 3.0 - sigma, mode),
        ) else {
            continue;
        };
        out.poses += 1;
        out.turned = out.turned.max(d(turned, own));
        out.across_modes = out.across_modes.max(d(own, home));
        out.mirror = out.mirror.max(d(mirrored, own));
        out.mirror_slice = out.mirror_slice.max(d(other, own));
    }
    out
}

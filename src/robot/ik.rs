//! Inverse kinematics of a general spherical 3-RRR leg, in closed form.
//!
//! With `w(q) = cos q w0_perp + sin q (u x w0) + (u . w0) u` (Rodrigues), the closure
//! `w(q) . v = cos alpha2` reads `A cos q + B sin q = C` with `A = w0_perp . v`,
//! `B = (u x w0) . v`, `C = cos alpha2 - (u . w0)(u . v)`: `q = atan2(B, A) +- acos(C / rho)`,
//! `rho = hypot(A, B)`. The two roots close the leg in its two working modes, told apart by
//! the sign of `w . (u x v)`; where `|C| > rho` no intermediate axis reaches `v`.

use super::{Joints, WorkingMode};
use super::{Leg, Robot};
use crate::error::KinematicsError;
use nalgebra::{Rotation3, Vector3};

/// Below this `rho = |u x v| sin alpha1` the leg is serially singular at `v`: `v` is along
/// `u` and every joint angle, or none, closes it.
pub const LEG_SINGULAR_RHO: f64 = 1e-12;

/// A leg's constants as its closed-form IK takes them, computed once per robot where many
/// poses are solved (a sweep's nominals): `w0`'s parts normal to `u` and along it, `u x w0`,
/// and `cos alpha2`.
#[derive(Clone, Copy, Debug)]
pub struct LegIk {
    u: Vector3<f64>,
    normal: Vector3<f64>,
    turned: Vector3<f64>,
    along: f64,
    cos_alpha2: f64,
}

impl LegIk {
    pub fn of(leg: &Leg) -> Self {
        let along = leg.u.dot(&leg.w0);
        LegIk {
            u: leg.u,
            normal: leg.w0 - leg.u * along,
            turned: leg.u.cross(&leg.w0),
            along,
            cos_alpha2: leg.alpha2.cos(),
        }
    }

    /// The closure on the platform axis `v` (base frame) as `A cos q + B sin q = C`:
    /// `(A, B, C) = (w0_perp . v, (u x w0) . v, cos alpha2 - (u . w0)(u . v))` (the module's
    /// comment); `hypot(A, B) = |u x v| sin alpha1`.
    #[inline]
    pub fn coefficients(&self, v: &Vector3<f64>) -> (f64, f64, f64) {
        (self.normal.dot(v), self.turned.dot(v), self.cos_alpha2 - self.along * self.u.dot(v))
    }

    /// The intermediate axis that closes the leg on the platform axis `v` (base frame) with
    /// the working-mode sign `sign` of `w . (u x v)`, and its joint's `(sin q, cos q)`, with no
    /// trigonometric call: for `q = atan2(B, A) +- acos(C / rho)`, the angle-sum formulas from
    /// `(A, B) / rho` and `(C / rho, sqrt((1 - C / rho)(1 + C / rho)))`. `index` names the leg
    /// in the errors.
    ///
    /// # Errors
    /// [`KinematicsError::Unreachable`] where no joint angle closes the leg;
    /// [`KinematicsError::Singular`] where the leg is serially singular (`v` along `u`, or the
    /// two roots meet).
    pub fn closure(&self, v: &Vector3<f64>, sign: f64, index: usize) -> Result<Closing, KinematicsError> {
        // |A|, |B| <= 1, so no hypot is needed.
        let (a, b, c) = self.coefficients(v);
        let rho = (a * a + b * b).sqrt();
        if !(rho >= LEG_SINGULAR_RHO) {
            // v along u: w . v = (u . w0)(u . v) whatever q, closing the leg at every q or at none.
            if c.abs() > LEG_SINGULAR_RHO {
                return Err(KinematicsError::Unreachable(format!(
                    "leg {index} cannot reach its platform axis, along u{index}, at any joint angle"
                )));
            }
            return Err(KinematicsError::Singular(format!(
                "leg {index} is serially singular: its platform axis is along u{index}"
            )));
        }
        let ratio = c / rho;
        if !(ratio.abs() <= 1.0) {
            return Err(KinematicsError::Unreachable(format!(
                "leg {index} cannot reach its platform axis (|C| / rho = {:.6})",
                ratio.abs()
            )));
        }
        let (cos_base, sin_base) = (a / rho, b / rho);
        let (cos_half, sin_half) = (ratio, ((1.0 - ratio) * (1.0 + ratio)).sqrt());
        let axis = |(sin, cos): (f64, f64)| self.normal * cos + self.turned * sin + self.u * self.along;
        let first = (sin_base * cos_half + cos_base * sin_half, cos_base * cos_half - sin_base * sin_half);
        let second = (sin_base * cos_half - cos_base * sin_half, cos_base * cos_half + sin_base * sin_half);
        let (w_first, w_second) = (axis(first), axis(second));
        let normal_to = self.u.cross(v);
        let (p, m) = (w_first.dot(&normal_to), w_second.dot(&normal_to));
        if p == 0.0 || m == 0.0 || p.signum() == m.signum() {
            return Err(KinematicsError::Singular(format!("leg {index} is serially singular: its two closures meet")));
        }
        Ok(if p.signum() == sign.signum() { (w_first, first) } else { (w_second, second) })
    }
}

/// The intermediate axes that put the platform of `robot` at `r` in working mode `mode`
/// ([`LegIk::closure`]).
///
/// # Errors
/// As [`LegIk::closure`], for the first leg that fails.
pub fn inverse_axes(
    robot: &Robot,
    r: &Rotation3<f64>,
    mode: WorkingMode,
) -> Result<[Vector3<f64>; 3], KinematicsError> {
    inverse_axes_of(&robot.legs.map(|leg| LegIk::of(&leg)), &robot.platform_axes(r), mode)
}

/// [`inverse_axes`] on the legs' constants and the platform axes `v` (base frame).
///
/// # Errors
/// As [`LegIk::closure`], for the first leg that fails.
pub fn inverse_axes_of(
    legs: &[LegIk; 3],
    v: &[Vector3<f64>; 3],
    mode: WorkingMode,
) -> Result<[Vector3<f64>; 3], KinematicsError> {
    Ok(closures(legs, v, mode)?.map(|(w, _)| w))
}

/// A leg's closing intermediate axis and its joint's `(sin q, cos q)` ([`LegIk::closure`]).
pub type Closing = (Vector3<f64>, (f64, f64));

/// Each leg's [`LegIk::closure`] on its platform axis `v_i` in working mode `mode`.
fn closures(legs: &[LegIk; 3], v: &[Vector3<f64>; 3], mode: WorkingMode) -> Result<[Closing; 3], KinematicsError> {
    let mut out = [(Vector3::zeros(), (0.0, 1.0)); 3];
    for i in 0..3 {
        out[i] = legs[i].closure(&v[i], mode.sign(i), i + 1)?;
    }
    Ok(out)
}

/// The joint angles that put the platform of `robot` at `r` in working mode `mode`.
///
/// # Errors
/// As [`LegIk::closure`], for the first leg that fails.
pub fn inverse_kinematics(robot: &Robot, r: &Rotation3<f64>, mode: WorkingMode) -> Result<Joints, KinematicsError> {
    let legs = robot.legs.map(|leg| LegIk::of(&leg));
    Ok(closures(&legs, &robot.platform_axes(r), mode)?.map(|(_, (sin, cos))| sin.atan2(cos)))
}

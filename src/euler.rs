//! Euler angles: the per-angle errors the paper argues against, for comparison.
//!
//! A base frame `G` (its columns in the robot's base frame) sees the orientation `R` as
//! `G^T R`; the Euler angles of that matrix, and so their errors, depend on `G`, while the
//! error pair does not.

use crate::tilt_torsion::wrap_pi;
use nalgebra::Matrix3;

/// An Euler-angle convention, rotations about the base axes in the order written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Convention {
    /// `R = Rz(a1) Ry(a2) Rx(a3)` (yaw, pitch, roll).
    Zyx,
    /// `R = Rz(a1) Ry(a2) Rz(a3)`.
    Zyz,
}

impl Convention {
    /// Both.
    pub const ALL: [Convention; 2] = [Convention::Zyx, Convention::Zyz];

    /// `"zyx"` or `"zyz"`.
    pub fn name(self) -> &'static str {
        match self {
            Convention::Zyx => "zyx",
            Convention::Zyz => "zyz",
        }
    }

    /// `[a1, a2, a3]`, radians. ZYX: `a2` in `[-pi/2, pi/2]`; ZYZ: `a2` in `[0, pi]`. At the
    /// convention's singularity (`a2 = +-pi/2`, resp. `0` or `pi`) the split between `a1`
    /// and `a3` is arbitrary, and the angles' errors blow up near it.
    ///
    /// ```
    /// use rotacc::euler::Convention;
    /// use nalgebra::{Rotation3, Vector3};
    /// use approx::assert_relative_eq;
    /// let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
    ///     * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.2)
    ///     * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
    /// let a = Convention::Zyx.angles(r.matrix());
    /// assert_relative_eq!(a[0], 0.3, epsilon = 1e-15);
    /// assert_relative_eq!(a[1], -0.2, epsilon = 1e-15);
    /// assert_relative_eq!(a[2], 0.1, epsilon = 1e-15);
    /// ```
    pub fn angles(self, r: &Matrix3<f64>) -> [f64; 3] {
        match self {
            Convention::Zyx => {
                [r[(1, 0)].atan2(r[(0, 0)]), (-r[(2, 0)]).atan2(r[(2, 1)].hypot(r[(2, 2)])), r[(2, 1)].atan2(r[(2, 2)])]
            }
            Convention::Zyz => {
                [r[(1, 2)].atan2(r[(0, 2)]), r[(0, 2)].hypot(r[(1, 2)]).atan2(r[(2, 2)]), r[(2, 1)].atan2(-r[(2, 0)])]
            }
        }
    }
}

/// Absolute per-angle differences, each wrapped to `[0, pi]`.
pub fn angle_errors(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| wrap_pi(b[k] - a[k]).abs())
}

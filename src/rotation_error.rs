//! The error pair of an axisymmetric end-effector (Briot & Bonev, eqs. 1 and 2), and the
//! single bi-invariant angle it improves on.
//!
//! For a nominal orientation `R0` and an actual one `R1` (both end-effector to base), the
//! relative rotation `R0^T R1` is expressed in the nominal end-effector frame. With `a` the
//! unit axis of symmetry in that frame:
//!
//! * **alpha** is the angle between the nominal and actual axes, `d0 = R0 a`, `d1 = R1 a`
//!   (the tilt of the relative rotation in a frame whose z axis is `a`);
//! * **beta** is the absolute torsion about the axis, in `[0, pi]`, left once the axes are
//!   made to coincide by the shortest rotation (the torsion of the same T&T decomposition).
//!
//! The robust forms use the relative unit quaternion `(w, v)` with `w >= 0`, split into a
//! twist part `t = v . a` and a swing part `p = |v x a|`:
//! `alpha = 2 atan2(p, hypot(t, w))`, `beta = 2 atan2(|t|, w)`. Both are well conditioned
//! for errors far below 1e-6 rad: no `acos` of a number near 1 and no division by `sin alpha`.
//! The paper's literal formulas ([`SymmetryAxis::error_pair_literal`]) are kept as the
//! reference these are tested against.

use crate::error::KinematicsError;
use crate::rotation::least_aligned_axis;
use crate::tilt_torsion::wrap_pi;
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};

/// The error pair, radians: `alpha` in `[0, pi]`, `beta` in `[0, pi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorPair {
    /// Tilt of the axis of symmetry.
    pub alpha: f64,
    /// Torsion about the axis of symmetry.
    pub beta: f64,
}

impl ErrorPair {
    /// The pair of the relative rotation `q` (expressed in the end-effector frame), for the
    /// unit axis of symmetry `axis` in that frame.
    ///
    /// ```
    /// use rotacc::rotation_error::ErrorPair;
    /// use nalgebra::{UnitQuaternion, Vector3};
    /// use approx::assert_relative_eq;
    /// // A pure torsion of 1e-7 rad about the axis: alpha = 0, beta = 1e-7.
    /// let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 1e-7);
    /// let e = ErrorPair::from_relative_quaternion(&q, &Vector3::z());
    /// assert_relative_eq!(e.alpha, 0.0);
    /// assert_relative_eq!(e.beta, 1e-7, max_relative = 1e-12);
    /// ```
    pub fn from_relative_quaternion(q: &UnitQuaternion<f64>, axis: &Vector3<f64>) -> Self {
        let (w, v) = if q.w >= 0.0 { (q.w, q.vector().into_owned()) } else { (-q.w, -q.vector()) };
        Self::from_scaled_quaternion(w, &v, axis)
    }

    /// The pair of the relative rotation whose quaternion, scaled by any positive factor, is
    /// `(w, v)` with `w >= 0` (for example `w = 1 + tr E` and `v` the axial vector of
    /// `E - E^T`, which is `4 w` times the unit quaternion), with `axis` the unit axis of
    /// symmetry in the frame of `v`: `alpha = 2 atan2(|v x a|, hypot(v . a, w))`,
    /// `beta = 2 atan2(|v . a|, w)`. Both are ratios, so the scale drops out.
    ///
    /// ```
    /// use rotacc::rotation_error::ErrorPair;
    /// use nalgebra::{UnitQuaternion, Vector3};
    /// use approx::assert_relative_eq;
    /// let q = UnitQuaternion::from_euler_angles(0.01, -0.02, 0.03);
    /// let unit = ErrorPair::from_relative_quaternion(&q, &Vector3::z());
    /// let scaled = ErrorPair::from_scaled_quaternion(4.0 * q.w, &(q.vector() * 4.0), &Vector3::z());
    /// assert_relative_eq!(unit.alpha, scaled.alpha, max_relative = 1e-15);
    /// assert_relative_eq!(unit.beta, scaled.beta, max_relative = 1e-15);
    /// ```
    pub fn from_scaled_quaternion(w: f64, v: &Vector3<f64>, axis: &Vector3<f64>) -> Self {
        let t = v.dot(axis);
        let p = v.cross(axis).norm();
        ErrorPair { alpha: 2.0 * p.atan2(t.hypot(w)), beta: 2.0 * t.abs().atan2(w) }
    }

    /// Degrees.
    pub fn to_degrees(self) -> ErrorPair {
        ErrorPair { alpha: self.alpha.to_degrees(), beta: self.beta.to_degrees() }
    }
}

/// The axis of symmetry of an end-effector, in its own frame, and a frame whose z axis it
/// is: the parameter of the error pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SymmetryAxis {
    axis: Unit<Vector3<f64>>,
    /// Columns x, y, z = axis: end-effector-aligned frame, used by the literal formulas.
    frame: Rotation3<f64>,
}

impl SymmetryAxis {
    /// The axis along `direction` (any length), with the x axis of its frame taken from
    /// `x_hint` projected normal to the axis.
    pub fn with_x_hint(direction: Vector3<f64>, x_hint: Vector3<f64>) -> Result<Self, KinematicsError> {
        if !direction.iter().chain(x_hint.iter()).all(|x| x.is_finite()) {
            return Err(KinematicsError::NonFinite("axis of symmetry"));
        }
        let axis = Unit::try_new(direction, 1e-12).ok_or(KinematicsError::ZeroVector("axis of symmetry"))?;
        let x = Unit::try_new(x_hint - axis.into_inner() * x_hint.dot(&axis), 1e-9)
            .ok_or(KinematicsError::ZeroVector("x axis (parallel to the axis of symmetry)"))?;
        let y = axis.cross(&x);
        let frame = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x.into_inner(), y, axis.into_inner()]));
        Ok(SymmetryAxis { axis, frame })
    }

    /// The axis along `direction`, with an arbitrary x axis (beta does not depend on it).
    ///
    /// ```
    /// use rotacc::rotation_error::SymmetryAxis;
    /// use nalgebra::Vector3;
    /// assert!(SymmetryAxis::new(Vector3::new(1.0, 1.0, 1.0)).is_ok());
    /// assert!(SymmetryAxis::new(Vector3::zeros()).is_err());
    /// ```
    pub fn new(direction: Vector3<f64>) -> Result<Self, KinematicsError> {
        // The base axis least aligned with the direction makes a well-conditioned hint.
        Self::with_x_hint(direction, Vector3::ith(least_aligned_axis(&direction), 1.0))
    }

    /// The unit axis, in the end-effector frame.
    pub fn axis(&self) -> &Unit<Vector3<f64>> {
        &self.axis
    }

    /// End-effector-aligned frame: its columns are x, y and the axis.
    pub fn frame(&self) -> &Rotation3<f64> {
        &self.frame
    }

    /// The error pair between a nominal and an actual orientation (robust forms).
    ///
    /// ```
    /// use rotacc::rotation_error::SymmetryAxis;
    /// use nalgebra::{Rotation3, Vector3};
    /// use approx::assert_relative_eq;
    /// let ee = SymmetryAxis::new(Vector3::z()).unwrap();
    /// let r0 = Rotation3::from_euler_angles(0.3, -0.2, 1.0);
    /// // Tilt the axis by 2e-6 rad (about the end-effector's own x axis).
    /// let r1 = r0 * Rotation3::from_axis_angle(&Vector3::x_axis(), 2e-6);
    /// let e = ee.error_pair(&r0, &r1);
    /// assert_relative_eq!(e.alpha, 2e-6, max_relative = 1e-9);
    /// assert!(e.beta < 1e-15);
    /// ```
    pub fn error_pair(&self, nominal: &Rotation3<f64>, actual: &Rotation3<f64>) -> ErrorPair {
        let relative = UnitQuaternion::from_rotation_matrix(&(nominal.inverse() * actual));
        ErrorPair::from_relative_quaternion(&relative, &self.axis)
    }

    /// The paper's eqs. 1 and 2, literally: `alpha = acos(d0 . d1)` and
    /// `beta = |atan2(r32/s, -r31/s) + atan2(r23/s, r13/s)|` (`s = sin alpha`), or
    /// `|atan2(r21, r11)|` at `alpha = 0`, with `r = F^T R0^T R1 F` (`F` = [`Self::frame`]),
    /// wrapped to `[0, pi]`. Inaccurate for small errors; kept as the reference.
    pub fn error_pair_literal(&self, nominal: &Rotation3<f64>, actual: &Rotation3<f64>) -> ErrorPair {
        let d0 = nominal * self.axis.into_inner();
        let d1 = actual * self.axis.into_inner();
        // Rounding can push the dot product of unit vectors just past 1.
        let alpha = d0.dot(&d1).clamp(-1.0, 1.0).acos();
        let r = (self.frame.inverse() * nominal.inverse() * actual * self.frame).into_inner();
        let beta = if alpha != 0.0 {
            let s = alpha.sin();
            (r[(2, 1)] / s).atan2(-r[(2, 0)] / s) + (r[(1, 2)] / s).atan2(r[(0, 2)] / s)
        } else {
            r[(1, 0)].atan2(r[(0, 0)])
        };
        ErrorPair { alpha, beta: wrap_pi(beta).abs() }
    }
}

/// The bi-invariant single angle: the rotation angle of `R0^T R1`, in `[0, pi]`,
/// as `2 atan2(|v|, |w|)` of its quaternion (accurate for tiny angles).
///
/// ```
/// use rotacc::rotation_error::rotation_angle;
/// use nalgebra::{Rotation3, Vector3};
/// use approx::assert_relative_eq;
/// let r0 = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
/// let axis = nalgebra::Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
/// let r1 = r0 * Rotation3::from_axis_angle(&axis, 3e-7);
/// assert_relative_eq!(rotation_angle(&r0, &r1), 3e-7, max_relative = 1e-9);
/// ```
pub fn rotation_angle(nominal: &Rotation3<f64>, actual: &Rotation3<f64>) -> f64 {
    let q = UnitQuaternion::from_rotation_matrix(&(nominal.inverse() * actual));
    2.0 * q.vector().norm().atan2(q.w.abs())
}

/// The textbook form of [`rotation_angle`], `acos((trace(R0^T R1) - 1) / 2)`: the reference.
pub fn rotation_angle_literal(nominal: &Rotation3<f64>, actual: &Rotation3<f64>) -> f64 {
    let tr = (nominal.inverse() * actual).matrix().trace();
    ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

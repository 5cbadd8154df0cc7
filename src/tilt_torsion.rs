//! Tilt-and-torsion (T&T) angles (Bonev, 2002).
//!
//! `R(phi, theta, sigma) = Rz(phi) Ry(theta) Rz(sigma - phi)`: the body's z axis is tilted
//! by `theta` about the horizontal axis at azimuth `phi + 90 deg`, and the body is turned by
//! the torsion `sigma` about its own z axis. Angles are in radians; `theta` lies in `[0, pi]`.
//!
//! The inverse is exact at `theta = 0`, where only `sigma` is defined (we take `phi = 0`),
//! and at `theta = pi`, where only `2 phi - sigma` is (again `phi = 0`).

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;

/// Tilt-and-torsion angles, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TiltTorsion {
    /// Azimuth of the tilt, in `(-pi, pi]`.
    pub phi: f64,
    /// Tilt, in `[0, pi]`.
    pub theta: f64,
    /// Torsion, in `(-pi, pi]` when returned by [`TiltTorsion::from_rotation`].
    pub sigma: f64,
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_pi(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r > PI { r - 2.0 * PI } else { r }
}

impl TiltTorsion {
    /// Angles given in radians.
    pub const fn new(phi: f64, theta: f64, sigma: f64) -> Self {
        Self { phi, theta, sigma }
    }

    /// Angles given in degrees.
    pub fn from_degrees(phi: f64, theta: f64, sigma: f64) -> Self {
        Self::new(phi.to_radians(), theta.to_radians(), sigma.to_radians())
    }

    /// `[phi, theta, sigma]` in degrees.
    pub fn to_degrees(self) -> [f64; 3] {
        [self.phi.to_degrees(), self.theta.to_degrees(), self.sigma.to_degrees()]
    }

    /// `Rz(phi) Ry(theta) Rz(sigma - phi)`, computed in closed form.
    ///
    /// ```
    /// use rotacc::tilt_torsion::TiltTorsion;
    /// use nalgebra::{Rotation3, Vector3};
    /// use approx::assert_relative_eq;
    /// let tt = TiltTorsion::from_degrees(30.0, 40.0, 50.0);
    /// let (p, t, s) = (tt.phi, tt.theta, tt.sigma);
    /// let product = Rotation3::from_axis_angle(&Vector3::z_axis(), p)
    ///     * Rotation3::from_axis_angle(&Vector3::y_axis(), t)
    ///     * Rotation3::from_axis_angle(&Vector3::z_axis(), s - p);
    /// assert_relative_eq!(tt.rotation(), product, epsilon = 1e-15);
    /// ```
    pub fn rotation(self) -> Rotation3<f64> {
        let (ss, cs) = (self.sigma - self.phi).sin_cos();
        let b = Matrix3::new(cs, -ss, 0.0, ss, cs, 0.0, 0.0, 0.0, 1.0);
        Rotation3::from_matrix_unchecked(Self::tilt_from_sines(self.phi.sin_cos(), self.theta.sin_cos()) * b)
    }

    /// `Q Rz(phi) Ry(theta)`, the part of the orientation `Q R_TT Rz(-sigma0) Q^T` of T&T angles
    /// taken in the frame `Q` that does not depend on sigma, from `phi.sin_cos()` and
    /// `theta.sin_cos()`: a sweep computes it once per pixel for all its slices.
    pub(crate) fn framed_part(q: &Matrix3<f64>, phi_sin_cos: (f64, f64), theta_sin_cos: (f64, f64)) -> Matrix3<f64> {
        q * Self::tilt_from_sines(phi_sin_cos, theta_sin_cos)
    }

    /// `Q R_TT Rz(-sigma0) Q^T` from its [`TiltTorsion::framed_part`], `phi.sin_cos()` and
    /// `(sigma - sigma0).sin_cos()`: `R_TT Rz(-sigma0) = Rz(phi) Ry(theta) Rz(sigma - sigma0 -
    /// phi)`, the last turn's sines from the angle difference, so that a pixel of a slice costs
    /// no trigonometric call.
    pub(crate) fn framed_orientation(
        q: &Matrix3<f64>,
        part: &Matrix3<f64>,
        (sp, cp): (f64, f64),
        (ss, cs): (f64, f64),
    ) -> Rotation3<f64> {
        let (s, c) = (ss * cp - cs * sp, cs * cp + ss * sp);
        let (c0, c1) = (part.column(0), part.column(1));
        let turned = Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, part.column(2).into_owned()]);
        Rotation3::from_matrix_unchecked(turned * q.transpose())
    }

    /// `Rz(phi) Ry(theta)`, the part of [`TiltTorsion::rotation`] that does not depend on
    /// sigma, from the sines and cosines of `phi` and `theta`.
    pub(crate) fn tilt_from_sines((sp, cp): (f64, f64), (st, ct): (f64, f64)) -> Matrix3<f64> {
        // [[cp ct, -sp, cp st], [sp ct, cp, sp st], [-st, 0, ct]].
        Matrix3::new(cp * ct, -sp, cp * st, sp * ct, cp, sp * st, -st, 0.0, ct)
    }

    /// The body's z axis in the base frame: `(cos phi sin theta, sin phi sin theta, cos theta)`.
    pub fn axis(self) -> Vector3<f64> {
        let (sp, cp) = self.phi.sin_cos();
        let (st, ct) = self.theta.sin_cos();
        Vector3::new(cp * st, sp * st, ct)
    }

    /// The T&T angles of a rotation.
    ///
    /// `theta = atan2(hypot(r13, r23), r33)`, `phi = atan2(r23, r13)`,
    /// `sigma = phi + atan2(r32, -r31)`; at `theta = 0` (to rounding) `phi = 0` and
    /// `sigma = atan2(r21, r11)`; at `theta = pi` `phi = 0` and `sigma = atan2(r21, -r11)`
    /// (there `R = Ry(pi) Rz(sigma)`). `phi` and `sigma` are wrapped
    /// to `(-pi, pi]`.
    ///
    /// ```
    /// use rotacc::tilt_torsion::TiltTorsion;
    /// use approx::assert_relative_eq;
    /// let tt = TiltTorsion::from_degrees(-120.0, 170.0, 35.0);
    /// let back = TiltTorsion::from_rotation(&tt.rotation());
    /// assert_relative_eq!(back.phi, tt.phi, epsilon = 1e-12);
    /// assert_relative_eq!(back.theta, tt.theta, epsilon = 1e-12);
    /// assert_relative_eq!(back.sigma, tt.sigma, epsilon = 1e-12);
    /// ```
    pub fn from_rotation(r: &Rotation3<f64>) -> Self {
        let m = r.matrix();
        let (r13, r23, r33) = (m[(0, 2)], m[(1, 2)], m[(2, 2)]);
        let s = r13.hypot(r23);
        let theta = s.atan2(r33);
        // Below this the axis direction carries no information about phi beyond rounding.
        const DEGENERATE: f64 = 1e-15;
        if s <= DEGENERATE {
            // theta = 0: R = Rz(sigma). theta = pi with phi = 0: R = Ry(pi) Rz(sigma)
            // = [[-cos sigma, sin sigma, 0], [sin sigma, cos sigma, 0], [0, 0, -1]].
            let sigma = if r33 > 0.0 { m[(1, 0)].atan2(m[(0, 0)]) } else { m[(1, 0)].atan2(-m[(0, 0)]) };
            return Self::new(0.0, theta, wrap_pi(sigma));
        }
        let phi = r23.atan2(r13);
        let sigma = phi + m[(2, 1)].atan2(-m[(2, 0)]);
        Self::new(phi, theta, wrap_pi(sigma))
    }
}

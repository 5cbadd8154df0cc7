//! The Agile Eye, a 3-RRR spherical parallel robot, in the conventions of
//! `docs/conventions.md` (after Bonev, Chablat & Wenger, ICRA 2006).
//!
//! * Base frame: the actuated axes are `u1 = e1, u2 = e2, u3 = e3`. Joint `i` turns
//!   `w_i = Rot(u_i, q_i) w_i0` with `w10 = e3, w20 = e1, w30 = e2`.
//! * Platform orientation `R` (platform to base); platform axes `v_i = R v_i'` with
//!   `v1' = e2, v2' = e3, v3' = e1`. All links span 90 deg, so closure is `w_i . v_i = 0`.
//! * Home: `q = 0`, `R = I`, T&T angles `(0, 0, 60 deg)`, working mode `+++`.
//! * Camera axis of symmetry: `(1,1,1)/sqrt 3` in the platform frame.
//! * T&T angles are taken in the frame `Q = [x_B y_B z_B]`, `z_B = (1,1,1)/sqrt3`,
//!   `x_B = (2,-1,-1)/sqrt6`, `y_B = (0,1,-1)/sqrt2`, with `R_TT = Q^T R Q Rz(sigma0)`.

pub mod dk;
pub mod ik;
pub mod jacobian;
pub mod singularity;

pub use dk::{direct_kinematics, direct_kinematics_in_mode, direct_kinematics_newton};
pub use ik::inverse_kinematics;
pub use jacobian::jacobian;

use crate::robot::{Joints, WorkingMode};
use crate::rotation::rot_z;
use crate::rotation_error::SymmetryAxis;
use crate::tilt_torsion::TiltTorsion;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::FRAC_PI_3;

/// The torsion offset `sigma0 = 60 deg` that puts home at T&T `(0, 0, 60 deg)`.
pub const SIGMA0: f64 = FRAC_PI_3;

/// The base (actuated) axes `u_i`.
pub fn base_axis(i: usize) -> Vector3<f64> {
    Vector3::ith(i, 1.0)
}

/// The platform axes in the base frame, `v_i = R v_i'`: the columns 2, 3, 1 of `R`.
#[inline]
pub fn platform_axes(r: &Rotation3<f64>) -> [Vector3<f64>; 3] {
    let m = r.matrix();
    [m.column(1).into_owned(), m.column(2).into_owned(), m.column(0).into_owned()]
}

/// The rotation whose platform axes are `v` (inverse of [`platform_axes`]).
#[inline]
pub fn rotation_from_platform_axes(v: &[Vector3<f64>; 3]) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[v[2], v[0], v[1]]))
}

/// The intermediate axis `w_i(q_i)`: `w1 = (0, -sin q1, cos q1)`, `w2 = (cos q2, 0, -sin q2)`,
/// `w3 = (-sin q3, cos q3, 0)`.
#[inline]
pub fn intermediate_axis(i: usize, q: f64) -> Vector3<f64> {
    let (s, c) = q.sin_cos();
    match i {
        0 => Vector3::new(0.0, -s, c),
        1 => Vector3::new(c, 0.0, -s),
        _ => Vector3::new(-s, c, 0.0),
    }
}

/// All three intermediate axes.
#[inline]
pub fn intermediate_axes(q: &Joints) -> [Vector3<f64>; 3] {
    [intermediate_axis(0, q[0]), intermediate_axis(1, q[1]), intermediate_axis(2, q[2])]
}

/// The joint angle that puts the intermediate axis of leg `i` along `w` (inverse of
/// [`intermediate_axis`]), in `(-pi, pi]`.
pub fn joint_from_intermediate_axis(i: usize, w: &Vector3<f64>) -> f64 {
    match i {
        0 => (-w.y).atan2(w.z),
        1 => (-w.z).atan2(w.x),
        _ => (-w.x).atan2(w.y),
    }
}

/// The base T&T frame `Q = [x_B y_B z_B]`.
pub fn tt_frame() -> Rotation3<f64> {
    // 1/sqrt2, 1/sqrt3, 1/sqrt6 and 2/sqrt6 (constants: no square roots per call).
    const S2: f64 = std::f64::consts::FRAC_1_SQRT_2;
    const S3: f64 = 0.577_350_269_189_625_8;
    const S6: f64 = 0.408_248_290_463_863_1;
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
        Vector3::new(2.0 * S6, -S6, -S6),
        Vector3::new(0.0, S2, -S2),
        Vector3::new(S3, S3, S3),
    ]))
}

/// The camera's axis of symmetry, `(1,1,1)/sqrt3` in the platform frame, with the frame
/// `Q` (whose x axis points toward `u1`) as its end-effector frame.
pub fn camera_axis() -> SymmetryAxis {
    SymmetryAxis::with_x_hint(Vector3::new(1.0, 1.0, 1.0), Vector3::new(2.0, -1.0, -1.0))
        .expect("constant, nonzero axis")
}

/// Platform orientation from T&T angles: `R = Q R_TT Rz(-sigma0) Q^T`.
///
/// ```
/// use rotacc::agile_eye::orientation_from_tt;
/// use rotacc::tilt_torsion::TiltTorsion;
/// use approx::assert_relative_eq;
/// let home = orientation_from_tt(TiltTorsion::from_degrees(0.0, 0.0, 60.0));
/// assert_relative_eq!(home, nalgebra::Rotation3::identity(), epsilon = 1e-15);
/// ```
pub fn orientation_from_tt(tt: TiltTorsion) -> Rotation3<f64> {
    let phi = tt.phi.sin_cos();
    orientation_from_parts(&tt_pixel_part(phi, tt.theta.sin_cos()), phi, (tt.sigma - SIGMA0).sin_cos())
}

/// The part of [`orientation_from_tt`] that does not depend on sigma, `Q Rz(phi) Ry(theta)`
/// ([`TiltTorsion::framed_part`] in the Agile Eye's frame).
fn tt_pixel_part(phi_sin_cos: (f64, f64), theta_sin_cos: (f64, f64)) -> Matrix3<f64> {
    TiltTorsion::framed_part(tt_frame().matrix(), phi_sin_cos, theta_sin_cos)
}

/// [`orientation_from_tt`] from its pixel part, `phi.sin_cos()` and `(sigma - sigma0).sin_cos()`
/// ([`TiltTorsion::framed_orientation`] in the Agile Eye's frame).
pub(crate) fn orientation_from_parts(
    part: &Matrix3<f64>,
    phi_sin_cos: (f64, f64),
    shifted_sigma_sin_cos: (f64, f64),
) -> Rotation3<f64> {
    TiltTorsion::framed_orientation(tt_frame().matrix(), part, phi_sin_cos, shifted_sigma_sin_cos)
}

/// T&T angles of a platform orientation: those of `R_TT = Q^T R Q Rz(sigma0)`.
pub fn tt_from_orientation(r: &Rotation3<f64>) -> TiltTorsion {
    let q = tt_frame();
    TiltTorsion::from_rotation(&(q.inverse() * r * q * rot_z(SIGMA0)))
}

/// `|u_i x v_i|` for each leg: zero where leg `i` is singular (`v_i = +-u_i`).
pub fn leg_sines(r: &Rotation3<f64>) -> [f64; 3] {
    let v = platform_axes(r);
    [0, 1, 2].map(|i| base_axis(i).cross(&v[i]).norm())
}

/// The working-mode signs `sign(w_i . (u_i x v_i))` of a configuration; `None` where some
/// leg is singular (a product of exactly zero).
pub fn working_mode_of(q: &Joints, r: &Rotation3<f64>) -> Option<WorkingMode> {
    let w = intermediate_axes(q);
    let v = platform_axes(r);
    WorkingMode::from_products([0, 1, 2].map(|i| w[i].dot(&base_axis(i).cross(&v[i]))))
}

/// The closure residuals `w_i . v_i`, zero for a consistent `(q, R)`.
pub fn closure_residuals(q: &Joints, r: &Rotation3<f64>) -> [f64; 3] {
    let w = intermediate_axes(q);
    let v = platform_axes(r);
    [0, 1, 2].map(|i| w[i].dot(&v[i]))
}

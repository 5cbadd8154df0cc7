//! Inverse kinematics: `w_i = eps_i (u_i x v_i) / |u_i x v_i|`, one solution per working mode.

use super::{base_axis, joint_from_intermediate_axis, platform_axes};
use crate::error::KinematicsError;
use crate::robot::{Joints, WorkingMode};
use nalgebra::{Rotation3, Vector3};

/// Below this `|u_i x v_i|` leg `i` is taken as serially singular: its joint angle is
/// undefined (any `w_i` normal to `u_i` closes the leg).
pub const LEG_SINGULAR_SINE: f64 = 1e-12;

/// The joint angles that put the platform at `r` in working mode `mode`, in `(-pi, pi]`.
///
/// ```
/// use rotacc::agile_eye::inverse_kinematics;
/// use rotacc::robot::WorkingMode;
/// use nalgebra::Rotation3;
/// let q = inverse_kinematics(&Rotation3::identity(), WorkingMode::HOME).unwrap();
/// assert_eq!(q, [0.0, 0.0, 0.0]);
/// ```
///
/// # Errors
/// [`KinematicsError::Singular`] where some `|u_i x v_i| < LEG_SINGULAR_SINE`.
pub fn inverse_kinematics(r: &Rotation3<f64>, mode: WorkingMode) -> Result<Joints, KinematicsError> {
    let (w, _) = intermediate_axes_closing(&platform_axes(r), &mode.signs())?;
    Ok([0, 1, 2].map(|i| joint_from_intermediate_axis(i, &w[i])))
}

/// The intermediate axes that close the legs on platform axes `v` in working mode `signs`:
/// `w_i = eps_i (u_i x v_i) / |u_i x v_i|`, with the smallest leg sine `min_i |u_i x v_i|`.
///
/// # Errors
/// [`KinematicsError::Singular`] where some `|u_i x v_i| < LEG_SINGULAR_SINE`.
#[inline]
pub fn intermediate_axes_closing(
    v: &[Vector3<f64>; 3],
    signs: &[f64; 3],
) -> Result<([Vector3<f64>; 3], f64), KinematicsError> {
    let (mut w, mut least) = ([Vector3::zeros(); 3], f64::INFINITY);
    for i in 0..3 {
        let n = base_axis(i).cross(&v[i]);
        let s = n.norm();
        if !(s >= LEG_SINGULAR_SINE) {
            return Err(KinematicsError::Singular(format!(
                "leg {} is serially singular (|u{0} x v{0}| = {s:.1e}), its joint angle is undefined",
                i + 1
            )));
        }
        w[i] = n * (signs[i] / s);
        least = least.min(s);
    }
    Ok((w, least))
}

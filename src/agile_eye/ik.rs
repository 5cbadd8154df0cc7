//! Inverse kinematics: `w_i = eps_i (u_i x v_i) / |u_i x v_i|`, one solution per working mode.

use super::{Joints, WorkingMode, base_axis, joint_from_intermediate_axis, platform_axes};
use crate::error::KinematicsError;
use nalgebra::Rotation3;

/// Below this `|u_i x v_i|` leg `i` is taken as serially singular: its joint angle is
/// undefined (any `w_i` normal to `u_i` closes the leg).
pub const LEG_SINGULAR_SINE: f64 = 1e-12;

/// The joint angles that put the platform at `r` in working mode `mode`, in `(-pi, pi]`.
///
/// ```
/// use rotacc::agile_eye::{inverse_kinematics, WorkingMode};
/// use nalgebra::Rotation3;
/// let q = inverse_kinematics(&Rotation3::identity(), WorkingMode::HOME).unwrap();
/// assert_eq!(q, [0.0, 0.0, 0.0]);
/// ```
///
/// # Errors
/// [`KinematicsError::Singular`] where some `|u_i x v_i| < LEG_SINGULAR_SINE`.
pub fn inverse_kinematics(r: &Rotation3<f64>, mode: WorkingMode) -> Result<Joints, KinematicsError> {
    let v = platform_axes(r);
    let mut q = [0.0; 3];
    for i in 0..3 {
        let n = base_axis(i).cross(&v[i]);
        let s = n.norm();
        if !(s >= LEG_SINGULAR_SINE) {
            return Err(KinematicsError::Singular(format!(
                "leg {} is serially singular (|u{0} x v{0}| = {s:.1e}), its joint angle is undefined",
                i + 1
            )));
        }
        q[i] = joint_from_intermediate_axis(i, &(n * (mode.sign(i) / s)));
    }
    Ok(q)
}

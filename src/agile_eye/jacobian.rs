//! The velocity relation `A omega = B qdot` and the distance to singularity.
//!
//! Differentiating `w_i . v_i = 0` with `dw_i/dt = qdot_i u_i x w_i` and
//! `dv_i/dt = omega x v_i` gives `(w_i x v_i) . omega = ((u_i x w_i) . v_i) qdot_i`:
//! rows `A_i = (w_i x v_i)^T`, `B = diag((u_i x w_i) . v_i)`. Type 1 singularities are
//! `det B = 0`, Type 2 `det A = 0`; on the Agile Eye both occur only where some
//! `v_i = +-u_i`.

use super::{base_axis, intermediate_axes, platform_axes};
use crate::robot::{Jacobian, Joints};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// The rows `A_i = w_i x v_i` of `A`, at intermediate axes `w` and platform axes `v`.
#[inline]
pub fn a_rows(w: &[Vector3<f64>; 3], v: &[Vector3<f64>; 3]) -> [Vector3<f64>; 3] {
    [0, 1, 2].map(|i| w[i].cross(&v[i]))
}

/// `A`, rows `A_i = (w_i x v_i)^T`, at intermediate axes `w` and platform axes `v`.
#[inline]
pub fn a_matrix(w: &[Vector3<f64>; 3], v: &[Vector3<f64>; 3]) -> Matrix3<f64> {
    Matrix3::from_rows(&a_rows(w, v).map(|row| row.transpose()))
}

/// The diagonal of `B`, `B_ii = (u_i x w_i) . v_i`, at intermediate axes `w` and platform
/// axes `v`.
#[inline]
pub fn b_diagonal(w: &[Vector3<f64>; 3], v: &[Vector3<f64>; 3]) -> Vector3<f64> {
    Vector3::from_fn(|i, _| base_axis(i).cross(&w[i]).dot(&v[i]))
}

/// At joints `q` and platform orientation `r` (assumed to close the loops).
pub fn jacobian(q: &Joints, r: &Rotation3<f64>) -> Jacobian {
    let w = intermediate_axes(q);
    let v = platform_axes(r);
    Jacobian { a: a_matrix(&w, &v), b: b_diagonal(&w, &v) }
}

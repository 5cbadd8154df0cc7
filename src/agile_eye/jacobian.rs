//! The velocity relation `A omega = B qdot` and the distance to singularity.
//!
//! Differentiating `w_i . v_i = 0` with `dw_i/dt = qdot_i u_i x w_i` and
//! `dv_i/dt = omega x v_i` gives `(w_i x v_i) . omega = ((u_i x w_i) . v_i) qdot_i`:
//! rows `A_i = (w_i x v_i)^T`, `B = diag((u_i x w_i) . v_i)`. Type 1 singularities are
//! `det B = 0`, Type 2 `det A = 0`; on the Agile Eye both occur only where some
//! `v_i = +-u_i`.

use super::{Joints, base_axis, intermediate_axes, platform_axes};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// `A` and `B` at a configuration `(q, R)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian {
    /// Rows `(w_i x v_i)^T`.
    pub a: Matrix3<f64>,
    /// The diagonal of `B`, `(u_i x w_i) . v_i`.
    pub b: Vector3<f64>,
}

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

impl Jacobian {
    /// At joints `q` and platform orientation `r` (assumed to close the loops).
    pub fn new(q: &Joints, r: &Rotation3<f64>) -> Self {
        let w = intermediate_axes(q);
        let v = platform_axes(r);
        Jacobian { a: a_matrix(&w, &v), b: b_diagonal(&w, &v) }
    }

    /// `det A` (zero at Type 2 singularities).
    pub fn det_a(&self) -> f64 {
        self.a.determinant()
    }

    /// `det B` (zero at Type 1 singularities).
    pub fn det_b(&self) -> f64 {
        self.b.product()
    }

    /// `J = A^-1 B`, with `omega = J qdot`; `None` at a Type 2 singularity.
    pub fn joint_to_angular_velocity(&self) -> Option<Matrix3<f64>> {
        self.a.try_inverse().map(|ai| ai * Matrix3::from_diagonal(&self.b))
    }

    /// Inverse condition number of `J^-1 = B^-1 A` (1 isotropic, 0 singular): the
    /// ratio of its smallest to largest singular value; 0 where `B` or `A` is singular.
    pub fn inverse_condition(&self) -> f64 {
        if self.b.iter().any(|&b| b == 0.0) {
            return 0.0;
        }
        let j_inv = Matrix3::from_diagonal(&self.b.map(|b| 1.0 / b)) * self.a;
        let sv = j_inv.singular_values();
        let (min, max) = (sv.min(), sv.max());
        if max > 0.0 { min / max } else { 0.0 }
    }
}

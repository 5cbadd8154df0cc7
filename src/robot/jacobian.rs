//! The velocity relation `A omega = B qdot` of a spherical 3-RRR robot and the distance to
//! singularity.
//!
//! Differentiating the closure `w_i . v_i = cos alpha2_i` with `dw_i/dt = qdot_i u_i x w_i` and
//! `dv_i/dt = omega x v_i` gives `(w_i x v_i) . omega = ((u_i x w_i) . v_i) qdot_i`: rows
//! `A_i = (w_i x v_i)^T`, `B = diag((u_i x w_i) . v_i)`. Type 1 (serial) singularities are
//! `det B = 0`, Type 2 (parallel) ones `det A = 0`.

use nalgebra::{Matrix3, Vector3};

/// `A` and `B` at a configuration `(q, R)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian {
    /// Rows `(w_i x v_i)^T`.
    pub a: Matrix3<f64>,
    /// The diagonal of `B`, `(u_i x w_i) . v_i`.
    pub b: Vector3<f64>,
}

impl Jacobian {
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

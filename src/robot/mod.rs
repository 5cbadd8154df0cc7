//! Spherical 3-RRR robots of any geometry (docs/conventions.md, "Any spherical 3-RRR
//! robot"): the Agile Eye is one preset among others.
//!
//! * All joint axes pass through the centre. Leg `i` has its actuated base axis `u_i`, its
//!   intermediate axis `w_i` and its platform axis `v_i = R v_i'` (`v_i'` in the platform
//!   frame, `R` platform to base). Joint `i` turns `w_i = Rot(u_i, q_i) w0_i`, positive about
//!   `u_i`; `w0_i` is the intermediate axis at `q_i = 0`.
//! * Link angles: proximal `alpha1_i = angle(u_i, w_i)`, distal `alpha2_i = angle(w_i, v_i)`;
//!   closure `w_i . v_i = cos alpha2_i`.
//! * Home is `q = 0` with `R = I`: the file's vectors close every leg there.
//! * Working mode: the signs of `w_i . (u_i x v_i)`, labelled as for the Agile Eye.
//! * T&T angles are taken in the base frame `Q = [x_B y_B z_B]`, `z_B` the end-effector's
//!   axis of symmetry at home: `R = Q R_TT(phi, theta, sigma) Rz(-sigma0) Q^T`, so that home
//!   is T&T `(0, 0, sigma0)`.

pub mod dk;
pub mod file;
pub mod ik;
pub mod jacobian;
pub mod mode;
pub mod presets;
pub mod report;
pub mod singularity;

pub use jacobian::Jacobian;
pub use mode::WorkingMode;

use crate::rotation::rot_z;
use crate::tilt_torsion::TiltTorsion;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Actuated joint angles `(q1, q2, q3)`, radians.
pub type Joints = [f64; 3];

/// One solution of the direct kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AssemblyMode {
    /// Platform orientation (platform to base).
    pub rotation: Rotation3<f64>,
    /// The working mode it lies in; `None` if some leg is exactly singular.
    pub mode: Option<WorkingMode>,
}

/// One leg: unit axes at home and its two link angles (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// Actuated base axis, base frame.
    pub u: Vector3<f64>,
    /// Intermediate axis at `q_i = 0`, base frame.
    pub w0: Vector3<f64>,
    /// Platform axis, platform frame.
    pub v_platform: Vector3<f64>,
    /// `angle(u, w0)`.
    pub alpha1: f64,
    /// `angle(w0, v_platform)`, the distal link: closure `w . v = cos alpha2`.
    pub alpha2: f64,
}

impl Leg {
    /// The leg with these unit axes, its link angles read off them.
    pub fn from_axes(u: Vector3<f64>, w0: Vector3<f64>, v_platform: Vector3<f64>) -> Self {
        Leg { u, w0, v_platform, alpha1: angle_between(&u, &w0), alpha2: angle_between(&w0, &v_platform) }
    }

    /// `w(q) = Rot(u, q) w0 = cos q w0_perp + sin q (u x w0) + (u . w0) u`, with
    /// `w0_perp = w0 - (u . w0) u` (Rodrigues).
    #[inline]
    pub fn intermediate_axis(&self, q: f64) -> Vector3<f64> {
        let (s, c) = q.sin_cos();
        let along = self.u.dot(&self.w0);
        (self.w0 - self.u * along) * c + self.u.cross(&self.w0) * s + self.u * along
    }
}

impl Leg {
    /// The closure on the platform axis `v` (base frame) as `A cos q + B sin q = C`
    /// ([`ik::LegIk::coefficients`]).
    #[inline]
    pub fn closure_coefficients(&self, v: &Vector3<f64>) -> (f64, f64, f64) {
        ik::LegIk::of(self).coefficients(v)
    }
}

/// The angle between two unit vectors, accurate at every angle: `atan2(|a x b|, a . b)`.
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// A spherical 3-RRR robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    pub name: String,
    /// Where the design comes from, as the file says.
    pub source: Option<String>,
    pub legs: [Leg; 3],
    /// The end-effector's axis of symmetry, platform frame, unit.
    pub axis_platform: Vector3<f64>,
    /// The T&T base frame `Q`, columns `x_B, y_B, z_B` in base coordinates.
    pub tt_frame: Rotation3<f64>,
    /// The torsion of home, radians.
    pub sigma0: f64,
    /// FNV-1a (64 bits) of the robot file's text, as the summary and the recording state it.
    pub fingerprint: u64,
}

impl Robot {
    /// The intermediate axes at joints `q`.
    #[inline]
    pub fn intermediate_axes(&self, q: &Joints) -> [Vector3<f64>; 3] {
        std::array::from_fn(|i| self.legs[i].intermediate_axis(q[i]))
    }

    /// The platform axes in the base frame, `v_i = R v_i'`.
    #[inline]
    pub fn platform_axes(&self, r: &Rotation3<f64>) -> [Vector3<f64>; 3] {
        std::array::from_fn(|i| r * self.legs[i].v_platform)
    }

    /// Platform orientation from T&T angles: `R = Q R_TT Rz(-sigma0) Q^T`, through the parts the
    /// sweep's pixels share ([`TiltTorsion::framed_orientation`]), to the same bits.
    pub fn orientation_from_tt(&self, tt: TiltTorsion) -> Rotation3<f64> {
        let (q, phi) = (self.tt_frame.matrix(), tt.phi.sin_cos());
        let part = TiltTorsion::framed_part(q, phi, tt.theta.sin_cos());
        TiltTorsion::framed_orientation(q, &part, phi, (tt.sigma - self.sigma0).sin_cos())
    }

    /// T&T angles of a platform orientation: those of `R_TT = Q^T R Q Rz(sigma0)`.
    pub fn tt_from_orientation(&self, r: &Rotation3<f64>) -> TiltTorsion {
        TiltTorsion::from_rotation(&(self.tt_frame.inverse() * r * self.tt_frame * rot_z(self.sigma0)))
    }

    /// The products `w_i . (u_i x v_i)` whose signs are the working mode.
    pub fn mode_products(&self, w: &[Vector3<f64>; 3], v: &[Vector3<f64>; 3]) -> [f64; 3] {
        std::array::from_fn(|i| w[i].dot(&self.legs[i].u.cross(&v[i])))
    }

    /// The working mode of a configuration; `None` where some leg is exactly singular.
    pub fn working_mode_of(&self, q: &Joints, r: &Rotation3<f64>) -> Option<WorkingMode> {
        WorkingMode::from_products(self.mode_products(&self.intermediate_axes(q), &self.platform_axes(r)))
    }

    /// The closure residuals `w_i . v_i - cos alpha2_i`, zero for a consistent `(q, R)`.
    pub fn closure_residuals(&self, q: &Joints, r: &Rotation3<f64>) -> [f64; 3] {
        let (w, v) = (self.intermediate_axes(q), self.platform_axes(r));
        std::array::from_fn(|i| w[i].dot(&v[i]) - self.legs[i].alpha2.cos())
    }

    /// `A omega = B qdot` at `(q, R)`: differentiating `w_i . v_i = cos alpha2_i` gives rows
    /// `A_i = (w_i x v_i)^T` and `B_ii = (u_i x w_i) . v_i`, as for the Agile Eye.
    pub fn jacobian(&self, q: &Joints, r: &Rotation3<f64>) -> Jacobian {
        let (w, v) = (self.intermediate_axes(q), self.platform_axes(r));
        let rows = std::array::from_fn::<_, 3, _>(|i| w[i].cross(&v[i]).transpose());
        Jacobian { a: Matrix3::from_rows(&rows), b: Vector3::from_fn(|i, _| self.legs[i].u.cross(&w[i]).dot(&v[i])) }
    }

    /// `|u_i x v_i|` for each leg at orientation `r`.
    pub fn leg_sines(&self, r: &Rotation3<f64>) -> [f64; 3] {
        let v = self.platform_axes(r);
        std::array::from_fn(|i| self.legs[i].u.cross(&v[i]).norm())
    }

    /// The working mode of home (`q = 0`, `R = I`); `None` where a leg is singular there.
    pub fn home_mode(&self) -> Option<WorkingMode> {
        self.working_mode_of(&[0.0; 3], &Rotation3::identity())
    }

    /// The end-effector's axis of symmetry at orientation `r`, base frame.
    pub fn axis_at(&self, r: &Rotation3<f64>) -> Vector3<f64> {
        r * self.axis_platform
    }
}

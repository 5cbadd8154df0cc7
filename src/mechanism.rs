//! A robot as every computation uses it: its geometry ([`Robot`], plain data) and the
//! kinematics that serve it, behind one interface.
//!
//! The kinematics are chosen once, in [`Mechanism::new`]: the Agile Eye's closed forms
//! (`crate::agile_eye`: IK, DK in its four assembly modes, the singularity curves) for the
//! exact Agile Eye geometry, the general spherical 3-RRR kinematics (`crate::robot`: IK by the
//! leg closures, DK by Newton's method and by reduction to one angle) for every other robot.
//! Both answer the same questions; nothing outside this file asks which one it has.
//!
//! An enum over the two kinds rather than a trait object: each question is one `match`, which
//! the sweep's inner loop inlines, and a third kind of mechanism is a new variant whose every
//! missing answer the compiler lists.

use crate::agile_eye;
use crate::agile_eye::singularity::SingularityCurve;
use crate::error::KinematicsError;
use crate::robot::{AssemblyMode, Jacobian, Joints, Robot, WorkingMode};
use crate::sweep::nominal::{NoNominal, Nominal, RobotConstants};
use crate::tilt_torsion::TiltTorsion;
use nalgebra::{Rotation3, Vector3};
use std::sync::Arc;

/// A robot with its kinematics.
#[derive(Clone, Debug, PartialEq)]
pub struct Mechanism {
    robot: Arc<Robot>,
    kinematics: Kinematics,
}

/// Which kinematics answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kinematics {
    /// The Agile Eye's closed forms, with its constants (`agile_eye::tt_frame`, `SIGMA0`, the
    /// camera axis) in place of the file's roundings of them.
    ClosedForm,
    /// Any spherical 3-RRR robot, from its geometry.
    General,
}

/// The closed form's axis of symmetry, `(1,1,1)/sqrt 3` of the platform.
static CAMERA_AXIS: std::sync::LazyLock<Vector3<f64>> =
    std::sync::LazyLock::new(|| agile_eye::camera_axis().axis().into_inner());

impl Mechanism {
    /// `robot` with the kinematics that serve it: the one place where they are chosen.
    pub fn new(robot: impl Into<Arc<Robot>>) -> Self {
        let robot = robot.into();
        let kinematics = if is_agile_eye(&robot) { Kinematics::ClosedForm } else { Kinematics::General };
        Mechanism { robot, kinematics }
    }

    /// The Agile Eye preset, through its closed forms.
    pub fn agile_eye() -> &'static Mechanism {
        static EYE: std::sync::OnceLock<Mechanism> = std::sync::OnceLock::new();
        EYE.get_or_init(|| Mechanism::new(crate::robot::presets::agile_eye().clone()))
    }

    /// Its geometry.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Its name, as its file gives it.
    pub fn name(&self) -> &str {
        &self.robot.name
    }

    /// Whether its kinematics are in closed form, with its three-fold symmetry: the analyses
    /// that rest on them (`--compare`, the symmetry checks of `--mode all`) need it, and its
    /// certified pixels cost a fraction of another robot's.
    pub fn closed_form(&self) -> bool {
        self.kinematics == Kinematics::ClosedForm
    }

    /// Whether every orientation has a configuration (every leg closes on any platform axis).
    pub fn reaches_every_orientation(&self) -> bool {
        self.closed_form()
    }

    /// Its singularity curves in T&T space, where they are known in closed form; elsewhere
    /// they are traced slice by slice (`crate::robot::singularity`).
    pub fn singularity_curves(&self) -> Option<[SingularityCurve; 6]> {
        self.closed_form().then(SingularityCurve::all)
    }

    /// The T&T base frame `Q`.
    pub fn tt_frame(&self) -> Rotation3<f64> {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::tt_frame(),
            Kinematics::General => self.robot.tt_frame,
        }
    }

    /// The torsion of home, radians.
    pub fn sigma0(&self) -> f64 {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::SIGMA0,
            Kinematics::General => self.robot.sigma0,
        }
    }

    /// The end-effector's axis of symmetry, platform frame, unit.
    pub fn axis_platform(&self) -> Vector3<f64> {
        match self.kinematics {
            Kinematics::ClosedForm => *CAMERA_AXIS,
            Kinematics::General => self.robot.axis_platform,
        }
    }

    /// The axis of symmetry at orientation `r`, base frame.
    pub fn axis_at(&self, r: &Rotation3<f64>) -> Vector3<f64> {
        r * self.axis_platform()
    }

    /// Platform orientation from T&T angles, `R = Q R_TT Rz(-sigma0) Q^T`.
    pub fn orientation_from_tt(&self, tt: TiltTorsion) -> Rotation3<f64> {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::orientation_from_tt(tt),
            Kinematics::General => self.robot.orientation_from_tt(tt),
        }
    }

    /// T&T angles of a platform orientation.
    pub fn tt_from_orientation(&self, r: &Rotation3<f64>) -> TiltTorsion {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::tt_from_orientation(r),
            Kinematics::General => self.robot.tt_from_orientation(r),
        }
    }

    /// The actuated axes `u_i`, base frame.
    pub fn base_axes(&self) -> [Vector3<f64>; 3] {
        match self.kinematics {
            Kinematics::ClosedForm => [0, 1, 2].map(agile_eye::base_axis),
            Kinematics::General => self.robot.legs.map(|leg| leg.u),
        }
    }

    /// The intermediate axes `w_i` at joints `q`.
    pub fn intermediate_axes(&self, q: &Joints) -> [Vector3<f64>; 3] {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::intermediate_axes(q),
            Kinematics::General => self.robot.intermediate_axes(q),
        }
    }

    /// The platform axes `v_i = R v_i'`, base frame, leg by leg.
    pub fn platform_axes(&self, r: &Rotation3<f64>) -> [Vector3<f64>; 3] {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::platform_axes(r),
            Kinematics::General => self.robot.platform_axes(r),
        }
    }

    /// `|u_i x v_i|` for each leg at orientation `r`: zero where leg `i` is serially singular
    /// whatever its joint.
    pub fn leg_sines(&self, r: &Rotation3<f64>) -> [f64; 3] {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::leg_sines(r),
            Kinematics::General => self.robot.leg_sines(r),
        }
    }

    /// The inverse kinematics in working mode `mode`.
    ///
    /// # Errors
    /// Where some leg cannot close on its platform axis, or is serially singular there.
    pub fn inverse_kinematics(&self, r: &Rotation3<f64>, mode: WorkingMode) -> Result<Joints, KinematicsError> {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::inverse_kinematics(r, mode),
            Kinematics::General => crate::robot::ik::inverse_kinematics(&self.robot, r, mode),
        }
    }

    /// Every assembly mode of joints `q`, each with its working mode: those in a working mode
    /// (the closed form's four), and for the general kinematics also the solutions with every
    /// leg singular (`v_i = +-u_i`, no working mode) where the closure admits them.
    ///
    /// # Errors
    /// Where the direct kinematics degenerates (a singularity) or the joints are not finite.
    pub fn assembly_modes(&self, q: &Joints) -> Result<Vec<AssemblyMode>, KinematicsError> {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::direct_kinematics(q).map(|s| s.to_vec()),
            Kinematics::General => crate::robot::dk::assembly_modes(&self.robot, q),
        }
    }

    /// The direct kinematics of joints `q` in working mode `mode`, on the branch through
    /// `near` (a nearby configuration's orientation, in that mode).
    ///
    /// # Errors
    /// Where it degenerates, or has no solution in `mode` near `near`.
    pub fn direct_kinematics_near(
        &self,
        q: &Joints,
        mode: WorkingMode,
        near: &Rotation3<f64>,
    ) -> Result<Rotation3<f64>, KinematicsError> {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::direct_kinematics_in_mode(q, mode),
            Kinematics::General => crate::robot::dk::newton(&self.robot, q, near),
        }
    }

    /// `A` and `B` of `A omega = B qdot` at `(q, R)`.
    pub fn jacobian(&self, q: &Joints, r: &Rotation3<f64>) -> Jacobian {
        match self.kinematics {
            Kinematics::ClosedForm => agile_eye::jacobian(q, r),
            Kinematics::General => self.robot.jacobian(q, r),
        }
    }

    /// What every nominal pose of this mechanism shares, computed once (for a sweep's slice).
    pub fn nominals(&self) -> Nominals<'_> {
        let constants = match self.kinematics {
            Kinematics::ClosedForm => None,
            Kinematics::General => Some(RobotConstants::of(&self.robot)),
        };
        Nominals { mechanism: self, constants }
    }

    /// The nominal pose `r0` in working mode `signs`, prepared for the error pair of the
    /// joint errors within `eps` (radians).
    ///
    /// # Errors
    /// [`NoNominal`] where a leg cannot reach its platform axis or is serially singular.
    pub fn nominal(&self, r0: &Rotation3<f64>, eps: f64, signs: [f64; 3]) -> Result<Nominal, NoNominal> {
        self.nominals().at(r0, eps, signs)
    }
}

impl From<Robot> for Mechanism {
    fn from(robot: Robot) -> Self {
        Mechanism::new(robot)
    }
}

/// A mechanism's nominal poses, with what they share computed once.
pub struct Nominals<'a> {
    mechanism: &'a Mechanism,
    /// The general kinematics' legs and closure (`None` for the closed form).
    constants: Option<RobotConstants>,
}

impl Nominals<'_> {
    /// [`Mechanism::nominal`].
    #[inline]
    pub fn at(&self, r0: &Rotation3<f64>, eps: f64, signs: [f64; 3]) -> Result<Nominal, NoNominal> {
        match &self.constants {
            None => Nominal::new(r0, eps, signs, &CAMERA_AXIS),
            Some(constants) => Nominal::of_constants(&self.mechanism.robot, constants, r0, eps, signs),
        }
    }
}

/// Whether `robot` is the Agile Eye of `crate::agile_eye` (to 1e-14 in every vector and
/// 1e-14 rad in sigma0), whose closed forms then apply.
fn is_agile_eye(robot: &Robot) -> bool {
    let eye = crate::robot::presets::agile_eye();
    let close = |a: &Vector3<f64>, b: &Vector3<f64>| (a - b).amax() <= 1e-14;
    robot
        .legs
        .iter()
        .zip(&eye.legs)
        .all(|(a, b)| close(&a.u, &b.u) && close(&a.w0, &b.w0) && close(&a.v_platform, &b.v_platform))
        && close(&robot.axis_platform, &eye.axis_platform)
        && (robot.tt_frame.matrix() - eye.tt_frame.matrix()).amax() <= 1e-14
        && (robot.sigma0 - eye.sigma0).abs() <= 1e-14
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::presets;

    #[test]
    fn the_closed_form_serves_the_agile_eye_alone() {
        assert!(Mechanism::new(presets::agile_eye().clone()).closed_form());
        for name in ["orbita3d", "bai-2009"] {
            assert!(!Mechanism::new(presets::preset(name).unwrap()).closed_form(), "{name}");
        }
        // The Agile Eye turned by a rotation of its base is the same robot, not the closed form's frames.
        let mut turned = presets::agile_eye().clone();
        let q = Rotation3::from_euler_angles(0.3, -0.2, 0.1);
        for leg in &mut turned.legs {
            (leg.u, leg.w0) = (q * leg.u, q * leg.w0);
        }
        turned.tt_frame = q * turned.tt_frame;
        assert!(!Mechanism::new(turned).closed_form());
    }

    #[test]
    fn both_kinematics_agree_on_the_agile_eye() {
        // The general kinematics of the Agile Eye's own geometry answer as its closed forms.
        let eye = Mechanism::new(presets::agile_eye().clone());
        let general = Mechanism { kinematics: Kinematics::General, ..eye.clone() };
        assert_eq!(eye.axis_platform(), general.axis_platform(), "the file's axis is the camera's, to the bit");
        for (k, tt) in [(10.0, 30.0, 0.0), (-70.0, 80.0, 120.0), (150.0, 5.0, 45.0)].into_iter().enumerate() {
            let tt = TiltTorsion::from_degrees(tt.0, tt.1, tt.2);
            let r = eye.orientation_from_tt(tt);
            assert!((r.matrix() - general.orientation_from_tt(tt).matrix()).amax() < 1e-14);
            let mode = WorkingMode::all()[k];
            let q = eye.inverse_kinematics(&r, mode).unwrap();
            let q_general = general.inverse_kinematics(&r, mode).unwrap();
            assert!((0..3).all(|i| (q[i] - q_general[i]).abs() < 1e-12), "{q:?} against {q_general:?}");
            let near = general.direct_kinematics_near(&q, mode, &r).unwrap();
            assert!((eye.direct_kinematics_near(&q, mode, &r).unwrap().matrix() - near.matrix()).amax() < 1e-12);
            let (a, b) = (eye.jacobian(&q, &r), general.jacobian(&q, &r));
            assert!((a.a - b.a).amax() < 1e-12 && (a.b - b.b).amax() < 1e-12);
            let modes = |m: &Mechanism| {
                let mut s: Vec<_> = m.assembly_modes(&q).unwrap().iter().filter_map(|a| a.mode).collect();
                s.sort();
                s
            };
            assert_eq!(modes(&eye), modes(&general));
        }
    }
}

//! A nominal pose prepared for evaluating the error pair of perturbed poses: the one place
//! where every method solves the direct kinematics of a sample and measures it.

use crate::agile_eye::dk::{outside_mode, solve_platform_axes};
use crate::agile_eye::ik::intermediate_axes_closing;
use crate::agile_eye::{base_axis, platform_axes};
use nalgebra::{Rotation3, Vector3};

/// A nominal pose prepared for fast evaluation of the error pair of perturbed poses.
#[derive(Clone, Copy, Debug)]
pub struct Nominal {
    /// Joint-error half-width, radians.
    pub eps: f64,
    /// Working-mode signs `eps_i`.
    pub signs: [f64; 3],
    /// Nominal platform axes `v_i` (base frame).
    pub(crate) v0: [Vector3<f64>; 3],
    /// `d0 x v0_i`, so that the twist `(sum_i v0_i x v_i) . d0 = sum_i v_i . (d0 x v0_i)`.
    pub(crate) g: [Vector3<f64>; 3],
    /// Nominal axis of symmetry in the base frame, `d0 = R0 a`.
    pub(crate) d0: Vector3<f64>,
    /// The axis of symmetry in the platform frame, reordered to the platform axes:
    /// `R a = a_x v3 + a_y v1 + a_z v2`.
    pub(crate) a: [f64; 3],
    /// Nominal intermediate axes `w0_i = eps_i (u_i x v0_i) / |u_i x v0_i|` (the IK's) and
    /// `u_i x w0_i`: turning joint `i` by `d` gives `w_i = cos d w0_i + sin d (u_i x w0_i)`.
    pub(crate) w0: [Vector3<f64>; 3],
    pub(crate) uw0: [Vector3<f64>; 3],
    /// The smallest leg product `eps_i w0_i . (u_i x v0_i)` at the nominal (`|u_i x v0_i|` for
    /// the Agile Eye): the IK's sensitivity to the rounding of the nominal is its inverse.
    pub(crate) leg_product: f64,
    /// For a robot other than the Agile Eye, what its own DK needs (and then `w0` is the
    /// nominal intermediate axis's part normal to `u_i`, `v0` the columns of `R0` ordered as
    /// the Agile Eye's platform axes, `(R0 e2, R0 e3, R0 e1)`, so that the measures are
    /// computed as for it).
    pub(crate) general: Option<GeneralLegs>,
}

/// A robot's geometry as a nominal pose of it needs it: its DK by Newton's method from the
/// nominal orientation (`crate::robot::dk`), on the closure `w_i . (R v_i') = cos alpha2_i`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GeneralLegs {
    /// The actuated axes `u_i`.
    pub(crate) u: [Vector3<f64>; 3],
    /// `(u_i . w_i) u_i`, the part of each intermediate axis along `u_i`, which a joint turn
    /// leaves.
    pub(crate) along: [Vector3<f64>; 3],
    /// The closure equations.
    pub(crate) closure: crate::robot::dk::Closure,
    /// The nominal orientation, Newton's start.
    pub(crate) r0: Rotation3<f64>,
    /// The inverse of the closure's Jacobian at the nominal (rows `v0_i x w0_i`), for the
    /// first steps (the chord method: every sample of a small box lies within its reach).
    chord: Option<nalgebra::Matrix3<f64>>,
}

impl GeneralLegs {
    /// The smallest leg product `eps_i w_i . (u_i x R v_i')` at intermediate axes `w` and
    /// orientation `r`, in the working mode of `signs`.
    #[inline]
    pub(crate) fn min_product(&self, signs: &[f64; 3], w: &[Vector3<f64>; 3], r: &Rotation3<f64>) -> f64 {
        (0..3)
            .map(|i| signs[i] * w[i].dot(&self.u[i].cross(&(r * self.closure.v_platform[i]))))
            .fold(f64::INFINITY, f64::min)
    }

    /// The DK at intermediate axes `w` by Newton's method from the nominal orientation, the
    /// nominal's Jacobian for the first steps and each sample's own after; `None` where it
    /// does not converge.
    #[inline(always)]
    fn solve_from_nominal(&self, w: &[Vector3<f64>; 3]) -> Option<Rotation3<f64>> {
        let chord = self.chord.as_ref().map(|inverse| (inverse, CHORD_STEPS));
        let r = self.closure.solve(w, &self.r0, chord, NEWTON_STEPS, NEWTON_TOLERANCE)?;
        // One step past the tolerance: the chord step shrinks the error by a factor of about
        // eps, so the solution is then exact to rounding, as the Agile Eye's closed form.
        Some(self.closure.step(w, &r, self.chord.as_ref()))
    }
}

/// Newton steps a sample's DK may take before it counts as singular.
const NEWTON_STEPS: usize = 16;
/// Of them, the first steps with the nominal's Jacobian (see [`GeneralLegs::chord`]).
const CHORD_STEPS: usize = 4;
/// The largest change of any entry of the platform's orientation between two solutions of a
/// continuation one step apart: the branch moves by less over a step that it follows, while
/// another assembly mode of the working mode lies farther away.
const MAX_TURN: f64 = 0.05;
/// Halvings of a segment the continuation may make before it gives up.
const FOLLOW_HALVINGS: i32 = 16;
/// Closure residuals below this end Newton's method (`crate::robot::dk::NEWTON_TOLERANCE`).
const NEWTON_TOLERANCE: f64 = crate::robot::dk::NEWTON_TOLERANCE;

/// What every nominal of a robot shares: its legs' constants for the IK and its closure
/// equations, computed once per slice (they cost six cosines).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RobotConstants {
    legs: [crate::robot::ik::LegIk; 3],
    closure: crate::robot::dk::Closure,
}

impl RobotConstants {
    pub(crate) fn of(robot: &crate::robot::Robot) -> Self {
        RobotConstants {
            legs: robot.legs.map(|leg| crate::robot::ik::LegIk::of(&leg)),
            closure: crate::robot::dk::Closure::of(robot),
        }
    }
}

/// Why a robot's orientation has no nominal pose in a working mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoNominal {
    /// Some leg cannot reach its platform axis at any joint angle.
    Unreachable,
    /// Some leg is serially singular there (its joint angle is undefined).
    Singular,
}

/// The measures of a pose against the nominal, as every method computes them. Tilt:
/// `tan(alpha/2) = |d0 x d1| / (1 + d0 . d1)`. Torsion: the relative rotation's quaternion
/// scaled by `4w` is `(1 + tr, sum_i v0_i x v_i)` in the base frame, and its twist about `d0`
/// gives `tan(beta/2) = |t| / (1 + tr)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PoseMeasures {
    /// `1 + tr(R0^T R)`.
    pub one_plus_trace: f64,
    /// The scaled twist `t = (sum_i v0_i x v_i) . d0`.
    pub twist: f64,
    /// The axis of symmetry `d1 = R a`.
    pub d1: Vector3<f64>,
    /// `|d0 x d1|^2 = sin^2 alpha`.
    pub sin2_alpha: f64,
    /// `1 + d0 . d1 = 1 + cos alpha`.
    pub one_plus_cos: f64,
}

impl PoseMeasures {
    /// `tan^2(alpha/2)`.
    #[inline(always)]
    pub fn tan2_half_alpha(&self) -> f64 {
        self.sin2_alpha / (self.one_plus_cos * self.one_plus_cos)
    }

    /// `tan^2(beta/2)`.
    #[inline(always)]
    pub fn tan2_half_beta(&self) -> f64 {
        self.twist * self.twist / (self.one_plus_trace * self.one_plus_trace)
    }
}

/// Whether a sample's DK solution counts, with its measures `m` and smallest leg product (or
/// sine) `min_sine`: within 120 deg of the nominal (`1 + tr >= 1`) and at least
/// [`SAMPLE_SINGULAR_SINE`] from a leg singularity, neither of them NaN.
#[inline(always)]
fn admissible(m: &PoseMeasures, min_sine: f64) -> bool {
    m.one_plus_trace >= 1.0 && min_sine >= SAMPLE_SINGULAR_SINE
}

/// An angle from the square of the tangent of its half, `2 atan(sqrt(t2))`.
#[inline(always)]
pub(crate) fn angle_of_tan2_half(t2: f64) -> f64 {
    2.0 * t2.sqrt().atan()
}

/// A perturbed pose the sweep must not give a number for: the direct kinematics
/// degenerates, leaves the nominal's working mode (a singularity was crossed), or lands
/// more than 120 deg away (another assembly mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LeftAssemblyMode;

/// Below this `min |u_i x v_i|` at a sample the pixel counts as singular.
pub const SAMPLE_SINGULAR_SINE: f64 = 1e-9;

/// A sample proves that its box holds a singularity where the closed form puts it outside
/// the nominal's working mode with every leg at least this far from singular, and the
/// closed form's conditioning (`OutsideMode::conditioning`) at least
/// [`WITNESS_CONDITIONING`]: the computed axes, and with them the products
/// `w_i . (u_i x v_i)`, then err by about `1e-15 / 1e-6`, three orders of magnitude below
/// the products, so their signs, and the working modes of the four solutions, are certain.
pub const WITNESS_SINE: f64 = 1e-6;
pub const WITNESS_CONDITIONING: f64 = 1e-6;

impl Nominal {
    /// Prepares the nominal pose `r0` in working mode `signs`, with the unit axis of symmetry
    /// `axis` in the platform frame. Its intermediate axes are the inverse kinematics',
    /// `w0_i = eps_i (u_i x v0_i) / |u_i x v0_i|`; [`NoNominal::Singular`] where a leg is serially singular
    /// (`|u_i x v0_i| < LEG_SINGULAR_SINE`, where the IK is undefined).
    pub fn new(r0: &Rotation3<f64>, eps: f64, signs: [f64; 3], axis: &Vector3<f64>) -> Result<Self, NoNominal> {
        let v0 = platform_axes(r0);
        let d0 = r0 * axis;
        let g = v0.map(|v| d0.cross(&v));
        let (w0, leg_product) = intermediate_axes_closing(&v0, &signs).map_err(|_| NoNominal::Singular)?;
        let uw0 = std::array::from_fn(|i| base_axis(i).cross(&w0[i]));
        Ok(Nominal { eps, signs, v0, g, d0, a: [axis.y, axis.z, axis.x], w0, uw0, leg_product, general: None })
    }

    /// The nominal pose `r0` of `robot` in working mode `signs` (its IK's joints), through
    /// `robot`'s own kinematics: [`crate::robot::ik`] for the nominal, Newton's method from
    /// `r0` for every sample.
    pub fn of_robot(
        robot: &crate::robot::Robot,
        r0: &Rotation3<f64>,
        eps: f64,
        signs: [f64; 3],
    ) -> Result<Self, NoNominal> {
        Self::of_constants(robot, &RobotConstants::of(robot), r0, eps, signs)
    }

    /// [`Nominal::of_robot`] with the robot's constants computed once (`constants`, of `robot`).
    pub(crate) fn of_constants(
        robot: &crate::robot::Robot,
        constants: &RobotConstants,
        r0: &Rotation3<f64>,
        eps: f64,
        signs: [f64; 3],
    ) -> Result<Self, NoNominal> {
        let mode = crate::robot::WorkingMode::from_products(signs).expect("signs of +-1");
        let closure = constants.closure;
        let v: [Vector3<f64>; 3] = std::array::from_fn(|i| r0 * closure.v_platform[i]);
        let w = crate::robot::ik::inverse_axes_of(&constants.legs, &v, mode).map_err(|e| match e {
            crate::error::KinematicsError::Unreachable(_) => NoNominal::Unreachable,
            _ => NoNominal::Singular,
        })?;
        // The columns of R0, ordered as the Agile Eye's platform axes.
        let v0 = platform_axes(r0);
        let axis = robot.axis_platform;
        let d0 = r0 * axis;
        let g = v0.map(|v| d0.cross(&v));
        let legs = &robot.legs;
        let along: [Vector3<f64>; 3] = std::array::from_fn(|i| legs[i].u * legs[i].u.dot(&w[i]));
        let general = GeneralLegs {
            u: std::array::from_fn(|i| legs[i].u),
            along,
            closure,
            r0: *r0,
            chord: closure.at(r0, &w).1.try_inverse(),
        };
        Ok(Nominal {
            eps,
            signs,
            v0,
            g,
            d0,
            a: [axis.y, axis.z, axis.x],
            w0: std::array::from_fn(|i| w[i] - along[i]),
            uw0: std::array::from_fn(|i| legs[i].u.cross(&w[i])),
            leg_product: general.min_product(&signs, &w, r0),
            general: Some(general),
        })
    }

    /// The intermediate axis of leg `i` with its joint turned from the nominal by an offset
    /// `d` given as `d.sin_cos()`: `cos d w0_i + sin d (u_i x w0_i)` (plus the part along `u_i`
    /// for a robot whose intermediate axes are not normal to its actuated ones). Every method
    /// computes perturbed axes through this, so that at a common offset they see the same bits.
    #[inline(always)]
    pub fn axis(&self, i: usize, (sin, cos): (f64, f64)) -> Vector3<f64> {
        match &self.general {
            None => self.w0[i] * cos + self.uw0[i] * sin,
            Some(g) => self.w0[i] * cos + self.uw0[i] * sin + g.along[i],
        }
    }

    /// The three intermediate axes at joint offsets `dq`.
    pub fn axes(&self, dq: &[f64; 3]) -> [Vector3<f64>; 3] {
        [0, 1, 2].map(|i| self.axis(i, dq[i].sin_cos()))
    }

    /// The DK in the nominal's working mode at the perturbed intermediate axes `w`, with its
    /// measures; [`LeftAssemblyMode`] where the sample is degenerate, lands more than 120 deg
    /// from the nominal (`1 + tr = 2 + 2 cos(angle)` below 1) or within
    /// [`SAMPLE_SINGULAR_SINE`] of a leg singularity. Every method evaluates samples through
    /// this, so that they agree to the bit and call the same pixels singular (but for the
    /// grid of a robot other than the Agile Eye, which solves by continuation,
    /// [`Nominal::solve_near`], with the same checks, to rounding).
    #[inline(always)]
    pub(crate) fn solve(&self, w: &[Vector3<f64>; 3]) -> Result<([Vector3<f64>; 3], PoseMeasures), LeftAssemblyMode> {
        let (v, min_sine) = match &self.general {
            None => solve_platform_axes(w, &self.signs).ok_or(LeftAssemblyMode)?,
            Some(g) => self.solve_general(g, w)?,
        };
        let m = self.measures(&v);
        if !admissible(&m, min_sine) {
            return Err(LeftAssemblyMode);
        }
        Ok((v, m))
    }

    /// A robot's DK by Newton's method from the nominal orientation: the columns of `R`
    /// ordered as the Agile Eye's platform axes, and the smallest leg product
    /// `eps_i w_i . (u_i x R v_i')`. Not proven to be the branch continuous from the nominal
    /// (the samples of `grid` and `corners` prove nothing between them).
    #[inline(never)]
    fn solve_general(
        &self,
        g: &GeneralLegs,
        w: &[Vector3<f64>; 3],
    ) -> Result<([Vector3<f64>; 3], f64), LeftAssemblyMode> {
        let r = g.solve_from_nominal(w).ok_or(LeftAssemblyMode)?;
        Ok((platform_axes(&r), g.min_product(&self.signs, w, &r)))
    }

    /// [`Nominal::solve`] for a robot other than the Agile Eye (`g`, this nominal's) at joint
    /// offsets `to` (intermediate axes `w`), on the branch through `from`, the offsets of a
    /// sample whose solution `last` is on it: Newton's method from each of `starts` in turn
    /// (predictions of the solution near `last`), a solution kept where it lies within
    /// [`MAX_TURN`] of `last`; else the branch followed from `from` ([`Nominal::follow`]).
    #[inline]
    pub(crate) fn solve_near(
        &self,
        g: &GeneralLegs,
        (from, last): ([f64; 3], &Rotation3<f64>),
        (to, w): ([f64; 3], &[Vector3<f64>; 3]),
        starts: &[Rotation3<f64>],
    ) -> Result<(Rotation3<f64>, PoseMeasures), LeftAssemblyMode> {
        for start in starts {
            let solved = g.closure.solve_continued(w, start, NEWTON_STEPS, NEWTON_TOLERANCE);
            if let Some(found) = solved.and_then(|r| self.accepted(g, w, last, r)) {
                return Ok(found);
            }
        }
        self.follow(g, from, last, to)
    }

    /// The solution `r` at intermediate axes `w` with its measures, where it is admissible (see
    /// [`Nominal::solve`]) and within [`MAX_TURN`] of `last`, a solution on the branch nearby.
    #[inline]
    fn accepted(
        &self,
        g: &GeneralLegs,
        w: &[Vector3<f64>; 3],
        last: &Rotation3<f64>,
        r: Rotation3<f64>,
    ) -> Option<(Rotation3<f64>, PoseMeasures)> {
        let m = self.measures(&platform_axes(&r));
        let near = (r.matrix() - last.matrix()).amax() <= MAX_TURN;
        (near && admissible(&m, g.min_product(&self.signs, w, &r))).then_some((r, m))
    }

    /// The branch at joint offsets `to`, followed from `from` where its solution is `last`:
    /// along the segment, each step's solution by Newton's method from the last one, kept where
    /// it lies within [`MAX_TURN`] of it and is admissible, the step halved where it does not
    /// (down to [`FOLLOW_HALVINGS`] halvings of the segment) and doubled after a success.
    /// [`LeftAssemblyMode`] where the branch cannot be followed so (a singularity on the way).
    pub(crate) fn follow(
        &self,
        g: &GeneralLegs,
        from: [f64; 3],
        last: &Rotation3<f64>,
        to: [f64; 3],
    ) -> Result<(Rotation3<f64>, PoseMeasures), LeftAssemblyMode> {
        let smallest = 0.5f64.powi(FOLLOW_HALVINGS);
        let (mut t, mut h, mut r) = (0.0, 1.0f64, (*last, self.measures(&platform_axes(last))));
        while t < 1.0 {
            let next = (t + h).min(1.0);
            let at: [f64; 3] = std::array::from_fn(|i| from[i] + next * (to[i] - from[i]));
            let w = self.axes(&at);
            let solved = g.closure.solve_continued(&w, &r.0, NEWTON_STEPS, NEWTON_TOLERANCE);
            match solved.and_then(|s| self.accepted(g, &w, &r.0, s)) {
                Some(found) => (t, h, r) = (next, h * 2.0, found),
                None if h > smallest => h /= 2.0,
                None => return Err(LeftAssemblyMode),
            }
        }
        Ok(r)
    }

    /// The measures of the pose with platform axes `v` (see [`PoseMeasures`]).
    #[inline(always)]
    pub(crate) fn measures(&self, v: &[Vector3<f64>; 3]) -> PoseMeasures {
        let one_plus_trace = 1.0 + self.v0[0].dot(&v[0]) + self.v0[1].dot(&v[1]) + self.v0[2].dot(&v[2]);
        let twist = self.g[0].dot(&v[0]) + self.g[1].dot(&v[1]) + self.g[2].dot(&v[2]);
        let d1 = v[0] * self.a[0] + v[1] * self.a[1] + v[2] * self.a[2];
        let sin2_alpha = self.d0.cross(&d1).norm_squared();
        PoseMeasures { one_plus_trace, twist, d1, sin2_alpha, one_plus_cos: 1.0 + self.d0.dot(&d1) }
    }

    /// `(tan^2(alpha/2), tan^2(beta/2))` at the perturbed intermediate axes `w`, both
    /// monotone in the pair.
    #[inline(always)]
    pub fn half_tangents_sq(&self, w: &[Vector3<f64>; 3]) -> Result<(f64, f64), LeftAssemblyMode> {
        let (_, m) = self.solve(w)?;
        Ok((m.tan2_half_alpha(), m.tan2_half_beta()))
    }

    /// The error pair (radians) at joint offsets `dq` (radians).
    pub fn error_at(&self, dq: &[f64; 3]) -> Result<(f64, f64), LeftAssemblyMode> {
        let (a2, b2) = self.half_tangents_sq(&self.axes(dq))?;
        Ok((angle_of_tan2_half(a2), angle_of_tan2_half(b2)))
    }

    /// Whether the intermediate axes `w` (of joint offsets of the box) prove that the box holds
    /// a singularity: the DK has no solution there in the nominal's working mode, with the
    /// margins of [`WITNESS_SINE`] and [`WITNESS_CONDITIONING`]. Along the segment of joint
    /// offsets from the nominal to them, the DK's branch continuous from the nominal would
    /// otherwise stay in that mode (its products `w_i . (u_i x v_i)` change sign only through a
    /// leg singularity) and reach a solution there (it can be continued wherever `A` is
    /// regular): so it meets a singularity on the way.
    pub(crate) fn crosses_singularity(&self, w: &[Vector3<f64>; 3]) -> bool {
        outside_mode(w, &self.signs)
            .is_some_and(|o| o.leg_sine >= WITNESS_SINE && o.conditioning >= WITNESS_CONDITIONING)
    }

    /// The part of `x` normal to the nominal axis of symmetry, `x - d0 (d0 . x)`: for the
    /// axis `d1`, a vector of length `sin alpha`.
    #[inline(always)]
    pub(crate) fn normal_part(&self, x: &Vector3<f64>) -> Vector3<f64> {
        x - self.d0 * self.d0.dot(x)
    }
}

//! Direct kinematics of a general spherical 3-RRR robot: every assembly mode, and Newton's
//! method from a given orientation.
//!
//! **All assembly modes, by a one-parameter reduction.** Take the two legs `a`, `b` whose
//! platform axes are the least parallel, and the third `c`. The axis `v_a` lies on the cone
//! `v . w_a = cos alpha2_a`, `v_a(t) = cos alpha2_a w_a + sin alpha2_a (cos t e + sin t f)`
//! (`e`, `f` normal to `w_a`). Given `v_a`, the axis `v_b` lies on that leg's cone and makes
//! the platform's angle with `v_a` (`v_a . v_b = v_a' . v_b'`): the two circles meet in
//! `v_b = x w_b + y v_a +- z (w_b x v_a)` (two branches, real where the circles meet). Both
//! axes fix `R`, and leg `c` leaves one equation in `t`,
//! `f(t) = (R(t) v_c') . w_c - cos alpha2_c = 0`. Its roots on both branches are the assembly
//! modes (at most eight, the degree of the polynomial of Gosselin, Sefrioui & Richard,
//! J. Mech. Design 116, 1994). They are bracketed on [`SAMPLES`] values of `t` per branch,
//! across the branches where they join, and at the local minima of `|f|` (a double or a
//! close pair of roots), bisected, then polished by Newton's method on the three closure
//! equations; tests check the set against Newton's method from many random starts.
//!
//! **Newton's method** on `r_i(R) = (R v_i') . w_i - cos alpha2_i` with the update
//! `R <- exp([delta]x) R`: `d r_i / d delta = (v_i x w_i) . delta`, rows `-A_i`, regular away
//! from the parallel singularity (`det A = 0`).

use super::Robot;
use super::{AssemblyMode, Joints, WorkingMode};
use crate::error::KinematicsError;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::TAU;

/// Values of the parameter per branch at which the roots are bracketed.
pub const SAMPLES: usize = 1440;
/// Newton's method stops once every closure residual is below this.
pub const NEWTON_TOLERANCE: f64 = 1e-14;
/// Solutions whose matrices differ by less than this in every entry are one (about the
/// rotation angle between them, in radians).
const SAME_SOLUTION: f64 = 1e-7;
/// A leg product `w_i . (u_i x v_i)` below this gives the solution no working mode.
pub const MODE_PRODUCT_FLOOR: f64 = 1e-10;

/// The closure equations of a robot, `r_i(R) = (R v_i') . w_i - cos alpha2_i`: what every
/// solve of its DK (here, the sweep's samples, the certified method's branch) runs on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closure {
    /// The platform axes `v_i'`, platform frame.
    pub v_platform: [Vector3<f64>; 3],
    pub cos_alpha2: [f64; 3],
}

impl Closure {
    pub fn of(robot: &Robot) -> Self {
        Closure {
            v_platform: std::array::from_fn(|i| robot.legs[i].v_platform),
            cos_alpha2: std::array::from_fn(|i| robot.legs[i].alpha2.cos()),
        }
    }

    /// The residuals at `(R, w)` and their derivative in the update `R <- exp([delta]x) R`,
    /// rows `(v_i x w_i)^T`.
    #[inline]
    pub fn at(&self, r: &Rotation3<f64>, w: &[Vector3<f64>; 3]) -> (Vector3<f64>, Matrix3<f64>) {
        let v = self.platform(r);
        (self.residual(&v, w), rows(&v, w))
    }

    /// The platform axes `v_i = R v_i'`.
    #[inline(always)]
    fn platform(&self, r: &Rotation3<f64>) -> [Vector3<f64>; 3] {
        std::array::from_fn(|i| r * self.v_platform[i])
    }

    /// The residuals `v_i . w_i - cos alpha2_i`.
    #[inline(always)]
    fn residual(&self, v: &[Vector3<f64>; 3], w: &[Vector3<f64>; 3]) -> Vector3<f64> {
        Vector3::from_fn(|i, _| v[i].dot(&w[i]) - self.cos_alpha2[i])
    }

    /// The update from `r` at `w` with `residual` there: `-inverse residual` for a given
    /// inverse of the derivative (the chord method), else the current derivative's solve;
    /// `None` where that is singular.
    #[inline(always)]
    fn update(
        v: &[Vector3<f64>; 3],
        w: &[Vector3<f64>; 3],
        residual: &Vector3<f64>,
        inverse: Option<&Matrix3<f64>>,
    ) -> Option<Vector3<f64>> {
        match inverse {
            Some(inverse) => Some(-(inverse * residual)),
            None => rows(v, w).lu().solve(&-residual),
        }
    }

    /// One step of Newton's method at `w` from `r`, with `inverse` for the derivative's
    /// inverse where given (the chord method) and the current derivative's otherwise (no step
    /// where that is singular).
    #[inline]
    pub fn step(&self, w: &[Vector3<f64>; 3], r: &Rotation3<f64>, inverse: Option<&Matrix3<f64>>) -> Rotation3<f64> {
        let v = self.platform(r);
        let delta = Self::update(&v, w, &self.residual(&v, w), inverse).unwrap_or_else(Vector3::zeros);
        turned(&delta, r)
    }

    /// Newton's method at `w` from `start`, until every residual is at most `tolerance`,
    /// within `steps` steps: the first `chord.1` with the fixed matrix `chord.0` (an inverse of
    /// the derivative near the solution: the chord method), the others with the current
    /// derivative. `None` where it does not converge or a step is singular.
    #[inline]
    pub fn solve(
        &self,
        w: &[Vector3<f64>; 3],
        start: &Rotation3<f64>,
        chord: Option<(&Matrix3<f64>, usize)>,
        steps: usize,
        tolerance: f64,
    ) -> Option<Rotation3<f64>> {
        let mut r = *start;
        for step in 0..steps {
            let v = self.platform(&r);
            let residual = self.residual(&v, w);
            if residual.amax() <= tolerance {
                return Some(r);
            }
            let inverse = chord.filter(|&(_, n)| step < n).map(|(inverse, _)| inverse);
            let delta = Self::update(&v, w, &residual, inverse)?;
            if !delta.iter().all(|d| d.is_finite()) {
                return None;
            }
            r = turned(&delta, &r);
        }
        None
    }

    /// Newton's method at `w` from `start`, a close prediction of the solution (a
    /// continuation's), with each step's own derivative solved by Cramer's rule. It ends with
    /// the step taken from residuals at most `tolerance`, or with a step shorter than
    /// [`EXACT_STEP`]: Newton's error after a step is of the order of the step's square, so
    /// either leaves the solution exact to rounding. `None` where it does not converge within
    /// `steps` steps or a derivative is singular.
    #[inline]
    pub fn solve_continued(
        &self,
        w: &[Vector3<f64>; 3],
        start: &Rotation3<f64>,
        steps: usize,
        tolerance: f64,
    ) -> Option<Rotation3<f64>> {
        let mut r = *start;
        for _ in 0..steps {
            let v = self.platform(&r);
            let residual = self.residual(&v, w);
            let delta = cramer(&row_vectors(&v, w), &-residual)?;
            r = turned(&delta, &r);
            if residual.amax() <= tolerance || delta.norm_squared() <= EXACT_STEP * EXACT_STEP {
                return Some(r);
            }
        }
        None
    }
}

/// A Newton step shorter than this (radians) leaves an error of the order of its square
/// times the derivative's conditioning: below rounding.
const EXACT_STEP: f64 = 1e-12;

/// The solution `x` of `A x = b`, `A` with rows `a[i]`, by Cramer's rule:
/// `x = (b_0 (a_1 x a_2) + b_1 (a_2 x a_0) + b_2 (a_0 x a_1)) / det A`; `None` where that is
/// not finite (`A` singular).
#[inline(always)]
fn cramer(a: &[Vector3<f64>; 3], b: &Vector3<f64>) -> Option<Vector3<f64>> {
    let c = [a[1].cross(&a[2]), a[2].cross(&a[0]), a[0].cross(&a[1])];
    let det = a[0].dot(&c[0]);
    let x = (c[0] * b[0] + c[1] * b[1] + c[2] * b[2]) / det;
    x.iter().all(|x| x.is_finite()).then_some(x)
}

/// `exp([delta]x)` by Rodrigues' formula, `I + a [delta]x + b [delta]x^2` with
/// `a = sin t / t`, `b = (1 - cos t) / t^2`, `t = |delta|`: below `t = 2^-7` (every step near a
/// solution) from their series to `t^6`, whose truncation is below `t^8 / 9! < 1e-22`, with no
/// square root or library call; beyond, as [`Rotation3::new`].
#[inline(always)]
fn exp(delta: &Vector3<f64>) -> Rotation3<f64> {
    let t2 = delta.norm_squared();
    if !(t2 <= SMALL_STEP * SMALL_STEP) {
        return Rotation3::new(*delta);
    }
    let a = 1.0 + t2 * (-1.0 / 6.0 + t2 * (1.0 / 120.0 - t2 / 5040.0));
    let b = 0.5 + t2 * (-1.0 / 24.0 + t2 * (1.0 / 720.0 - t2 / 40320.0));
    let k = delta.cross_matrix();
    Rotation3::from_matrix_unchecked(Matrix3::identity() + k * a + k * k * b)
}

/// `exp([delta]x) r`, the update of Newton's method. Below `|delta| = ` [`TINY_STEP`] (the
/// last steps of every solve), `r + [delta]x r`: the terms dropped from `exp`, at most
/// `|delta|^2 / 2 < 4.4e-19` in each entry, are below 0.4 % of half an ulp of 1.
#[inline(always)]
fn turned(delta: &Vector3<f64>, r: &Rotation3<f64>) -> Rotation3<f64> {
    if delta.norm_squared() <= TINY_STEP * TINY_STEP {
        let m = r.matrix();
        let column = |k: usize| m.column(k) + delta.cross(&m.column(k));
        return Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[column(0), column(1), column(2)]));
    }
    exp(delta) * r
}

/// The largest step [`turned`] takes to first order: `2^-30` rad.
const TINY_STEP: f64 = 9.313225746154785e-10;

/// The largest step [`exp`] takes from its series: `2^-7` rad.
const SMALL_STEP: f64 = 0.0078125;

/// The closure's derivative in the update `R <- exp([delta]x) R`: rows `(v_i x w_i)^T`.
#[inline(always)]
fn rows(v: &[Vector3<f64>; 3], w: &[Vector3<f64>; 3]) -> Matrix3<f64> {
    Matrix3::from_rows(&std::array::from_fn::<_, 3, _>(|i| v[i].cross(&w[i]).transpose()))
}

/// The rows of [`rows`] as vectors, `v_i x w_i`, for Cramer's rule.
#[inline(always)]
fn row_vectors(v: &[Vector3<f64>; 3], w: &[Vector3<f64>; 3]) -> [Vector3<f64>; 3] {
    std::array::from_fn(|i| v[i].cross(&w[i]))
}

/// Newton's method on the closure equations of `robot` at joints `q`, from `start`.
///
/// # Errors
/// [`KinematicsError::NoConvergence`] where it does not reach [`NEWTON_TOLERANCE`] within 60
/// steps (a parallel singularity on the way, or no solution near `start`).
pub fn newton(robot: &Robot, q: &Joints, start: &Rotation3<f64>) -> Result<Rotation3<f64>, KinematicsError> {
    let w = robot.intermediate_axes(q);
    newton_on_axes(robot, &w, start)
}

/// [`newton`] at the intermediate axes `w` (at most 60 steps).
pub fn newton_on_axes(
    robot: &Robot,
    w: &[Vector3<f64>; 3],
    start: &Rotation3<f64>,
) -> Result<Rotation3<f64>, KinematicsError> {
    // Orthonormal to rounding: the updates keep it so, and the residuals alone would not.
    let start = Rotation3::from_matrix(start.matrix());
    Closure::of(robot).solve(w, &start, None, 60, NEWTON_TOLERANCE).ok_or_else(|| {
        KinematicsError::NoConvergence(
            "direct kinematics (Newton) did not converge: no solution near the start, or a parallel singularity on the way"
                .into(),
        )
    })
}

/// The reduction to one parameter at given intermediate axes.
struct Reduction<'a> {
    robot: &'a Robot,
    w: [Vector3<f64>; 3],
    /// Legs `a`, `b` (the cone leg and the circle leg) and `c` (the residual's).
    legs: [usize; 3],
    /// `[v_a' v_b' v_a' x v_b']^-1`, so that `R = [v_a v_b v_a x v_b]` times it.
    frame: Matrix3<f64>,
    /// `v_a' . v_b'`.
    k: f64,
    /// A basis normal to `w_a`.
    e: Vector3<f64>,
    f: Vector3<f64>,
}

impl<'a> Reduction<'a> {
    fn new(robot: &'a Robot, w: [Vector3<f64>; 3]) -> Self {
        let v: [Vector3<f64>; 3] = std::array::from_fn(|i| robot.legs[i].v_platform);
        let legs = [[0, 1, 2], [0, 2, 1], [1, 2, 0]]
            .into_iter()
            .max_by(|x, y| v[x[0]].cross(&v[x[1]]).norm().total_cmp(&v[y[0]].cross(&v[y[1]]).norm()))
            .expect("three pairs");
        let [a, b, _] = legs;
        let frame = Matrix3::from_columns(&[v[a], v[b], v[a].cross(&v[b])])
            .try_inverse()
            .expect("legs with distinct platform axes");
        let e = crate::rotation::least_aligned_axis(&w[a]);
        let e = w[a].cross(&Vector3::ith(e, 1.0)).normalize();
        let f = w[a].cross(&e);
        Reduction { robot, w, legs, frame, k: v[a].dot(&v[b]), e, f }
    }

    /// `v_a(t)`.
    fn cone_axis(&self, t: f64) -> Vector3<f64> {
        let (s, c) = t.sin_cos();
        let a2 = self.robot.legs[self.legs[0]].alpha2;
        self.w[self.legs[0]] * a2.cos() + (self.e * c + self.f * s) * a2.sin()
    }

    /// `1 - |x w_b + y v_a|^2` (the circles meet where it is not negative) and the rotation
    /// on branch `branch` (`+-1`) with the residual of leg `c`, clamping the first at zero.
    fn at(&self, t: f64, branch: f64) -> Option<(f64, Rotation3<f64>, f64)> {
        let [_, b, c] = self.legs;
        let va = self.cone_axis(t);
        let wb = self.w[b];
        let g = wb.dot(&va);
        let d = 1.0 - g * g;
        if !(d > 1e-24) {
            return None;
        }
        let cb = self.robot.legs[b].alpha2.cos();
        let (x, y) = ((cb - g * self.k) / d, (self.k - g * cb) / d);
        let p = wb * x + va * y;
        let rest = 1.0 - p.norm_squared();
        let z = (rest.max(0.0) / d).sqrt();
        let vb = p + wb.cross(&va) * (branch * z);
        let m = Matrix3::from_columns(&[va, vb, va.cross(&vb)]) * self.frame;
        let r = Rotation3::from_matrix_unchecked(m);
        let residual = (r * self.robot.legs[c].v_platform).dot(&self.w[c]) - self.robot.legs[c].alpha2.cos();
        Some((rest, r, residual))
    }

    /// The residual on `branch` at `t`, where the circles meet.
    fn residual(&self, t: f64, branch: f64) -> Option<f64> {
        self.at(t, branch).filter(|x| x.0 >= 0.0).map(|x| x.2)
    }

    /// Bisects `[lo, hi]`, whose residuals on `branch` have opposite signs (the ends may be
    /// where the branches join: residuals there are the clamped ones).
    fn bisect(&self, mut lo: f64, mut hi: f64, branch: f64) -> Option<Rotation3<f64>> {
        let value = |t: f64| self.at(t, branch).map(|x| x.2);
        let mut f_lo = value(lo)?;
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            let f_mid = value(mid)?;
            if (f_mid < 0.0) == (f_lo < 0.0) {
                (lo, f_lo) = (mid, f_mid);
            } else {
                hi = mid;
            }
        }
        self.at(0.5 * (lo + hi), branch).map(|x| x.1)
    }

    /// The parameter in `[valid, invalid]` where the circles stop meeting.
    fn junction(&self, mut valid: f64, mut invalid: f64) -> f64 {
        for _ in 0..80 {
            let mid = 0.5 * (valid + invalid);
            if self.at(mid, 1.0).is_some_and(|x| x.0 >= 0.0) {
                valid = mid;
            } else {
                invalid = mid;
            }
        }
        valid
    }

    /// Starting rotations, one near each root of the residual.
    fn candidates(&self) -> Vec<Rotation3<f64>> {
        let t = |k: usize| TAU * (k % SAMPLES) as f64 / SAMPLES as f64;
        let mut out = Vec::new();
        for branch in [1.0, -1.0] {
            let values: Vec<Option<f64>> = (0..SAMPLES).map(|k| self.residual(t(k), branch)).collect();
            for k in 0..SAMPLES {
                let (lo, hi) = (t(k), if k + 1 == SAMPLES { TAU } else { t(k + 1) });
                match (values[k], values[(k + 1) % SAMPLES]) {
                    (Some(f0), Some(f1)) => {
                        if f0 == 0.0 {
                            out.extend(self.at(lo, branch).map(|x| x.1));
                        } else if (f0 < 0.0) != (f1 < 0.0) {
                            out.extend(self.bisect(lo, hi, branch));
                        }
                        // A local minimum of |f| without a sign change: a double root or
                        // two roots closer than a step; Newton's method decides.
                        let prev = values[(k + SAMPLES - 1) % SAMPLES];
                        if let Some(p) = prev
                            && f0.abs() < p.abs()
                            && f0.abs() < f1.abs()
                            && (p < 0.0) == (f0 < 0.0)
                            && (f1 < 0.0) == (f0 < 0.0)
                        {
                            out.extend(self.at(lo, branch).map(|x| x.1));
                        }
                    }
                    // The branches join between the samples: a sign change between the
                    // sample and the junction, on either branch, holds a root.
                    (Some(f0), None) | (None, Some(f0)) => {
                        let (valid, invalid) = if values[k].is_some() { (lo, hi) } else { (hi, lo) };
                        let j = self.junction(valid, invalid);
                        if let Some(fj) = self.at(j, branch).map(|x| x.2)
                            && (fj < 0.0) != (f0 < 0.0)
                        {
                            out.extend(self.bisect(valid, j, branch));
                        }
                        out.extend(self.at(j, branch).map(|x| x.1));
                    }
                    (None, None) => {}
                }
            }
        }
        out
    }
}

/// Every assembly mode of `robot` at joints `q`: the solutions of the closure equations,
/// each with its working mode (`None` where a leg product is below [`MODE_PRODUCT_FLOOR`]),
/// ordered by mode label (those without one last) and then by rotation.
///
/// # Errors
/// [`KinematicsError::Unreachable`] where the joints close no configuration.
pub fn assembly_modes(robot: &Robot, q: &Joints) -> Result<Vec<AssemblyMode>, KinematicsError> {
    if !q.iter().all(|x| x.is_finite()) {
        return Err(KinematicsError::NonFinite("joint angles"));
    }
    let w = robot.intermediate_axes(q);
    let reduction = Reduction::new(robot, w);
    let mut found: Vec<Rotation3<f64>> = Vec::new();
    for start in reduction.candidates() {
        let Ok(r) = newton_on_axes(robot, &w, &start) else { continue };
        if !found.iter().any(|s| (s.matrix() - r.matrix()).amax() < SAME_SOLUTION) {
            found.push(r);
        }
    }
    if found.is_empty() {
        return Err(KinematicsError::Unreachable("no configuration closes the three legs at these joints".into()));
    }
    let mut modes: Vec<AssemblyMode> = found
        .into_iter()
        .map(|rotation| {
            let products = robot.mode_products(&w, &robot.platform_axes(&rotation));
            let mode = if products.iter().all(|p| p.abs() >= MODE_PRODUCT_FLOOR) {
                WorkingMode::from_products(products)
            } else {
                None
            };
            AssemblyMode { rotation, mode }
        })
        .collect();
    modes.sort_by(|x, y| {
        let key = |m: &AssemblyMode| m.mode.map_or(String::from("~"), |m| m.to_string());
        key(x).cmp(&key(y)).then_with(|| {
            let (a, b) = (x.rotation.matrix(), y.rotation.matrix());
            a.iter().zip(b.iter()).map(|(p, q)| p.total_cmp(q)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
        })
    });
    Ok(modes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_exponential_is_rodrigues_to_rounding() {
        // Across the switch to the library and down to tiny steps, along several axes.
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            let t = SMALL_STEP * 2.0 * (0.93f64).powi(k);
            let axis = Vector3::new((k as f64).sin(), (1.7 * k as f64).cos(), 0.3).normalize();
            let (ours, library) = (exp(&(axis * t)), Rotation3::new(axis * t));
            worst = worst.max((ours.matrix() - library.matrix()).amax());
            assert!((ours.matrix().transpose() * ours.matrix() - Matrix3::identity()).amax() < 4.0 * f64::EPSILON);
        }
        assert!(worst < 4.0 * f64::EPSILON, "{worst:e}");
    }
}

//! Maximising alpha and beta over the joint-error box of one nominal pose: the swappable
//! piece of the sweep ([`Maximizer`]), with the paper's grid and the box's corners.

use crate::agile_eye::dk::solve_platform_axes;
use crate::agile_eye::ik::intermediate_axes_closing;
use crate::agile_eye::{base_axis, platform_axes};
use crate::rotation_error::HalfTangents;
use nalgebra::{Rotation3, Vector3};

/// Where in the box `[-eps, eps]^3` a maximum was reached, by the number of joint offsets
/// at an end of their interval: 3 corner, 2 edge, 1 face, 0 inside.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BoxLocation {
    /// All three joints at an end.
    Corner,
    /// Two joints at an end.
    Edge,
    /// One joint at an end.
    Face,
    /// No joint at an end.
    Inside,
}

impl BoxLocation {
    /// From the number of joint offsets at an end of their interval.
    pub fn from_ends(at_end: usize) -> Self {
        match at_end {
            3 => BoxLocation::Corner,
            2 => BoxLocation::Edge,
            1 => BoxLocation::Face,
            _ => BoxLocation::Inside,
        }
    }

    /// `"corner"`, `"edge"`, `"face"`, `"inside"`.
    pub fn name(self) -> &'static str {
        match self {
            BoxLocation::Corner => "corner",
            BoxLocation::Edge => "edge",
            BoxLocation::Face => "face",
            BoxLocation::Inside => "inside",
        }
    }

    /// All four, in order.
    pub const ALL: [BoxLocation; 4] = [BoxLocation::Corner, BoxLocation::Edge, BoxLocation::Face, BoxLocation::Inside];
}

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
    pub t: f64,
    /// The axis of symmetry `d1 = R a`, `|d0 x d1|^2` and `1 + d0 . d1`.
    pub d1: Vector3<f64>,
    pub sin2: f64,
    pub cos1: f64,
}

impl PoseMeasures {
    /// `tan^2(alpha/2)`.
    #[inline(always)]
    pub fn tan2_half_alpha(&self) -> f64 {
        self.sin2 / (self.cos1 * self.cos1)
    }

    /// `tan^2(beta/2)`.
    #[inline(always)]
    pub fn tan2_half_beta(&self) -> f64 {
        self.t * self.t / (self.one_plus_trace * self.one_plus_trace)
    }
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

impl Nominal {
    /// Prepares the nominal pose `r0` in working mode `signs`, with the unit axis of symmetry
    /// `axis` in the platform frame. Its intermediate axes are the inverse kinematics',
    /// `w0_i = eps_i (u_i x v0_i) / |u_i x v0_i|`; `None` where a leg is serially singular
    /// (`|u_i x v0_i| < LEG_SINGULAR_SINE`, where the IK is undefined).
    pub fn new(r0: &Rotation3<f64>, eps: f64, signs: [f64; 3], axis: &Vector3<f64>) -> Option<Self> {
        let v0 = platform_axes(r0);
        let d0 = r0 * axis;
        let g = v0.map(|v| d0.cross(&v));
        let w0 = intermediate_axes_closing(&v0, &signs).ok()?;
        let uw0 = std::array::from_fn(|i| base_axis(i).cross(&w0[i]));
        Some(Nominal { eps, signs, v0, g, d0, a: [axis.y, axis.z, axis.x], w0, uw0 })
    }

    /// The intermediate axis of leg `i` with its joint turned from the nominal by an offset
    /// `d` given as `d.sin_cos()`. Every method computes perturbed axes through this, so that
    /// at a common offset they see the same bits.
    #[inline(always)]
    pub fn axis(&self, i: usize, (sin, cos): (f64, f64)) -> Vector3<f64> {
        self.w0[i] * cos + self.uw0[i] * sin
    }

    /// The three intermediate axes at joint offsets `dq`.
    pub fn axes(&self, dq: &[f64; 3]) -> [Vector3<f64>; 3] {
        [0, 1, 2].map(|i| self.axis(i, dq[i].sin_cos()))
    }

    /// The DK in the nominal's working mode at the perturbed intermediate axes `w`, with its
    /// measures; [`LeftAssemblyMode`] where the sample is degenerate, lands more than 120 deg
    /// from the nominal (`1 + tr = 2 + 2 cos(angle)` below 1) or within
    /// [`SAMPLE_SINGULAR_SINE`] of a leg singularity. Every method evaluates samples through
    /// this, so that they agree to the bit and call the same pixels singular.
    #[inline(always)]
    pub(crate) fn solve(&self, w: &[Vector3<f64>; 3]) -> Result<([Vector3<f64>; 3], PoseMeasures), LeftAssemblyMode> {
        let (v, min_sine) = solve_platform_axes(w, &self.signs).ok_or(LeftAssemblyMode)?;
        let m = self.measures(&v);
        if !(m.one_plus_trace >= 1.0) || !(min_sine >= SAMPLE_SINGULAR_SINE) {
            return Err(LeftAssemblyMode);
        }
        Ok((v, m))
    }

    /// The measures of the pose with platform axes `v` (see [`PoseMeasures`]).
    #[inline(always)]
    pub(crate) fn measures(&self, v: &[Vector3<f64>; 3]) -> PoseMeasures {
        let one_plus_trace = 1.0 + self.v0[0].dot(&v[0]) + self.v0[1].dot(&v[1]) + self.v0[2].dot(&v[2]);
        let t = self.g[0].dot(&v[0]) + self.g[1].dot(&v[1]) + self.g[2].dot(&v[2]);
        let d1 = v[0] * self.a[0] + v[1] * self.a[1] + v[2] * self.a[2];
        let sin2 = self.d0.cross(&d1).norm_squared();
        PoseMeasures { one_plus_trace, t, d1, sin2, cos1: 1.0 + self.d0.dot(&d1) }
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
        let pair = HalfTangents { alpha: a2.sqrt(), beta: b2.sqrt() }.to_pair();
        Ok((pair.alpha, pair.beta))
    }
}

/// The largest value of one measure over the box, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    /// The maximum, radians.
    pub value: f64,
    /// Joint offsets where it was reached, radians.
    pub offsets: [f64; 3],
    /// Where in the box that is.
    pub location: BoxLocation,
    /// A proven upper bound of the maximum over the box, radians; `None` for methods that
    /// only sample the box.
    pub upper: Option<f64>,
}

impl Extremum {
    /// `(upper - value) / value`, the relative gap, for methods with an upper bound.
    pub fn relative_gap(&self) -> Option<f64> {
        self.upper.map(|u| (u - self.value) / self.value)
    }
}

/// The maxima of alpha and beta over the box of one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelMax {
    /// Largest alpha.
    pub alpha: Extremum,
    /// Largest beta.
    pub beta: Extremum,
    /// Direct-kinematics evaluations spent.
    pub evaluations: u64,
    /// For certifying methods: whether both gaps were closed to the tolerance. `None` for
    /// methods that only sample the box.
    pub certified: Option<bool>,
}

/// A way of maximising alpha and beta over the joint-error box of a nominal pose.
pub trait Maximizer: Sync {
    /// Short name, as given to `--method`.
    fn name(&self) -> &'static str;
    /// The maxima, or [`LeftAssemblyMode`] if any evaluated pose is singular.
    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode>;
}

/// Running maximum of the two half-tangents over samples, with the sample's indices.
struct Best {
    a2: f64,
    b2: f64,
    at_a: [usize; 3],
    at_b: [usize; 3],
}

impl Best {
    fn new() -> Self {
        Best { a2: -1.0, b2: -1.0, at_a: [0; 3], at_b: [0; 3] }
    }

    #[inline(always)]
    fn update(&mut self, (a2, b2): (f64, f64), at: [usize; 3]) {
        // Strict comparisons: the first maximum in loop order wins, so results are reproducible.
        if a2 > self.a2 {
            self.a2 = a2;
            self.at_a = at;
        }
        if b2 > self.b2 {
            self.b2 = b2;
            self.at_b = at;
        }
    }

    /// Converts to extrema, with offsets `offset(i, index)` and `n` samples per joint.
    fn finish(&self, offset: impl Fn(usize) -> f64, n: usize, evaluations: u64) -> PixelMax {
        let extremum = |t2: f64, at: [usize; 3]| {
            let ends = at.iter().filter(|&&k| k == 0 || k == n - 1).count();
            Extremum {
                value: angle_of_tan2_half(t2),
                offsets: at.map(&offset),
                location: BoxLocation::from_ends(ends),
                upper: None,
            }
        };
        PixelMax {
            alpha: extremum(self.a2, self.at_a),
            beta: extremum(self.b2, self.at_b),
            evaluations,
            certified: None,
        }
    }
}

/// The paper's method: `samples` values per joint, both ends included, `samples^3`
/// direct-kinematics solves per pixel. The `3 samples` intermediate axes are computed
/// once per pixel, not per sample.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Values per joint, at least 2.
    pub samples: usize,
}

impl Grid {
    /// The `k`-th of `n` offsets in `[-eps, eps]`, ends exact.
    pub fn offset(eps: f64, k: usize, n: usize) -> f64 {
        if k + 1 == n { eps } else { eps * (2.0 * k as f64 / (n - 1) as f64 - 1.0) }
    }

    fn maximize_samples(&self, nominal: &Nominal, n: usize) -> Result<PixelMax, LeftAssemblyMode> {
        let axes = |i: usize| -> Vec<Vector3<f64>> {
            (0..n).map(|k| nominal.axis(i, Self::offset(nominal.eps, k, n).sin_cos())).collect()
        };
        let (w1, w2, w3) = (axes(0), axes(1), axes(2));
        let mut best = Best::new();
        for (i, a) in w1.iter().enumerate() {
            for (j, b) in w2.iter().enumerate() {
                for (k, c) in w3.iter().enumerate() {
                    best.update(nominal.half_tangents_sq(&[*a, *b, *c])?, [i, j, k]);
                }
            }
        }
        Ok(best.finish(|k| Self::offset(nominal.eps, k, n), n, (n * n * n) as u64))
    }
}

impl Maximizer for Grid {
    fn name(&self) -> &'static str {
        "grid"
    }

    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        self.maximize_samples(nominal, self.samples)
    }
}

/// The 8 corners of the box only: the grid with 2 samples per joint.
#[derive(Clone, Copy, Debug)]
pub struct Corners;

impl Maximizer for Corners {
    fn name(&self) -> &'static str {
        "corners"
    }

    fn maximize(&self, nominal: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        Grid { samples: 2 }.maximize_samples(nominal, 2)
    }
}

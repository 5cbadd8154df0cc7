//! The goals stage 4 maximises over regions of the box (the tilt, the twist either way), their
//! models on a region (a function of the measure bounded by a second-order model of the platform
//! axes, [`Goal::model`]), how a region is split, and what the searches of a pixel have attained
//! ([`Search`]): shared by the closed form's models and the implicit stage's.

use crate::sweep::certified::margin::MARGIN;
use crate::sweep::certified::models::quadratic::{Quad, QuadVec, Span, hessian_times, quadratic_at, slope_spread};
use crate::sweep::certified::pixel::Sampler;
use crate::sweep::certified::region::Region;
use nalgebra::Vector3;

/// A measure attained in the box: its value (radians) and joint offsets.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Attained {
    pub value: f64,
    pub at: [f64; 3],
}

/// Both measures settled: attained values and proven upper bounds (radians).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Settled {
    pub alpha: (f64, [f64; 3], f64),
    pub beta: (f64, [f64; 3], f64),
}

/// A unit vector normal to the unit vector `d`.
pub(crate) fn any_normal(d: &Vector3<f64>) -> Vector3<f64> {
    let e = if d.x.abs() < 0.6 { Vector3::x() } else { Vector3::y() };
    d.cross(&e).normalize()
}

/// The value part of a vector of models.
pub(crate) fn values(a: &QuadVec) -> Vector3<f64> {
    Vector3::new(a[0].value, a[1].value, a[2].value)
}

/// The measure a search maximises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Goal {
    Tilt,
    /// `beta = |tau|`, the twist either way.
    Twist,
}

impl Goal {
    /// The goal's value at a sample, radians.
    pub(crate) fn value(self, s: &crate::sweep::certified::pixel::Sample) -> f64 {
        match self {
            Goal::Tilt => s.alpha(),
            Goal::Twist => s.tau().abs(),
        }
    }

    /// A model of a function of the measure on the region that grows with it, with the
    /// one-sided excess `extra` its upper bound adds (see [`Model`]). For the tilt, with
    /// `d1 = sum_k a_k v_k` and its part normal to `d0` written `(pa, pb)` in a basis
    /// `(u, d0 x u)`, `u` along that part at the best tilt attained: where `pa > 0` on the
    /// region, `pa <= sin alpha = |(pa, pb)| <= pa + sup pb^2 / (2 inf pa)`; elsewhere
    /// `sin^2 alpha = pa^2 + pb^2`. For the twist, `+-T / W = +-tan(tau / 2)`.
    pub(crate) fn model(self, px: &Sampler, span: &Span, v: &[QuadVec; 3], u: &Vector3<f64>) -> Option<Model> {
        let n = px.n;
        if self == Goal::Tilt {
            // d1 = sum_k a_k v_k, and its components along e.
            let d1: QuadVec = std::array::from_fn(|m| {
                let terms: [Quad; 3] = std::array::from_fn(|k| span.scale(&v[k][m], n.a[k]));
                span.add(&span.add(&terms[0], &terms[1]), &terms[2])
            });
            let along = |e: &Vector3<f64>| span.dot_const(e, &d1);
            // alpha below 90 deg on the region, where sin alpha grows with it.
            if !(span.bounds(&along(&n.d0)).0 > 0.0) {
                return None;
            }
            let (pa, pb) = (along(u), along(&n.d0.cross(u)));
            let ((pa_lo, _), (pb_lo, pb_hi)) = (span.bounds(&pa), span.bounds(&pb));
            if pa_lo > 0.0 {
                let pb_sup = pb_lo.abs().max(pb_hi.abs());
                let extra = pb_sup * pb_sup / (2.0 * pa_lo) * (1.0 + MARGIN);
                return Some(Model { f: pa, extra, units: Units::Sine, absolute: false });
            }
            let f = span.add(&span.mul(&pa, &pa), &span.mul(&pb, &pb));
            return Some(Model { f, extra: 0.0, units: Units::SineSquared, absolute: false });
        }
        let sum = |k: &[Vector3<f64>; 3]| {
            let terms: [Quad; 3] = std::array::from_fn(|i| span.dot_const(&k[i], &v[i]));
            span.add(&span.add(&terms[0], &terms[1]), &terms[2])
        };
        let t = sum(&n.g);
        let w = span.add(&span.constant(1.0), &sum(&n.v0));
        // Every rotation of the region within 120 deg of the nominal, as the sweep requires.
        if !(span.bounds(&w).0 >= 1.0) {
            return None;
        }
        let ratio = span.mul(&t, &span.recip(&w)?);
        // |T / W| is T / W or its opposite where the twist keeps its sign on the region;
        // elsewhere it is bounded by the larger end of the range.
        let (lo, hi) = span.bounds(&ratio);
        let (f, absolute) = if lo > 0.0 {
            (ratio, false)
        } else if hi < 0.0 {
            (span.scale(&ratio, -1.0), false)
        } else {
            (ratio, true)
        };
        Some(Model { f, extra: 0.0, units: Units::HalfTangent, absolute })
    }
}

/// What a goal's model measures: `sin alpha`, `sin^2 alpha` or `tan(tau / 2)`.
#[derive(Clone, Copy, Debug)]
enum Units {
    Sine,
    SineSquared,
    HalfTangent,
}

impl Units {
    /// Radians from a bound.
    fn radians(self, x: f64) -> f64 {
        match self {
            Units::Sine => x.clamp(0.0, 1.0).asin(),
            Units::SineSquared => x.clamp(0.0, 1.0).sqrt().asin(),
            Units::HalfTangent => 2.0 * x.atan(),
        }
    }
}

/// A goal's model on a region: a function `G` of the measure, increasing with it, with
/// `f <= G <= f + extra` pointwise for the model `f` (or, where `absolute`, `G = |f|`).
pub(crate) struct Model {
    pub(crate) f: Quad,
    extra: f64,
    units: Units,
    absolute: bool,
}

impl Model {
    /// The bound of the measure on the region, radians.
    pub(crate) fn upper(&self, span: &Span) -> f64 {
        self.upper_at(span, self.f.value, &self.f.grad, 0.0).0
    }

    /// The model's largest value (its magnitude, where `absolute`) on the region `span` about
    /// a point where the quadratic part's value is `value` (within `slack`) and its gradient
    /// `grad`, plus the remainder and excess, in radians; with the offset from that point
    /// where it is largest.
    fn upper_at(&self, span: &Span, value: f64, grad: &[f64; 3], slack: f64) -> (f64, [f64; 3]) {
        let (top, at) = span.max_of(value, grad, &self.f.hess);
        let (top, at) = if self.absolute {
            let (bottom, low_at) = span.min_of(value, grad, &self.f.hess);
            if -bottom > top { (-bottom, low_at) } else { (top, at) }
        } else {
            (top, at)
        };
        (self.units.radians(top + slack + self.f.rem + self.extra), at)
    }

    /// The bound the model of `region` gives on a part of it, `child`: its quadratic part's
    /// largest value there plus the remainder (which holds on the whole region). About the
    /// child's center, offset `s` from the region's, the quadratic part is
    /// `q(s) + (grad + H s) . d + d^T H d / 2`.
    pub(crate) fn upper_on(&self, region: &Region, child: &Region) -> f64 {
        let s: [f64; 3] = std::array::from_fn(|j| child.c[j] - region.c[j]);
        let f = &self.f;
        let hs = hessian_times(&f.hess, &s);
        let value = f.value + quadratic_at(&f.grad, &f.hess, &s);
        let grad = std::array::from_fn(|j| f.grad[j] + hs[j]);
        // The roundings of the shifted value and gradient: a few units of their terms' size.
        let size =
            f.value.abs() + (0..3).map(|j| (f.grad[j].abs() + hs[j].abs()) * (s[j].abs() + child.r[j])).sum::<f64>();
        self.upper_at(&Span::new(child.r), value, &grad, 8.0 * f64::EPSILON * size).0
    }

    /// The point of `region` where the model (its magnitude, where `absolute`) is largest, as
    /// [`Span::max_of`] finds it: a vertex, or inside along the axes where it is concave; kept
    /// inside the box `[-eps, eps]^3` too, past whose faces a narrowed region's ends may round
    /// by an ulp.
    pub(crate) fn toward(&self, region: &Region, eps: f64) -> [f64; 3] {
        let (_, at) = self.upper_at(&Span::new(region.r), self.f.value, &self.f.grad, 0.0);
        std::array::from_fn(|j| {
            let (lo, hi) = ((region.c[j] - region.r[j]).max(-eps), (region.c[j] + region.r[j]).min(eps));
            (region.c[j] + at[j]).clamp(lo, hi)
        })
    }

    /// The parts of `region` left to search, each under this model (most parts far from the
    /// maximum are left without being modelled themselves): the slab that holds the maximum
    /// ([`Model::reduce`]), or else the halves of [`split_wide`]. Those whose bound (at most
    /// `bound`) exceeds `limit` go to `keep` with it; the largest bound of the others is
    /// returned (`-inf` where there is none).
    pub(crate) fn parts(&self, region: &Region, bound: f64, limit: f64, mut keep: impl FnMut(Region, f64)) -> f64 {
        let mut dropped = f64::NEG_INFINITY;
        let mut queue = |part: Region| {
            let part_bound = self.upper_on(region, &part).min(bound);
            if part_bound <= limit {
                dropped = dropped.max(part_bound);
            } else {
                keep(part, part_bound);
            }
        };
        let reduced = self.reduce(region);
        if reduced != *region {
            queue(reduced);
        } else {
            split_wide(region, &self.f).for_each(queue);
        }
        dropped
    }

    /// The part of `region` that holds the maximum: along an axis `j` where the model's slope
    /// keeps the sign of `grad_j` with magnitude at least `m_j = |grad_j| - sum_k |H_jk| r_k`
    /// over the region and `m_j (2 r_j) > 2 rem + extra`, any point farther than
    /// `s_j = (2 rem + extra) / m_j` from the face the slope points to is below the point of
    /// that face with its other offsets (`G(p') - G(p) >= f(p') - f(p) - 2 rem - extra
    /// >= m_j (distance) - 2 rem - extra`), so the maximum lies within `s_j` of that face.
    pub(crate) fn reduce(&self, region: &Region) -> Region {
        let mut reduced = *region;
        if self.absolute {
            return reduced;
        }
        for j in 0..3 {
            let (g, r) = (self.f.grad[j], region.r[j]);
            let slope = g.abs() - slope_spread(&self.f.hess, &region.r, j);
            if !(slope > 0.0) {
                continue;
            }
            let s = (2.0 * self.f.rem + self.extra) / slope * (1.0 + MARGIN);
            if r > 0.0 && s < r {
                let face = region.c[j] + r.copysign(g);
                reduced.c[j] = face - (0.5 * s).copysign(g);
                reduced.r[j] = 0.5 * s;
            }
        }
        reduced
    }
}

/// The halves of `region` across the axes along which the model varies by at least [`WIDE`]
/// of its largest variation along one axis (splitting the others would hardly tighten the
/// bound), and across any other axis [`ELONGATION`] times longer than the shortest of those.
pub(crate) fn split_wide(region: &Region, f: &Quad) -> impl Iterator<Item = Region> + use<> {
    let spread: [f64; 3] =
        std::array::from_fn(|j| (f.grad[j].abs() + 0.5 * slope_spread(&f.hess, &region.r, j)) * region.r[j]);
    let widest = spread[0].max(spread[1]).max(spread[2]);
    let wide: [bool; 3] = std::array::from_fn(|j| region.r[j] > 0.0 && spread[j] >= WIDE * widest);
    let shortest = (0..3).filter(|&j| wide[j]).map(|j| region.r[j]).fold(f64::INFINITY, f64::min);
    let mut kept = *region;
    let mut narrow = [0.0; 3];
    for j in 0..3 {
        if !wide[j] && region.r[j] < ELONGATION * shortest {
            (narrow[j], kept.r[j]) = (region.r[j], 0.0);
        }
    }
    kept.split().map(move |mut child| {
        for (r, &whole) in child.r.iter_mut().zip(&narrow) {
            if whole > 0.0 {
                *r = whole;
            }
        }
        child
    })
}

/// Regions are split at most this much longer along an axis left whole than along the axes
/// split ([`split_wide`]): the remainders also grow with those axes.
const ELONGATION: f64 = 2.0;

/// See [`split_wide`]: the axis along which the linear part varies most, and any within 1 %
/// of it (the other axes' contributions are bounded by the parent's model, `Model::upper_on`).
const WIDE: f64 = 0.99;

/// What the searches of a pixel have attained, shared by its two goals: alpha, beta
/// (`|tau|`, the twist either way), and the direction of the best tilt's axis.
pub(crate) struct Search {
    pub(crate) alpha: Attained,
    pub(crate) beta: Attained,
    /// `tan^2` of half of each measure, at or below that of its attained value: a sample whose
    /// own is not above cannot raise it (`angle_of_tan2_half` is monotone), so only the
    /// others pay for an arc tangent.
    gates: [f64; 2],
    tol: f64,
    /// `u`, the unit part of the best tilt's axis normal to `d0`.
    pub(crate) toward: Vector3<f64>,
}

impl Search {
    pub(crate) fn new(alpha: Attained, beta: Attained, tol: f64, toward: Vector3<f64>) -> Self {
        // Just below `tan^2(x / 2)`, whatever its roundings.
        let gate = |x: f64| if x > 0.0 { (x / 2.0).tan().powi(2) * (1.0 - 1e-12) } else { f64::NEG_INFINITY };
        Search { alpha, beta, gates: [gate(alpha.value), gate(beta.value)], tol, toward }
    }

    /// The bound at or below which `goal` needs no more: `(1 + tol)` times what is attained,
    /// just inside.
    pub(crate) fn limit(&self, goal: Goal) -> f64 {
        let attained = if goal == Goal::Tilt { self.alpha.value } else { self.beta.value };
        attained * (1.0 + self.tol) * (1.0 - MARGIN)
    }

    /// The direction `u` of the tilt's model ([`Goal::model`]) on `region`, whose platform axes
    /// are modelled by `v`: the best tilt's where the region holds it, else that of the tilt at
    /// the region's center (the best tilt's where that one is too small to have a direction).
    pub(crate) fn tilt_direction(&self, px: &Sampler, region: &Region, v: &[QuadVec; 3]) -> Vector3<f64> {
        if region.contains(&self.alpha.at) {
            return self.toward;
        }
        let d1 = px.n.a[0] * values(&v[0]) + px.n.a[1] * values(&v[1]) + px.n.a[2] * values(&v[2]);
        px.n.normal_part(&d1).try_normalize(1e-9).map_or(self.toward, |u| px.n.normal_part(&u).normalize())
    }

    /// Takes the measures of a sample at `at`.
    pub(crate) fn attain(&mut self, px: &Sampler, s: &crate::sweep::certified::pixel::Sample, at: [f64; 3]) {
        let (ka, kb) = (s.m.tan2_half_alpha(), s.m.tan2_half_beta());
        if ka > self.gates[0] {
            let alpha = Goal::Tilt.value(s);
            if alpha > self.alpha.value {
                (self.alpha, self.gates[0]) = (Attained { value: alpha, at }, ka);
                if let Some(u) = px.n.normal_part(&s.m.d1).try_normalize(1e-9) {
                    self.toward = px.n.normal_part(&u).normalize();
                }
            }
        }
        if kb > self.gates[1] {
            let beta = Goal::Twist.value(s);
            if beta > self.beta.value {
                (self.beta, self.gates[1]) = (Attained { value: beta, at }, kb);
            }
        }
    }
}

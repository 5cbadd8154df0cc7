//! The closed-form stage: the Agile Eye's DK modelled on regions of the box by second-order
//! Taylor models (`quadratic.rs`) propagated through its closed form (`agile_eye/dk.rs`), and
//! each measure maximised by a branch and bound on those models. It settles the pixels next
//! to the singular curves, where the enclosures of `enclosure.rs` fail: those rest on a
//! continuation bounded through `|A^-1|`, which grows without bound as a leg nears its
//! singularity, while the closed form's derivatives grow only as `J = A^-1 B` does.
//!
//! **What it proves.** On a region, the closed form with the signs of a reference (the sweep's
//! solution at the center of the region or of the modelled region it was split from; its
//! non-trivial root `c / |c|` and the frame completed from it) is a solution of the closure
//! equations wherever `|c|` and the completing cross product do not
//! vanish. Where, over the whole region, they do not and every leg's product
//! `s_i w_i . (u_i x v_i)` is at least the sweep's singular threshold, that solution lies in
//! the nominal's working mode everywhere on the region, so it is the sweep's DK there (the
//! four assembly modes lie in four distinct working modes): no continuation, and nothing
//! assumed of the region's size. No region so modelled holds a singularity.
//!
//! **The measures**, each through a function `G` of the platform axes that grows with it
//! ([`Goal::model`]): `sin alpha` (or `sin^2 alpha` where the region reaches the nominal
//! axis) for the tilt, `|tan(tau / 2)| = |T / W|` for the twist either way
//! (`T = sum_i (d0 x v0_i) . v_i`, `W = 1 + tr(R0^T R) >= 1`). A region's bound is its model's
//! largest value, its quadratic part's bound on the region plus the remainder; along an axis
//! where the slope keeps its sign and outweighs the remainder, the maximum lies in a slab next
//! to one face ([`Model::reduce`]), so the search narrows the region instead of splitting it.
//! The values attained are the sweep's samples; a measure is settled once every region's
//! bound is within `(1 + tol)` of them.

use super::branch_bound::{self, Open, SMALLEST, Stage};
use super::margin::MARGIN;
use super::pixel::Sampler;
use super::quadratic::{Quad, QuadVec, Span, hessian_times, quadratic_at, slope_spread};
use super::region::Region;
use crate::sweep::nominal::SAMPLE_SINGULAR_SINE;
use nalgebra::Vector3;

/// Every leg's product kept at least this far from zero on an enclosed region: the sweep's
/// sample threshold, so that no sample of the region fails.
const LEG_SINE: f64 = SAMPLE_SINGULAR_SINE * (1.0 + MARGIN);

/// A measure attained in the box: its value (radians) and joint offsets.
#[derive(Clone, Copy, Debug)]
pub(super) struct Attained {
    pub value: f64,
    pub at: [f64; 3],
}

/// Both measures settled: attained values and proven upper bounds (radians).
#[derive(Clone, Copy, Debug)]
pub(super) struct Settled {
    pub alpha: (f64, [f64; 3], f64),
    pub beta: (f64, [f64; 3], f64),
}

/// A unit vector normal to the unit vector `d`.
pub(super) fn any_normal(d: &Vector3<f64>) -> Vector3<f64> {
    let e = if d.x.abs() < 0.6 { Vector3::x() } else { Vector3::y() };
    d.cross(&e).normalize()
}

/// The value part of a vector of models.
pub(super) fn values(a: &QuadVec) -> Vector3<f64> {
    Vector3::new(a[0].value, a[1].value, a[2].value)
}

/// The sweep's DK on `region`, as models of the platform axes `v_i` in the nominal's working
/// mode, from the closed form with each axis's sign that of `reference` (the sweep's solution
/// at a point of the region or of a region holding it); `None` where the region cannot be
/// shown free of the closed form's degeneracies and of leg singularities, or where an axis
/// is not within 60 deg of its reference.
///
/// Whatever the reference, a frame so modelled is the sweep's DK: its axes are those of a
/// solution of the closure (the closed form's candidates, up to sign), within 60 deg of those
/// of a rotation, so that it is a rotation itself (an improper orthogonal `Q^T F` has trace at
/// most 1, while theirs exceeds 1.5), and in the nominal's working mode (the leg products).
fn enclose(px: &Sampler, span: &Span, region: &Region, reference: &[Vector3<f64>; 3]) -> Option<[QuadVec; 3]> {
    let n = px.n;
    let w: [QuadVec; 3] = std::array::from_fn(|i| span.rotated(region.c[i], i, &n.w0[i], &n.uw0[i]));
    // The non-trivial root c = (-f c3, -f s3, e) of `agile_eye/dk.rs`.
    let neg = |a: &Quad| span.scale(a, -1.0);
    let (s1, c1) = (neg(&w[0][1]), w[0][2]);
    let (c2, s2) = (w[1][0], neg(&w[1][2]));
    let (s3, c3) = (neg(&w[2][0]), w[2][1]);
    let e = span.sub(&span.mul(&c1, &s2), &span.mul(&span.mul(&s1, &c2), &span.mul(&s3, &c3)));
    let f = span.add(&span.mul(&span.mul(&c1, &c2), &c3), &span.mul(&span.mul(&s1, &s2), &s3));
    let v3 = span.normalized(&[neg(&span.mul(&f, &c3)), neg(&span.mul(&f, &s3)), e])?;
    // The frame completed from the larger of v3 x w1 and v3 x w2 at the region's center.
    let at_center = values(&v3);
    let (v1, v2) = if at_center.cross(&values(&w[0])).norm_squared() >= at_center.cross(&values(&w[1])).norm_squared() {
        let v1 = span.normalized(&span.cross(&v3, &w[0]))?;
        (v1, span.cross(&v3, &v1))
    } else {
        let v2 = span.normalized(&span.cross(&v3, &w[1]))?;
        (span.cross(&v2, &v3), v2)
    };
    let mut v = [v1, v2, v3];
    for (k, axis) in v.iter_mut().enumerate() {
        let d = reference[k].dot(&values(axis));
        if !(d.abs() > 0.5) {
            return None;
        }
        if d < 0.0 {
            *axis = axis.map(|a| neg(&a));
        }
    }
    // s_i w_i . (u_i x v_i), with e1 x v = (0, -vz, vy), e2 x v = (vz, 0, -vx), e3 x v = (-vy, vx, 0).
    let product =
        |i: usize, (a, b): (usize, usize)| span.sub(&span.mul(&w[i][a], &v[i][b]), &span.mul(&w[i][b], &v[i][a]));
    let products = [product(0, (2, 1)), product(1, (0, 2)), product(2, (1, 0))];
    (0..3)
        .all(|i| {
            let (lo, hi) = span.bounds(&products[i]);
            (if n.signs[i] > 0.0 { lo } else { -hi }) >= LEG_SINE
        })
        .then_some(v)
}

/// The measure a search maximises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Goal {
    Tilt,
    /// `beta = |tau|`, the twist either way.
    Twist,
}

impl Goal {
    /// The goal's value at a sample, radians.
    pub(super) fn value(self, s: &super::pixel::Sample) -> f64 {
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
    pub(super) fn model(self, px: &Sampler, span: &Span, v: &[QuadVec; 3], u: &Vector3<f64>) -> Option<Model> {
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
pub(super) struct Model {
    pub(super) f: Quad,
    extra: f64,
    units: Units,
    absolute: bool,
}

impl Model {
    /// The bound of the measure on the region, radians.
    pub(super) fn upper(&self, span: &Span) -> f64 {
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
    pub(super) fn upper_on(&self, region: &Region, child: &Region) -> f64 {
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
    pub(super) fn toward(&self, region: &Region, eps: f64) -> [f64; 3] {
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
    pub(super) fn parts(&self, region: &Region, bound: f64, limit: f64, mut keep: impl FnMut(Region, f64)) -> f64 {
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
    pub(super) fn reduce(&self, region: &Region) -> Region {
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
pub(super) fn split_wide(region: &Region, f: &Quad) -> impl Iterator<Item = Region> + use<> {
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
pub(super) struct Search {
    pub(super) alpha: Attained,
    pub(super) beta: Attained,
    /// `tan^2` of half of each measure, at or below that of its attained value: a sample whose
    /// own is not above cannot raise it (`angle_of_tan2_half` is monotone), so only the
    /// others pay for an arc tangent.
    gates: [f64; 2],
    tol: f64,
    /// `u`, the unit part of the best tilt's axis normal to `d0`.
    pub(super) toward: Vector3<f64>,
}

impl Search {
    pub(super) fn new(alpha: Attained, beta: Attained, tol: f64, toward: Vector3<f64>) -> Self {
        // Just below `tan^2(x / 2)`, whatever its roundings.
        let gate = |x: f64| if x > 0.0 { (x / 2.0).tan().powi(2) * (1.0 - 1e-12) } else { f64::NEG_INFINITY };
        Search { alpha, beta, gates: [gate(alpha.value), gate(beta.value)], tol, toward }
    }

    /// The bound at or below which `goal` needs no more: `(1 + tol)` times what is attained,
    /// just inside.
    pub(super) fn limit(&self, goal: Goal) -> f64 {
        let attained = if goal == Goal::Tilt { self.alpha.value } else { self.beta.value };
        attained * (1.0 + self.tol) * (1.0 - MARGIN)
    }

    /// The direction `u` of the tilt's model ([`Goal::model`]) on `region`, whose platform axes
    /// are modelled by `v`: the best tilt's where the region holds it, else that of the tilt at
    /// the region's center (the best tilt's where that one is too small to have a direction).
    pub(super) fn tilt_direction(&self, px: &Sampler, region: &Region, v: &[QuadVec; 3]) -> Vector3<f64> {
        if region.contains(&self.alpha.at) {
            return self.toward;
        }
        let d1 = px.n.a[0] * values(&v[0]) + px.n.a[1] * values(&v[1]) + px.n.a[2] * values(&v[2]);
        px.n.normal_part(&d1).try_normalize(1e-9).map_or(self.toward, |u| px.n.normal_part(&u).normalize())
    }

    /// Takes the measures of a sample at `at`.
    pub(super) fn attain(&mut self, px: &Sampler, s: &super::pixel::Sample, at: [f64; 3]) {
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

/// The closed form's analysis of regions for one goal (stage 4 of the Agile Eye): each region
/// queued with the index among `references` of the sweep's solution at the center of the
/// region it was split from, where that one was modelled (the reference of its axes' signs,
/// so that only the others are solved at their centers).
struct ClosedForm<'a> {
    px: &'a Sampler<'a>,
    goal: Goal,
    s: &'a mut Search,
    references: Vec<[Vector3<f64>; 3]>,
    /// The whole box's enclosure, for the first region analysed (taken by it).
    whole_box: Option<Option<&'a [QuadVec; 3]>>,
}

impl Stage for ClosedForm<'_> {
    type Item = Option<u32>;

    fn limit(&self) -> f64 {
        self.s.limit(self.goal)
    }

    fn analyse(
        &mut self,
        region: Region,
        reference: Option<u32>,
        upper: f64,
        open: &mut Open<Option<u32>>,
    ) -> Option<f64> {
        let (px, goal) = (self.px, self.goal);
        let reference = match reference {
            Some(k) if !region.is_point() => k,
            _ => {
                let center = px.configuration(region.c).ok()?;
                self.s.attain(px, &center.sample, region.c);
                if region.is_point() {
                    return Some(goal.value(&center.sample));
                }
                self.references.push(center.v);
                (self.references.len() - 1) as u32
            }
        };
        let span = Span::new(region.r);
        let enclosed = match self.whole_box.take() {
            Some(whole_box) => whole_box.copied(),
            None => enclose(px, &span, &region, &self.references[reference as usize]),
        };
        let modelled = enclosed.and_then(|v| goal.model(px, &span, &v, &self.s.tilt_direction(px, &region, &v)));
        // A region that cannot be modelled (a degeneracy of the closed form, a leg near its
        // singularity, or a measure's own condition) is split.
        let Some(model) = modelled else {
            if !region.r.iter().any(|&r| r > px.eps() * SMALLEST) {
                return None;
            }
            open.split(&region, upper, || None);
            return Some(f64::NEG_INFINITY);
        };
        let bound = model.upper(&span).min(upper);
        let toward = model.toward(&region, px.eps());
        if let Ok(sample) = px.sample(toward) {
            self.s.attain(px, &sample, toward);
        }
        if bound <= self.s.limit(goal) {
            return Some(bound);
        }
        Some(model.parts(&region, bound, self.s.limit(goal), |part, upper| open.push(upper, part, Some(reference))))
    }
}

/// Maximises `goal` over the box by [`branch_bound::maximize`] within `budget` regions: the
/// largest bound left (radians), at most its limit, where it closes. `whole_box` is the whole
/// box's enclosure (`enclose` with the nominal's axes as reference), shared by the goals.
fn maximize(px: &Sampler, goal: Goal, s: &mut Search, budget: usize, whole_box: Option<&[QuadVec; 3]>) -> Option<f64> {
    let mut stage = ClosedForm { px, goal, s, references: Vec::new(), whole_box: Some(whole_box) };
    branch_bound::maximize(&mut stage, Region::whole(px.eps()), None, budget)
}

/// Settles both measures of the pixel of `px` by the closed-form branch and bound, from the
/// values `alpha` and `beta` already attained, to the relative tolerance `tol`, spending at
/// most `budget` regions per goal; `None` where it cannot.
pub(super) fn settle(px: &Sampler, alpha: Attained, beta: Attained, tol: f64, budget: usize) -> Option<Settled> {
    let toward = px.sample(alpha.at).ok().and_then(|a| px.n.normal_part(&a.m.d1).try_normalize(1e-9));
    let toward = toward.map_or_else(|| any_normal(&px.n.d0), |u| px.n.normal_part(&u).normalize());
    let mut s = Search::new(alpha, beta, tol, toward);
    let whole = Region::whole(px.eps());
    let whole_box = enclose(px, &Span::new(whole.r), &whole, &px.n.v0);
    let alpha_upper = maximize(px, Goal::Tilt, &mut s, budget, whole_box.as_ref())?;
    let beta_upper = maximize(px, Goal::Twist, &mut s, budget, whole_box.as_ref())?;
    // The tilt's limit may have been met before a later goal's sample raised alpha.
    let alpha_upper = alpha_upper.max(s.alpha.value);
    if !(alpha_upper <= s.alpha.value * (1.0 + tol)) {
        return None;
    }
    Some(Settled {
        alpha: (s.alpha.value, s.alpha.at, alpha_upper),
        beta: (s.beta.value, s.beta.at, beta_upper.max(s.beta.value)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::WorkingMode;
    use crate::sweep::certified::enclosure::enclose as enclose_by_continuation;
    use crate::sweep::{Raster, nominal_at};
    use crate::tilt_torsion::TiltTorsion;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// Nominal poses of sigma = 120 deg (P = 181) whose whole box the continuation cannot
    /// enclose: next to the C- curves, where this stage takes the pixels.
    fn hard_nominals(eps_deg: f64, count: usize) -> Vec<crate::sweep::nominal::Nominal> {
        let raster = Raster { pixels: 181, theta_max: 90f64.to_radians() };
        (0..raster.len())
            .filter_map(|i| raster.phi_theta_at(i))
            .filter_map(|(p, t)| {
                nominal_at(TiltTorsion::new(p, t, 120f64.to_radians()), eps_deg.to_radians(), WorkingMode::HOME)
            })
            .filter(|n| enclose_by_continuation(&Sampler::new(n), &Region::whole(n.eps)).is_err())
            .step_by(7)
            .take(count)
            .collect()
    }

    #[test]
    fn the_models_hold_against_the_sweeps_dk_where_the_continuation_fails() {
        // On the whole box, an octant and a corner region of each pose: at random offsets the
        // sweep's own DK solution lies within each platform axis model's remainder of its
        // quadratic part, and the remainders are not vacuous.
        let mut rng = StdRng::seed_from_u64(0x5eed_0fc1_05ed);
        let (mut checked, mut worst) = (0, 0.0f64);
        for n in hard_nominals(0.01, 40).iter().chain(&hard_nominals(0.1, 20)).chain(&hard_nominals(1.0, 20)) {
            let px = Sampler::new(n);
            let e = n.eps;
            let regions = [
                Region::whole(e),
                Region { c: [e / 2.0, -e / 2.0, e / 2.0], r: [e / 2.0; 3] },
                Region { c: [e * 0.875; 3], r: [e / 8.0; 3] },
            ];
            for region in regions {
                let Ok(center) = px.configuration(region.c) else { continue };
                let span = Span::new(region.r);
                let Some(v) = enclose(&px, &span, &region, &center.v) else { continue };
                for _ in 0..50 {
                    let d: [f64; 3] = std::array::from_fn(|j| region.c[j] + rng.random_range(-1.0..=1.0) * region.r[j]);
                    let at = px.configuration(d).expect("a modelled region holds no singularity");
                    for (k, axis) in v.iter().enumerate() {
                        for (m, model) in axis.iter().enumerate() {
                            let delta: [f64; 3] = std::array::from_fn(|j| d[j] - region.c[j]);
                            let quadratic = model.value + quadratic_at(&model.grad, &model.hess, &delta);
                            let error = (at.v[k][m] - quadratic).abs();
                            assert!(error <= model.rem + 1e-14, "axis {k}[{m}]: {error:e} above {:e}", model.rem);
                            worst = worst.max(error / model.rem.max(1e-300));
                        }
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked >= 4000, "only {checked} points checked");
        assert!(worst > 0.01, "the remainders are far above every error: {worst}");
    }

    #[test]
    fn settled_maxima_are_never_beaten_by_dense_sampling() {
        // Each pose's box sampled on a 13^3 grid and at 2000 random offsets: no sample above
        // the proven bounds, and the bounds within the tolerance of what is attained.
        let mut rng = StdRng::seed_from_u64(0xdecade);
        let (mut settled, mut closest) = (0, f64::INFINITY);
        for n in hard_nominals(0.01, 12).iter().chain(&hard_nominals(0.1, 12)).chain(&hard_nominals(1.0, 12)) {
            let px = Sampler::new(n);
            let corner = |f: &dyn Fn(&super::super::pixel::Sample) -> f64| {
                px.solved_corners()
                    .map(|s| Attained { value: f(&s), at: s.offsets })
                    .fold(Attained { value: 0.0, at: [0.0; 3] }, |a, b| if b.value > a.value { b } else { a })
            };
            let (alpha, beta) = (corner(&|s| s.alpha()), corner(&|s| s.tau().abs()));
            let Some(s) = settle(&px, alpha, beta, 1e-4, 65536) else { continue };
            settled += 1;
            assert!(s.alpha.2 <= s.alpha.0 * (1.0 + 1e-4) && s.beta.2 <= s.beta.0 * (1.0 + 1e-4), "{s:?}");
            let e = n.eps;
            let grid =
                (0..13usize.pow(3)).map(|k| [k % 13, k / 13 % 13, k / 169].map(|t| -e + 2.0 * e * t as f64 / 12.0));
            let random: Vec<[f64; 3]> = (0..2000).map(|_| std::array::from_fn(|_| rng.random_range(-e..=e))).collect();
            for d in grid.chain(random) {
                let sample = px.sample(d).expect("a settled box holds no singularity");
                assert!(sample.alpha() <= s.alpha.2, "alpha {} above {:?} at {d:?}", sample.alpha(), s.alpha);
                assert!(sample.tau().abs() <= s.beta.2, "beta {} above {:?} at {d:?}", sample.tau(), s.beta);
                closest = closest.min((s.alpha.2 - sample.alpha()) / s.alpha.2);
            }
        }
        assert!(settled >= 30, "only {settled} poses settled");
        // Not vacuous: some sample comes within the tolerance of its bound.
        assert!(closest <= 1e-4, "no sample within 1e-4 of its bound: {closest}");
    }
}

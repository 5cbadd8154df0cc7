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

use super::branch_bound::goal::{Attained, Goal, Search, Settled, any_normal, values};
use super::branch_bound::{self, Open, SMALLEST, Stage};
use super::margin::{MARGIN, at_least};
use super::models::quadratic::{Quad, QuadVec, Span};
use super::pixel::Sampler;
use super::region::Region;
use crate::sweep::nominal::SAMPLE_SINGULAR_SINE;
use nalgebra::Vector3;

/// Every leg's product kept at least this far from zero on an enclosed region: the sweep's
/// sample threshold, so that no sample of the region fails.
const LEG_SINE: f64 = SAMPLE_SINGULAR_SINE * (1.0 + MARGIN);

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
    let alpha_upper = at_least(alpha_upper, s.alpha.value);
    if !(alpha_upper <= s.alpha.value * (1.0 + tol)) {
        return None;
    }
    Some(Settled {
        alpha: (s.alpha.value, s.alpha.at, alpha_upper),
        beta: (s.beta.value, s.beta.at, at_least(beta_upper, s.beta.value)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::WorkingMode;
    use crate::sweep::certified::joint_space::enclosure::enclose as enclose_by_continuation;
    use crate::sweep::certified::models::quadratic::quadratic_at;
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

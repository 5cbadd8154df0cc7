//! The certified method for a robot other than the Agile Eye: its DK has no closed form, so
//! on each region of the box the branch of the DK continuous from the nominal is enclosed as
//! an implicit function, by a contraction, and modelled to second order on a ball
//! (`quadratic.rs`, [`second_order_increment`]), to first order on an oriented box
//! (`affine.rs`); each
//! measure is then maximised by the closed-form stage's branch and bound on those models
//! (`closed_form.rs`: the goals, the models' bounds, narrowing and splitting).
//!
//! **The contraction.** On a region of center `c` and half-widths `r`, with `R_c` the branch at
//! `c`, write `R = exp([delta]x) R_c` and `G_i(delta, q) = (R v_i') . w_i(q) - cos alpha2_i`
//! (the closure, `q` the joint offsets). With `J0 = dG/ddelta (0, c)` (rows
//! `(v_i x w_i)^T`) and any matrix `Y`, `T(delta) = delta - Y G(delta, q)` has, on the ball
//! `|delta| <= rho`, `|dT/ddelta| <= e + j + p rho` and `|T(0)| <= y |G(0, c)| + s`, where
//! `e >= |I - Y J0|_2`, `y >= |Y|_2` (the smaller of the Frobenius norm and
//! `sqrt(|M|_1 |M|_inf)`), and `j`, `p rho` bound `Y` times the rows' changes: row `i` of
//! `dG/ddelta` moves by at most `|q_i - c_i|` with the joint and `rho + rho / 2 + rho^2 / 6
//! <= 1.55 rho` with the rotation (unit vectors turned by those angles, the derivative of
//! `exp` within `rho / 2 + rho^2 / 6` of the identity); so, with
//! `|Y M| <= sum_i |Y e_i| |M_i|` for the rows `M_i` of a matrix `M`,
//! `j = min(y |r|, sum_i |Y e_i| r_i)` and `p = 1.55 min(sqrt3 y, sum_i |Y e_i|)`. And `s`
//! bounds `Y (G(0, q) - G(0, c))` the same way from `|G_i(0, q) - G_i(0, c)| <=
//! min(r_i |b_i| + r_i^2 |m_i| / 2, r_i)` (`b_i = (u_i x w_i) . R_c v_i'`, `m_i` the same
//! with `w_i`'s part normal to `u_i`; `b_i` is small next to a leg's serial singularity).
//! Where `y |G(0, c)| + s + (e + j + p rho) rho <= rho`, `T` maps the ball into itself and
//! contracts it: for every `q` of the region the closure has exactly one solution in the ball,
//! continuous in `q`. It is the branch: it is at `c` (where `R_c` is the branch), and the set
//! where the two agree is open and closed in the region. A region's `R_c` is the branch when it
//! lies in the ball of an enclosed region holding `c` (the root's is the nominal pose, which is
//! the branch at the nominal).
//!
//! **The models.** To first order, `delta(q) = -Y G(0, q) + E`, `|E| <= (e + j + p rho) rho`
//! (the fixed point minus one step from zero), with `G(0, q)` modelled from the perturbed axes;
//! then any vector `x` fixed in the platform is `exp([delta]x) R_c x = R_c x + delta x R_c x +
//! E2`, `|E2| <= rho^2 / 2`. To second order, one more step of `T` and one more term of `exp`
//! ([`second_order_increment`], [`second_order_turned`]), with errors of third order. The
//! columns of `R` give the measures, the platform axes the leg products, which must stay at
//! least the sweep's threshold (the branch in the working mode).

pub(crate) mod crossing;
pub(crate) mod oriented;

use self::oriented::{Center, OrientedBox};
use super::branch_bound::goal::{Attained, Goal, Search, any_normal};
use super::branch_bound::{self, Open, SMALLEST, Stage};
use super::margin::{MARGIN, at_least};
use super::models::affine::{Affine, AffineVec, Span};
use super::models::quadratic::{self, Quad, QuadVec};
use super::pixel::{Sample, Sampler};
use super::region::Region;
use crate::agile_eye::platform_axes;
use crate::sweep::method::{PixelMax, Status};
use crate::sweep::nominal::{GeneralLegs, SAMPLE_SINGULAR_SINE};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::BTreeMap;

/// The largest ball radius the rotation's bound `1.55 rho` is used with (radians).
const RHO_MAX: f64 = 0.3;
/// Regions that cannot be enclosed before a goal's search gives up: next to a parallel
/// singularity, where the regions that enclose shrink toward it without end, the search would
/// otherwise spend its whole budget, for a pixel whose values the grid then sets anyway.
const MAX_FAILURES: usize = 16;
/// The root ball is sought on boxes about the nominal of `eps` times `2^-k`, `k` up to this.
const ROOT_HALVINGS: i32 = 4;

/// The branch enclosed on a region: its value at the center and the ball it stays in.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ball {
    region: Region,
    center: Rotation3<f64>,
    rho: f64,
    /// `Y` and the ball's contraction factor `e + j + p rho` (see the module); on an oriented
    /// box, `P = V V^T Y` and no factor (the box's errors are its own).
    y_matrix: Matrix3<f64>,
    kappa: f64,
    /// Where the contraction holds on a box oriented by `J0`'s near-null direction instead of
    /// on the ball (`oriented.rs`): `rho` is then the box's radius, and the box decides.
    oriented: Option<OrientedBox>,
}

/// The closure's solution at `w` from `start` (the center of a ball holding the point, `y`
/// its `Y`), to residuals of 1e-15: 8 steps of the chord method with `Y` (every point of the
/// ball's region lies within its contraction), then Newton's own, then one more chord step,
/// which leaves it exact to rounding, as the sweep's own samples are.
fn newton(
    px: &Sampler,
    g: &GeneralLegs,
    w: &[Vector3<f64>; 3],
    start: &Rotation3<f64>,
    y: &Matrix3<f64>,
) -> Option<Rotation3<f64>> {
    px.count_solve();
    g.closure.solve(w, start, Some((y, 8)), 24, 1e-15).map(|r| g.closure.step(w, &r, Some(y)))
}

/// The rotation angle from `a` to `b`, accurate near zero.
fn angle(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    let m = (b * a.inverse()).into_inner();
    let s = Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]).norm() / 2.0;
    let c = (m.trace() - 1.0) / 2.0;
    s.atan2(c)
}

/// An upper bound of the spectral norm `|M|_2`: the smaller of the Frobenius norm and
/// `sqrt(|M|_1 |M|_inf)` (Holder).
fn spectral_bound(m: &Matrix3<f64>) -> f64 {
    let one = (0..3).map(|j| m.column(j).abs().sum()).fold(0.0, f64::max);
    let inf = (0..3).map(|i| m.row(i).abs().sum()).fold(0.0, f64::max);
    m.norm().min((one * inf).sqrt())
}

/// The contraction on `region` around the branch's value `center` at its center, if it holds.
pub(crate) fn enclose(px: &Sampler, g: &GeneralLegs, region: &Region, center: Rotation3<f64>) -> Option<Ball> {
    let w = px.axes(&region.c);
    let (residual, j0) = g.closure.at(&center, &w);
    let y_matrix = j0.try_inverse()?;
    let e = spectral_bound(&(Matrix3::identity() - y_matrix * j0)) * (1.0 + MARGIN) + 8.0 * f64::EPSILON;
    let y = spectral_bound(&y_matrix) * (1.0 + MARGIN);
    // The part of `Y dG` from the joints (`|dG_i/dq_i| <= 1`) and the part from the rotation
    // (each row `rho + rho / 2 + rho^2 / 6` at most, `<= 1.55 rho` for `rho <= 0.3`), each
    // bounded through `y` and the rows' norms, or through the columns of `Y`:
    // `|Y M| <= sum_i |Y e_i| |M_i|` for the rows `M_i` of `M`.
    let columns: [f64; 3] = std::array::from_fn(|i| y_matrix.column(i).norm() * (1.0 + MARGIN));
    let through_y = |m: [f64; 3]| (y * Vector3::from(m).norm()).min((0..3).map(|i| columns[i] * m[i]).sum::<f64>());
    let joints = through_y(region.r);
    // The closure's change at the center's rotation: with x_i = R_c v_i', the joint turns
    // `w_i` by `(cos d - 1) p_i + sin d (u_i x w_i)`, so `|G_i(0, q) - G_i(0, c)| <=
    // r_i |b_i| + r_i^2 |m_i| / 2` with `b_i = (u_i x w_i) . x_i`, `m_i = p_i . x_i` at `c`.
    let x: [Vector3<f64>; 3] = std::array::from_fn(|i| center * g.closure.v_platform[i]);
    let p: [Vector3<f64>; 3] = std::array::from_fn(|i| w[i] - g.along[i]);
    let uw: [Vector3<f64>; 3] = std::array::from_fn(|i| g.u[i].cross(&w[i]));
    let moved = std::array::from_fn(|i| {
        let r = region.r[i];
        ((r * uw[i].dot(&x[i]).abs() + 0.5 * r * r * p[i].dot(&x[i]).abs()) * (1.0 + MARGIN)).min(r)
    });
    let start = through_y(moved);
    let per_rho = 1.55 * (y * 3f64.sqrt()).min(columns.iter().sum::<f64>());
    // (e + joints + per_rho rho) rho + y |g| + start <= rho: the smallest rho of
    // per_rho rho^2 - (1 - e - joints) rho + c <= 0.
    let (a, b, c) = (per_rho, 1.0 - e - joints, (y * residual.norm() + start) * (1.0 + MARGIN));
    let disc = b * b - 4.0 * a * c;
    let rho = (b - disc.sqrt()) / (2.0 * a) * (1.0 + 1e-6) + 1e-300;
    if b > 0.0 && disc > 0.0 && rho <= RHO_MAX && a * rho * rho - b * rho + c <= 0.0 {
        let kappa = e + joints + per_rho * rho;
        return Some(Ball { region: *region, center, rho, y_matrix, kappa, oriented: None });
    }
    let at_center = Center { x, w: &w, p, uw, residual, j0, y: y_matrix, moved, r: region.r };
    let oriented = OrientedBox::enclose(&at_center)?;
    let rho = oriented.radius();
    Some(Ball { region: *region, center, rho, y_matrix: oriented.p, kappa: 0.0, oriented: Some(oriented) })
}

/// The first-order model on the ball's region of the rotation `delta(q)` from `R_c`,
/// `R(q) = exp([delta]x) R_c`: `-Y G(0, q)` with the contraction's error.
fn increment(px: &Sampler, g: &GeneralLegs, span: &Span, ball: &Ball) -> AffineVec {
    let n = px.n;
    let region = &ball.region;
    // G(0, q)_i = (R_c v_i') . w_i(q) - cos alpha2_i.
    let residual: [Affine; 3] = std::array::from_fn(|i| {
        let (w, x) = (span.rotated(region.c[i], i, &n.w0[i], &n.uw0[i]), ball.center * g.closure.v_platform[i]);
        let along = span.constant(g.along[i].dot(&x) - g.closure.cos_alpha2[i]);
        span.add(&span.dot_const(&x, &w), &along)
    });
    // The model's error per component: the ball's `kappa rho`, or the box's `V (K rho)`.
    let errors: [f64; 3] = match &ball.oriented {
        None => [ball.kappa * ball.rho * (1.0 + MARGIN); 3],
        Some(b) => std::array::from_fn(|j| {
            ((0..3).map(|k| b.v[(j, k)].abs() * b.err[k]).sum::<f64>() + b.p_rounding[j]) * (1.0 + MARGIN)
        }),
    };
    std::array::from_fn(|k| {
        let e = errors[k];
        let y = ball.y_matrix.row(k);
        let terms: [Affine; 3] = std::array::from_fn(|i| span.scale(&residual[i], -y[i]));
        let d = span.add(&span.add(&terms[0], &terms[1]), &terms[2]);
        Affine { rem: d.rem + e, dev: d.dev + e, ..d }
    })
}

/// First-order models on the ball's region of the vectors `R x` for the platform-frame vectors
/// `xs`, from the rotation's model `delta`: `R_c x + delta x R_c x`, within `rho^2 / 2`.
fn turned<const N: usize>(span: &Span, ball: &Ball, delta: &AffineVec, xs: [Vector3<f64>; N]) -> [AffineVec; N] {
    let e2 = 0.5 * ball.rho * ball.rho * (1.0 + MARGIN);
    xs.map(|x| {
        let x = ball.center * x;
        // x + delta x x, componentwise: (dy xz - dz xy, dz xx - dx xz, dx xy - dy xx).
        let cross = [
            span.sub(&span.scale(&delta[1], x.z), &span.scale(&delta[2], x.y)),
            span.sub(&span.scale(&delta[2], x.x), &span.scale(&delta[0], x.z)),
            span.sub(&span.scale(&delta[0], x.y), &span.scale(&delta[1], x.x)),
        ];
        std::array::from_fn(|m| {
            let f = span.add(&span.constant(x[m]), &cross[m]);
            Affine { rem: f.rem + e2, dev: f.dev + e2, ..f }
        })
    })
}

/// The platform's columns (ordered as the Agile Eye's platform axes, as the measures take
/// them) on the ball's region, to second order, or `None` where some leg product may fall
/// below the sweep's threshold (the branch may leave the working mode): on a ball from
/// [`second_order_increment`], on an oriented box from the first-order model.
fn frame(px: &Sampler, g: &GeneralLegs, ball: &Ball) -> Option<[QuadVec; 3]> {
    let span = quadratic::Span::new(ball.region.r);
    if ball.oriented.is_some() {
        let v = first_order_frame(px, g, &Span { r: ball.region.r }, ball)?;
        return Some(v.map(|axis| axis.map(|m| span.lift(&m))));
    }
    let w: [QuadVec; 3] = std::array::from_fn(|i| intermediate_axis(px, g, &span, ball, i));
    let delta = second_order_increment(g, &span, ball, &w);
    if !legs_in_mode(px, g, ball) {
        let platform = second_order_turned(&span, ball, &delta, g.closure.v_platform);
        for (i, v) in platform.iter().enumerate() {
            // s_i w_i . (u_i x v_i) = s_i v_i . (w_i x u_i).
            let product = span.scale(&span.dot(v, &span.cross_const(&w[i], &g.u[i])), px.n.signs[i]);
            if !(span.bounds(&product).0 >= SAMPLE_SINGULAR_SINE * (1.0 + MARGIN)) {
                return None;
            }
        }
    }
    Some(second_order_turned(&span, ball, &delta, [Vector3::y(), Vector3::z(), Vector3::x()]))
}

/// Whether every leg product `s_i w_i . (u_i x v_i)` stays at least the sweep's threshold on
/// the ball's region, from its value at the center: on the region `v_i` turns by at most
/// `rho` from `R_c v_i'` (on an oriented box, `rho` is the radius of a ball holding it) and
/// `w_i` by at most `r_i`, so the product moves by at most `rho + r_i` (`false` where that
/// does not settle it).
fn legs_in_mode(px: &Sampler, g: &GeneralLegs, ball: &Ball) -> bool {
    let w = px.axes(&ball.region.c);
    (0..3).all(|i| {
        let at_center = px.n.signs[i] * (ball.center * g.closure.v_platform[i]).dot(&w[i].cross(&g.u[i]));
        let moved = (ball.rho + ball.region.r[i]) * (1.0 + MARGIN) + 8.0 * f64::EPSILON;
        at_center - moved >= SAMPLE_SINGULAR_SINE * (1.0 + MARGIN)
    })
}

/// The intermediate axis `w_i(q)` of leg `i` on the ball's region, to second order.
fn intermediate_axis(px: &Sampler, g: &GeneralLegs, span: &quadratic::Span, ball: &Ball, i: usize) -> QuadVec {
    let n = px.n;
    let w = span.rotated(ball.region.c[i], i, &n.w0[i], &n.uw0[i]);
    std::array::from_fn(|m| span.combine(g.along[i][m], [(1.0, &w[m])]))
}

/// `exp([d]x) x - (x + d x x + d x (d x x) / 2)` is at most `|d|^3 / 6 (1 + |d| / 4)` for a
/// unit `x`: Rodrigues' coefficients `sin t / t` and `(1 - cos t) / t^2` are within `t^2 / 6`
/// and `t^2 / 24` of `1` and `1 / 2`, on `|d x x| <= t` and `|d x (d x x)| <= t^2`.
fn exp_tail(t: f64) -> f64 {
    t * t * t / 6.0 * (1.0 + t / 4.0) * (1.0 + MARGIN)
}

/// Second-order models on the ball's region of the rotation `delta(q)` from `R_c`: one more
/// step of the contraction, `delta2 = T(delta1)` from `delta1 = T(0) = -Y G(0, q)`, within
/// `kappa |delta - delta1| <= kappa^2 rho` of the fixed point (`T` contracts the ball by
/// `kappa`, and `|delta - delta1| = |T(delta) - T(0)| <= kappa rho`). `G(delta1, q)_i` is
/// `x_i . w_i + (delta1 x x_i) . w_i + ((delta1 . x_i)(delta1 . w_i) - |delta1|^2 x_i . w_i) / 2`,
/// `x_i = R_c v_i'`, to within [`exp_tail`]`(rho)` (`delta1` lies in the ball, `x_i` and
/// `w_i` are unit vectors), which `Y` carries into component `k` as `sum_i |Y_ki|` times it.
/// `w` holds the intermediate axes' models on the region.
fn second_order_increment(g: &GeneralLegs, span: &quadratic::Span, ball: &Ball, w: &[QuadVec; 3]) -> QuadVec {
    let y = &ball.y_matrix;
    let x: [Vector3<f64>; 3] = std::array::from_fn(|i| ball.center * g.closure.v_platform[i]);
    let xw: [Quad; 3] = std::array::from_fn(|i| span.dot_const(&x[i], &w[i]));
    // G(0, q)_i = x_i . w_i(q) - cos alpha2_i, and delta1 = -Y G(0, q).
    let residual: [Quad; 3] = std::array::from_fn(|i| span.combine(-g.closure.cos_alpha2[i], [(1.0, &xw[i])]));
    let delta1: QuadVec = std::array::from_fn(|k| {
        span.combine(0.0, [(-y[(k, 0)], &residual[0]), (-y[(k, 1)], &residual[1]), (-y[(k, 2)], &residual[2])])
    });
    let square = span.dot(&delta1, &delta1);
    let at_delta1: [Quad; 3] = std::array::from_fn(|i| {
        // (d x x) . w = -d . (w x x), and (d x (d x x)) . w = (d . x)(d . w) - |d|^2 x . w.
        let first = span.dot(&delta1, &span.cross_const(&w[i], &x[i]));
        let turned = span.mul(&span.dot_const(&x[i], &delta1), &span.dot(&delta1, &w[i]));
        let shrunk = span.mul(&square, &xw[i]);
        span.combine(0.0, [(1.0, &residual[i]), (-1.0, &first), (0.5, &turned), (-0.5, &shrunk)])
    });
    let (tail, fixed) = (exp_tail(ball.rho), ball.kappa * ball.kappa * ball.rho * (1.0 + MARGIN));
    std::array::from_fn(|k| {
        let d = span.combine(
            0.0,
            [(1.0, &delta1[k]), (-y[(k, 0)], &at_delta1[0]), (-y[(k, 1)], &at_delta1[1]), (-y[(k, 2)], &at_delta1[2])],
        );
        let e = (y[(k, 0)].abs() + y[(k, 1)].abs() + y[(k, 2)].abs()) * tail + fixed;
        Quad { rem: d.rem + e, ..d }
    })
}

/// Second-order models on the ball's region of the vectors `R x` for the platform-frame unit
/// vectors `xs`, from the rotation's model `delta`:
/// `y + delta x y + (delta (delta . y) - |delta|^2 y) / 2`, `y = R_c x`, within
/// [`exp_tail`]`(rho)` (the fixed point lies in the ball).
fn second_order_turned<const N: usize>(
    span: &quadratic::Span,
    ball: &Ball,
    delta: &QuadVec,
    xs: [Vector3<f64>; N],
) -> [QuadVec; N] {
    let tail = exp_tail(ball.rho);
    let square = span.dot(delta, delta);
    xs.map(|x| {
        let y = ball.center * x;
        let along = span.dot_const(&y, delta);
        let [d0, d1, d2] = delta;
        // (delta x y)_m, then the second order's delta_m (delta . y) / 2 and -|delta|^2 y_m / 2.
        let term = |m: usize, a: (f64, &Quad), b: (f64, &Quad)| {
            let f = span.combine(y[m], [a, b, (0.5, &span.mul(&delta[m], &along)), (-0.5 * y[m], &square)]);
            Quad { rem: f.rem + tail, ..f }
        };
        [term(0, (y.z, d1), (-y.y, d2)), term(1, (y.x, d2), (-y.z, d0)), term(2, (y.y, d0), (-y.x, d1))]
    })
}

/// The platform's columns on the region to first order, with the leg products checked as in
/// [`frame`].
fn first_order_frame(px: &Sampler, g: &GeneralLegs, span: &Span, ball: &Ball) -> Option<[AffineVec; 3]> {
    let delta = increment(px, g, span, ball);
    let n = px.n;
    let unsettled = !legs_in_mode(px, g, ball);
    for (i, v) in unsettled.then(|| turned(span, ball, &delta, g.closure.v_platform)).iter().flatten().enumerate() {
        let w = span.rotated(ball.region.c[i], i, &n.w0[i], &n.uw0[i]);
        let w: AffineVec = std::array::from_fn(|m| span.add(&w[m], &span.constant(g.along[i][m])));
        // s_i w_i . (u_i x v_i) = s_i v_i . (w_i x u_i).
        let wu = [
            span.sub(&span.scale(&w[1], g.u[i].z), &span.scale(&w[2], g.u[i].y)),
            span.sub(&span.scale(&w[2], g.u[i].x), &span.scale(&w[0], g.u[i].z)),
            span.sub(&span.scale(&w[0], g.u[i].y), &span.scale(&w[1], g.u[i].x)),
        ];
        let product = span.scale(&span.dot(v, &wu), n.signs[i]);
        if !(span.range(&product).0 >= SAMPLE_SINGULAR_SINE * (1.0 + MARGIN)) {
            return None;
        }
    }
    Some(turned(span, ball, &delta, [Vector3::y(), Vector3::z(), Vector3::x()]))
}

impl Ball {
    /// The branch at `offsets` of the ball's region: Newton's solution from its center,
    /// accepted only inside the ball (where the solution is unique, so the branch's).
    pub(crate) fn branch_at(&self, px: &Sampler, g: &GeneralLegs, offsets: &[f64; 3]) -> Option<Rotation3<f64>> {
        let w = px.axes(offsets);
        newton(px, g, &w, &self.center, &self.y_matrix).filter(|r| match &self.oriented {
            None => angle(&self.center, r) <= self.rho * (1.0 - MARGIN),
            Some(b) => b.holds(&self.center, r),
        })
    }
}

/// The first step of a [`Path`], as a share of its segment, and the largest it doubles back
/// to; [`follow`]'s paths, short segments inside a region that could not be enclosed, try
/// the whole segment first.
const FIRST_STEP: f64 = 0.125;
/// Steps shorter than this share of the segment end a [`Path`].
const SHORTEST_STEP: f64 = 1.0 / 4096.0;

/// The branch followed along the segment from a point where it is known to another, each
/// step proven by the contraction: step `k` encloses the region centred at the last point
/// reached that covers the segment up to the next one, so that Newton's solution there,
/// accepted only inside the ball, is the branch (the closure has one solution in the ball,
/// continuous over the region, and the set where it is the branch is open and closed). Steps
/// halve where a region cannot be enclosed and double (up to the first step) where it can.
///
/// Yields each point reached, as `(t, offsets, branch, ball)`: the share of the segment, the
/// offsets, the branch there and the ball of the region that reached it (which holds the
/// point). It ends at `t = 1`, or earlier where a step shorter than [`SHORTEST_STEP`] still
/// fails.
pub(crate) struct Path<'a> {
    px: &'a Sampler<'a>,
    g: &'a GeneralLegs,
    from: [f64; 3],
    d: [f64; 3],
    t: f64,
    branch: Rotation3<f64>,
    step: f64,
    first: f64,
}

impl<'a> Path<'a> {
    /// The path from `from`, where the branch is `branch`, to `to`, in steps of at most
    /// [`FIRST_STEP`].
    pub(crate) fn new(
        px: &'a Sampler<'a>,
        g: &'a GeneralLegs,
        from: [f64; 3],
        branch: Rotation3<f64>,
        to: [f64; 3],
    ) -> Self {
        Self::stepping(px, g, from, branch, to, FIRST_STEP)
    }

    /// The path in steps of at most `first` of the segment.
    fn stepping(
        px: &'a Sampler<'a>,
        g: &'a GeneralLegs,
        from: [f64; 3],
        branch: Rotation3<f64>,
        to: [f64; 3],
        first: f64,
    ) -> Self {
        Path { px, g, from, d: std::array::from_fn(|j| to[j] - from[j]), t: 0.0, branch, step: first, first }
    }

    fn at(&self, t: f64) -> [f64; 3] {
        std::array::from_fn(|j| self.from[j] + self.d[j] * t)
    }
}

impl Iterator for Path<'_> {
    type Item = (f64, [f64; 3], Rotation3<f64>, Ball);

    fn next(&mut self) -> Option<Self::Item> {
        while self.t < 1.0 {
            let next = (self.t + self.step).min(1.0);
            let (here, there) = (self.at(self.t), self.at(next));
            // The region about the point reached, covering the segment to `next`.
            let region = Region { c: here, r: self.d.map(|x| x.abs() * (next - self.t)) };
            let reached = enclose(self.px, self.g, &region, self.branch)
                .and_then(|ball| Some((ball.branch_at(self.px, self.g, &there)?, ball)));
            let Some((branch, ball)) = reached else {
                self.step /= 2.0;
                if self.step < SHORTEST_STEP {
                    self.t = f64::INFINITY;
                    return None;
                }
                continue;
            };
            (self.t, self.branch, self.step) = (next, branch, (self.step * 2.0).min(self.first));
            return Some((next, there, branch, ball));
        }
        None
    }
}

/// The branch at `to` and a ball holding `to`, followed from the center of `ball` ([`Path`]).
fn follow(px: &Sampler, g: &GeneralLegs, ball: &Ball, to: [f64; 3]) -> Option<(Rotation3<f64>, Ball)> {
    let (t, _, branch, reached) = Path::stepping(px, g, ball.region.c, ball.center, to, 1.0).last()?;
    (t == 1.0).then_some((branch, reached))
}

/// The measures of the branch at `offsets` of the region of `ball`.
fn sample(px: &Sampler, g: &GeneralLegs, ball: &Ball, offsets: [f64; 3]) -> Option<Sample> {
    let r = ball.branch_at(px, g, &offsets)?;
    Some(Sample::new(offsets, px.n.measures(&platform_axes(&r))))
}

/// What a pixel's searches learn of a region, shared by its two goals (whose first regions
/// are the same): the branch at its center, and its ball with the platform's columns there
/// (`None` where it could not be enclosed or modelled), keyed by the region's bits. The
/// entries (about 1.3 kB each) stay where they were first stored; the map holds their indices.
struct Known {
    index: BTreeMap<[u64; 6], u32>,
    entries: Vec<(Rotation3<f64>, Option<Enclosed>)>,
}

impl Known {
    /// Room for the regions of most pixels' searches (some 40 next to the singularities), so
    /// that the entries are seldom moved as they grow.
    const ROOM: usize = 64;

    fn new() -> Self {
        Known { index: BTreeMap::new(), entries: Vec::with_capacity(Self::ROOM) }
    }

    fn key(region: &Region) -> [u64; 6] {
        std::array::from_fn(|k| if k < 3 { region.c[k] } else { region.r[k - 3] }.to_bits())
    }

    /// The index of `region`'s entry, where known.
    fn find(&self, region: &Region) -> Option<usize> {
        self.index.get(&Self::key(region)).map(|&k| k as usize)
    }

    /// Stores `region`'s entry, returning its index.
    fn insert(&mut self, region: &Region, entry: (Rotation3<f64>, Option<Enclosed>)) -> usize {
        self.index.insert(Self::key(region), self.entries.len() as u32);
        self.entries.push(entry);
        self.entries.len() - 1
    }
}

/// A region's ball and the platform's columns on it.
type Enclosed = (Ball, [QuadVec; 3]);

/// The implicit stage's analysis of regions for one goal: each region queued with the index
/// among `balls` of the last enclosed region holding it (the ball its center's solution is
/// checked against); `known` holds the regions met before, `failed` counts those that could
/// not be enclosed or modelled.
struct Implicit<'a> {
    px: &'a Sampler<'a>,
    g: &'a GeneralLegs,
    goal: Goal,
    s: &'a mut Search,
    known: &'a mut Known,
    balls: Vec<Ball>,
    failed: usize,
}

impl Stage for Implicit<'_> {
    type Item = u32;

    fn limit(&self) -> f64 {
        self.s.limit(self.goal)
    }

    fn analyse(&mut self, region: Region, holder: u32, upper: f64, open: &mut Open<u32>) -> Option<f64> {
        let (px, g, goal) = (self.px, self.g, self.goal);
        let (entry, index) = match self.known.find(&region) {
            Some(entry) => (entry, holder),
            None => {
                // The branch at the center: from the holder's ball where its region holds the
                // center (the part of a region that could not be enclosed may lie outside), else
                // followed there from the holder's center, the ball that reaches it becoming
                // the holder.
                let (center, index) = if self.balls[holder as usize].region.contains(&region.c) {
                    (self.balls[holder as usize].branch_at(px, g, &region.c)?, holder)
                } else {
                    let (center, reached) = follow(px, g, &self.balls[holder as usize], region.c)?;
                    self.balls.push(reached);
                    (center, (self.balls.len() - 1) as u32)
                };
                let ball = if region.is_point() { None } else { enclose(px, g, &region, center) };
                let enclosed = ball.and_then(|b| Some((b, frame(px, g, &b)?)));
                (self.known.insert(&region, (center, enclosed)), index)
            }
        };
        let (center, enclosed) = &self.known.entries[entry];
        let Some((ball, v)) = enclosed else {
            if region.is_point() {
                let here = Sample::new(region.c, px.n.measures(&platform_axes(center)));
                self.s.attain(px, &here, region.c);
                return Some(goal.value(&here));
            }
            return split_failed(open, &region, upper, index, &mut self.failed, px.eps());
        };
        // The center's branch, as solved to rounding.
        self.s.attain(px, &Sample::new(region.c, px.n.measures(&platform_axes(center))), region.c);
        let span = quadratic::Span::new(region.r);
        // A goal's own condition failing on the region (alpha below 90 deg, every rotation
        // within 120 deg of the nominal) splits it, its ball holding the parts' centers.
        let Some(model) = goal.model(px, &span, v, &self.s.tilt_direction(px, &region, v)) else {
            self.balls.push(*ball);
            let held = (self.balls.len() - 1) as u32;
            return split_failed(open, &region, upper, held, &mut self.failed, px.eps());
        };
        let bound = model.upper(&span).min(upper);
        if bound <= self.s.limit(goal) {
            return Some(bound);
        }
        // The branch where the model points: the value it attains may close other regions.
        let toward = model.toward(&region, px.eps());
        if let Some(at) = sample(px, g, ball, toward) {
            self.s.attain(px, &at, toward);
        }
        if bound <= self.s.limit(goal) {
            return Some(bound);
        }
        self.balls.push(*ball);
        let held = (self.balls.len() - 1) as u32;
        Some(model.parts(&region, bound, self.s.limit(goal), |part, upper| open.push(upper, part, held)))
    }
}

/// Maximises `goal` over the box by [`branch_bound::maximize`] within `budget` regions, `root`
/// the ball holding the whole box's center (the whole box's own, or a smaller one's about the
/// nominal): the largest bound left (radians), or `None` where it cannot close; `known` holds
/// the regions met before.
fn maximize(
    px: &Sampler,
    g: &GeneralLegs,
    root: &Ball,
    goal: Goal,
    s: &mut Search,
    budget: usize,
    known: &mut Known,
) -> Option<f64> {
    let mut stage = Implicit { px, g, goal, s, known, balls: vec![*root], failed: 0 };
    branch_bound::maximize(&mut stage, Region::whole(px.eps()), 0, budget)
}

/// A region that could not be enclosed or modelled, split into parts held by `holder` under
/// its parent's bound `upper` (nothing closed: negative infinity); `None` where the search gives
/// up instead (the region is already narrower than [`SMALLEST`] of `eps` on every axis, or more
/// than [`MAX_FAILURES`] regions failed).
fn split_failed(
    open: &mut Open<u32>,
    region: &Region,
    upper: f64,
    holder: u32,
    failed: &mut usize,
    eps: f64,
) -> Option<f64> {
    *failed += 1;
    if !region.r.iter().any(|&r| r > eps * SMALLEST) || *failed > MAX_FAILURES {
        return None;
    }
    open.split(region, upper, || holder);
    Some(f64::NEG_INFINITY)
}

/// The pixel of `px`, a robot other than the Agile Eye: certified where both measures close
/// within `tol`, unresolved (with the values attained) elsewhere; `None` where not even the
/// whole box can be enclosed.
pub(crate) fn settle(px: &Sampler, g: &GeneralLegs, tol: f64, budget: usize) -> Option<PixelMax> {
    // The whole box's ball, or else that of the largest box about the nominal of half, a
    // quarter ... of its size that can be enclosed: the search follows the branch from it to
    // the centers of the regions it does not hold.
    let root = (0..=ROOT_HALVINGS)
        .map(|k| Region { c: [0.0; 3], r: [px.eps() * 2f64.powi(-k); 3] })
        .find_map(|region| enclose(px, g, &region, g.r0))?;
    // The root's center is the nominal, where the branch is `R0`.
    let nominal = Sample::new([0.0; 3], px.n.measures(&px.n.v0));
    let zero = Attained { value: 0.0, at: [0.0; 3] };
    let toward = px.n.normal_part(&nominal.m.d1).try_normalize(1e-9).unwrap_or_else(|| any_normal(&px.n.d0));
    let mut s = Search::new(zero, zero, tol, toward);
    s.attain(px, &nominal, [0.0; 3]);
    for corner in crate::sweep::joint_box::VERTEX_SIGNS.iter().map(|v| root.region.vertex(*v)) {
        if let Some(c) = sample(px, g, &root, corner) {
            s.attain(px, &c, corner);
        }
    }
    // The whole box, where the searches start, is the root's region or one that could not be
    // enclosed about the nominal, whose branch is `R0`.
    let mut known = Known::new();
    let whole = Region::whole(px.eps());
    let enclosed = if root.region == whole { frame(px, g, &root).map(|v| (root, v)) } else { None };
    known.insert(&whole, (g.r0, enclosed));
    let alpha_upper = maximize(px, g, &root, Goal::Tilt, &mut s, budget, &mut known);
    let beta_upper = alpha_upper.and_then(|_| maximize(px, g, &root, Goal::Twist, &mut s, budget, &mut known));
    let (alpha, beta) = (s.alpha, s.beta);
    let settled =
        |upper: Option<f64>, value: f64| upper.filter(|u| *u <= value * (1.0 + tol)).map(|u| at_least(u, value));
    let (a, b) = (settled(alpha_upper, alpha.value), settled(beta_upper, beta.value));
    let status = if a.is_some() && b.is_some() { Status::Certified } else { Status::Unresolved };
    let upper = |u: Option<f64>| u.unwrap_or(f64::INFINITY);
    Some(px.result((alpha.value, alpha.at, upper(a)), (beta.value, beta.at, upper(b)), status))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::WorkingMode;
    use crate::robot::file;
    use crate::sweep::nominal::Nominal;
    use crate::tilt_torsion::TiltTorsion;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// The Agile Eye's geometry as a robot file: the general path, whose branch next to the
    /// serial singularities `v_i = -u_i` of the slice sigma = 120 deg has gains in the hundreds.
    const AGILE_EYE_SYMMETRIC: &str = include_str!("../../../../tests/common/agile-eye-symmetric.toml");

    #[test]
    fn the_second_order_model_holds_the_branch_and_is_tighter_than_the_first() {
        // Where the ball holds, at offsets of its region: the platform's columns on the branch
        // (followed from the center in 32 Newton steps) lie within the second-order models'
        // remainders, which are not vacuous, and which are below the first-order models'.
        let robot = file::parse(AGILE_EYE_SYMMETRIC, "aes").unwrap();
        let mut rng = StdRng::seed_from_u64(7);
        let (mut balls, mut tighter, mut worst) = (0, 0, 0.0f64);
        for k in 0..600 {
            let (phi, theta) = (rng.random_range(-180.0..180.0f64), rng.random_range(10.0..88.0f64));
            let sigma = [120.0f64, 0.0, 60.0][k % 3];
            let tt = TiltTorsion::new(phi.to_radians(), theta.to_radians(), sigma.to_radians());
            let r0 = robot.orientation_from_tt(tt);
            let eps = [0.01f64, 0.1, 1.0][(k / 3) % 3].to_radians();
            let Ok(n) = Nominal::of_robot(&robot, &r0, eps, WorkingMode::HOME.signs()) else { continue };
            let (px, g) = (Sampler::new(&n), n.general.as_ref().unwrap());
            // The whole box, or a half-box about a point of it, whose branch is followed there.
            let region = if k % 2 == 0 {
                Region { c: [0.0; 3], r: [eps; 3] }
            } else {
                Region { c: std::array::from_fn(|_| eps * rng.random_range(-0.5..0.5)), r: [eps / 2.0; 3] }
            };
            let follow = |to: &[f64; 3], from: &[f64; 3], start: Rotation3<f64>| {
                let mut branch = start;
                for step in 1..=32 {
                    let at = std::array::from_fn(|j| from[j] + (to[j] - from[j]) * step as f64 / 32.0);
                    branch = g.closure.solve(&px.axes(&at), &branch, None, 40, 1e-15)?;
                }
                Some(branch)
            };
            let Some(center) = follow(&region.c, &[0.0; 3], g.r0) else { continue };
            let Some(ball) = enclose(&px, g, &region, center) else { continue };
            if ball.oriented.is_some() {
                continue;
            }
            let (Some(second), Some(first)) =
                (frame(&px, g, &ball), first_order_frame(&px, g, &Span { r: region.r }, &ball))
            else {
                continue;
            };
            balls += 1;
            let rem = |v: &[QuadVec; 3]| v.iter().flatten().map(|m| m.rem).fold(0.0, f64::max);
            let first_rem = first.iter().flatten().map(|m| m.rem).fold(0.0, f64::max);
            tighter += usize::from(rem(&second) < first_rem);
            for _ in 0..8 {
                let q: [f64; 3] = std::array::from_fn(|j| region.c[j] + region.r[j] * rng.random_range(-1.0..=1.0));
                let branch = follow(&q, &region.c, center).unwrap();
                let columns = platform_axes(&branch);
                let d: [f64; 3] = std::array::from_fn(|j| q[j] - region.c[j]);
                for (model, column) in second.iter().zip(&columns) {
                    for m in 0..3 {
                        let f = &model[m];
                        let off = (column[m] - f.value - quadratic::quadratic_at(&f.grad, &f.hess, &d)).abs();
                        assert!(off <= f.rem * (1.0 + 1e-9) + 1e-15, "{off:e} against {:e} at {q:?}", f.rem);
                        worst = worst.max(off / f.rem);
                    }
                }
            }
        }
        assert!(balls > 150, "only {balls} balls");
        assert!(worst > 1e-3, "vacuous: the worst error is {worst} of its bound");
        assert!(tighter == balls, "{tighter} of {balls} tighter");
    }

    #[test]
    fn the_oriented_box_holds_the_branch_and_bounds_its_models_error() {
        // Where the ball fails and the box holds, at offsets of the region: the branch
        // (followed from the center in 32 Newton steps) lies in the box, and its distance from
        // the model's first step `-P G(0, q)` stays within the box's errors, coordinate by
        // coordinate, which are not vacuous.
        let robot = file::parse(AGILE_EYE_SYMMETRIC, "aes").unwrap();
        let mut rng = StdRng::seed_from_u64(5);
        let (mut boxes, mut worst) = (0, [0.0f64; 3]);
        for k in 0..400 {
            let (phi, theta) = (rng.random_range(-180.0..180.0f64), rng.random_range(70.0..86.0f64));
            let tt = TiltTorsion::new(phi.to_radians(), theta.to_radians(), 120f64.to_radians());
            let r0 = robot.orientation_from_tt(tt);
            let eps = [0.01f64, 0.1][k % 2].to_radians();
            let Ok(n) = Nominal::of_robot(&robot, &r0, eps, WorkingMode::HOME.signs()) else { continue };
            let (px, g) = (Sampler::new(&n), n.general.as_ref().unwrap());
            let region = Region { c: [0.0; 3], r: [eps / [1.0, 2.0, 4.0][k % 3]; 3] };
            let Some(ball) = enclose(&px, g, &region, g.r0) else { continue };
            let Some(b) = ball.oriented else { continue };
            boxes += 1;
            for _ in 0..12 {
                let q: [f64; 3] = std::array::from_fn(|j| region.c[j] + region.r[j] * rng.random_range(-1.0..=1.0));
                let mut branch = ball.center;
                for step in 1..=32 {
                    let at = std::array::from_fn(|j| region.c[j] + (q[j] - region.c[j]) * step as f64 / 32.0);
                    branch = g.closure.solve(&px.axes(&at), &branch, None, 40, 1e-15).unwrap();
                }
                assert!(b.holds(&ball.center, &branch), "the branch outside the box at {q:?}");
                let delta = crate::rotation::rotation_vector(&(branch * ball.center.inverse()));
                let first = -(b.p * g.closure.at(&ball.center, &px.axes(&q)).0);
                let off = b.v.transpose() * (delta - first);
                for j in 0..3 {
                    assert!(
                        off[j].abs() <= b.err[j] * (1.0 + 1e-9) + 1e-15,
                        "coordinate {j}: {off:?} against {:?}",
                        b.err
                    );
                    worst[j] = worst[j].max(off[j].abs() / b.err[j]);
                }
            }
        }
        assert!(boxes > 40, "only {boxes} oriented boxes");
        assert!(worst.iter().all(|&w| w > 5e-3), "{worst:?}");
    }
}

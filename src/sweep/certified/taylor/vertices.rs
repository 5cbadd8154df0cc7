//! The maxima proven at vertices from the Taylor model (see the parent module): the twist
//! by monotonicity along every axis, the tilt by the arcs of directions on which its
//! projections are not monotone.

use super::expansion::Expansion;
use super::{PerAxis, at_signs, row_sums};
use crate::sweep::certified::margin::MARGIN;
use crate::sweep::certified::pixel::{Sample, Sampler};
use crate::sweep::joint_box::{VERTEX_SIGNS, vertex};

/// Arcs about a column's normal wider than `asin(MAX_ARC_SINE)` on either side are not
/// tried: the support bound grows with `tan` of the half-width, and would not settle the
/// pixel.
const MAX_ARC_SINE: f64 = 0.5;

/// The sample at `at`, where it is proven on the branch: the Agile Eye's sign-matched closed
/// form is; another robot's Newton solution is where it lies near enough to the nominal for
/// the model's uniqueness ball (`Expansion::branch_trace`), or else within the ball about the
/// model's own rotation at `at` (`Expansion::branch_ball`, one more solve for the axes).
fn branch_sample(px: &Sampler, model: &Expansion, at: [f64; 3]) -> Option<Sample> {
    let s = px.sample(at).ok()?;
    match (&px.n.general, model.branch_trace) {
        (None, _) => Some(s),
        (Some(_), Some(trace)) if s.m.one_plus_trace >= trace => Some(s),
        (Some(_), _) => {
            let ball = model.branch_ball.as_ref()?;
            let c = px.configuration(at).ok()?;
            ball.holds(&px.n.v0, &c.v, &at).then_some(s)
        }
    }
}

/// A maximum and the vertex of the box where it is attained.
pub(super) type AtVertex = (f64, [f64; 3]);

/// The largest `beta = |tau|` and its vertex, where the twist is monotone along every axis.
pub(super) fn twist_max(px: &Sampler, model: &Expansion) -> Option<AtVertex> {
    let eps = px.eps();
    let rows = row_sums(&model.h);
    let monotone = |k: usize| model.g[k].abs() > (2.0 * eps * rows[k] + model.b.tau_slope[k]) * (1.0 + MARGIN);
    if !(monotone(0) && monotone(1) && monotone(2)) {
        return None;
    }
    let signs = model.g.map(f64::signum);
    let (up, down) = (vertex(eps, &signs), vertex(-eps, &signs));
    // s^(up) = g . up + Q and -s^(down) = g . up - Q: the quadratic part decides which way
    // twists further, where it beats the remainder.
    let quad = eps * eps * at_signs(&model.h, &signs);
    let plus = || Some((branch_sample(px, model, up)?.tau(), up));
    let minus = || Some((-branch_sample(px, model, down)?.tau(), down));
    if quad.abs() <= model.b.tau * (1.0 + MARGIN) {
        let (p, m) = (plus()?, minus()?);
        Some(if m.0 > p.0 { m } else { p })
    } else if quad > 0.0 {
        plus()
    } else {
        minus()
    }
}

/// The largest alpha and its vertex, where the tilt's maximum is proven at one.
pub(super) fn tilt_max(px: &Sampler, model: &Expansion) -> Option<AtVertex> {
    let eps = px.eps();
    let (r1, r2) = (row_sums(&model.x1), row_sums(&model.x2));
    // |n . d(x - m delta)/d delta_j| <= slack[j] for every unit n; |x - m delta| <= spread.
    let slack: PerAxis = std::array::from_fn(|j| 2.0 * eps * (r1[j] + r2[j]) + model.b.x_slope[j]);
    let spread = eps * eps * (r1[0] + r1[1] + r1[2] + r2[0] + r2[1] + r2[2]) + model.b.x;
    let values = vertex_values(eps, model);
    let mut best = 0;
    for (k, value) in values.iter().enumerate() {
        if value.0 > values[best].0 {
            best = k;
        }
    }
    // Checked first against the most any vertex can attain, so that a sure failure costs no
    // DK solve.
    let arcs = arc_bound(eps, model, &slack)? + spread;
    if !(arcs < (values[best].0.sqrt() + model.b.x) * (1.0 - MARGIN)) {
        return None;
    }
    let top = best_vertex(px, model, &values, values[best].1)?;
    if !(arcs < top.sin_alpha * (1.0 - MARGIN)) {
        return None;
    }
    Some((top.alpha(), top.offsets))
}

/// The model's squared `|x^|` at the vertices, with the vertices, by opposite pairs
/// `eps s`, `-eps s` with `s_0 = +1`: `x^(+-eps s) = +-eps m s + eps^2 Q(s)`.
fn vertex_values(eps: f64, model: &Expansion) -> [(f64, [f64; 3]); 8] {
    let m = &model.m;
    let mut values = [(0.0, [0.0; 3]); 8];
    for k in 0..4 {
        let s = VERTEX_SIGNS[1 | k << 1];
        let lin = [0, 1].map(|c| eps * (m[0][c] + s[1] * m[1][c] + s[2] * m[2][c]));
        let quad = [at_signs(&model.x1, &s), at_signs(&model.x2, &s)].map(|q| eps * eps * q);
        let norm2 = |sign: f64| (sign * lin[0] + quad[0]).powi(2) + (sign * lin[1] + quad[1]).powi(2);
        values[2 * k] = (norm2(1.0), vertex(eps, &s));
        values[2 * k + 1] = (norm2(-1.0), vertex(-eps, &s));
    }
    values
}

/// A bound of `|x|` on the arcs of unit directions `n` where some `n . x` is not monotone
/// along some axis, before the spread of the quadratic part and remainder; `None` where an
/// arc is too wide. Off those arcs the maximum of `|x| = max_n n . x` is at a vertex; on the
/// arc about the normal of `m_j`, of half-width `asin(slack_j / |m_j|)`, it is below the
/// zonotope's support, largest at an end of the arc up to `1 / cos`. At the ends
/// `n = cos (m_j^perp) +- sin (m_j) / |m_j|`, and
/// `support / cos = eps sum_k |m_j x m_k +- tan (m_j . m_k)| / |m_j|`.
fn arc_bound(eps: f64, model: &Expansion, slack: &PerAxis) -> Option<f64> {
    let m = &model.m;
    let cross = |j: usize, k: usize| m[j][0] * m[k][1] - m[j][1] * m[k][0];
    let dots = |j: usize, k: usize| m[j][0] * m[k][0] + m[j][1] * m[k][1];
    let mut arcs = f64::NEG_INFINITY;
    for (j, slack) in slack.iter().enumerate() {
        let len = dots(j, j).sqrt();
        let inv = 1.0 / len;
        let sin = slack * inv;
        if !(sin <= MAX_ARC_SINE) {
            return None;
        }
        let tan = sin / (1.0 - sin * sin).sqrt();
        let end = |t: f64| (0..3).map(|k| (cross(j, k) + t * dots(j, k)).abs()).sum::<f64>();
        arcs = arcs.max(eps * inv * end(tan).max(end(-tan)));
    }
    Some(arcs)
}

/// The vertex of largest sampled tilt, starting from `start`: every other vertex is shown
/// below the best one so far by the model or sampled (the best so far only grows, so earlier
/// verdicts stand).
fn best_vertex(px: &Sampler, model: &Expansion, values: &[(f64, [f64; 3]); 8], start: [f64; 3]) -> Option<Sample> {
    let mut top = branch_sample(px, model, start)?;
    let below = |x2: f64, top: f64| {
        let room = top * (1.0 - MARGIN) - model.b.x;
        room > 0.0 && x2 < room * room
    };
    for &(x2, v) in values {
        if v == top.offsets || below(x2, top.sin_alpha) {
            continue;
        }
        let s = branch_sample(px, model, v)?;
        // By the reported angle: vertices that tie exactly can differ in its last bit.
        if s.sin_alpha > top.sin_alpha || (s.sin_alpha == top.sin_alpha && s.alpha() > top.alpha()) {
            top = s;
        }
    }
    Some(top)
}

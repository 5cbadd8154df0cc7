//! The whole box at once, from a second-order Taylor model of the DK at the nominal pose
//! with proven remainders on its values and first derivatives: where those settle both
//! measures, the pixel costs two DK solves (rarely three or four), with no enclosure and no
//! bisection. It applies while the platform turns by at most [`W_MAX`] over the box.
//!
//! **The model** (`expansion.rs`). The platform is `v_i = exp([omega]) v0_i`, with `omega` the
//! rotation vector of `R R0^T` (base frame); leg `i` closes where
//! `G_i(omega, delta) = w_i(delta_i) . exp([omega]) v0_i = 0`,
//! `w_i = cos delta_i w0_i + sin delta_i uw0_i`. Order by order in `delta`, with the rows
//! `A_i = w0_i x v0_i` and `b_i = uw0_i . v0_i` of the velocity relation at the nominal:
//! - first: `A_i . omega1 = b_i delta_i`, so `omega1 = J delta`, `J = A^-1 diag(b)`;
//! - second: `A_i . omega2 = q_i` with
//!   `q_i = (w0_i . omega1)(v0_i . omega1) / 2 + delta_i (c_i . omega1)`, `c_i = v0_i x uw0_i`.
//!
//! **The remainder** (`remainder.rs`). At `omega^ = omega1 + omega2` every `|G_i|` is of third
//! order, bounded term by term. With `C = A^-1` (as computed; `D_omega G = -A` at the
//! nominal), `|C y| <= sum_i |C_i| |y_i|` over its columns, and
//! `kappa = sum_i |C_i| (1.5 |omega| + eps)` bounding `|I + C D_omega G|` on a ball of radius
//! `rho` about `omega^` (each row of `D_omega G` is within that of `-A`'s),
//! `|C G(omega^)| + kappa rho <= rho` with `kappa < 1` makes `omega -> omega + C G` a
//! contraction of the ball (Krawczyk): the DK has exactly one solution in it, continuous in
//! `delta` from the nominal, and no leg gets near a singularity there
//! (`|u_i x v_i| >= |b_i| - |omega|`), so it is the branch the sign-matched closed form
//! returns, and `|omega - omega^| <= rho` on the whole box. Differentiating
//! `G(omega(delta), delta) = 0` bounds the derivatives the same way:
//! `D(omega - omega^) = -K^-1 Phi` with `|K^-1 y| <= |C y| / (1 - kappa)` and `Phi` the
//! derivative of the model's residual, of second order. The residual is bounded from norms
//! first; where that settles nothing, leg by leg from the model's own projections on each
//! leg's axes, which next to singularities (where `omega^` lies along the direction `A`
//! nearly annuls) is orders of magnitude finer. Another robot's samples, solved by Newton's
//! method, are the branch where they lie in the contraction's ball: about the nominal, or
//! about the model's `omega^` at their own offsets (`expansion.rs: BranchBall`).
//!
//! **The measures.** The twist `tau = 2 atan(tan(|omega|/2) / |omega| (omega . d0))` differs
//! from `s = omega . d0` by third-order terms, and its gradient from `d0` by second-order
//! ones; `sin alpha = |x|`, `x` the part of `exp([omega]) d0` normal to `d0`, whose model is
//! `x^ = (omega . e2 + (omega . e1)(omega . d0)/2, -omega . e1 + (omega . e2)(omega . d0)/2)`
//! in a frame `(d0, e1, e2 = d0 x e1)`. Both models are quadratic in `delta`.
//!
//! **Exactness** (`vertices.rs`). The twist is monotone along axis `j` on the whole box where
//! its model's derivative `g_j + 2 (H delta)_j` keeps its sign with room for the remainder:
//! then its largest and smallest values are at the vertex its gradient points to and at the
//! opposite one, exactly. For the tilt, `|x| = max n . x` over unit vectors `n` of the plane;
//! where every `n . x` is monotone along every axis (outside narrow arcs about the normals of
//! the columns `m_j` of the linear part) its maximum is at a vertex, so below the largest
//! `|x|` of a vertex; on those arcs it is below the support of the zonotope `M box` plus the
//! model's quadratic part and remainder. When that bound falls short of the best vertex's
//! `|x|`, that vertex is the maximum, exactly. So both maxima are attained at vertices, with
//! `upper = lower`.
//!
//! **Rounding.** `A`'s rows are unit vectors, and the model is used only where
//! `sum_i |C_i| <= CONDITION_MAX`, so the rounding of `C` and of the identities used for
//! `b_i` and `c_i` (which hold up to the nominal's rounded closure `w0_i . v0_i`) stays many
//! orders of magnitude below the relative margin of every inequality (`margin.rs`).
//!
//! Any failed condition hands the pixel to the enclosures and the branch and bound, which
//! give the same answer where both apply.

mod expansion;
mod remainder;
mod vertices;

use super::pixel::Sampler;
use crate::sweep::method::{PixelMax, Status};
use expansion::Expansion;
use vertices::AtVertex;

/// The largest rotation `|omega|` over the box the model is used for, and the bounds of the
/// exponential's series it needs there: `sum_{k >= n} W^k / k! <= EXP_n W^n` for `W <= W_MAX`
/// (so also for the derivatives of the remainders, whose series start one term lower), and
/// `e^W <= EXP`.
const W_MAX: f64 = 0.2;
const EXP1: f64 = 1.11;
const EXP2: f64 = 0.54;
const EXP3: f64 = 0.18;
const EXP4: f64 = 0.045;
const EXP5: f64 = 0.009;
const EXP: f64 = 1.23;

/// Per joint axis: a slope, a bound, a row of a quadratic form.
type PerAxis = [f64; 3];

/// A quadratic form `delta^T H delta` on the joint offsets, by its entries
/// `[H00, H11, H22, H01, H02, H12]`.
type Quadratic = [f64; 6];

/// `sum_k |H_jk|` for each row `j`.
fn row_sums(h: &Quadratic) -> PerAxis {
    let a = h.map(f64::abs);
    [a[0] + a[3] + a[4], a[1] + a[3] + a[5], a[2] + a[4] + a[5]]
}

/// `delta^T H delta`.
fn form_at(h: &Quadratic, d: &PerAxis) -> f64 {
    h[0] * d[0] * d[0]
        + h[1] * d[1] * d[1]
        + h[2] * d[2] * d[2]
        + 2.0 * (h[3] * d[0] * d[1] + h[4] * d[0] * d[2] + h[5] * d[1] * d[2])
}

/// `s^T H s` for a sign pattern `s` (`s_j = +-1`).
fn at_signs(h: &Quadratic, s: &PerAxis) -> f64 {
    h[0] + h[1] + h[2] + 2.0 * (h[3] * s[0] * s[1] + h[4] * s[0] * s[2] + h[5] * s[1] * s[2])
}

/// The pixel of `px` with both maxima proven at vertices from the model; `None` where the
/// model does not settle it. Norm bounds of the residual first; next to singularities, the
/// finer ones leg by leg.
pub(super) fn settle(px: &Sampler) -> Option<PixelMax> {
    let (twist, alpha) = maxima(px, false).or_else(|| maxima(px, true))?;
    Some(px.result((alpha.0, alpha.1, alpha.0), (twist.0, twist.1, twist.0), Status::Certified))
}

/// The twist's and the tilt's maxima with their vertices, from the model with the residual
/// bounded leg by leg where `refined`.
fn maxima(px: &Sampler, refined: bool) -> Option<(AtVertex, AtVertex)> {
    // Borrowed where it is built: the model is a few hundred bytes, not worth a move.
    let Some(model) = &Expansion::new(px.n, refined) else { return None };
    Some((vertices::twist_max(px, model)?, vertices::tilt_max(px, model)?))
}

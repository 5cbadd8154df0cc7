//! The remainders of the Taylor model on the box: the closure residual at the model
//! (third order, bounded term by term, from norms or leg by leg), then, by the Krawczyk
//! contraction, the distance from the model to the DK's solution and the error of its slopes,
//! and from those the errors of the measures' models.

use super::{EXP, EXP1, EXP2, EXP3, EXP4, EXP5, PerAxis, W_MAX};
use crate::sweep::certified::margin::MARGIN;

/// Bounds over the box of the model's error, all `>= 0`.
pub(super) struct Bounds {
    /// `|tau - s^|` and, per axis, `|d tau / d delta_j - d s^ / d delta_j|`.
    pub tau: f64,
    pub tau_slope: PerAxis,
    /// `|x - x^|` and, per axis, `|d x / d delta_j - d x^ / d delta_j|` (Euclidean, in the plane).
    pub x: f64,
    pub x_slope: PerAxis,
    /// Every DK solution within this angle of the nominal is the branch (see [`Bounds::new`]);
    /// `None` where that is not proven.
    pub branch_reach: Option<f64>,
    /// At every offset the DK has exactly one solution within this distance of the model's
    /// `omega^` (see [`Bounds::new`]), the branch.
    pub unique: f64,
}

/// The sizes of the model's parts on the box, from which its remainders are bounded.
pub(super) struct Sizes {
    /// `|C_i|` for the columns of `C = A^-1` (`|C y| <= sum_i |C_i| |y_i|`), and `min |b_i|`.
    pub col_norms: PerAxis,
    pub b_min: f64,
    /// `|omega1| <= omega1`, `|omega2| <= omega2`, `|D omega1| <= d_omega1`,
    /// `|D omega2| <= d_omega2` (operator norms through Frobenius ones),
    /// `|d omega^ / d delta_j| <= slope[j]`.
    pub omega1: f64,
    pub omega2: f64,
    pub d_omega1: f64,
    pub d_omega2: f64,
    pub slope: PerAxis,
    /// `max |w_i . v_i - cos alpha2_i|`: the nominal's closure, as rounded.
    pub closure: f64,
    /// The part of the closure the model leaves out (`w_i . v_i` for the Agile Eye, whose
    /// model drops it; zero for a robot whose model keeps it), and `max |k_i|`, the part it
    /// keeps (`expansion.rs`).
    pub omitted: f64,
    pub k_max: f64,
}

/// Bounds of `y . omega1` and `y . omega2` on the box for one vector `y`, with their slopes
/// along each axis.
#[derive(Clone, Copy, Debug)]
pub(super) struct Projection {
    pub first: f64,
    pub first_slope: PerAxis,
    pub second: f64,
    pub second_slope: PerAxis,
}

impl Projection {
    /// The projection on `k y`, for `|k|` given.
    pub fn scaled(&self, k: f64) -> Self {
        let times = |v: &PerAxis| v.map(|x| k * x);
        Projection {
            first: k * self.first,
            first_slope: times(&self.first_slope),
            second: k * self.second,
            second_slope: times(&self.second_slope),
        }
    }

    /// `|y . omega^|` and its slopes.
    fn hat(&self) -> (f64, PerAxis) {
        (self.first + self.second, std::array::from_fn(|j| self.first_slope[j] + self.second_slope[j]))
    }
}

/// The model's projections that the leg-by-leg residuals use: on each leg's `w0_i`, `v0_i`,
/// `uw0_i` and `c_i` (`legs[i]`), and on the frame `(d0, e1, e2)` of the tilt.
pub(super) struct Projections {
    pub legs: [[Projection; 4]; 3],
    pub frame: [Projection; 3],
    pub closure: [LegClosure; 3],
}

/// The parts of leg `i`'s closure that vanish for the Agile Eye (`u_i . w0_i = 0`,
/// `w0_i . v0_i = 0`), by their sizes: `k = |w0_i . v0_i|`, `m = |p_i . v0_i|` with `p_i` the
/// part of `w0_i` normal to `u_i`, and that axis's part along `u_i`, `a_i u_i`, by
/// `along = |a_i|` and `along_cross = |v0_i x a_i u_i|`.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct LegClosure {
    pub k: f64,
    pub m: f64,
    pub along: f64,
    pub along_cross: f64,
}

/// The second-order terms `q_i(delta)` on the box: `|q_i| <= q_sup[i]` and
/// `|d q_i / d delta_j| <= dq_sup[i][j]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct SecondOrderSizes {
    pub q_sup: PerAxis,
    pub dq_sup: [PerAxis; 3],
}

/// Per-leg bounds of the model's residual on the box, `|G_i(omega^(delta), delta)| <= res[i]`
/// and `|d G_i / d delta_j| <= slope[i][j]`, and of the terms the tilt's model leaves out
/// (`cross`, Euclidean, with its slopes).
pub(super) struct Residuals {
    res: PerAxis,
    slope: [PerAxis; 3],
    cross: f64,
    cross_slope: PerAxis,
}

impl Residuals {
    /// From norms alone: the products with `omega2` that the second order leaves (the
    /// kept closure `k_i` adds `k_i (|omega^|^2 - |omega1|^2) / 2`), exp's remainder beyond
    /// second order, the joint's rotation beyond second order
    /// (`|w_i(d) - w_i - d uw_i + d^2 p_i / 2| <= |d|^3 / 6 (1 + d^2 / 32)`, its derivative
    /// `<= d^2 / 2 (1 + d^2 / 18)`), the nominal's rounded closure and the part of it the
    /// model leaves out; then the same terms differentiated.
    pub fn crude(eps: f64, z: &Sizes) -> Self {
        let (w1, w2, d1, d2) = (z.omega1, z.omega2, z.d_omega1, z.d_omega2);
        let (w, d) = (w1 + w2, d1 + d2);
        let (e2, e3) = (eps * eps, eps * eps * eps);
        let (joint3, joint2) = (e3 / 6.0 * (1.0 + e2 / 32.0), e2 / 2.0 * (1.0 + e2 / 18.0));
        let kept = 1.0 + z.k_max;
        let res = 0.5 * kept * w2 * (w + w1)
            + eps * w2
            + EXP3 * w * w * w
            + EXP2 * eps * w * w
            + e2 * w / 2.0
            + joint3
            + z.closure
            + z.omitted * (e2 + w * w);
        let cross_slope = 0.5 * (d2 * (w + w1) + w2 * (d + d1));
        let slope = kept * cross_slope
            + w2
            + eps * d2
            + EXP2 * w * w * d
            + EXP2 * w * w
            + EXP1 * eps * w * d
            + eps * w
            + 0.5 * EXP * e2 * d
            + joint2
            + EXP * joint3 * d
            + z.omitted * (eps + w * d);
        let sqrt2 = std::f64::consts::SQRT_2;
        Residuals {
            res: [res; 3],
            slope: [[slope; 3]; 3],
            cross: sqrt2 * 0.5 * w2 * (w + w1),
            cross_slope: [sqrt2 * cross_slope; 3],
        }
    }

    /// Leg by leg, from the model's projections: the same terms as [`Residuals::crude`], with
    /// `A_i . omega^ = b_i delta_i + q_i` and `w0 . [omega]^3 v0 = |omega|^2 (A . omega)`. Next
    /// to singularities, where `omega^` lies along the direction `A` nearly annuls, these are
    /// orders of magnitude below the norm bounds.
    pub fn refined(eps: f64, z: &Sizes, b: &PerAxis, p: &Projections, q: &SecondOrderSizes) -> Self {
        let mut res = [0.0; 3];
        let mut slope = [[0.0; 3]; 3];
        for i in 0..3 {
            (res[i], slope[i]) = leg_residual(eps, z, b[i].abs(), &p.legs[i], &p.closure[i], q, i);
        }
        let (cross, cross_slope) = tilt_cross(&p.frame);
        Residuals { res, slope, cross, cross_slope }
    }
}

/// The residual of leg `i` and its slopes, with `bi = |b_i|`, its projections `pw`, `pv`,
/// `pu`, `pc` on `w0_i`, `v0_i`, `uw0_i`, `c_i`, and the parts `l` of its closure that the
/// Agile Eye's lacks. With `w_i(delta) = w0_i + sin delta uw0_i + (cos delta - 1) p_i` and
/// `E = exp([omega^])`, the residual is, term by term:
/// - `[(w0 . omega2)(v0 . omega^) + (w0 . omega1)(v0 . omega2) - k (|omega^|^2 - |omega1|^2)] / 2`
///   (the second order at `omega^` less the model's), and `delta (c . omega2)`;
/// - `w0 . (E - I - [omega] - [omega]^2 / 2) v0`, whose third and fourth orders are
///   `|omega|^2 (A . omega) / 6` and `-|omega|^2 [(w0 . omega)(v0 . omega) - k |omega|^2] / 24`;
/// - `delta uw0 . (E - I - [omega]) v0` and `(sin delta - delta) uw0 . E v0`;
/// - `(cos delta - 1) p . (E - I) v0`, with `p . omega x v0 = -A . omega - omega . (v0 x a u)`
///   and `|p . omega| <= |w0 . omega| + |a| |omega|`, and `(cos delta - 1 + delta^2 / 2) m`;
/// - the nominal's rounded closure.
fn leg_residual(
    eps: f64,
    z: &Sizes,
    bi: f64,
    [pw, pv, pu, pc]: &[Projection; 4],
    l: &LegClosure,
    q: &SecondOrderSizes,
    i: usize,
) -> (f64, PerAxis) {
    let (w1, w2, d2) = (z.omega1, z.omega2, z.d_omega2);
    let w = w1 + w2;
    let (e2, e3, ww, www) = (eps * eps, eps * eps * eps, w * w, w * w * w);
    let ((wh, dwh), (vh, dvh), (uh, duh)) = (pw.hat(), pv.hat(), pu.hat());
    let aw = bi * eps + q.q_sup[i];
    // |uw0 . (E v0 - v0 - omega x v0)| and |p . (E v0 - v0)|.
    let inner = 0.5 * (uh * vh + bi * ww) + EXP3 * www;
    let ph = wh + l.along * w;
    let wx = aw + l.along_cross * w + 0.5 * ph * vh + 0.5 * l.m * ww + EXP3 * www;
    let res = 0.5 * (pw.second * vh + pw.first * pv.second)
        + 0.5 * l.k * w2 * (w + w1)
        + eps * pc.second
        + ww * aw / 6.0
        + ww * wh * vh / 24.0
        + l.k * ww * ww / 24.0
        + EXP5 * ww * www
        + eps * inner
        + 0.5 * e2 * wx
        + e3 / 6.0 * (bi + w)
        + e2 * e2 / 24.0 * l.m
        + z.closure * (1.0 + e2 + ww);
    let slope = std::array::from_fn(|j| {
        let ind = if i == j { 1.0 } else { 0.0 };
        let h = z.slope[j];
        let daw = bi * ind + q.dq_sup[i][j];
        let d_inner = 0.5 * (duh[j] * vh + uh * dvh[j] + 2.0 * bi * w * h) + EXP2 * ww * h;
        let d_ph = dwh[j] + l.along * h;
        let d_wx = daw + l.along_cross * h + 0.5 * (d_ph * vh + ph * dvh[j]) + l.m * w * h + EXP2 * ww * h;
        0.5 * (pw.second_slope[j] * vh
            + pw.second * dvh[j]
            + pw.first_slope[j] * pv.second
            + pw.first * pv.second_slope[j])
            + l.k * (w2 * h + w1 * d2)
            + ind * pc.second
            + eps * pc.second_slope[j]
            + (2.0 * w * h * aw + ww * daw) / 6.0
            + (2.0 * w * h * wh * vh + ww * (dwh[j] * vh + wh * dvh[j])) / 24.0
            + l.k * www * h / 6.0
            + EXP4 * ww * ww * h
            + ind * inner
            + eps * d_inner
            + ind * eps * wx
            + 0.5 * e2 * d_wx
            + ind * 0.5 * e2 * (bi + w)
            + ind * e3 / 6.0 * l.m
            + EXP / 6.0 * e3 * h
            + eps * z.closure
    });
    (res, slope)
}

/// What the tilt's model leaves out, in component `k`: `(e_k . omega2)(d0 . omega^) / 2 +
/// (e_k . omega1)(d0 . omega2) / 2`, Euclidean over `k = 1, 2`, with its slopes.
fn tilt_cross([pd, pe1, pe2]: &[Projection; 3]) -> (f64, PerAxis) {
    let (dh, ddh) = pd.hat();
    let cross_of = |pe: &Projection| -> (f64, PerAxis) {
        (
            0.5 * (pe.second * dh + pe.first * pd.second),
            std::array::from_fn(|j| {
                0.5 * (pe.second_slope[j] * dh
                    + pe.second * ddh[j]
                    + pe.first_slope[j] * pd.second
                    + pe.first * pd.second_slope[j])
            }),
        )
    };
    let ((c1, s1), (c2, s2)) = (cross_of(pe1), cross_of(pe2));
    (c1.hypot(c2), std::array::from_fn(|j| s1[j].hypot(s2[j])))
}

/// Each row of `D_omega G` is within `JACOBIAN_DRIFT |omega| + eps` of its value `-A_i` at the
/// nominal on the ball: the joint turns `w_i` by at most `2 sin(eps/2) <= eps`, the platform
/// moves `v_i` by at most `2 sin(|omega|/2)`, and the exponential's left Jacobian differs from
/// the identity by at most `(|omega|/2) sqrt(1 + |omega|^2/9)`; for `|omega| <= W_MAX` the last
/// two stay below `1.5 |omega|`.
const JACOBIAN_DRIFT: f64 = 1.5;
/// `|I - C A|`, the rounding of the computed inverse: of the order of `cond(A) 2^-52`, with
/// `cond(A) <= sqrt3 CONDITION_MAX` (`expansion.rs`), below `4e-12`.
const INVERSE_RESIDUAL: f64 = 1e-11;
/// The first radius tried is this much above the residual's image, so that the contraction
/// test has room once `kappa` is evaluated on the ball itself.
const RADIUS_ROOM: f64 = 1.05;
/// The largest contraction factor accepted: beyond it `1 / (1 - kappa)` inflates the
/// slopes' bounds too much to settle anything.
const KAPPA_MAX: f64 = 0.9;
/// Lipschitz constants over the ball (`|omega| <= W_MAX`), per unit of `omega`: of
/// `D_omega G_i` (`JACOBIAN_LIPSCHITZ`) and of `D_omega x` (`AXIS_JACOBIAN_LIPSCHITZ`), both at
/// least the bound `e^W` of the exponential's second derivative from its series; of
/// `exp([omega]) y` for a unit `y`, which also moves `d G_i / d delta_i`
/// (`ROTATION_LIPSCHITZ`, above 1: the exponential of SO(3) is 1-Lipschitz, its left Jacobian
/// having norm 1).
const JACOBIAN_LIPSCHITZ: f64 = 1.7;
const ROTATION_LIPSCHITZ: f64 = 1.11;
const AXIS_JACOBIAN_LIPSCHITZ: f64 = 1.25;
/// `|tau - omega . d0| <= TWIST_CUBIC |omega|^3` and `|d tau / d omega - d0| <=
/// TWIST_GRADIENT |omega|^2` for `|omega| <= W_MAX` (sampled over that ball, the ratios stay
/// below 0.033 and 0.097).
const TWIST_CUBIC: f64 = 0.18;
const TWIST_GRADIENT: f64 = 0.6;

impl Bounds {
    /// The least `1 + tr(R0^T R) = 2 + 2 cos angle` of a solution within [`Bounds::branch_reach`]
    /// of the nominal.
    pub fn branch_trace(&self) -> Option<f64> {
        self.branch_reach.map(|reach| 2.0 + 2.0 * reach.cos())
    }

    /// The remainders; `None` where the contraction argument fails.
    pub fn new(eps: f64, z: &Sizes, r: &Residuals) -> Option<Self> {
        let w = z.omega1 + z.omega2;
        let c = &z.col_norms;
        let c_sum = c[0] + c[1] + c[2];
        // Krawczyk on the ball of radius rho: |C G(omega^)| + kappa rho <= rho, with
        // kappa >= |I + C D_omega G| <= sum_i |C_i| (JACOBIAN_DRIFT |omega| + eps) + |I - C A|.
        let c_res = c[0] * r.res[0] + c[1] * r.res[1] + c[2] * r.res[2];
        let kappa_at = |radius: f64| c_sum * (JACOBIAN_DRIFT * (w + radius) + eps) + INVERSE_RESIDUAL;
        let rho = RADIUS_ROOM * c_res / (1.0 - kappa_at(0.0));
        let kappa = kappa_at(rho);
        if !(kappa < KAPPA_MAX) || !(c_res <= (1.0 - kappa) * rho) {
            return None;
        }
        let wb = w + rho;
        if !(wb < z.b_min) || !(wb <= W_MAX) {
            return None;
        }
        // D(omega - omega^) = -K^-1 Phi, |K^-1 y| <= |C y| / (1 - kappa), where Phi is the
        // derivative of the residual plus D G's change over the ball.
        let rho_slope: PerAxis = std::array::from_fn(|j| {
            let phi = |i: usize| {
                r.slope[i][j]
                    + JACOBIAN_LIPSCHITZ * rho * z.slope[j]
                    + if i == j { ROTATION_LIPSCHITZ * rho } else { 0.0 }
            };
            (c[0] * phi(0) + c[1] * phi(1) + c[2] * phi(2)) / (1.0 - kappa)
        });
        // At every offset the closure has at most one solution within `unique` of omega^,
        // where T is a contraction (kappa_at(unique) < 1 and |omega| <= W_MAX), and every
        // solution within `unique - w` of the nominal is in that ball: a solution that near,
        // whatever method found it, is the branch (which is within wb). Its rotation angle
        // theta reads `1 + tr(R0^T R) = 2 + 2 cos theta`.
        let contracting = ((1.0 - INVERSE_RESIDUAL) / c_sum - eps) / JACOBIAN_DRIFT - w;
        let unique = (W_MAX - w).min(contracting * (1.0 - MARGIN));
        let reach = unique - w;
        let branch_reach = (reach >= wb && kappa_at(unique) < 1.0).then_some(reach * (1.0 - MARGIN));
        Some(Bounds {
            branch_reach,
            unique,
            tau: rho + TWIST_CUBIC * wb * wb * wb,
            tau_slope: std::array::from_fn(|j| rho_slope[j] + TWIST_GRADIENT * wb * wb * (z.slope[j] + rho_slope[j])),
            x: ROTATION_LIPSCHITZ * rho + EXP3 * w * w * w + r.cross,
            x_slope: std::array::from_fn(|j| {
                ROTATION_LIPSCHITZ * rho_slope[j]
                    + AXIS_JACOBIAN_LIPSCHITZ * rho * z.slope[j]
                    + EXP2 * w * w * z.slope[j]
                    + r.cross_slope[j]
            }),
        })
    }
}

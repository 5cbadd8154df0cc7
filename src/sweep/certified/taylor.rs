//! The whole box at once, from a second-order Taylor model of the DK at the nominal pose
//! with proven remainders on its values and first derivatives: where those settle both
//! measures, the pixel costs two DK solves (rarely three or four) and about 2,000
//! instructions of model, with no enclosure and no bisection. At eps = 0.01 deg that is
//! 98.9 % of the default sweep's pixels (95.0 % at sigma = 120); at 0.1 deg 82 to 99 % of a
//! slice's, at 1 deg 12 to 58 %. It applies while the platform turns by at most
//! `W_MAX = 0.2` rad over the box.
//!
//! **The model.** The platform is `v_i = exp([omega]) v0_i`, with `omega` the rotation vector
//! of `R R0^T` (base frame); leg `i` closes where
//! `G_i(omega, delta) = w_i(delta_i) . exp([omega]) v0_i = 0`,
//! `w_i = cos delta_i w0_i + sin delta_i uw0_i`. Order by order in `delta`:
//! - first: `a_i . omega1 + b_i delta_i = 0` with `a_i = v0_i x w0_i`, `b_i = uw0_i . v0_i`,
//!   so `omega1 = J delta`, `J = -A^-1 diag(b)`;
//! - second: `a_i . omega2 = -q_i` with
//!   `q_i = (w0_i . omega1)(v0_i . omega1) / 2 + delta_i (c_i . omega1)`, `c_i = v0_i x uw0_i`.
//!
//! **The remainder.** At `omega^ = omega1 + omega2` every `|G_i|` is of third order, bounded
//! term by term (`Residuals`). With `C = A^-1` (as computed), `|C y| <= sum_i |C_i| |y_i|`
//! over its columns, and `kappa = sum_i |C_i| (1.5 |omega| + eps)` bounding `|I - C D_omega G|`
//! on a ball of radius `rho` about `omega^` (each row of `D_omega G` is within that of `A`'s),
//! `|C G(omega^)| + kappa rho <= rho` with `kappa < 1` makes `omega -> omega - C G` a
//! contraction of the ball (Krawczyk): the DK has exactly one solution in it, continuous in
//! `delta` from the nominal, and no leg gets near a singularity there
//! (`|u_i x v_i| >= |b_i| - |omega|`), so it is the branch the sign-matched closed form
//! returns, and `|omega - omega^| <= rho` on the whole box. Differentiating
//! `G(omega(delta), delta) = 0` bounds the derivatives the same way:
//! `D(omega - omega^) = -K^-1 Phi` with `|K^-1 y| <= |C y| / (1 - kappa)` and `Phi` the
//! derivative of the model's residual, of second order. The residual is bounded from norms
//! first; where that settles nothing, leg by leg from the model's own projections on each
//! leg's axes, which next to singularities (where `omega^` lies along the direction `A`
//! nearly annuls) is orders of magnitude finer. Tested against the DK at random offsets of
//! the box: the worst sampled error is 0.16 of its bound for the values and 0.43 for the
//! slopes.
//!
//! **The measures.** The twist `tau = 2 atan(tan(|omega|/2) / |omega| (omega . d0))` differs
//! from `s = omega . d0` by third-order terms, and its gradient from `d0` by at most
//! `0.6 |omega|^2` (for `|omega| <= 0.2`); `sin alpha = |x|`, `x` the part of `exp([omega]) d0` normal to `d0`,
//! whose model is `x^ = (omega . e2 + (omega . e1)(omega . d0)/2, -omega . e1 + (omega . e2)(omega . d0)/2)`
//! in a frame `(d0, e1, e2 = d0 x e1)`. Both models are quadratic in `delta`.
//!
//! **Exactness.** The twist is monotone along axis `j` on the whole box where its model's
//! derivative `g_j + 2 (H delta)_j` keeps its sign with room for the remainder: then its
//! largest and smallest values are at the vertex its gradient points to and at the opposite
//! one, exactly. For the tilt, `|x| = max n . x` over unit vectors `n` of the plane; where
//! every `n . x` is monotone along every axis (outside narrow arcs about the normals of the
//! columns `m_j` of the linear part) its maximum is at a vertex, so below the largest `|x|`
//! of a vertex; on those arcs it is below the support of the zonotope `M box` plus the
//! model's quadratic part and remainder. When that bound falls short of the best vertex's
//! `|x|`, that vertex is the maximum, exactly. So both maxima are attained at vertices,
//! with `upper = lower`, as on the whole-box enclosures' exact path.
//!
//! Rounding: `A`'s rows are unit vectors, and the model is used only where
//! `sum_i |C_i| <= 1e4`, so the rounding of `C` and of the identities used for `b_i` and
//! `c_i` (which hold up to the nominal's rounded closure `w0_i . v0_i`) stays many orders of
//! magnitude below the relative margin `MARGIN` of every inequality, as elsewhere in the
//! certified method.
//!
//! Any failed condition hands the pixel to the enclosures and the branch and bound, which
//! give the same answer where both apply.

use super::{MARGIN, PixelState, pixel_max, sample};
use crate::sweep::method::{Nominal, PixelMax};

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

/// A quadratic form `delta^T H delta` on the joint offsets, by its entries
/// `[H00, H11, H22, H01, H02, H12]`.
type Quadratic = [f64; 6];

type V3 = [f64; 3];

fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}

fn l1(x: &V3) -> f64 {
    x[0].abs() + x[1].abs() + x[2].abs()
}

/// `sum_k |H_jk|` for each row `j`.
fn row_sums(h: &Quadratic) -> V3 {
    let a = h.map(f64::abs);
    [a[0] + a[3] + a[4], a[1] + a[3] + a[5], a[2] + a[4] + a[5]]
}

/// `s^T H s` for a sign pattern `s` (`s_j = +-1`).
fn at_signs(h: &Quadratic, s: &V3) -> f64 {
    h[0] + h[1] + h[2] + 2.0 * (h[3] * s[0] * s[1] + h[4] * s[0] * s[2] + h[5] * s[1] * s[2])
}

/// The model of the kinematics at the nominal, second order in the joint offsets, with the
/// bounds of its remainder on the box `[-eps, eps]^3`.
struct Expansion {
    /// `omega^ . d0 = g . delta + delta^T h delta`.
    g: V3,
    h: Quadratic,
    /// `x^ = m delta + (delta^T x1 delta, delta^T x2 delta)`, `m` by columns.
    m: [[f64; 2]; 3],
    x1: Quadratic,
    x2: Quadratic,
    b: Bounds,
    /// The plane normal to `d0` in which `x` is written.
    #[cfg(test)]
    frame: [V3; 2],
}

/// Bounds over the box of the model's error, all `>= 0`.
struct Bounds {
    /// `|tau - s^|` and, per axis, `|d tau / d delta_j - d s^ / d delta_j|`.
    tau: f64,
    tau_slope: V3,
    /// `|x - x^|` and, per axis, `|d x / d delta_j - d x^ / d delta_j|` (Euclidean, in the plane).
    x: f64,
    x_slope: V3,
}

/// The sizes of the model's parts on the box, from which its remainders are bounded.
struct Sizes {
    /// `|C_i|` for the columns of `C = A^-1` (`|C y| <= sum_i |C_i| |y_i|`), and `min |b_i|`.
    c: V3,
    b_min: f64,
    /// `|omega1| <= w1`, `|omega2| <= w2`, `|D omega1| <= d1`, `|D omega2| <= d2` (operator
    /// norms through Frobenius ones), `|d omega^ / d delta_j| <= slope[j]`.
    w1: f64,
    w2: f64,
    d1: f64,
    d2: f64,
    slope: V3,
    /// `max |w0_i . v0_i|`: the nominal's closure, as rounded.
    closure: f64,
}

/// Per-leg bounds of the model's residual on the box, `|G_i(omega^(delta), delta)| <= res[i]`
/// and `|d G_i / d delta_j| <= slope[i][j]`, and of the terms the tilt's model leaves out
/// (`cross`, Euclidean, with its slopes).
struct Residuals {
    res: V3,
    slope: [V3; 3],
    cross: f64,
    cross_slope: V3,
}

impl Residuals {
    /// From norms alone: the products with `omega2` that the second order leaves, exp's
    /// remainder beyond second order, the joint's rotation beyond second order, the
    /// nominal's rounded closure; then the same terms differentiated.
    fn crude(eps: f64, z: &Sizes) -> Self {
        let (w1, w2, d1, d2) = (z.w1, z.w2, z.d1, z.d2);
        let (w, d) = (w1 + w2, d1 + d2);
        let (e2, e3) = (eps * eps, eps * eps * eps);
        let res = 0.5 * w2 * (w + w1)
            + eps * w2
            + EXP3 * w * w * w
            + EXP2 * eps * w * w
            + e2 * w / 2.0
            + e3 / 6.0
            + z.closure;
        let cross_slope = 0.5 * (d2 * (w + w1) + w2 * (d + d1));
        let slope = cross_slope
            + w2
            + eps * d2
            + EXP2 * w * w * d
            + EXP2 * w * w
            + EXP1 * eps * w * d
            + eps * w
            + 0.5 * EXP * e2 * d
            + e2 / 2.0
            + EXP / 6.0 * e3 * d
            + eps * z.closure;
        let sqrt2 = std::f64::consts::SQRT_2;
        Residuals {
            res: [res; 3],
            slope: [[slope; 3]; 3],
            cross: sqrt2 * 0.5 * w2 * (w + w1),
            cross_slope: [sqrt2 * cross_slope; 3],
        }
    }
}

impl Residuals {
    /// Leg by leg, from the model's projections on each leg's axes (`legs[i]`: `w0_i`,
    /// `v0_i`, `uw0_i`, `c_i`) and on the frame `(d0, e1, e2)`: the same terms as
    /// [`Residuals::crude`], with `a_i . omega^ = -b_i delta_i - q_i` and
    /// `w0 . [omega]^3 v0 = -|omega|^2 (a . omega)`. Next to singularities, where `omega^`
    /// lies along the direction `A` nearly annuls, these are orders of magnitude below the
    /// norm bounds.
    fn refined(
        eps: f64,
        z: &Sizes,
        b: &V3,
        legs: &[[Projection; 4]; 3],
        q_sup: &V3,
        dq_sup: &[V3; 3],
        frame: [Projection; 3],
    ) -> Self {
        let w = z.w1 + z.w2;
        let (e2, e3, ww, www) = (eps * eps, eps * eps * eps, w * w, w * w * w);
        let mut res = [0.0; 3];
        let mut slope = [[0.0; 3]; 3];
        for i in 0..3 {
            let [pw, pv, pu, pc] = &legs[i];
            let ((wh, dwh), (vh, dvh), (uh, duh)) = (pw.hat(), pv.hat(), pu.hat());
            let bi = b[i].abs();
            let aw = bi * eps + q_sup[i];
            // |uw0 . (E v0 - v0 - omega x v0)| and |w0 . (E v0 - v0)|.
            let inner = 0.5 * (uh * vh + bi * ww) + EXP3 * www;
            let wx = aw + 0.5 * wh * vh + EXP3 * www;
            res[i] = 0.5 * (pw.two * vh + pw.one * pv.two)
                + eps * pc.two
                + ww * aw / 6.0
                + ww * wh * vh / 24.0
                + EXP5 * ww * www
                + eps * inner
                + 0.5 * e2 * wx
                + e3 / 6.0 * (bi + w)
                + z.closure * (1.0 + e2 + ww);
            for j in 0..3 {
                let ind = if i == j { 1.0 } else { 0.0 };
                let h = z.slope[j];
                let daw = bi * ind + dq_sup[i][j];
                let d_inner = 0.5 * (duh[j] * vh + uh * dvh[j] + 2.0 * bi * w * h) + EXP2 * ww * h;
                let d_wx = daw + 0.5 * (dwh[j] * vh + wh * dvh[j]) + EXP2 * ww * h;
                slope[i][j] = 0.5
                    * (pw.two_slope[j] * vh + pw.two * dvh[j] + pw.one_slope[j] * pv.two + pw.one * pv.two_slope[j])
                    + ind * pc.two
                    + eps * pc.two_slope[j]
                    + (2.0 * w * h * aw + ww * daw) / 6.0
                    + (2.0 * w * h * wh * vh + ww * (dwh[j] * vh + wh * dvh[j])) / 24.0
                    + EXP4 * ww * ww * h
                    + ind * inner
                    + eps * d_inner
                    + ind * eps * wx
                    + 0.5 * e2 * d_wx
                    + ind * 0.5 * e2 * (bi + w)
                    + EXP / 6.0 * e3 * h
                    + eps * z.closure;
            }
        }
        // The tilt's model leaves out, in component k, (e_k . omega2)(d0 . omega^) / 2 +
        // (e_k . omega1)(d0 . omega2) / 2.
        let [pd, pe1, pe2] = &frame;
        let (dh, ddh) = pd.hat();
        let cross_of = |pe: &Projection| -> (f64, V3) {
            (
                0.5 * (pe.two * dh + pe.one * pd.two),
                std::array::from_fn(|j| {
                    0.5 * (pe.two_slope[j] * dh + pe.two * ddh[j] + pe.one_slope[j] * pd.two + pe.one * pd.two_slope[j])
                }),
            )
        };
        let ((c1, s1), (c2, s2)) = (cross_of(pe1), cross_of(pe2));
        Residuals { res, slope, cross: c1.hypot(c2), cross_slope: std::array::from_fn(|j| s1[j].hypot(s2[j])) }
    }
}

impl Bounds {
    /// The remainders; `None` where the contraction argument fails.
    fn new(eps: f64, z: &Sizes, r: &Residuals) -> Option<Self> {
        let w = z.w1 + z.w2;
        let c_sum = z.c[0] + z.c[1] + z.c[2];
        // Krawczyk on the ball of radius rho: |C G(omega^)| + kappa rho <= rho, where each row
        // of D_omega G is within 1.5 |omega| + eps of A's, so kappa <= sum_i |C_i| (1.5 |omega| + eps).
        let c_res = z.c[0] * r.res[0] + z.c[1] * r.res[1] + z.c[2] * r.res[2];
        // (Plus |I - C A|, rounding-level: below 3 cond(A) 2^-52 < 1e-11.)
        let kappa_at = |radius: f64| c_sum * (1.5 * (w + radius) + eps) + 1e-11;
        let rho = 1.05 * c_res / (1.0 - kappa_at(0.0));
        let kappa = kappa_at(rho);
        if !(kappa < 0.9) || !(c_res <= (1.0 - kappa) * rho) {
            return None;
        }
        let wb = w + rho;
        if !(wb < z.b_min) || !(wb <= W_MAX) {
            return None;
        }
        // D(omega - omega^) = -K^-1 Phi, |K^-1 y| <= |C y| / (1 - kappa), where Phi is the
        // derivative of the residual plus D G's change over the ball.
        let rho_slope: V3 = std::array::from_fn(|j| {
            let phi = |i: usize| r.slope[i][j] + 1.7 * rho * z.slope[j] + if i == j { 1.11 * rho } else { 0.0 };
            (z.c[0] * phi(0) + z.c[1] * phi(1) + z.c[2] * phi(2)) / (1.0 - kappa)
        });
        Some(Bounds {
            tau: rho + 0.18 * wb * wb * wb,
            tau_slope: std::array::from_fn(|j| rho_slope[j] + 0.6 * wb * wb * (z.slope[j] + rho_slope[j])),
            x: 1.11 * rho + EXP3 * w * w * w + r.cross,
            x_slope: std::array::from_fn(|j| {
                1.11 * rho_slope[j] + 1.25 * rho * z.slope[j] + EXP2 * w * w * z.slope[j] + r.cross_slope[j]
            }),
        })
    }
}

/// Bounds of `y . omega1` and `y . omega2` on the box, with their slopes along each axis.
struct Projection {
    one: f64,
    one_slope: V3,
    two: f64,
    two_slope: V3,
}

impl Projection {
    /// The projection on `k y`, for `|k|` given.
    fn scaled(&self, k: f64) -> Self {
        let times = |v: &V3| v.map(|x| k * x);
        Projection {
            one: k * self.one,
            one_slope: times(&self.one_slope),
            two: k * self.two,
            two_slope: times(&self.two_slope),
        }
    }

    /// `|y . omega^|` and its slopes.
    fn hat(&self) -> (f64, V3) {
        (self.one + self.two, std::array::from_fn(|j| self.one_slope[j] + self.two_slope[j]))
    }
}

impl Expansion {
    /// The model at the nominal of `n`; `None` where `A` is singular or ill-conditioned, or
    /// the remainder cannot be bounded.
    fn new(n: &Nominal, refined: bool) -> Option<Self> {
        let eps = n.eps;
        let v0: [V3; 3] = n.v0.map(Into::into);
        let w0: [V3; 3] = n.w0.map(Into::into);
        let uw0: [V3; 3] = n.uw0.map(Into::into);
        let a: [V3; 3] = std::array::from_fn(|i| cross(&v0[i], &w0[i]));
        // C = A^-1 by columns: the cofactors over the determinant.
        let cof = [cross(&a[1], &a[2]), cross(&a[2], &a[0]), cross(&a[0], &a[1])];
        let det = dot(&a[0], &cof[0]);
        let inv_det = 1.0 / det;
        let cols = cof.map(|k| k.map(|x| x * inv_det));
        let col_norms = cols.map(|k| norm(&k));
        let c_sum = col_norms[0] + col_norms[1] + col_norms[2];
        // The rows of A are unit vectors (v0_i normal to w0_i): below this condition number
        // the rounding of C, relative `cond 2^-52`, stays orders of magnitude under MARGIN.
        if !(c_sum <= 1e4) {
            return None;
        }
        // b_i = uw0_i . v0_i = -(u_i . a_i), and c_i = v0_i x uw0_i = u_i (v0_i . w0_i) -
        // w0_i (v0_i . u_i) = -v0_i[i] w0_i: identities up to the rounding of the nominal's
        // closure, which MARGIN covers.
        let b: V3 = std::array::from_fn(|i| -a[i][i]);
        // J = -C diag(b) by columns; J^T f = (-b_k C_k . f)_k.
        let j: [V3; 3] = std::array::from_fn(|k| cols[k].map(|x| -b[k] * x));
        let jt = |f: &V3| -> V3 { [dot(&j[0], f), dot(&j[1], f), dot(&j[2], f)] };
        // q_i = (P_i . delta)(Q_i . delta) / 2 + delta_i (S_i . delta), as quadratic forms.
        let mut q_sup = [0.0; 3];
        let mut dq_sup = [[0.0; 3]; 3];
        let mut forms = [[0.0; 6]; 3];
        for i in 0..3 {
            let p = jt(&w0[i]);
            let q = jt(&v0[i]);
            let s = p.map(|x| -v0[i][i] * x);
            let pq = |r: usize, t: usize| 0.25 * (p[r] * q[t] + q[r] * p[t]);
            let mut f = [pq(0, 0), pq(1, 1), pq(2, 2), pq(0, 1), pq(0, 2), pq(1, 2)];
            // delta_i (S . delta): S_i on the diagonal, S_k / 2 on the off-diagonal (i, k).
            f[i] += s[i];
            let off = |k: usize| match (i.min(k), i.max(k)) {
                (0, 1) => 3,
                (0, 2) => 4,
                _ => 5,
            };
            for k in (0..3).filter(|&k| k != i) {
                f[off(k)] += 0.5 * s[k];
            }
            // |q_i| <= eps^2 sum_jk |F_jk| and |d q_i / d delta_j| = 2 |(F delta)_j|.
            let rows = row_sums(&f);
            q_sup[i] = eps * eps * (rows[0] + rows[1] + rows[2]);
            dq_sup[i] = rows.map(|r| 2.0 * eps * r);
            forms[i] = f;
        }
        let j_cols = [0, 1, 2].map(|k| b[k].abs() * col_norms[k]);
        // |C y| <= sum_i |C_i| |y_i|, column by column of D omega2 = -C Dq.
        let c_times = |y: [f64; 3]| col_norms[0] * y[0] + col_norms[1] * y[1] + col_norms[2] * y[2];
        let d2_cols = [0, 1, 2].map(|r| c_times([dq_sup[0][r], dq_sup[1][r], dq_sup[2][r]]));
        let sizes = Sizes {
            c: col_norms,
            b_min: b[0].abs().min(b[1].abs()).min(b[2].abs()),
            w1: eps * (j_cols[0] + j_cols[1] + j_cols[2]),
            w2: c_times(q_sup),
            d1: norm(&j_cols),
            d2: norm(&d2_cols),
            slope: std::array::from_fn(|k| j_cols[k] + d2_cols[k]),
            closure: (0..3).fold(0.0f64, |m, i| m.max(dot(&w0[i], &v0[i]).abs())),
        };
        // The frame (d0, e1, e2 = d0 x e1): e1 normal to d0, from the base axis least
        // aligned with it.
        let d0: V3 = n.d0.into();
        let k = if d0[0].abs() <= d0[1].abs() && d0[0].abs() <= d0[2].abs() {
            0
        } else if d0[1].abs() <= d0[2].abs() {
            1
        } else {
            2
        };
        let mut axis = [0.0; 3];
        axis[k] = 1.0;
        let e1 = cross(&d0, &axis);
        let e1 = e1.map(|x| x / norm(&e1));
        let e2 = cross(&d0, &e1);
        let residuals = if refined {
            // |y . omega1| <= eps |J^T y|_1; y . omega2 = -(C^T y) . q.
            let project = |y: &V3| -> Projection {
                let l = jt(y);
                let z = [dot(&cols[0], y).abs(), dot(&cols[1], y).abs(), dot(&cols[2], y).abs()];
                Projection {
                    one: eps * l1(&l),
                    one_slope: l.map(f64::abs),
                    two: dot(&z, &q_sup),
                    two_slope: std::array::from_fn(|j| z[0] * dq_sup[0][j] + z[1] * dq_sup[1][j] + z[2] * dq_sup[2][j]),
                }
            };
            let legs = std::array::from_fn(|i| {
                let [pw, pv, pu] = [w0[i], v0[i], uw0[i]].map(|y| project(&y));
                let pc = pw.scaled(v0[i][i].abs());
                [pw, pv, pu, pc]
            });
            Residuals::refined(eps, &sizes, &b, &legs, &q_sup, &dq_sup, [d0, e1, e2].map(|y| project(&y)))
        } else {
            Residuals::crude(eps, &sizes)
        };
        let bounds = Bounds::new(eps, &sizes, &residuals)?;
        // omega^ . f = (J^T f) . delta - sum_i (C^T f)_i q_i(delta).
        // With y = C^T f, J^T f = -b y.
        let parts = |f: &V3| -> (V3, Quadratic) {
            let y = [dot(&cols[0], f), dot(&cols[1], f), dot(&cols[2], f)];
            (
                [0, 1, 2].map(|k| -b[k] * y[k]),
                std::array::from_fn(|e| -(y[0] * forms[0][e] + y[1] * forms[1][e] + y[2] * forms[2][e])),
            )
        };
        let ((g, h), (l1v, h1), (l2v, h2)) = (parts(&d0), parts(&e1), parts(&e2));
        // x^ = (p2 + p1 s / 2, -p1 + p2 s / 2), p_k = omega^ . e_k, s = omega^ . d0.
        let half_product = |l: &V3| -> Quadratic {
            let e = |r: usize, t: usize| 0.25 * (l[r] * g[t] + l[t] * g[r]);
            [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)]
        };
        let (hp1, hp2) = (half_product(&l1v), half_product(&l2v));
        let x1 = std::array::from_fn(|e| h2[e] + hp1[e]);
        let x2 = std::array::from_fn(|e| -h1[e] + hp2[e]);
        let m = std::array::from_fn(|k| [l2v[k], -l1v[k]]);
        Some(Expansion {
            g,
            h,
            m,
            x1,
            x2,
            b: bounds,
            #[cfg(test)]
            frame: [e1, e2],
        })
    }
}

/// The pixel of `n` with both maxima proven at vertices from the model; `None` where the
/// model does not settle it.
pub(super) fn settle(n: &Nominal, state: &PixelState) -> Option<PixelMax> {
    // Norm bounds first; next to singularities, the finer ones leg by leg.
    let settled = |model: &Expansion| Some((twist_max(n, state, model)?, tilt_max(n, state, model)?));
    let (twist, alpha) = Expansion::new(n, false)
        .and_then(|m| settled(&m))
        .or_else(|| Expansion::new(n, true).and_then(|m| settled(&m)))?;
    Some(pixel_max(n, state, (alpha.0, alpha.1, alpha.0), (twist.0, twist.1, twist.0), true))
}

/// The vertex `eps s` of the box.
fn vertex(eps: f64, s: &V3) -> [f64; 3] {
    s.map(|x| x * eps)
}

/// The largest `beta = |tau|` and its vertex, where the twist is monotone along every axis.
fn twist_max(n: &Nominal, state: &PixelState, model: &Expansion) -> Option<(f64, [f64; 3])> {
    let eps = n.eps;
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
    let plus = || Some((sample(n, state, up).ok()?.tau(), up));
    let minus = || Some((-sample(n, state, down).ok()?.tau(), down));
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
fn tilt_max(n: &Nominal, state: &PixelState, model: &Expansion) -> Option<(f64, [f64; 3])> {
    let eps = n.eps;
    let (r1, r2) = (row_sums(&model.x1), row_sums(&model.x2));
    // |n . d(x - m delta)/d delta_j| <= slack[j] for every unit n; |x - m delta| <= spread.
    let slack: V3 = std::array::from_fn(|j| 2.0 * eps * (r1[j] + r2[j]) + model.b.x_slope[j]);
    let spread = eps * eps * (r1[0] + r1[1] + r1[2] + r2[0] + r2[1] + r2[2]) + model.b.x;
    // The model at the vertices (squared norms), by opposite pairs:
    // x^(-+eps s) = -+eps m s + eps^2 Q(s).
    let m = &model.m;
    let mut values = [(0.0, [0.0; 3]); 8];
    let mut best = 0;
    for k in 0..4 {
        let s = [1.0, if k & 1 == 1 { 1.0 } else { -1.0 }, if k & 2 == 2 { 1.0 } else { -1.0 }];
        let lin = [0, 1].map(|c| eps * (m[0][c] + s[1] * m[1][c] + s[2] * m[2][c]));
        let quad = [at_signs(&model.x1, &s), at_signs(&model.x2, &s)].map(|q| eps * eps * q);
        let norm2 = |sign: f64| (sign * lin[0] + quad[0]).powi(2) + (sign * lin[1] + quad[1]).powi(2);
        values[2 * k] = (norm2(1.0), vertex(eps, &s));
        values[2 * k + 1] = (norm2(-1.0), vertex(-eps, &s));
    }
    for (k, value) in values.iter().enumerate() {
        if value.0 > values[best].0 {
            best = k;
        }
    }
    // Off the arcs where some n . x is not monotone, the maximum is at a vertex; on the arc
    // about the normal of m_j it is below the zonotope's support (largest at an end of the
    // arc, up to 1 / cos) plus the spread. At the ends n = cos (m_j^perp) +- sin (m_j) / |m_j|,
    // support / cos = eps sum_k |m_j x m_k +- tan (m_j . m_k)| / |m_j|. Checked first
    // against the most any vertex can attain, so that a sure failure costs no DK solve.
    let cross = |j: usize, k: usize| m[j][0] * m[k][1] - m[j][1] * m[k][0];
    let dots = |j: usize, k: usize| m[j][0] * m[k][0] + m[j][1] * m[k][1];
    let mut arcs = f64::NEG_INFINITY;
    for (j, slack) in slack.iter().enumerate() {
        let len = dots(j, j).sqrt();
        let inv = 1.0 / len;
        let sin = slack * inv;
        if !(sin <= 0.5) {
            return None;
        }
        let tan = sin / (1.0 - sin * sin).sqrt();
        let end = |t: f64| (0..3).map(|k| (cross(j, k) + t * dots(j, k)).abs()).sum::<f64>();
        arcs = arcs.max(eps * inv * end(tan).max(end(-tan)));
    }
    let arcs = arcs + spread;
    if !(arcs < (values[best].0.sqrt() + model.b.x) * (1.0 - MARGIN)) {
        return None;
    }
    // Every other vertex below the best one's sampled value, by the model or by its own
    // sample (the best so far only grows, so earlier verdicts stand).
    let mut top = sample(n, state, values[best].1).ok()?;
    let below = |x2: f64, top: f64| {
        let room = top * (1.0 - MARGIN) - model.b.x;
        room > 0.0 && x2 < room * room
    };
    for &(x2, v) in &values {
        if v == top.offsets || below(x2, top.sin_alpha) {
            continue;
        }
        let s = sample(n, state, v).ok()?;
        // By the reported angle: vertices that tie exactly can differ in its last bit.
        if s.sin_alpha > top.sin_alpha || (s.sin_alpha == top.sin_alpha && s.alpha() > top.alpha()) {
            top = s;
        }
    }
    if !(arcs < top.sin_alpha * (1.0 - MARGIN)) {
        return None;
    }
    Some((top.alpha(), top.offsets))
}

#[cfg(test)]
mod tests {
    //! The model and its remainders against the DK itself, at random offsets of the box:
    //! every bound must hold, and stay within a few orders of the error it bounds.
    use super::super::solve;
    use super::super::tests::uniform;
    use super::*;
    use crate::agile_eye::WorkingMode;
    use crate::sweep::{Raster, nominal_at};
    use crate::tilt_torsion::TiltTorsion;

    /// `delta^T h delta`.
    fn value(h: &Quadratic, d: &V3) -> f64 {
        h[0] * d[0] * d[0]
            + h[1] * d[1] * d[1]
            + h[2] * d[2] * d[2]
            + 2.0 * (h[3] * d[0] * d[1] + h[4] * d[0] * d[2] + h[5] * d[1] * d[2])
    }

    /// `d (delta^T h delta) / d delta_j`.
    fn slope(h: &Quadratic, d: &V3, j: usize) -> f64 {
        let row = [[h[0], h[3], h[4]], [h[3], h[1], h[5]], [h[4], h[5], h[2]]][j];
        2.0 * dot(&row, d)
    }

    /// `tau` and `x` (in the model's frame) at offsets `d`, from the DK.
    fn truth(n: &Nominal, model: &Expansion, d: &V3) -> (f64, [f64; 2]) {
        let c = solve(n, &PixelState::new(n), *d).expect("a regular pose");
        let d1: V3 = c.s.m.d1.into();
        (c.s.tau(), [dot(&model.frame[0], &d1), dot(&model.frame[1], &d1)])
    }

    fn modelled(model: &Expansion, d: &V3) -> (f64, [f64; 2]) {
        let lin = |c: usize| model.m[0][c] * d[0] + model.m[1][c] * d[1] + model.m[2][c] * d[2];
        (dot(&model.g, d) + value(&model.h, d), [lin(0) + value(&model.x1, d), lin(1) + value(&model.x2, d)])
    }

    #[test]
    fn the_remainders_hold_on_the_box_and_are_not_vacuous() {
        let mut rnd = uniform(7);
        let raster = Raster { pixels: 31, theta_max: 90f64.to_radians() };
        let (mut models, mut worst, mut worst_refined) = (0, [0.0f64; 4], 0.0f64);
        for eps_deg in [0.01, 0.1, 1.0] {
            let eps = f64::to_radians(eps_deg);
            for sigma in [0.0, 60.0, 120.0f64] {
                for i in 0..raster.len() {
                    let Some((phi, theta)) = raster.phi_theta_at(i) else { continue };
                    let Some(n) = nominal_at(TiltTorsion::new(phi, theta, sigma.to_radians()), eps, WorkingMode::HOME)
                    else {
                        continue;
                    };
                    for refined in [false, true] {
                        let Some(model) = Expansion::new(&n, refined) else { continue };
                        models += 1;
                        let b = &model.b;
                        for k in 0..12 {
                            // Vertices, edges and the inside.
                            let d: V3 = std::array::from_fn(|j| {
                                if k < 4 && j != k % 3 { eps.copysign(rnd()) } else { eps * rnd() }
                            });
                            let (tau, x) = truth(&n, &model, &d);
                            let (s, xm) = modelled(&model, &d);
                            let x_err = (x[0] - xm[0]).hypot(x[1] - xm[1]);
                            assert!((tau - s).abs() <= b.tau, "tau {tau:e} model {s:e} bound {:e}", b.tau);
                            worst_refined = worst_refined.max(if refined { (tau - s).abs() / b.tau } else { 0.0 });
                            assert!(x_err <= b.x, "x error {x_err:e} bound {:e}", b.x);
                            worst[0] = worst[0].max((tau - s).abs() / b.tau);
                            worst[1] = worst[1].max(x_err / b.x);
                            // Central differences, a step small enough that their own error
                            // (third derivatives times h^2, and rounding over h) stays far below the bounds.
                            let h = eps * 1e-3;
                            for j in 0..3 {
                                let mut up = d;
                                let mut down = d;
                                up[j] = (d[j] + h).min(eps);
                                down[j] = (d[j] - h).max(-eps);
                                let width = up[j] - down[j];
                                let ((tu, xu), (td, xd)) = (truth(&n, &model, &up), truth(&n, &model, &down));
                                let mid: V3 = std::array::from_fn(|k| (up[k] + down[k]) / 2.0);
                                let t_slope = model.g[j] + slope(&model.h, &mid, j);
                                let x_slope = [
                                    model.m[j][0] + slope(&model.x1, &mid, j),
                                    model.m[j][1] + slope(&model.x2, &mid, j),
                                ];
                                let fd = 1e-8 * (t_slope.abs() + x_slope[0].abs() + x_slope[1].abs());
                                let t_err = ((tu - td) / width - t_slope).abs();
                                let x_err =
                                    ((xu[0] - xd[0]) / width - x_slope[0]).hypot((xu[1] - xd[1]) / width - x_slope[1]);
                                assert!(
                                    t_err <= b.tau_slope[j] + fd,
                                    "tau slope error {t_err:e} bound {:e}",
                                    b.tau_slope[j]
                                );
                                assert!(x_err <= b.x_slope[j] + fd, "x slope error {x_err:e} bound {:e}", b.x_slope[j]);
                                worst[2] = worst[2].max(t_err / b.tau_slope[j]);
                                worst[3] = worst[3].max(x_err / b.x_slope[j]);
                            }
                        }
                    }
                }
            }
        }
        assert!(models > 2000, "only {models} models");
        println!("{models} models");
        // The bounds are crude, but not by more than a few orders of magnitude: at the worst
        // sample the error is at least that fraction of its bound.
        println!("worst error / bound: {worst:?}, refined tau {worst_refined}");
        assert!(worst.iter().all(|&w| w > 1e-3), "{worst:?}");
    }
}

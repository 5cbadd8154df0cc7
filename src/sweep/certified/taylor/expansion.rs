//! The Taylor model of the kinematics at the nominal pose, second order in the joint
//! offsets, and the measures' models built on it (see the parent module).

use super::remainder::{Bounds, LegClosure, Projection, Projections, Residuals, SecondOrderSizes, Sizes};
use super::{PerAxis, Quadratic, form_at, row_sums};
use crate::agile_eye::jacobian::a_rows;
use crate::rotation::{least_aligned_axis, rotation_vector};
use crate::sweep::certified::margin::MARGIN;
use crate::sweep::nominal::Nominal;
use crate::sweep::nominal::SAMPLE_SINGULAR_SINE;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Above this `sum_i |C_i|` (a bound of the condition number of `A`, whose rows are unit
/// vectors) the model is not used: below it the rounding of `C`, relative `cond 2^-52`,
/// stays orders of magnitude under the margin of every inequality.
pub(super) const CONDITION_MAX: f64 = 1e4;

/// The model of the kinematics at the nominal, second order in the joint offsets, with the
/// bounds of its remainder on the box `[-eps, eps]^3`.
pub(super) struct Expansion {
    /// `omega^ . d0 = g . delta + delta^T h delta`.
    pub g: PerAxis,
    pub h: Quadratic,
    /// `x^ = m delta + (delta^T x1 delta, delta^T x2 delta)`, `m` by columns.
    pub m: [[f64; 2]; 3],
    pub x1: Quadratic,
    pub x2: Quadratic,
    pub b: Bounds,
    /// For a robot other than the Agile Eye: every DK solution whose `1 + tr(R0^T R)` is at
    /// least this is the branch (`Bounds::branch_reach`); `None` otherwise.
    pub branch_trace: Option<f64>,
    /// For a robot other than the Agile Eye: the ball about `omega^` in which the DK has one
    /// solution, to accept samples farther from the nominal than `branch_trace` allows.
    pub branch_ball: Option<BranchBall>,
    /// The plane normal to `d0` in which `x` is written.
    #[cfg(test)]
    pub frame: [Vector3<f64>; 2],
}

/// The model's rotation vector `omega^ = J delta + C q(delta)` (base frame, `R R0^T =
/// exp([omega])`) and the radius `Bounds::unique` about it within which the DK has exactly one
/// solution at every offset of the box: the branch.
pub(super) struct BranchBall {
    j: [Vector3<f64>; 3],
    c: [Vector3<f64>; 3],
    forms: [Quadratic; 3],
    radius: f64,
}

impl BranchBall {
    /// Whether a DK solution at offsets `delta`, with platform axes `v` (the nominal's `v0`),
    /// lies in the ball, so that it is the branch: the rotation vector of
    /// `M = R R0^T = sum_k v_k v0_k^T` (`rotation_vector`, accurate at small angles) within the
    /// radius of `omega^(delta)`, with room for the rounding of both (`1e-12`, against radii of
    /// order `1 / sum_i |C_i|`, at least `1e-4`).
    pub fn holds(&self, v0: &[Vector3<f64>; 3], v: &[Vector3<f64>; 3], delta: &PerAxis) -> bool {
        let m = (0..3).map(|k| v[k] * v0[k].transpose()).sum::<Matrix3<f64>>();
        let omega = rotation_vector(&Rotation3::from_matrix_unchecked(m));
        let model =
            (0..3).map(|k| self.j[k] * delta[k] + self.c[k] * form_at(&self.forms[k], delta)).sum::<Vector3<f64>>();
        (omega - model).norm() + 1e-12 <= self.radius * (1.0 - MARGIN)
    }
}

/// One leg at the nominal as the model takes it: the intermediate axis `w_i` (unit), the
/// platform axis `v_i`, `c_i = v_i x uw_i` with `uw_i = u_i x w_i` (the joint turns `w_i` to
/// `w_i(d) = (u_i . w_i) u_i + cos d p_i + sin d uw_i`, `p_i` its part normal to `u_i`), and the closure's parts the model keeps in its second order:
/// `k_i = w_i . v_i` and `m_i = p_i . v_i` (zero for the Agile Eye, whose closure
/// `w_i . v_i = 0` leaves them at rounding level: its remainder bounds them instead).
#[derive(Clone, Copy)]
pub(super) struct Leg {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
    /// `A_i = w_i x v_i`, the velocity relation's row.
    pub a: Vector3<f64>,
    pub c: Vector3<f64>,
    pub k: f64,
    pub m: f64,
    /// `b_i = uw_i . v_i`, the velocity relation's joint coefficient.
    pub b: f64,
}

/// The legs of the nominal `n`: the Agile Eye's from its own identities (`u_i = e_i`, so that
/// `b_i = A_ii` and `c_i = -v_i[i] w_i`, up to the nominal's rounded closure), any other
/// robot's from its geometry; with the closure residual `|w_i . v_i - cos alpha2_i|` as
/// computed, the largest over the legs.
fn legs(n: &Nominal) -> ([Leg; 3], f64) {
    match &n.general {
        None => {
            let a = a_rows(&n.w0, &n.v0);
            let legs = std::array::from_fn(|i| Leg {
                w: n.w0[i],
                v: n.v0[i],
                a: a[i],
                c: n.w0[i] * -n.v0[i][i],
                k: 0.0,
                m: 0.0,
                b: a[i][i],
            });
            (legs, (0..3).fold(0.0f64, |m, i| m.max(n.w0[i].dot(&n.v0[i]).abs())))
        }
        Some(g) => {
            let legs: [Leg; 3] = std::array::from_fn(|i| {
                let (p, uw) = (n.w0[i], n.uw0[i]);
                let (w, v) = (p + g.along[i], g.r0 * g.closure.v_platform[i]);
                Leg { w, v, a: w.cross(&v), c: v.cross(&uw), k: w.dot(&v), m: p.dot(&v), b: uw.dot(&v) }
            });
            let closure = (0..3).fold(0.0f64, |m, i| m.max((legs[i].k - g.closure.cos_alpha2[i]).abs()));
            (legs, closure)
        }
    }
}

/// The first order at the nominal: `C = A^-1` by columns, with `A_i = w_i x v_i`, and
/// `J = C diag(b)` by columns.
struct FirstOrder {
    cols: [Vector3<f64>; 3],
    col_norms: PerAxis,
    b: PerAxis,
    j: [Vector3<f64>; 3],
}

impl FirstOrder {
    /// `None` where `A` is singular or ill-conditioned.
    fn of(legs: &[Leg; 3]) -> Option<Self> {
        let a = legs.map(|l| l.a);
        // C = A^-1 by columns: the cofactors over the determinant.
        let cof = [a[1].cross(&a[2]), a[2].cross(&a[0]), a[0].cross(&a[1])];
        let inv_det = 1.0 / a[0].dot(&cof[0]);
        let cols = cof.map(|k| k * inv_det);
        let col_norms = cols.map(|k| k.norm());
        if !(col_norms[0] + col_norms[1] + col_norms[2] <= CONDITION_MAX) {
            return None;
        }
        let b: PerAxis = legs.map(|l| l.b);
        let j = std::array::from_fn(|k| cols[k] * b[k]);
        Some(FirstOrder { cols, col_norms, b, j })
    }

    /// `J^T f`: `omega1 . f = (J^T f) . delta`.
    fn jt(&self, f: &Vector3<f64>) -> PerAxis {
        [self.j[0].dot(f), self.j[1].dot(f), self.j[2].dot(f)]
    }

    /// `omega^ . f = (J^T f) . delta + sum_i (C^T f)_i q_i(delta)`: its linear part and its
    /// quadratic form, with `J^T f = b (C^T f)`.
    fn projection_on(&self, f: &Vector3<f64>, forms: &[Quadratic; 3]) -> (PerAxis, Quadratic) {
        let y = [self.cols[0].dot(f), self.cols[1].dot(f), self.cols[2].dot(f)];
        (
            [0, 1, 2].map(|k| self.b[k] * y[k]),
            std::array::from_fn(|e| y[0] * forms[0][e] + y[1] * forms[1][e] + y[2] * forms[2][e]),
        )
    }
}

/// The second order: `A omega2 = q` with, leg by leg, as quadratic forms,
/// `q_i = (w_i . omega1)(v_i . omega1) / 2 - k_i |omega1|^2 / 2 + delta_i (c_i . omega1)
/// - m_i delta_i^2 / 2` (the second-order terms of the closure
/// `w_i(delta_i) . exp([omega]) v_i`, with `omega1` for `omega`).
fn second_order(eps: f64, first: &FirstOrder, legs: &[Leg; 3]) -> ([Quadratic; 3], SecondOrderSizes) {
    let mut sizes = SecondOrderSizes { q_sup: [0.0; 3], dq_sup: [[0.0; 3]; 3] };
    let mut forms = [[0.0; 6]; 3];
    // |omega1|^2 = delta^T (J^T J) delta.
    let jj = |r: usize, t: usize| first.j[r].dot(&first.j[t]);
    let gram = [jj(0, 0), jj(1, 1), jj(2, 2), jj(0, 1), jj(0, 2), jj(1, 2)];
    for (i, leg) in legs.iter().enumerate() {
        let (p, q, s) = (first.jt(&leg.w), first.jt(&leg.v), first.jt(&leg.c));
        let pq = |r: usize, t: usize| 0.25 * (p[r] * q[t] + q[r] * p[t]);
        let mut f = [pq(0, 0), pq(1, 1), pq(2, 2), pq(0, 1), pq(0, 2), pq(1, 2)];
        if leg.k != 0.0 {
            for (e, g) in f.iter_mut().zip(gram) {
                *e -= 0.5 * leg.k * g;
            }
        }
        // delta_i (S . delta): S_i on the diagonal, S_k / 2 on the off-diagonal (i, k).
        f[i] += s[i] - 0.5 * leg.m;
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
        sizes.q_sup[i] = eps * eps * (rows[0] + rows[1] + rows[2]);
        sizes.dq_sup[i] = rows.map(|r| 2.0 * eps * r);
        forms[i] = f;
    }
    (forms, sizes)
}

impl Sizes {
    fn of(eps: f64, first: &FirstOrder, second: &SecondOrderSizes, legs: &[Leg; 3], n: &Nominal, closure: f64) -> Self {
        let (b, col_norms, dq_sup) = (&first.b, first.col_norms, &second.dq_sup);
        let j_cols = [0, 1, 2].map(|k| b[k].abs() * col_norms[k]);
        // |C y| <= sum_i |C_i| |y_i|, column by column of D omega2 = C Dq.
        let c_times = |y: [f64; 3]| col_norms[0] * y[0] + col_norms[1] * y[1] + col_norms[2] * y[2];
        let d2_cols = [0, 1, 2].map(|r| c_times([dq_sup[0][r], dq_sup[1][r], dq_sup[2][r]]));
        let b_min = b[0].abs().min(b[1].abs()).min(b[2].abs());
        // The Agile Eye's model leaves out w_i . v_i (zero up to rounding), which its remainder
        // bounds; another robot's keeps it, and must keep its legs' products
        // eps_i w_i . (u_i x v_i) = |b_i| - (eps + |omega|) at least the sweep's threshold.
        let (omitted, b_min) = match n.general {
            None => (closure, b_min),
            Some(_) => (0.0, b_min - eps - SAMPLE_SINGULAR_SINE * (1.0 + MARGIN)),
        };
        Sizes {
            col_norms,
            b_min,
            omega1: eps * (j_cols[0] + j_cols[1] + j_cols[2]),
            omega2: c_times(second.q_sup),
            d_omega1: Vector3::from(j_cols).norm(),
            d_omega2: Vector3::from(d2_cols).norm(),
            slope: std::array::from_fn(|k| j_cols[k] + d2_cols[k]),
            closure,
            omitted,
            k_max: legs.iter().fold(0.0f64, |m, l| m.max(l.k.abs())),
        }
    }
}

/// The frame `(e1, e2 = d0 x e1)` of the plane normal to `d0`, `e1` from the base axis least
/// aligned with `d0`.
fn normal_frame(d0: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let e1 = d0.cross(&Vector3::ith(least_aligned_axis(d0), 1.0));
    let e1 = e1 / e1.norm();
    [e1, d0.cross(&e1)]
}

/// The bounds of `y . omega1` and `y . omega2` on the box: `|y . omega1| <= eps |J^T y|_1`,
/// `y . omega2 = (C^T y) . q`.
fn projection(eps: f64, first: &FirstOrder, second: &SecondOrderSizes, y: &Vector3<f64>) -> Projection {
    let l = first.jt(y);
    let z = first.cols.map(|c| c.dot(y).abs());
    let (q_sup, dq_sup) = (&second.q_sup, &second.dq_sup);
    Projection {
        first: eps * (l[0].abs() + l[1].abs() + l[2].abs()),
        first_slope: l.map(f64::abs),
        second: z[0] * q_sup[0] + z[1] * q_sup[1] + z[2] * q_sup[2],
        second_slope: std::array::from_fn(|j| z[0] * dq_sup[0][j] + z[1] * dq_sup[1][j] + z[2] * dq_sup[2][j]),
    }
}

impl Expansion {
    /// The model at the nominal of `n`, with the residual bounded leg by leg where `refined`
    /// and from norms otherwise; `None` where `A` is singular or ill-conditioned, or the
    /// remainder cannot be bounded.
    pub fn new(n: &Nominal, refined: bool) -> Option<Self> {
        let eps = n.eps;
        let (legs, closure) = legs(n);
        let first = FirstOrder::of(&legs)?;
        let (forms, second) = second_order(eps, &first, &legs);
        let sizes = Sizes::of(eps, &first, &second, &legs, n, closure);
        let d0 = n.d0;
        let [e1, e2] = normal_frame(&d0);
        let residuals = if refined {
            let project = |y: &Vector3<f64>| projection(eps, &first, &second, y);
            let (projected, leg_closure) = match &n.general {
                // Through the Agile Eye's identities (`u_i = e_i`, `w_i . v_i = 0`).
                None => (
                    std::array::from_fn(|i| {
                        let [pw, pv, pu] = [n.w0[i], n.v0[i], n.uw0[i]].map(|y| project(&y));
                        let pc = pw.scaled(n.v0[i][i].abs());
                        [pw, pv, pu, pc]
                    }),
                    [LegClosure::default(); 3],
                ),
                Some(g) => (
                    std::array::from_fn(|i| [legs[i].w, legs[i].v, n.uw0[i], legs[i].c].map(|y| project(&y))),
                    std::array::from_fn(|i| LegClosure {
                        k: legs[i].k.abs(),
                        m: legs[i].m.abs(),
                        along: g.along[i].norm(),
                        along_cross: legs[i].v.cross(&g.along[i]).norm(),
                    }),
                ),
            };
            let projections =
                Projections { legs: projected, frame: [d0, e1, e2].map(|y| project(&y)), closure: leg_closure };
            Residuals::refined(eps, &sizes, &first.b, &projections, &second)
        } else {
            Residuals::crude(eps, &sizes)
        };
        let bounds = Bounds::new(eps, &sizes, &residuals)?;
        let ((g, h), (l1, h1), (l2, h2)) =
            (first.projection_on(&d0, &forms), first.projection_on(&e1, &forms), first.projection_on(&e2, &forms));
        // x^ = (p2 + p1 s / 2, -p1 + p2 s / 2), p_k = omega^ . e_k, s = omega^ . d0.
        let half_product = |l: &PerAxis| -> Quadratic {
            let e = |r: usize, t: usize| 0.25 * (l[r] * g[t] + l[t] * g[r]);
            [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)]
        };
        let (hp1, hp2) = (half_product(&l1), half_product(&l2));
        Some(Expansion {
            g,
            h,
            m: std::array::from_fn(|k| [l2[k], -l1[k]]),
            x1: std::array::from_fn(|e| h2[e] + hp1[e]),
            x2: std::array::from_fn(|e| -h1[e] + hp2[e]),
            branch_trace: n.general.as_ref().and_then(|_| bounds.branch_trace()),
            branch_ball: n.general.as_ref().map(|_| BranchBall {
                j: first.j,
                c: first.cols,
                forms,
                radius: bounds.unique,
            }),
            b: bounds,
            #[cfg(test)]
            frame: [e1, e2],
        })
    }
}

#[cfg(test)]
mod tests {
    //! The model and its remainders against the DK itself, at random offsets of the box:
    //! every bound must hold, and stay within a few orders of the error it bounds.
    use super::*;
    use crate::robot::WorkingMode;
    use crate::sweep::certified::pixel::Sampler;
    use crate::sweep::{Raster, nominal_at};
    use crate::tilt_torsion::TiltTorsion;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// `d (delta^T h delta) / d delta_j`.
    fn slope(h: &Quadratic, d: &PerAxis, j: usize) -> f64 {
        let row = [[h[0], h[3], h[4]], [h[3], h[1], h[5]], [h[4], h[5], h[2]]][j];
        2.0 * (row[0] * d[0] + row[1] * d[1] + row[2] * d[2])
    }

    /// `tau` and `x` (in the model's frame) at offsets `d`, from the DK.
    fn truth(n: &Nominal, model: &Expansion, d: &PerAxis) -> (f64, [f64; 2]) {
        let c = Sampler::new(n).configuration(*d).expect("a regular pose");
        if let (Some(_), Some(trace)) = (&n.general, model.branch_trace) {
            // Newton's solution, accepted as the branch by the model's own test.
            assert!(c.sample.m.one_plus_trace >= trace, "a sample off the model's branch at {d:?}");
        }
        if let Some(ball) = &model.branch_ball {
            // And by the ball about the model's rotation, which must hold the branch.
            assert!(ball.holds(&n.v0, &c.v, d), "a sample outside the model's ball at {d:?}");
        }
        let d1 = c.sample.m.d1;
        (c.sample.tau(), [model.frame[0].dot(&d1), model.frame[1].dot(&d1)])
    }

    fn modelled(model: &Expansion, d: &PerAxis) -> (f64, [f64; 2]) {
        let lin = |c: usize| model.m[0][c] * d[0] + model.m[1][c] * d[1] + model.m[2][c] * d[2];
        let g = &model.g;
        (
            g[0] * d[0] + g[1] * d[1] + g[2] * d[2] + form_at(&model.h, d),
            [lin(0) + form_at(&model.x1, d), lin(1) + form_at(&model.x2, d)],
        )
    }

    /// The worst sampled error over its bound: `[tau, x, tau's slopes, x's slopes]`.
    fn worst_errors(n: &Nominal, model: &Expansion, rng: &mut StdRng) -> [f64; 4] {
        let (eps, b) = (n.eps, &model.b);
        let mut worst = [0.0f64; 4];
        for k in 0..12 {
            // Vertices, edges and the inside.
            let d: PerAxis = std::array::from_fn(|j| {
                let u: f64 = rng.random_range(-1.0..1.0);
                if k < 4 && j != k % 3 { eps.copysign(u) } else { eps * u }
            });
            let (tau, x) = truth(n, model, &d);
            let (s, xm) = modelled(model, &d);
            let x_err = (x[0] - xm[0]).hypot(x[1] - xm[1]);
            assert!((tau - s).abs() <= b.tau, "tau {tau:e} model {s:e} bound {:e}", b.tau);
            assert!(x_err <= b.x, "x error {x_err:e} bound {:e}", b.x);
            worst[0] = worst[0].max((tau - s).abs() / b.tau);
            worst[1] = worst[1].max(x_err / b.x);
            // Central differences, a step small enough that their own error (third
            // derivatives times h^2, and rounding over h) stays far below the bounds.
            let h = eps * 1e-3;
            for j in 0..3 {
                let (mut up, mut down) = (d, d);
                up[j] = (d[j] + h).min(eps);
                down[j] = (d[j] - h).max(-eps);
                let width = up[j] - down[j];
                let ((tu, xu), (td, xd)) = (truth(n, model, &up), truth(n, model, &down));
                let mid: PerAxis = std::array::from_fn(|k| (up[k] + down[k]) / 2.0);
                let t_slope = model.g[j] + slope(&model.h, &mid, j);
                let x_slope = [model.m[j][0] + slope(&model.x1, &mid, j), model.m[j][1] + slope(&model.x2, &mid, j)];
                let fd = 1e-8 * (t_slope.abs() + x_slope[0].abs() + x_slope[1].abs());
                let t_err = ((tu - td) / width - t_slope).abs();
                let x_err = ((xu[0] - xd[0]) / width - x_slope[0]).hypot((xu[1] - xd[1]) / width - x_slope[1]);
                assert!(t_err <= b.tau_slope[j] + fd, "tau slope error {t_err:e} bound {:e}", b.tau_slope[j]);
                assert!(x_err <= b.x_slope[j] + fd, "x slope error {x_err:e} bound {:e}", b.x_slope[j]);
                worst[2] = worst[2].max(t_err / b.tau_slope[j]);
                worst[3] = worst[3].max(x_err / b.x_slope[j]);
            }
        }
        worst
    }

    #[test]
    fn the_remainders_hold_on_the_box_and_are_not_vacuous() {
        let mut rng = StdRng::seed_from_u64(7);
        let raster = Raster { pixels: 31, theta_max: 90f64.to_radians() };
        let (mut models, mut worst) = (0, [0.0f64; 4]);
        for eps_deg in [0.01, 0.1, 1.0] {
            for sigma in [0.0, 60.0, 120.0f64] {
                for i in 0..raster.len() {
                    let Some((phi, theta)) = raster.phi_theta_at(i) else { continue };
                    let tt = TiltTorsion::new(phi, theta, sigma.to_radians());
                    let Some(n) = nominal_at(tt, f64::to_radians(eps_deg), WorkingMode::HOME) else { continue };
                    for refined in [false, true] {
                        let Some(model) = Expansion::new(&n, refined) else { continue };
                        models += 1;
                        let w = worst_errors(&n, &model, &mut rng);
                        worst = std::array::from_fn(|k| worst[k].max(w[k]));
                    }
                }
            }
        }
        assert!(models > 2000, "only {models} models");
        // The bounds are crude, but not by more than a few orders of magnitude: at the worst
        // sample the error is at least that fraction of its bound.
        assert!(worst.iter().all(|&w| w > 1e-3), "{worst:?}");
    }

    /// A robot of neither preset's kind: intermediate axes neither normal to the actuated
    /// ones nor closing at right angles (`alpha1 = 70`, `alpha2 = 80` deg), cones apart.
    const SKEW: &str = "name = \"skew\"\n[symmetric]\nalpha1_deg = 70\nalpha2_deg = 80\n\
        base_cone_deg = 40\nplatform_cone_deg = 60\nplatform_offset_deg = 50\n";

    #[test]
    fn another_robots_remainders_hold_on_the_box_and_are_not_vacuous() {
        // The model of the closure w_i(delta) . exp([omega]) v_i = cos alpha2_i with its
        // second-order closure terms kept (k_i, m_i), against Newton's DK of every sample.
        use crate::robot::{file, presets};
        let mut rng = StdRng::seed_from_u64(11);
        let raster = Raster { pixels: 25, theta_max: 90f64.to_radians() };
        let robots =
            [presets::preset("orbita3d").unwrap(), presets::agile_eye().clone(), file::parse(SKEW, "skew").unwrap()];
        for robot in &robots {
            let (mut models, mut leg_by_leg, mut unique) = (0, 0, 0);
            let (mut worst, mut worst_leg_by_leg) = ([0.0f64; 4], [0.0f64; 4]);
            for eps_deg in [0.01, 0.1, 1.0] {
                for sigma in [10.0, 70.0, 130.0f64] {
                    for i in 0..raster.len() {
                        let Some((phi, theta)) = raster.phi_theta_at(i) else { continue };
                        let r0 = robot.orientation_from_tt(TiltTorsion::new(phi, theta, sigma.to_radians()));
                        let signs = WorkingMode::HOME.signs();
                        let Ok(n) = Nominal::of_robot(robot, &r0, f64::to_radians(eps_deg), signs) else { continue };
                        for refined in [false, true] {
                            let Some(model) = Expansion::new(&n, refined) else { continue };
                            models += 1;
                            leg_by_leg += usize::from(refined);
                            unique += usize::from(model.branch_trace.is_some());
                            let w = worst_errors(&n, &model, &mut rng);
                            let worst = if refined { &mut worst_leg_by_leg } else { &mut worst };
                            *worst = std::array::from_fn(|k| worst[k].max(w[k]));
                        }
                    }
                }
            }
            let counts = format!("{}: {models} models, {leg_by_leg} leg by leg, {unique} unique", robot.name);
            assert!(models > 600 && leg_by_leg * 3 > models && unique * 4 > models * 3, "{counts}");
            assert!(worst.iter().all(|&w| w > 1e-3), "{}: {worst:?}", robot.name);
            assert!(worst_leg_by_leg.iter().all(|&w| w > 1e-3), "{}: {worst_leg_by_leg:?}", robot.name);
        }
    }

    #[test]
    fn the_ball_about_the_model_holds_the_branch_and_no_other_assembly_mode() {
        // Next to the singularities, where the ball about the nominal proves nothing: at the
        // box's vertices, of every assembly mode the DK has there, the ball must accept the
        // one Newton's method reaches from the nominal and reject all the others.
        use crate::robot::{dk, file, ik};
        let robot = file::parse(SKEW, "skew").unwrap();
        let raster = Raster { pixels: 41, theta_max: 90f64.to_radians() };
        let (mut checked, mut rejected, mut nearest) = (0, 0, f64::INFINITY);
        for sigma in [10.0, 70.0, 130.0f64] {
            for i in 0..raster.len() {
                let Some((phi, theta)) = raster.phi_theta_at(i) else { continue };
                let r0 = robot.orientation_from_tt(TiltTorsion::new(phi, theta, sigma.to_radians()));
                let eps = 0.1f64.to_radians();
                let Ok(n) = Nominal::of_robot(&robot, &r0, eps, WorkingMode::HOME.signs()) else { continue };
                let Some(model) = Expansion::new(&n, true).or_else(|| Expansion::new(&n, false)) else { continue };
                let Some(ball) = model.branch_ball.as_ref().filter(|_| model.branch_trace.is_none()) else { continue };
                let q0 = ik::inverse_kinematics(&robot, &r0, WorkingMode::HOME).unwrap();
                for signs in crate::sweep::joint_box::VERTEX_SIGNS {
                    let d: PerAxis = signs.map(|s| s * eps);
                    let Ok(c) = Sampler::new(&n).configuration(d) else { continue };
                    assert!(ball.holds(&n.v0, &c.v, &d), "the branch outside the ball at {d:?}");
                    let q = std::array::from_fn(|k| q0[k] + d[k]);
                    let mut same = 0;
                    for mode in dk::assembly_modes(&robot, &q).unwrap() {
                        let v = crate::agile_eye::platform_axes(&mode.rotation);
                        let apart = (0..3).map(|k| (v[k] - c.v[k]).norm()).fold(0.0, f64::max);
                        assert_eq!(ball.holds(&n.v0, &v, &d), apart < 1e-9, "mode {apart:e} from the branch at {d:?}");
                        same += usize::from(apart < 1e-9);
                        rejected += usize::from(apart >= 1e-9);
                        if apart >= 1e-9 {
                            nearest = nearest.min(apart / ball.radius);
                        }
                    }
                    assert_eq!(same, 1, "the branch among the assembly modes at {d:?}");
                    checked += 1;
                }
            }
        }
        // Some of the modes rejected lie within a few dozen radii of the branch.
        let counts = format!("{checked} vertices, {rejected} other modes rejected, the nearest {nearest} radii away");
        assert!(checked > 100 && rejected > 3 * checked && nearest < 50.0, "{counts}");
    }
}

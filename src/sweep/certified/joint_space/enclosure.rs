//! Enclosures of the kinematics on a region of the joint-error box: every configuration of
//! the region, on the branch of the DK continuous from the region's center, lies in balls
//! around the center's values, and the second derivatives of the measures are bounded there.
//!
//! **What it proves.** At the center `c`, `A` and `J = A^-1 B` are computed exactly. With
//! `a0 >= |A(c)^-1|_2`, every configuration of the region has
//! `|A^-1| <= a = a0 / (1 - a0 (|r| + Psi + sqrt3 Psi^2))` (see [`a_change`]), where
//! `Psi = 2 a0 |B r|` bounds the rotation away from `R(c)`: along any segment from `c` the
//! platform turns at most at `a |B r| < Psi`, so it never reaches `Psi` (a continuation
//! argument). The same argument keeps every `B_ii` away from zero, so the region holds no
//! singularity and the sign-matched closed-form DK is that branch; the region is also required
//! to stay within 90 deg of the nominal, where `sin alpha` grows with alpha. The rotation away
//! from `R(c)` is then at most `rot = a |B r|`, which puts every `w_i`, `v_i`, `A^-1`, `B` and
//! `omega_j = J e_j` of the region in a ball around its value at `c`; products are bounded by
//! the product rule, `|x y - x0 y0| <= sup|x| |y - y0| + sup|y| |x - x0|` (ball arithmetic, one
//! radius per quantity over all joints).
//!
//! **What it gives.** Bounds `hd[j][k]` of `|P d^2 d1 / d delta_j d delta_k|` (`P` projects
//! normal to the nominal axis `d0`, `d1` is the axis) and `ht[j][k]` of
//! `|d^2 tau / d delta_j d delta_k|` (`tau` the signed twist, `beta = |tau|`) over the region:
//! here from norms alone, `|d_k omega_j| <= a (|omega_k| + (1 + sqrt3 |omega_k|) |omega_j|)`
//! with every factor at its sup; `refine.rs` replaces them by the exact formulas at the center
//! plus the balls' radius.
//!
//! **What it relies on.** The sampler's closed-form DK at the center; the margin of
//! `margin.rs` on every inequality.

use crate::agile_eye::jacobian::{a_matrix, b_diagonal};
use crate::sweep::certified::margin::MARGIN;
use crate::sweep::certified::pixel::{Configuration, Sampler};
use crate::sweep::certified::region::Region;
use crate::sweep::nominal::Nominal;
use nalgebra::{Matrix3, Vector3};

pub(crate) const SQRT3: f64 = 1.732_050_807_568_877_2;

/// The region could not be enclosed: its center is singular, or the continuation fails (the
/// region is too large for its distance to a singularity).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NotEnclosed;

/// The kinematics on a region: the center's configuration and Jacobian, and the bounds.
pub(crate) struct Enclosure {
    pub center: Configuration,
    /// `omega_j = J e_j` at the center.
    pub omega: [Vector3<f64>; 3],
    /// `d tau / d delta_j` at the center.
    pub grad_tau: [f64; 3],
    /// Bounds on the region of `|P d^2 d1 / d delta_j d delta_k|` and `|d^2 tau / d delta_j d delta_k|`
    /// (left at zero by `refine` for a pair with a fixed axis: every bound multiplies them by
    /// its zero width).
    pub hd: [[f64; 3]; 3],
    pub ht: [[f64; 3]; 3],
    pub reach: Reach,
    pub omega_ball: OmegaBall,
    pub twist: TwistBall,
}

/// The continuation's bounds: how far the region's configurations are from the center's.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reach {
    /// `A(c)^-1`, `a0 >= |A(c)^-1|` and `a >= |A^-1|` anywhere on the region.
    pub inv: Matrix3<f64>,
    pub a0: f64,
    pub a: f64,
    /// The region's half-widths.
    pub r: [f64; 3],
    /// The largest rotation away from `R(c)`, `a |B r|`.
    pub rot: f64,
    /// `|A^-1 - A(c)^-1| <= rho_inv` on the region.
    pub rho_inv: f64,
}

/// The balls of the columns `omega_j = J e_j` and of `y_jk` (see `refine.rs`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct OmegaBall {
    /// `|omega_j - omega_j(c)| <= rho` on the region, for every `j`.
    pub rho: f64,
    /// `|omega_j| <= sup[j]` on the region.
    pub sup: [f64; 3],
    /// The radius of every `y_jk`.
    pub rho_y: f64,
}

/// The twist `tau = 2 atan2(T, W)` with `W = 1 + tr C`, `T = tr D`, `C = sum_i v0_i v_i^T`,
/// `D = [d0]x C`, and the parts of its derivatives, `W_j = omega_j . S`, `T_j = omega_j . U`
/// with `S = sum_i v_i x v0_i`, `U = sum_i v_i x (d0 x v0_i)`: values at the center, radii
/// (`rho_*`) and sups on the region.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TwistBall {
    pub s_c: Vector3<f64>,
    pub u_c: Vector3<f64>,
    pub rho_s: f64,
    pub rho_u: f64,
    pub s_sup: f64,
    pub u_sup: f64,
    pub w_c: f64,
    pub t_c: f64,
    pub rho_w: f64,
    pub rho_t: f64,
    /// `N = W^2 + T^2 >= n_min` on the region.
    pub n_min: f64,
    pub w_sup: f64,
    pub t_sup: f64,
    pub wj_sup: [f64; 3],
    pub tj_sup: [f64; 3],
}

/// The enclosure of `region`, with norm bounds of the second derivatives.
pub(crate) fn enclose(px: &Sampler, region: &Region) -> Result<Enclosure, NotEnclosed> {
    let center = px.configuration(region.c).map_err(|_| NotEnclosed)?;
    let inv = a_matrix(&center.w, &center.v).try_inverse().ok_or(NotEnclosed)?;
    let b = b_diagonal(&center.w, &center.v);
    let reach = Reach::of(&center, inv, &b, region)?;
    let omega: [Vector3<f64>; 3] = std::array::from_fn(|j| inv.column(j) * b[j]);
    let omega_ball = OmegaBall::of(&reach, &b, &omega);
    let (twist, grad_tau) = TwistBall::of(px.n, &center, &omega, &reach, &omega_ball)?;
    let (hd, ht) = norm_bounds(reach.a, &omega_ball.sup, &twist);
    Ok(Enclosure { center, omega, grad_tau, hd, ht, reach, omega_ball, twist })
}

impl Reach {
    /// The continuation on `region` from its center `center`, with `A(c)^-1 = inv` and
    /// `B(c) = diag(b)`.
    fn of(center: &Configuration, inv: Matrix3<f64>, b: &Vector3<f64>, region: &Region) -> Result<Self, NotEnclosed> {
        let a0 = spectral_norm_bound(&inv);
        let rn = region.norm_r();
        // The platform turns at |A^-1 B delta'| <= a |B r|, with |B_ii| at most its value at c
        // plus the change of w_i and v_i (below the cruder Psi0 = 2 a0 |r| >= Psi).
        let psi0 = 2.0 * a0 * rn;
        let rb = (0..3).map(|i| ((b[i].abs() + region.r[i] + psi0).min(1.0) * region.r[i]).powi(2)).sum::<f64>().sqrt();
        let psi = 2.0 * a0 * rb;
        let denom = 1.0 - a0 * a_change(rn, psi);
        if !(denom > 0.0) {
            return Err(NotEnclosed);
        }
        let a = a0 / denom * (1.0 + MARGIN);
        if !(a * rb < psi * (1.0 - MARGIN) || rn == 0.0) {
            return Err(NotEnclosed);
        }
        if (0..3).any(|i| !(b[i].abs() > (region.r[i] + psi) * (1.0 + MARGIN))) {
            return Err(NotEnclosed);
        }
        let rot = a * rb;
        let rho_inv = a * a0 * a_change(rn, rot);
        // Every rotation of the region is within 90 deg of the nominal (the center's has cosine
        // (W - 2) / 2, and the region adds at most rot, with sin rot <= rot): there alpha < 90 deg
        // and the bounds on sin alpha are bounds on alpha.
        if !((center.sample.m.one_plus_trace - 2.0) / 2.0 > rot * (1.0 + MARGIN)) {
            return Err(NotEnclosed);
        }
        Ok(Reach { inv, a0, a, r: region.r, rot, rho_inv })
    }

    /// The largest half-width.
    pub fn r_max(&self) -> f64 {
        self.r[0].max(self.r[1]).max(self.r[2])
    }
}

/// A bound of `|A(delta) - A(c)|_2` over the configurations within `rn = |r|` of the center in
/// joint offsets and within the angle `rot` of its rotation: `|r| + rot + sqrt3 rot^2`. Row `i`
/// of `A` is `w_i x v_i`. Turning the joints moves the rows by `(w_i(delta) - w_i) x v_i(delta)`,
/// of norms at most `r_i`: `|r|` in all. Turning the platform by `theta <= rot` about `k` moves
/// them by `w_i x (R - I) v_i = -sin theta (w_i . k) v_i + (1 - cos theta) w_i x (k x (k x v_i))`
/// (Rodrigues, with `w_i . v_i = 0` at the center), whose first part is
/// `-sin theta diag(w_i . k) V` with `V` the orthonormal rows `v_i`, of norm at most
/// `sin theta`, and whose second has rows of norm at most `theta^2 / 2`. (The rows' norms
/// alone would give `|r| + sqrt3 rot`: next to a singularity the continuation then fails on
/// boxes `sqrt3` times smaller.)
pub(crate) fn a_change(rn: f64, rot: f64) -> f64 {
    rn + rot + SQRT3 * rot * rot
}

impl OmegaBall {
    /// With `omega_j = A^-1 B e_j`: `A^-1` moves by at most `rho_inv` and `B_jj` by at most
    /// `r_j + rot` (`|B_jj| <= 1`).
    fn of(reach: &Reach, b: &Vector3<f64>, omega: &[Vector3<f64>; 3]) -> Self {
        let (r, rot) = (reach.r, reach.rot);
        let mut rho: f64 = 0.0;
        let mut sup = [0.0; 3];
        for j in 0..3 {
            let db = r[j] + rot;
            let rho_j = reach.rho_inv * (b[j].abs() + db).min(1.0) + reach.inv.column(j).norm() * db;
            rho = rho.max(rho_j);
            sup[j] = omega[j].norm();
        }
        let sup = sup.map(|x| x + rho);
        let big = sup[0].max(sup[1]).max(sup[2]);
        // Radii of the dot products of w_i, v_i, p_i (unit vectors) with omega_k, and of y_jk.
        let r_max = reach.r_max();
        let rho_p = r_max + rot + r_max * rot;
        let rho_wo = rho + big * r_max;
        let rho_vo = rho + big * rot;
        let rho_po = rho + big * rho_p;
        let rho_y = SQRT3 * (big * (rho_vo + rho_wo) + 2.0 * rho_po);
        OmegaBall { rho, sup, rho_y }
    }
}

impl TwistBall {
    /// The twist's parts at `center` and their balls, with `d tau / d delta_j` at the center,
    /// `tau_j = 2 (W T_j - T W_j) / (W^2 + T^2)`; `Err` where `W` may vanish on the region.
    fn of(
        n: &Nominal,
        center: &Configuration,
        omega: &[Vector3<f64>; 3],
        reach: &Reach,
        ball: &OmegaBall,
    ) -> Result<(Self, [f64; 3]), NotEnclosed> {
        let rot = reach.rot;
        let g_sum: f64 = n.g.iter().map(|g| g.norm()).sum();
        let s_c: Vector3<f64> = (0..3).map(|i| center.v[i].cross(&n.v0[i])).sum();
        let u_c: Vector3<f64> = (0..3).map(|i| center.v[i].cross(&n.g[i])).sum();
        let (rho_s, rho_u) = (3.0 * rot, g_sum * rot);
        let (s_sup, u_sup) = (s_c.norm() + rho_s, u_c.norm() + rho_u);
        let (w_c, t_c) = (center.sample.m.one_plus_trace, center.sample.m.twist);
        let (rho_w, rho_t) = (3.0 * rot, g_sum * rot);
        let w_lo = w_c - rho_w;
        if !(w_lo > 0.0) {
            return Err(NotEnclosed);
        }
        let n_min = w_lo * w_lo + (t_c.abs() - rho_t).max(0.0).powi(2);
        let (w_sup, t_sup) = (w_c.abs() + rho_w, t_c.abs() + rho_t);
        let wj: [f64; 3] = omega.map(|o| o.dot(&s_c));
        let tj: [f64; 3] = omega.map(|o| o.dot(&u_c));
        let q = w_c * w_c + t_c * t_c;
        let grad_tau = std::array::from_fn(|j| 2.0 * (w_c * tj[j] - t_c * wj[j]) / q);
        let (om, rho_om) = (&ball.sup, ball.rho);
        let wj_sup: [f64; 3] = std::array::from_fn(|j| wj[j].abs() + om[j] * rho_s + s_sup * rho_om);
        let tj_sup: [f64; 3] = std::array::from_fn(|j| tj[j].abs() + om[j] * rho_u + u_sup * rho_om);
        let twist = TwistBall {
            s_c,
            u_c,
            rho_s,
            rho_u,
            s_sup,
            u_sup,
            w_c,
            t_c,
            rho_w,
            rho_t,
            n_min,
            w_sup,
            t_sup,
            wj_sup,
            tj_sup,
        };
        Ok((twist, grad_tau))
    }

    /// `|tau_jk|` from bounds of `|W_jk|` and `|T_jk|`:
    /// `tau_jk = 2 [(W_k T_j + W T_jk - T_k W_j - T W_jk) / N - (W T_j - T W_j) N_k / N^2]`.
    pub fn second_derivative_bound(&self, j: usize, k: usize, wjk_sup: f64, tjk_sup: f64) -> f64 {
        let (wj, tj, w, t, nm) = (&self.wj_sup, &self.tj_sup, self.w_sup, self.t_sup, self.n_min);
        let num = wj[k] * tj[j] + w * tjk_sup + tj[k] * wj[j] + t * wjk_sup;
        let cross_term = (w * tj[j] + t * wj[j]) * 2.0 * (w * wj[k] + t * tj[k]);
        2.0 * (num / nm + cross_term / (nm * nm)) * (1.0 + MARGIN)
    }
}

/// The norm bounds of the second derivatives: `|d_k omega_j| <= a (|omega_k| + (1 + sqrt3
/// |omega_k|) |omega_j|)` (from the formula of `y_jk` in `refine.rs`), and the same products
/// with every factor at its sup.
fn norm_bounds(a: f64, om_sup: &[f64; 3], twist: &TwistBall) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let mut hd = [[0.0; 3]; 3];
    let mut ht = [[0.0; 3]; 3];
    for j in 0..3 {
        for k in j..3 {
            let (oj, ok) = (om_sup[j], om_sup[k]);
            let dw_sup = a * (ok + (1.0 + SQRT3 * ok) * oj).min(oj + (1.0 + SQRT3 * oj) * ok);
            hd[j][k] = (dw_sup + oj * ok) * (1.0 + MARGIN);
            hd[k][j] = hd[j][k];
            ht[j][k] = twist.second_derivative_bound(
                j,
                k,
                dw_sup * twist.s_sup + 4.0 * oj * ok,
                dw_sup * twist.u_sup + oj * ok * (1.0 + twist.t_sup),
            );
            ht[k][j] = ht[j][k];
        }
    }
    (hd, ht)
}

/// An upper bound of the spectral norm: `min(|m|_F, sqrt(|m|_1 |m|_inf))`.
fn spectral_norm_bound(m: &Matrix3<f64>) -> f64 {
    let col_sum = (0..3).map(|j| m.column(j).abs().sum()).fold(0.0, f64::max);
    let row_sum = (0..3).map(|i| m.row(i).abs().sum()).fold(0.0, f64::max);
    m.norm().min((col_sum * row_sum).sqrt())
}

#[cfg(test)]
pub(crate) mod tests {
    //! The enclosures against the DK itself and its finite differences: every bound must
    //! hold at every sampled point of its region, and the fine bounds stay close to the truth.
    use super::*;
    use crate::robot::WorkingMode;
    use crate::sweep::certified::joint_space::refine::refine;
    use crate::sweep::{Raster, nominal_at};
    use crate::tilt_torsion::TiltTorsion;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// Nominal poses of two slices at eps = 0.01 deg, the second crossed by the C- curves.
    pub(in crate::sweep::certified) fn nominals() -> Vec<Nominal> {
        let raster = Raster { pixels: 15, theta_max: 90f64.to_radians() };
        let eps = 0.01f64.to_radians();
        [0.0, 120.0f64]
            .iter()
            .flat_map(|s| {
                (0..raster.len())
                    .filter_map(move |i| raster.phi_theta_at(i).map(|(p, t)| TiltTorsion::new(p, t, s.to_radians())))
            })
            .filter_map(|tt| nominal_at(tt, eps, WorkingMode::HOME))
            .collect()
    }

    /// `P d1` and `tau` at joint offsets `d`, from the DK.
    fn at(px: &Sampler, d: [f64; 3]) -> (Vector3<f64>, f64) {
        let c = px.configuration(d).expect("a regular pose");
        (px.n.normal_part(&c.sample.m.d1), c.sample.tau())
    }

    fn shifted(d: [f64; 3], j: usize, x: f64) -> [f64; 3] {
        let mut d = d;
        d[j] += x;
        d
    }

    /// Central second differences of `P d1` and `tau` at `d`, step `h`.
    fn second_differences(px: &Sampler, d: [f64; 3], h: f64) -> ([[Vector3<f64>; 3]; 3], [[f64; 3]; 3]) {
        let mut hd = [[Vector3::zeros(); 3]; 3];
        let mut ht = [[0.0; 3]; 3];
        for j in 0..3 {
            for k in 0..3 {
                let corner = |sj: f64, sk: f64| at(px, shifted(shifted(d, j, sj * h), k, sk * h));
                let ((a, ta), (b, tb), (c, tc), (e, te)) =
                    (corner(1.0, 1.0), corner(1.0, -1.0), corner(-1.0, 1.0), corner(-1.0, -1.0));
                hd[j][k] = (a - b - c + e) / (4.0 * h * h);
                ht[j][k] = (ta - tb - tc + te) / (4.0 * h * h);
            }
        }
        (hd, ht)
    }

    #[test]
    fn the_continuation_bounds_hold_on_regions_near_their_limit() {
        // Regions up to 64 times the box, where the continuation is tight: every sampled
        // configuration must stay within the rotation bound of the center's, keep its B_ii
        // signs, and have an inverse of A within its radius of the center's.
        let mut rng = StdRng::seed_from_u64(0x0123_4567_89ab_cdef);
        let (mut checked, mut tight) = (0, 0);
        for n in nominals() {
            let px = Sampler::new(&n);
            for scale in [1.0, 4.0, 16.0, 64.0] {
                let region = Region { c: [0.0; 3], r: [scale * n.eps; 3] };
                let Ok(e) = enclose(&px, &region) else { continue };
                let b0 = b_diagonal(&e.center.w, &e.center.v);
                let mut worst: f64 = 0.0;
                for _ in 0..20 {
                    let d: [f64; 3] = std::array::from_fn(|j| region.c[j] + rng.random_range(-1.0..1.0) * region.r[j]);
                    let c = px.configuration(d).expect("no singularity in an enclosed region");
                    let trace: f64 = (0..3).map(|i| c.v[i].dot(&e.center.v[i])).sum();
                    let angle = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
                    let rot = e.reach.rot;
                    assert!(angle <= rot * (1.0 + 1e-9) + 1e-12, "rotation {angle:e} above {rot:e}");
                    let b = b_diagonal(&c.w, &c.v);
                    assert!((0..3).all(|i| b[i] * b0[i] > 0.0), "B changed sign");
                    let inv = a_matrix(&c.w, &c.v).try_inverse().expect("regular");
                    let (change, rho) = ((inv - e.reach.inv).singular_values().max(), e.reach.rho_inv);
                    assert!(change <= rho * (1.0 + 1e-9), "|A^-1 - A(c)^-1| = {change:e} above {rho:e}");
                    worst = worst.max(change / rho);
                    checked += 1;
                }
                if worst > 0.1 {
                    tight += 1;
                }
            }
        }
        assert!(checked > 2000, "only {checked} points checked");
        // The bounds are not vacuous: some regions come within a tenth of them.
        assert!(tight > 0, "no region came within a tenth of its bound");
    }

    #[test]
    fn second_derivative_bounds_hold_on_their_regions() {
        let mut checked = 0;
        let mut rng = StdRng::seed_from_u64(0x9e37_79b9_7f4a_7c15);
        for n in nominals() {
            let px = Sampler::new(&n);
            let eps = n.eps;
            // The whole box and one of its octants.
            for region in [Region::whole(eps), Region { c: [eps / 2.0, -eps / 2.0, eps / 2.0], r: [eps / 2.0; 3] }] {
                for fine in [false, true] {
                    let Ok(mut e) = enclose(&px, &region) else { continue };
                    if fine {
                        refine(&n, &mut e);
                    }
                    let h = 1e-3 * eps;
                    for _ in 0..3 {
                        let d: [f64; 3] =
                            std::array::from_fn(|j| region.c[j] + rng.random_range(-1.0..1.0) * (region.r[j] - h));
                        let (hd, ht) = second_differences(&px, d, h);
                        for j in 0..3 {
                            for k in 0..3 {
                                let (fd, bound) = (hd[j][k].norm(), e.hd[j][k]);
                                assert!(
                                    fd <= bound * (1.0 + 1e-4) + 1e-6,
                                    "fine {fine}: |P d1_{j}{k}| = {fd:e} above {bound:e}"
                                );
                                let (fd, bound) = (ht[j][k].abs(), e.ht[j][k]);
                                assert!(
                                    fd <= bound * (1.0 + 1e-4) + 1e-6,
                                    "fine {fine}: |tau_{j}{k}| = {fd:e} above {bound:e}"
                                );
                            }
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 600, "only {checked} points checked");
    }

    #[test]
    fn fine_bounds_are_far_closer_to_the_second_derivatives_than_norm_bounds() {
        // Excess of a bound over the second derivative at the center, relative to the
        // largest second derivative, over the poses of two slices (medians).
        let excess = |bound: &[[f64; 3]; 3], truth: &[[f64; 3]; 3]| {
            let scale = truth.iter().flatten().fold(0.0, |m: f64, x| m.max(*x));
            (0..9).map(|i| bound[i / 3][i % 3] - truth[i / 3][i % 3]).fold(0.0, f64::max) / scale
        };
        let (mut fine_excess, mut ratio) = (vec![], vec![]);
        for n in &nominals() {
            let px = Sampler::new(n);
            let full = Region::whole(n.eps);
            let Ok(crude) = enclose(&px, &full) else { continue };
            let mut fine = enclose(&px, &full).expect("as the crude one");
            refine(n, &mut fine);
            let (hd, ht) = second_differences(&px, [0.0; 3], 1e-3 * n.eps);
            let hd = hd.map(|row| row.map(|h| h.norm()));
            let ht = ht.map(|row| row.map(f64::abs));
            let fine = excess(&fine.hd, &hd).max(excess(&fine.ht, &ht));
            fine_excess.push(fine);
            ratio.push(excess(&crude.hd, &hd).min(excess(&crude.ht, &ht)) / fine);
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        assert!(fine_excess.len() > 300, "only {} poses enclosed", fine_excess.len());
        let (fine, ratio) = (median(&mut fine_excess), median(&mut ratio));
        assert!(fine <= 1.0, "median excess of the fine bounds {fine}");
        assert!(ratio >= 10.0, "median ratio of crude to fine excess {ratio}");
    }

    #[test]
    fn first_derivatives_match_finite_differences() {
        for n in nominals().iter().step_by(7) {
            let px = Sampler::new(n);
            let Ok(e) = enclose(&px, &Region::whole(n.eps)) else { continue };
            let h = 1e-3 * n.eps;
            for j in 0..3 {
                let ((dp, tp), (dm, tm)) = (at(&px, shifted([0.0; 3], j, h)), at(&px, shifted([0.0; 3], j, -h)));
                let grad = (tp - tm) / (2.0 * h);
                let model = e.grad_tau[j];
                assert!(
                    (grad - model).abs() <= 1e-6 * (1.0 + grad.abs()),
                    "d tau / d delta_{j}: {grad:e} vs {model:e}"
                );
                // d (P d1) / d delta_j = P (omega_j x d0) at the nominal.
                let fd = (dp - dm) / (2.0 * h);
                let model = e.omega[j].cross(&n.d0);
                assert!((fd - model).norm() <= 1e-6 * (1.0 + fd.norm()), "d d1 / d delta_{j}");
            }
        }
    }
}

//! Finer bounds of an enclosure's second derivatives: the exact formulas at the region's
//! center plus the radius that holds every configuration of the region (the balls of
//! `enclosure.rs`), a few dozen operations per pair of joints.
//!
//! On the closure manifold (`w_i . v_i = 0`) differentiating `A omega_j = B e_j` gives
//! `A d omega_j / d delta_k = y_jk`, `(y_jk)_i = delta_ij p_j . omega_k + delta_ik p_i . omega_j
//! + (w_i . omega_k)(v_i . omega_j)` with `p_i = v_i x (u_i x w_i)`; then
//! `d_jk d1 = (d_k omega_j) x d1 + omega_j x (omega_k x d1)`. The twist is
//! `tau = 2 atan2(T, W)` with `W = 1 + tr C`, `T = tr D`, `C = sum_i v0_i v_i^T = R0 R^T`,
//! `D = [d0]x C`, whose derivatives follow from those of `v_i`:
//! `W_j = omega_j . S`, `W_jk = (d_k omega_j) . S + omega_k . C omega_j - (omega_j . omega_k)(W - 1)`
//! with `S = sum_i v_i x v0_i`, and likewise `T` with `U = sum_i v_i x (d0 x v0_i)` and `D`.

use super::enclosure::Enclosure;
use crate::agile_eye::base_axis;
use crate::sweep::certified::margin::MARGIN;
use crate::sweep::nominal::Nominal;
use nalgebra::Vector3;

/// Replaces the norm bounds of `e` by the finer ones.
pub(crate) fn refine(n: &Nominal, e: &mut Enclosure) {
    let dots = Dots::of(n, e);
    let r = e.reach.r;
    let (mut hd, mut ht) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for j in 0..3 {
        for k in j..3 {
            // A pair with a fixed axis enters every bound multiplied by its zero width.
            if r[j] == 0.0 || r[k] == 0.0 {
                continue;
            }
            (hd[j][k], ht[j][k]) = pair_bounds(n, e, &dots, j, k);
            hd[k][j] = hd[j][k];
            ht[k][j] = ht[j][k];
        }
    }
    e.hd = hd;
    e.ht = ht;
}

/// Dot products with `omega_k` at the center, `[i][k]`: of `w_i`, `v_i`,
/// `p_i = v_i x (u_i x w_i)`, `v0_i` and `g_i = d0 x v0_i`.
struct Dots {
    w: [[f64; 3]; 3],
    v: [[f64; 3]; 3],
    p: [[f64; 3]; 3],
    v0: [[f64; 3]; 3],
    g: [[f64; 3]; 3],
}

impl Dots {
    fn of(n: &Nominal, e: &Enclosure) -> Self {
        let (cc, omega) = (&e.center, &e.omega);
        let mut dots =
            Dots { w: [[0.0; 3]; 3], v: [[0.0; 3]; 3], p: [[0.0; 3]; 3], v0: [[0.0; 3]; 3], g: [[0.0; 3]; 3] };
        for i in 0..3 {
            let p = cc.v[i].cross(&base_axis(i).cross(&cc.w[i]));
            for (k, o) in omega.iter().enumerate() {
                dots.w[i][k] = cc.w[i].dot(o);
                dots.v[i][k] = cc.v[i].dot(o);
                dots.p[i][k] = p.dot(o);
                dots.v0[i][k] = n.v0[i].dot(o);
                dots.g[i][k] = n.g[i].dot(o);
            }
        }
        dots
    }
}

/// The bounds of `|P d_jk d1|` and `|tau_jk|` on the region.
fn pair_bounds(n: &Nominal, e: &Enclosure, dots: &Dots, j: usize, k: usize) -> (f64, f64) {
    let (reach, ball, tw) = (&e.reach, &e.omega_ball, &e.twist);
    let (omega, rot, rho_om) = (&e.omega, reach.rot, ball.rho);
    let mut y = Vector3::from_fn(|i, _| dots.w[i][k] * dots.v[i][j]);
    y[j] += dots.p[j][k];
    y[k] += dots.p[k][j];
    let dw = reach.inv * y;
    let rho_dw = reach.a0 * ball.rho_y + reach.rho_inv * (y.norm() + ball.rho_y);
    let dw_sup = dw.norm() + rho_dw;
    let (oj, ok) = (ball.sup[j], ball.sup[k]);
    // d_jk d1 = (d_k omega_j) x d1 + omega_j x (omega_k x d1).
    let d1 = e.center.sample.m.d1;
    let h = dw.cross(&d1) + omega[j].cross(&omega[k].cross(&d1));
    let rho_h = dw_sup * rot + rho_dw + oj * ok * rot + 2.0 * oj * rho_om + ok * rho_om;
    let hd = (n.normal_part(&h).norm() + rho_h) * (1.0 + MARGIN);
    // omega_k . C omega_j (|C|, |D| <= 1, moving by at most rot) and omega_j . omega_k.
    let rho_quad = (oj + ok) * rho_om + oj * ok * rot;
    let rho_oo = (oj + ok) * rho_om;
    let oo = omega[j].dot(&omega[k]);
    // omega_k . C omega_j = sum_i (v0_i . omega_k)(v_i . omega_j), likewise D with g_i.
    let (mut quad_c, mut quad_d) = (0.0, 0.0);
    for i in 0..3 {
        quad_c += dots.v0[i][k] * dots.v[i][j];
        quad_d += dots.g[i][k] * dots.v[i][j];
    }
    let wjk = dw.dot(&tw.s_c) + quad_c - oo * (tw.w_c - 1.0);
    let tjk = dw.dot(&tw.u_c) + quad_d - oo * tw.t_c;
    let wjk_sup = wjk.abs() + dw_sup * tw.rho_s + tw.s_sup * rho_dw + rho_quad + oj * ok * tw.rho_w + 3.0 * rho_oo;
    let tjk_sup = tjk.abs() + dw_sup * tw.rho_u + tw.u_sup * rho_dw + rho_quad + oj * ok * tw.rho_t + tw.t_sup * rho_oo;
    (hd, tw.second_derivative_bound(j, k, wjk_sup, tjk_sup))
}

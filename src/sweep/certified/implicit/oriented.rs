//! The implicit stage's contraction on a box oriented by the near-null direction of `J0`, where
//! the ball of `implicit.rs` fails: next to a singularity `J0` nearly annuls one direction, and
//! over a region the branch moves far along it (the DK's gain there is the inverse of `J0`'s
//! smallest singular value) and little across. A ball must hold the long axis in every
//! direction, and `|I - Y J|` on it grows with that axis times `|Y|`; a box with one half-width
//! per singular direction keeps each direction's own scale (Krawczyk's operator on a box,
//! componentwise, in coordinates where `J0` is diagonal).
//!
//! **The map.** With `V` an orthonormal frame (columns, to rounding) whose last axis is the
//! right singular vector of `J0`'s smallest singular value (any frame makes the argument
//! below hold; this one makes it succeed), `delta = V z` and `Yv = V^T Y` (`Y` the computed inverse of `J0`),
//! `T(z) = z - Yv G(V z, q)`; its fixed points are the closure's solutions. On the box
//! `Z = {|z_k| <= rho_k}` and the region, `|dT/dz| <= K` entrywise, with, for
//! `|delta| <= theta = |rho|`,
//!
//! ```text
//! K_km = |I - Yv J0 V|_km + sum_i |Yv_ki| (s_im + e_i) + sum_n rho_n |Yv L_n V|_km
//!        + rho_3^2 |Yv Q3 V|_km + rho_3^3 |Yv C3 V|_km,
//! e_i  = r_i theta (1.5 + 0.68 theta) + 7/6 (2 rho_3 |b| + |b|^2)
//!        + 0.625 (3 rho_3^2 |b| + 3 rho_3 |b|^2 + |b|^3) + 0.35 theta^4,
//!        |b| = (rho_1^2 + rho_2^2)^(1/2)
//! ```
//!
//! Row `i` of `dG/ddelta` is `(y_i x w_i(q))^T J_l(delta)`, `y_i = exp([delta]x) x_i`,
//! `x_i = R_c v_i'`, `J_l` the left Jacobian of `exp`. Against its value at `(0, c)` it moves
//! - with the joint by `(x_i x dw_i)^T`, `dw_i = sin d (u_i x w_i) + (cos d - 1) p_i` (`p_i` the
//!   part of `w_i` normal to `u_i`), whose component on `V_m` is at most
//!   `s_im = r_i |(x_i x (u_i x w_i)) . V_m| + r_i^2 / 2 |(x_i x p_i) . V_m|`;
//! - linearly in `delta`, by `sum_n z_n L_n` with row `i` of `L_n`
//!   `((V_n x x_i) x w_i)^T + (a_i x V_n)^T / 2` (`a_i = x_i x w_i`, from `J_l = I + [delta]x / 2
//!   + ...`), kept exactly;
//! - at orders 2 and 3 in `delta`, by the terms of `y_i = sum_j [delta]x^j x_i / j!` and
//!   `J_l = sum_k [delta]x^k / (k + 1)!` of those total degrees, the forms `Q_i` and `C_i`; with
//!   `delta = z_3 V_3 + b`, their parts `z_3^2 Q_i(V_3)` and `z_3^3 C_i(V_3)` along the last
//!   axis are kept exactly (matrices `Q3`, `C3` of rows `Q_i(V_3) = ((V_3 x (V_3 x x_i)) x
//!   w_i)^T / 2 + ((V_3 x x_i) x w_i)^T [V_3]x / 2 + a_i^T [V_3]x^2 / 6` and `C_i(V_3) =
//!   ((V_3 x (V_3 x (V_3 x x_i))) x w_i)^T / 6 + ((V_3 x (V_3 x x_i)) x w_i)^T [V_3]x / 4 +
//!   ((V_3 x x_i) x w_i)^T [V_3]x^2 / 6 + a_i^T [V_3]x^3 / 24`), the others bounded through the
//!   forms' norms, `sum_{j+k=n} 1 / (j! (k + 1)!)`, `7/6` and `0.625`:
//!   `7/6 (2 rho_3 |b| + |b|^2) + 0.625 (3 rho_3^2 |b| + 3 rho_3 |b|^2 + |b|^3)`;
//! - and by the rest, at most `r_i theta (1.5 + 0.68 theta) + 0.35 theta^4` for
//!   `theta <= 0.3`: the joint's part `dw_i` turned by the platform (`((y_i - x_i) x dw_i)^T
//!   J_l + (x_i x dw_i)^T (J_l - I)`, with `|y_i - x_i| <= theta` and `|J_l - I| <= theta / 2 +
//!   theta^2 / 6`), and the orders from 4 on (`0.258 theta^4 + 0.0875 theta^5 + ...`).
//!
//! And `|T(0)_k| <= t_k = |(Yv G(0, c))_k| + sum_i |Yv_ki| g_i`, with `g_i` the bound of
//! `|G_i(0, q) - G_i(0, c)|` of `implicit.rs`. Where `t + K rho <= rho` componentwise, `T` maps
//! `Z` into itself and contracts it in the norm `max_k |z_k| / rho_k` (by the factor
//! `max_k (K rho)_k / rho_k < 1`): for every `q` of the region the closure has exactly one
//! solution `V z*` with `z*` in `Z`, continuous in `q`, and `|z* - T(0)|_k = |T(z*) - T(0)|_k
//! <= (K rho)_k`. The half-widths are found by iterating `rho <- 1.1 (t + K rho)` from `2 t`.

use crate::sweep::certified::margin::MARGIN;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Iterations of the half-widths before the box is given up.
const ITERATIONS: usize = 12;
/// The largest `|rho|` (radians) the rest's bound holds for.
const THETA_MAX: f64 = 0.3;

/// The box where the contraction holds, in the frame of the columns of `v`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OrientedBox {
    pub v: Matrix3<f64>,
    /// Half-widths `rho_k` along `V_k`, and the bounds `(K rho)_k` of `|z* - T(0)|_k`.
    pub radii: [f64; 3],
    pub err: [f64; 3],
    /// `V Yv = V V^T Y` as computed, and per component a bound of its rounding times
    /// `G(0, q)`: the model is `delta(q) = -P G(0, q) + V (z* - T(0))`.
    pub p: Matrix3<f64>,
    pub p_rounding: [f64; 3],
}

/// What the contraction needs at the region's center: the branch's platform axes
/// `x_i = R_c v_i'`, the intermediate axes `w_i(c)`, their parts `p_i` normal to `u_i` and
/// `u_i x w_i`, the residual `G(0, c)`, `J0` and its inverse, and the bounds `g_i`.
pub(crate) struct Center<'a> {
    pub x: [Vector3<f64>; 3],
    pub w: &'a [Vector3<f64>; 3],
    pub p: [Vector3<f64>; 3],
    pub uw: [Vector3<f64>; 3],
    pub residual: Vector3<f64>,
    pub j0: Matrix3<f64>,
    pub y: Matrix3<f64>,
    pub moved: [f64; 3],
    pub r: [f64; 3],
}

/// An orthonormal frame whose last axis is `J0`'s right singular vector of its smallest
/// singular value, the direction `Y = J0^-1` stretches most: two steps of the power method on
/// `Y Y^T` from `Y`'s longest column (the two other singular values being near each other and
/// far above the smallest next to a singularity, the rest of the frame matters little).
fn frame(y: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let longest = (0..3).max_by(|&a, &b| y.column(a).norm_squared().total_cmp(&y.column(b).norm_squared()))?;
    let yy = y * y.transpose();
    let mut axis = y.column(longest).into_owned();
    for _ in 0..2 {
        axis = (yy * axis).try_normalize(0.0)?;
    }
    let first = axis.cross(&Vector3::ith(crate::rotation::least_aligned_axis(&axis), 1.0)).try_normalize(0.0)?;
    Some(Matrix3::from_columns(&[first, axis.cross(&first), axis]))
}

impl OrientedBox {
    /// The contraction on the box about the center `c`; `None` where it does not hold.
    pub fn enclose(c: &Center) -> Option<Self> {
        let v = frame(&c.y)?;
        let yv = v.transpose() * c.y;
        let abs_yv = yv.abs();
        let yv_sums: [f64; 3] = std::array::from_fn(|k| abs_yv.row(k).sum());
        // |I - Yv J0 V| with the rounding of the product, and the joints' part through Yv.
        let slack: [f64; 3] = yv_sums.map(|s| 1e-14 * (1.0 + s));
        let e0 = (Matrix3::identity() - yv * c.j0 * v).abs();
        let s = Matrix3::from_fn(|i, m| {
            let ri = c.r[i];
            ri * c.x[i].cross(&c.uw[i]).dot(&v.column(m)).abs()
                + 0.5 * ri * ri * c.x[i].cross(&c.p[i]).dot(&v.column(m)).abs()
        });
        let fixed = Matrix3::from_fn(|k, m| e0[(k, m)] + slack[k]) + abs_yv * s;
        // `|Yv M V|` of a matrix of rows' changes `M`, with its product's rounding.
        let through = |m: Matrix3<f64>| {
            let m = (yv * m * v).abs();
            Matrix3::from_fn(|k, j| m[(k, j)] + slack[k])
        };
        // |Yv L_n V| for the singular directions V_n.
        let a: [Vector3<f64>; 3] = std::array::from_fn(|i| c.x[i].cross(&c.w[i]));
        let linear: [Matrix3<f64>; 3] = std::array::from_fn(|n| {
            let vn = v.column(n).into_owned();
            through(Matrix3::from_rows(&std::array::from_fn::<_, 3, _>(|i| {
                (vn.cross(&c.x[i]).cross(&c.w[i]) + 0.5 * a[i].cross(&vn)).transpose()
            })))
        });
        // |Yv Q3 V|: the rows' change of second order along the last axis, kept exactly.
        let last = v.column(2).into_owned();
        let second = through(Matrix3::from_rows(&std::array::from_fn::<_, 3, _>(|i| {
            let turned = last.cross(&c.x[i]);
            (0.5 * last.cross(&turned).cross(&c.w[i])
                + 0.5 * turned.cross(&c.w[i]).cross(&last)
                + a[i].cross(&last).cross(&last) / 6.0)
                .transpose()
        })));
        // |Yv C3 V|: the third order along the last axis, kept exactly.
        let third = through(Matrix3::from_rows(&std::array::from_fn::<_, 3, _>(|i| {
            let turned = last.cross(&c.x[i]);
            let twice = last.cross(&turned);
            (last.cross(&twice).cross(&c.w[i]) / 6.0
                + 0.25 * twice.cross(&c.w[i]).cross(&last)
                + turned.cross(&c.w[i]).cross(&last).cross(&last) / 6.0
                - a[i].cross(&last) / 24.0)
                .transpose()
        })));
        let start: [f64; 3] = std::array::from_fn(|k| {
            let gk = (0..3).map(|i| abs_yv[(k, i)] * c.moved[i]).sum::<f64>();
            ((yv.row(k) * c.residual)[0].abs() + gk) * (1.0 + MARGIN) + 1e-300
        });
        let need = |rho: &[f64; 3]| -> Option<[f64; 3]> {
            let theta = Vector3::from(*rho).norm() * (1.0 + 1e-12);
            if !(theta <= THETA_MAX) {
                return None;
            }
            let across = rho[0].hypot(rho[1]) * (1.0 + 1e-12);
            let (along, t2) = (rho[2], theta * theta);
            let rest: [f64; 3] = std::array::from_fn(|i| {
                c.r[i] * theta * (1.5 + 0.68 * theta)
                    + 7.0 / 3.0 * along * across
                    + 7.0 / 6.0 * across * across
                    + 0.625 * across * (3.0 * along * along + 3.0 * along * across + across * across)
                    + 0.35 * t2 * t2
            });
            let k = fixed
                + Matrix3::from_fn(|k, _| (0..3).map(|i| abs_yv[(k, i)] * rest[i]).sum::<f64>())
                + linear[0] * rho[0]
                + linear[1] * rho[1]
                + linear[2] * rho[2]
                + second * (rho[2] * rho[2])
                + third * (rho[2] * rho[2] * rho[2]);
            let k_rho = k * Vector3::from(*rho);
            Some(std::array::from_fn(|j| k_rho[j] * (1.0 + MARGIN)))
        };
        let mut rho = start.map(|t| 2.0 * t);
        for _ in 0..ITERATIONS {
            let err = need(&rho)?;
            let total: [f64; 3] = std::array::from_fn(|k| start[k] + err[k]);
            if (0..3).all(|k| total[k] <= rho[k] * (1.0 - MARGIN)) {
                let sizes = v.abs() * abs_yv;
                let g_sup: Vector3<f64> = std::array::from_fn::<_, 3, _>(|i| c.residual[i].abs() + c.moved[i]).into();
                let p_rounding = (sizes * g_sup).map(|x| 1e-14 * x).into();
                return Some(OrientedBox { v, radii: rho, err, p: v * yv, p_rounding });
            }
            rho = total.map(|t| 1.1 * t);
        }
        None
    }

    /// `|rho|`, the radius of a ball holding the box.
    pub fn radius(&self) -> f64 {
        Vector3::from(self.radii).norm() * (1.0 + 1e-12)
    }

    /// Whether the rotation `r` is `exp([V z]x) R_c` with `z` in the box: then, the solution
    /// being unique there, the branch.
    pub fn holds(&self, center: &Rotation3<f64>, r: &Rotation3<f64>) -> bool {
        let delta = crate::rotation::rotation_vector(&(r * center.inverse()));
        let z = self.v.transpose() * delta;
        let slack = 1e-15 * delta.norm();
        (0..3).all(|k| z[k].abs() + slack <= self.radii[k] * (1.0 - MARGIN))
    }
}

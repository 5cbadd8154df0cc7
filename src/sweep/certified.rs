//! The certified method: the largest alpha and beta over the joint-error box, with a proven
//! upper bound beside the attained lower bound.
//!
//! For a box of half-width `r` around joint offsets `c`, with `Delta = delta - c`:
//!
//! 1. **Enclosures of the kinematics on the box.** At `c`, `A` and `J = A^-1 B` are computed
//!    exactly. With `a0 = |A(c)^-1|_F`, every configuration of the box (on the branch of the
//!    DK continuous from `c`) satisfies `|A^-1| <= a = a0 / (1 - a0 sqrt3 (r + Psi))`, where
//!    `Psi = 2 a0 sqrt3 r` bounds the rotation away from `R(c)`: along any segment from `c`
//!    the rotation moves at most `a sqrt3 r < Psi`, so it never reaches `Psi` (a
//!    continuation argument). The same argument keeps every `B_ii` away from zero, so the
//!    box holds no singularity and the sign-matched closed-form DK is that branch. Then
//!    `|omega_k| <= m = a`, `|d omega_j / d delta_k| <= h = a (1 + 2m + sqrt3 m^2)`, and the
//!    second derivatives of the camera axis `d1` and of the twist angle `tau` are bounded by
//!    `Hd = h + m^2` and `Ht = 2 |N'| / Q + 2 |N| |Q'| / Q^2` (see [`analyse`]), where
//!    `tau' = 2 N / Q` and `Q = cos^2(alpha/2) >= cos^2(theta/2)`, `theta` the largest
//!    rotation from the nominal.
//! 2. **Linear model plus remainder.** `sin alpha = |P d1|` (`P` projects normal to `d0`)
//!    and `tau` are their first-order Taylor models plus `Hd (3r)^2 / 2` (resp. `Ht`); the
//!    model's maximum over the box is at a vertex, which gives the upper bound.
//! 3. **Exactness by monotonicity.** Where each `d tau / d delta_j` keeps its sign over the
//!    box, `tau` is monotone along every axis and its extremes are at two opposite vertices:
//!    the maximum is then attained, and exact. For alpha, a corner cube at the best vertex on
//!    which `|P d1|` is monotone along every axis, and the three slabs that make up the rest
//!    of the box all below the vertex value, give the same.
//! 4. **Branch and bound.** Otherwise the box is bisected along all three axes, best upper
//!    bound first, until `upper - lower <= tol * lower` or the budget runs out.
//!
//! The inequalities are evaluated in floating point, each with a relative margin of 1e-9:
//! many orders of magnitude above the rounding of the few dozen operations behind them.

use super::method::{BoxLocation, Extremum, LeftAssemblyMode, Maximizer, Nominal, PixelMax};
use crate::agile_eye::dk::solve_platform_axes;
use crate::agile_eye::{base_axis, intermediate_axis};
use nalgebra::{Matrix3, Vector3};
use std::collections::BinaryHeap;
use std::f64::consts::FRAC_PI_2;

const SQRT3: f64 = 1.732_050_807_568_877_2;
/// Relative margin required of every floating-point inequality of a certificate.
const MARGIN: f64 = 1e-9;

/// `--method certified`: proven maxima to a relative tolerance.
#[derive(Clone, Copy, Debug)]
pub struct Certified {
    /// Relative gap `(upper - lower) / lower` to reach.
    pub tol: f64,
    /// Largest number of boxes analysed per measure and pixel.
    pub budget: usize,
}

impl Default for Certified {
    fn default() -> Self {
        Certified { tol: 1e-4, budget: 512 }
    }
}

/// A configuration of the box: joint offsets and the exact DK there.
struct Config {
    offsets: [f64; 3],
    w: [Vector3<f64>; 3],
    v: [Vector3<f64>; 3],
    /// `|d0 x d1| = sin alpha`.
    sin_alpha: f64,
    /// Exact alpha.
    alpha: f64,
    /// Signed twist about the axis, `beta = |tau|`.
    tau: f64,
    /// Scaled quaternion of `R0^T R` in the base frame: `(1 + tr, sum v0_i x v_i)`.
    qw: f64,
    qv: Vector3<f64>,
    d1: Vector3<f64>,
}

fn config(n: &Nominal, offsets: [f64; 3]) -> Result<Config, LeftAssemblyMode> {
    let w = [0, 1, 2].map(|i| intermediate_axis(i, n.q0[i] + offsets[i]));
    let (v, _) = solve_platform_axes(&w, &n.signs).ok_or(LeftAssemblyMode)?;
    let qw = 1.0 + n.v0[0].dot(&v[0]) + n.v0[1].dot(&v[1]) + n.v0[2].dot(&v[2]);
    if !(qw >= 1.0) {
        return Err(LeftAssemblyMode);
    }
    let qv = n.v0[0].cross(&v[0]) + n.v0[1].cross(&v[1]) + n.v0[2].cross(&v[2]);
    let t = n.g[0].dot(&v[0]) + n.g[1].dot(&v[1]) + n.g[2].dot(&v[2]);
    let d1 = v[0] * n.a[0] + v[1] * n.a[1] + v[2] * n.a[2];
    let cross = n.d0.cross(&d1);
    let sin_alpha = cross.norm();
    let alpha = 2.0 * sin_alpha.atan2(1.0 + n.d0.dot(&d1));
    Ok(Config { offsets, w, v, sin_alpha, alpha, tau: 2.0 * t.atan2(qw), qw, qv, d1 })
}

/// The bounds of one box for one measure.
#[derive(Clone, Copy, Debug)]
struct Bound {
    /// Proven upper bound of the measure (sin alpha, or |tau|) on the box.
    upper: f64,
    /// The measure at `lower_at`, a point of the box.
    lower: f64,
    lower_at: [f64; 3],
    /// The exact value in radians at `lower_at` (alpha, or |tau|).
    lower_rad: f64,
    /// `upper == lower`: the maximum over the box is attained at `lower_at`.
    exact: bool,
}

/// Both measures' bounds on one box.
struct BoxBounds {
    alpha: Bound,
    beta: Bound,
    evaluations: u64,
}

fn vertex(c: &[f64; 3], r: f64, s: [f64; 3]) -> [f64; 3] {
    [c[0] + s[0] * r, c[1] + s[1] * r, c[2] + s[2] * r]
}

const SIGNS: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [-1.0, 1.0, 1.0],
    [1.0, 1.0, 1.0],
];

/// Analyses the box of half-width `r` around `c`. `Err` where the enclosures fail (the box
/// is too close to a singularity to be bounded at this size) or a DK is degenerate.
fn analyse(n: &Nominal, c: [f64; 3], r: f64) -> Result<BoxBounds, LeftAssemblyMode> {
    let cc = config(n, c)?;
    let mut evaluations = 1;
    // A and B at the center.
    let a_mat = Matrix3::from_rows(&[0, 1, 2].map(|i| cc.w[i].cross(&cc.v[i]).transpose()));
    let b = Vector3::from_fn(|i, _| base_axis(i).cross(&cc.w[i]).dot(&cc.v[i]));
    let inv = a_mat.try_inverse().ok_or(LeftAssemblyMode)?;
    // |A^-1|_2 <= min(|A^-1|_F, sqrt(|A^-1|_1 |A^-1|_inf)).
    let col_sum = (0..3).map(|j| inv.column(j).abs().sum()).fold(0.0, f64::max);
    let row_sum = (0..3).map(|i| inv.row(i).abs().sum()).fold(0.0, f64::max);
    let a0 = inv.norm().min((col_sum * row_sum).sqrt());
    let psi = 2.0 * a0 * SQRT3 * r;
    let denom = 1.0 - a0 * SQRT3 * (r + psi);
    if !(denom > 0.0) {
        return Err(LeftAssemblyMode);
    }
    let a = a0 / denom * (1.0 + MARGIN);
    if !(a * SQRT3 * r < psi * (1.0 - MARGIN)) || b.iter().any(|bi| !(bi.abs() > (r + psi) * (1.0 + MARGIN))) {
        return Err(LeftAssemblyMode);
    }
    // Largest rotation from the nominal on the box: that of the center plus psi.
    let theta_c = 2.0 * cc.qv.norm().atan2(cc.qw);
    let theta_max = theta_c + psi;
    if !(theta_max < FRAC_PI_2) {
        return Err(LeftAssemblyMode);
    }
    let m = a;
    let h = a * (1.0 + 2.0 * m + SQRT3 * m * m);
    let hd = h + m * m;
    // Twist: tau' = 2 N / Q with the relative quaternion (w, v), |v| <= vm = sin(theta/2),
    // Q = w^2 + t^2 >= cos^2(theta/2); |N| <= m (1 + vm + vm^2) / 2,
    // |N'| <= (Hd (1 + vm + vm^2) + m^2 (vm + vm^2/2 + (1 + vm)/2 + vm (1 + vm))) / 2,
    // |Q'| <= m vm (2 + vm).
    let (vm, cm) = (theta_max / 2.0).sin_cos();
    let q_min = cm * cm;
    let n_max = 0.5 * m * (1.0 + vm + vm * vm);
    let dn_max = 0.5 * (hd * (1.0 + vm + vm * vm) + m * m * (vm + 0.5 * vm * vm + 0.5 * (1.0 + vm) + vm * (1.0 + vm)));
    let dq_max = m * vm * (2.0 + vm);
    let ht = 2.0 * dn_max / q_min + 2.0 * n_max * dq_max / (q_min * q_min);
    // omega_j = A^-1 e_j B_jj.
    let omega: [Vector3<f64>; 3] = [0, 1, 2].map(|j| inv.column(j) * b[j]);

    let alpha = alpha_bound(n, &cc, &omega, c, r, hd, &mut evaluations)?;
    let beta = beta_bound(n, &cc, &omega, c, r, ht, &mut evaluations)?;
    Ok(BoxBounds { alpha, beta, evaluations })
}

fn alpha_bound(
    n: &Nominal,
    cc: &Config,
    omega: &[Vector3<f64>; 3],
    c: [f64; 3],
    r: f64,
    hd: f64,
    evaluations: &mut u64,
) -> Result<Bound, LeftAssemblyMode> {
    let d0 = n.d0;
    let project = |x: Vector3<f64>| x - d0 * d0.dot(&x);
    let xc = project(cc.d1);
    let mm: [Vector3<f64>; 3] = omega.map(|w| project(w.cross(&cc.d1)));
    let rem = 4.5 * hd * r * r;
    let lin = |d: [f64; 3]| (xc + mm[0] * d[0] + mm[1] * d[1] + mm[2] * d[2]).norm();
    let (mut best, mut best_s) = (-1.0, SIGNS[0]);
    for s in SIGNS {
        let value = lin([s[0] * r, s[1] * r, s[2] * r]);
        if value > best {
            best = value;
            best_s = s;
        }
    }
    let upper_lin = best + rem;
    let at = vertex(&c, r, best_s);
    let vc = config(n, at)?;
    *evaluations += 1;
    let mut bound = Bound { upper: upper_lin, lower: vc.sin_alpha, lower_at: at, lower_rad: vc.alpha, exact: false };
    // Exactness: corner cubes of side lambda * r at candidate vertices, on each of which |x| is
    // monotone along every axis, and boxes covering the rest of the box, all below the best
    // vertex value. Around the nominal (x_c = 0) the linear model is symmetric, so the
    // opposite vertex ties to first order and must be a candidate too.
    let x_max = xc.norm() + r * (mm[0].norm() + mm[1].norm() + mm[2].norm());
    let monotone_at = |sv: [f64; 3], lambda: f64| {
        (0..3).all(|j| {
            let sj = sv[j];
            let mut xi = sj * xc.dot(&mm[j]);
            for k in 0..3 {
                let ck = sv[k] * sj * mm[k].dot(&mm[j]);
                xi += r * if ck >= 0.0 { (1.0 - lambda) * ck } else { ck };
            }
            let err = x_max * 3.0 * hd * r + rem * (mm[j].norm() + 3.0 * hd * r);
            xi - err > MARGIN * mm[j].norm() * x_max
        })
    };
    // The largest linear-model value over a box given per axis as [lo, hi] in units of r.
    let box_max = |iv: [[f64; 2]; 3]| {
        let mut m: f64 = 0.0;
        for s in SIGNS {
            let pick = |j: usize| r * if s[j] > 0.0 { iv[j][1] } else { iv[j][0] };
            m = m.max(lin([pick(0), pick(1), pick(2)]));
        }
        m
    };
    // The interval s * [a, b] (a <= b), as [lo, hi].
    let signed = |sj: f64, a: f64, b: f64| if sj > 0.0 { [a, b] } else { [-b, -a] };
    let opposite = best_s.map(|x| -x);
    let mut other: Option<Config> = None;
    for lambda in [0.5, 0.1, 0.01] {
        if !monotone_at(best_s, lambda) {
            continue;
        }
        let keep = 1.0 - lambda;
        // One candidate: the rest is covered by three slabs s_j delta_j <= (1 - lambda) r.
        let slabs = (0..3).all(|j| {
            let mut iv = [[-1.0, 1.0]; 3];
            iv[j] = signed(best_s[j], -1.0, keep);
            box_max(iv) + rem < bound.lower * (1.0 - MARGIN)
        });
        if slabs {
            bound.upper = bound.lower;
            bound.exact = true;
            break;
        }
        // Two opposite candidates: the rest is covered by nine boxes, one per pair (j, k) with
        // s_j delta_j <= (1 - lambda) r and s_k delta_k >= -(1 - lambda) r.
        if !monotone_at(opposite, lambda) {
            continue;
        }
        if other.is_none() {
            other = Some(config(n, vertex(&c, r, opposite))?);
            *evaluations += 1;
        }
        let o = other.as_ref().expect("just set");
        let top = bound.lower.max(o.sin_alpha);
        let rest = (0..3).all(|j| {
            (0..3).all(|k| {
                let mut iv = [[-1.0, 1.0]; 3];
                if j == k {
                    iv[j] = signed(best_s[j], -keep, keep);
                } else {
                    iv[j] = signed(best_s[j], -1.0, keep);
                    iv[k] = signed(best_s[k], -keep, 1.0);
                }
                box_max(iv) + rem < top * (1.0 - MARGIN)
            })
        });
        if rest {
            if o.sin_alpha > bound.lower {
                bound = Bound { upper: o.sin_alpha, lower: o.sin_alpha, lower_at: o.offsets, lower_rad: o.alpha, exact: true };
            } else {
                bound.upper = bound.lower;
                bound.exact = true;
            }
            break;
        }
    }
    Ok(bound)
}

fn beta_bound(
    n: &Nominal,
    cc: &Config,
    omega: &[Vector3<f64>; 3],
    c: [f64; 3],
    r: f64,
    ht: f64,
    evaluations: &mut u64,
) -> Result<Bound, LeftAssemblyMode> {
    // Quaternion (w, V) of R0^T R(c), V in the base frame; Q = w^2 + t^2, t = V . d0.
    let w = cc.qw.sqrt() / 2.0;
    let vb = cc.qv / (2.0 * cc.qw.sqrt());
    let t = vb.dot(&n.d0);
    let q = w * w + t * t;
    // d tau / d delta_j = 2 (w t' - t w') / Q, with omega turned back by the relative rotation.
    let grad: [f64; 3] = omega.map(|om| {
        let back = n.v0[0] * cc.v[0].dot(&om) + n.v0[1] * cc.v[1].dot(&om) + n.v0[2] * cc.v[2].dot(&om);
        let dt = 0.5 * n.d0.dot(&(back * w + vb.cross(&back)));
        let dw = -0.5 * vb.dot(&back);
        2.0 * (w * dt - t * dw) / q
    });
    let rem = 4.5 * ht * r * r;
    let slope: f64 = grad.iter().map(|g| g.abs()).sum::<f64>() * r;
    let sgn = grad.map(|g| if g >= 0.0 { 1.0 } else { -1.0 });
    let monotone = grad.iter().all(|g| g.abs() > 3.0 * ht * r * (1.0 + MARGIN));
    if monotone {
        // tau is monotone along every axis: its extremes are at two opposite vertices.
        let hi = config(n, vertex(&c, r, sgn))?;
        let lo = config(n, vertex(&c, r, sgn.map(|s| -s)))?;
        *evaluations += 2;
        let (value, at) = if hi.tau >= -lo.tau { (hi.tau, hi.offsets) } else { (-lo.tau, lo.offsets) };
        return Ok(Bound { upper: value, lower: value, lower_at: at, lower_rad: value, exact: true });
    }
    let upper = (cc.tau + slope).max(-(cc.tau - slope)) + rem;
    let dir = if cc.tau >= 0.0 { 1.0 } else { -1.0 };
    let at = vertex(&c, r, sgn.map(|s| s * dir));
    let vc = config(n, at)?;
    *evaluations += 1;
    Ok(Bound { upper, lower: vc.tau.abs(), lower_at: at, lower_rad: vc.tau.abs(), exact: false })
}

/// A box waiting in the branch and bound, ordered by its upper bound.
struct Open {
    upper: f64,
    c: [f64; 3],
    r: f64,
}

impl PartialEq for Open {
    fn eq(&self, o: &Self) -> bool {
        self.upper == o.upper
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

/// The result of one measure's search.
struct Search {
    best: Bound,
    upper: f64,
    converged: bool,
    evaluations: u64,
}

/// Branch and bound for one measure (`pick` chooses alpha or beta), from the root bounds;
/// `to_rad` maps a bound to radians, where the tolerance applies.
fn search(
    n: &Nominal,
    root: Bound,
    tol: f64,
    budget: usize,
    pick: impl Fn(&BoxBounds) -> Bound,
    to_rad: impl Fn(f64) -> f64,
) -> Search {
    let mut best = root;
    let mut evaluations = 0;
    if root.exact {
        return Search { best, upper: root.upper, converged: true, evaluations };
    }
    let mut open = BinaryHeap::new();
    open.push(Open { upper: root.upper, c: [0.0; 3], r: n.eps });
    let mut analysed = 1;
    while let Some(top) = open.peek() {
        if to_rad(top.upper) <= best.lower_rad * (1.0 + tol) {
            return Search { best, upper: top.upper.max(best.lower), converged: true, evaluations };
        }
        if analysed >= budget {
            break;
        }
        let b = open.pop().expect("peeked");
        let r = b.r / 2.0;
        for s in SIGNS {
            let c = vertex(&b.c, r, s);
            analysed += 1;
            match analyse(n, c, r) {
                Ok(bb) => {
                    evaluations += bb.evaluations;
                    let m = pick(&bb);
                    if m.lower > best.lower {
                        best = m;
                    }
                    // An exact box is settled: its maximum is its lower bound, already kept.
                    if !m.exact {
                        open.push(Open { upper: m.upper, c, r });
                    }
                }
                // Too close to a singularity at this size: keep it open with the parent's bound.
                Err(_) => open.push(Open { upper: b.upper, c, r }),
            }
        }
    }
    match open.peek() {
        // Every box settled exactly: the best of them is the maximum.
        None => Search { best, upper: best.lower, converged: true, evaluations },
        Some(t) => Search { best, upper: t.upper.max(best.lower), converged: false, evaluations },
    }
}

/// Bounds for a root box whose enclosures fail: the corners as lower bounds, no upper bound.
fn unbounded_root(n: &Nominal) -> Result<BoxBounds, LeftAssemblyMode> {
    let inf = |lower: f64, at: [f64; 3], rad: f64| Bound { upper: f64::INFINITY, lower, lower_at: at, lower_rad: rad, exact: false };
    let mut alpha = inf(-1.0, [0.0; 3], 0.0);
    let mut beta = inf(-1.0, [0.0; 3], 0.0);
    for s in SIGNS {
        let v = config(n, vertex(&[0.0; 3], n.eps, s))?;
        if v.sin_alpha > alpha.lower {
            alpha = inf(v.sin_alpha, v.offsets, v.alpha);
        }
        if v.tau.abs() > beta.lower {
            beta = inf(v.tau.abs(), v.offsets, v.tau.abs());
        }
    }
    Ok(BoxBounds { alpha, beta, evaluations: 8 })
}

fn location(offsets: &[f64; 3], eps: f64) -> BoxLocation {
    BoxLocation::from_ends(offsets.iter().filter(|d| d.abs() == eps).count())
}

impl Maximizer for Certified {
    fn name(&self) -> &'static str {
        "certified"
    }

    fn maximize(&self, n: &Nominal) -> Result<PixelMax, LeftAssemblyMode> {
        let root = analyse(n, [0.0; 3], n.eps).or_else(|_| unbounded_root(n))?;
        let asin = |s: f64| s.min(1.0).asin();
        let a = search(n, root.alpha, self.tol, self.budget, |b| b.alpha, asin);
        let b = search(n, root.beta, self.tol, self.budget, |b| b.beta, |x| x);
        // alpha's bounds are on sin alpha (< 1 on a bounded box): back to radians. An exact
        // maximum keeps its exact radian value rather than asin(sin alpha).
        let alpha_upper = if a.converged && a.upper <= a.best.lower { a.best.lower_rad } else { asin(a.upper) };
        let extremum = |s: &Search, upper: f64| Extremum {
            value: s.best.lower_rad,
            offsets: s.best.lower_at,
            location: location(&s.best.lower_at, n.eps),
            upper: Some(upper.max(s.best.lower_rad)),
        };
        Ok(PixelMax {
            alpha: extremum(&a, alpha_upper),
            beta: extremum(&b, b.upper),
            evaluations: root.evaluations + a.evaluations + b.evaluations,
            certified: Some(a.converged && b.converged),
        })
    }
}

/// Whether the root box's certificates close alpha and beta exactly, without bisection
/// (`None` where its enclosures fail): for diagnostics and tests.
pub fn root_exactness(n: &Nominal) -> Option<(bool, bool)> {
    analyse(n, [0.0; 3], n.eps).ok().map(|b| (b.alpha.exact, b.beta.exact))
}

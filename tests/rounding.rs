//! The certified upper bounds against the same kinematics evaluated in double-double
//! arithmetic (`twofloat`, about 32 significant digits): at every certified pixel's maxima, the
//! exact measure is at most its upper bound. The Agile Eye with its exact constants (`Q`'s
//! entries, `sigma0 = pi/3`, the camera axis, closure `w_i . v_i = 0`); any other robot with its
//! geometry's `f64` values taken as exact.

mod common;

use nalgebra::{Rotation3, Vector3};
use rotacc::mechanism::Mechanism;
use rotacc::robot::WorkingMode;
use rotacc::sweep::{Certified, Pixel, Raster, SweepParams, sweep_slice};
use twofloat::TwoFloat as D;

type V = [D; 3];
/// A matrix by rows.
type M = [[D; 3]; 3];

fn d(x: f64) -> D {
    D::from(x)
}
fn vd(x: &Vector3<f64>) -> V {
    [d(x.x), d(x.y), d(x.z)]
}
fn add(a: &V, b: &V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: &V, s: D) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: &V, b: &V) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &V, b: &V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn mv(m: &M, x: &V) -> V {
    [dot(&m[0], x), dot(&m[1], x), dot(&m[2], x)]
}
fn mm(a: &M, b: &M) -> M {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}
fn transpose(a: &M) -> M {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}
fn column(a: &M, j: usize) -> V {
    [a[0][j], a[1][j], a[2][j]]
}

/// `(sin x, cos x)` in double-double: `x` reduced by multiples of `pi/2`, then Taylor series to
/// the 40th order (below 1e-40 on `|r| <= pi/4`).
fn sin_cos(x: D) -> (D, D) {
    let half_pi = twofloat::consts::FRAC_PI_2;
    let k = (x / half_pi).hi().round();
    let r = x - half_pi * k;
    let r2 = r * r;
    let (mut s, mut c, mut ts, mut tc) = (d(0.0), d(0.0), r, d(1.0));
    for n in 0..20 {
        s += ts;
        c += tc;
        ts = -ts * r2 / d(((2 * n + 2) * (2 * n + 3)) as f64);
        tc = -tc * r2 / d(((2 * n + 1) * (2 * n + 2)) as f64);
    }
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

fn rz(a: D) -> M {
    let (s, c) = sin_cos(a);
    [[c, -s, d(0.0)], [s, c, d(0.0)], [d(0.0), d(0.0), d(1.0)]]
}
fn ry(a: D) -> M {
    let (s, c) = sin_cos(a);
    [[c, d(0.0), s], [d(0.0), d(1.0), d(0.0)], [-s, d(0.0), c]]
}

/// A robot's geometry in double-double.
struct Exact {
    /// The T&T frame `Q`, by rows.
    q: M,
    sigma0: D,
    axis: V,
    /// Per leg: `u`, `w0` (at `q = 0`), `v_platform`, `cos alpha2`.
    legs: [(V, V, V, D); 3],
}

impl Exact {
    /// The Agile Eye with its exact constants.
    fn agile_eye() -> Self {
        let (s2, s3, s6) = (d(2.0).sqrt(), d(3.0).sqrt(), d(6.0).sqrt());
        let x = [d(2.0) / s6, d(-1.0) / s6, d(-1.0) / s6];
        let y = [d(0.0), d(1.0) / s2, d(-1.0) / s2];
        let z = [d(1.0) / s3, d(1.0) / s3, d(1.0) / s3];
        let e = |i: usize| vd(&Vector3::ith(i, 1.0));
        Exact {
            q: transpose(&[x, y, z]),
            sigma0: twofloat::consts::FRAC_PI_2 * d(2.0) / d(3.0),
            axis: z,
            legs: [(e(0), e(2), e(1), d(0.0)), (e(1), e(0), e(2), d(0.0)), (e(2), e(1), e(0), d(0.0))],
        }
    }

    /// Any robot, its `f64` geometry taken as exact.
    fn of(robot: &rotacc::robot::Robot) -> Self {
        let m = robot.tt_frame.matrix();
        Exact {
            q: std::array::from_fn(|i| std::array::from_fn(|j| d(m[(i, j)]))),
            sigma0: d(robot.sigma0),
            axis: vd(&robot.axis_platform),
            legs: robot.legs.map(|l| (vd(&l.u), vd(&l.w0), vd(&l.v_platform), sin_cos(d(l.alpha2)).1)),
        }
    }

    /// `R0 = Q Rz(phi) Ry(theta) Rz(sigma - sigma0 - phi) Q^T`.
    fn orientation(&self, phi: f64, theta: f64, sigma: f64) -> M {
        let turn = rz(d(sigma) - self.sigma0 - d(phi));
        mm(&mm(&mm(&self.q, &rz(d(phi))), &mm(&ry(d(theta)), &turn)), &transpose(&self.q))
    }

    /// `Rot(u_i, angle) w0_i`.
    fn intermediate(&self, i: usize, angle: D) -> V {
        let (u, w0, _, _) = &self.legs[i];
        let along = dot(u, w0);
        let normal = add(w0, &scale(u, -along));
        let (s, c) = sin_cos(angle);
        add(&add(&scale(&normal, c), &scale(&cross(u, w0), s)), &scale(u, along))
    }

    /// Leg `i`'s joint at orientation `r`, refined from `q` by Newton's method on its closure.
    fn joint(&self, i: usize, r: &M, q: f64) -> D {
        let (u, _, vp, cos_a2) = &self.legs[i];
        let v = mv(r, vp);
        let mut q = d(q);
        for _ in 0..4 {
            let f = dot(&self.intermediate(i, q), &v) - *cos_a2;
            // d/dq Rot(u, q) w0 = u x Rot(u, q) w0.
            let slope = dot(&cross(u, &self.intermediate(i, q)), &v);
            q -= f / slope;
        }
        q
    }

    /// The DK at joints `q` refined from `start` by Newton's method on the closure, with
    /// `R <- exp([delta]x) R` to second order (the steps are of the order of `1e-15`).
    fn dk(&self, q: &[D; 3], start: &M) -> M {
        let w: [V; 3] = std::array::from_fn(|i| self.intermediate(i, q[i]));
        let mut r = *start;
        for _ in 0..3 {
            let v: [V; 3] = std::array::from_fn(|i| mv(&r, &self.legs[i].2));
            let f: [D; 3] = std::array::from_fn(|i| -(dot(&v[i], &w[i]) - self.legs[i].3));
            let a: [V; 3] = std::array::from_fn(|i| cross(&v[i], &w[i]));
            // Cramer's rule for a . delta = f.
            let c = [cross(&a[1], &a[2]), cross(&a[2], &a[0]), cross(&a[0], &a[1])];
            let det = dot(&a[0], &c[0]);
            let delta = scale(&add(&add(&scale(&c[0], f[0]), &scale(&c[1], f[1])), &scale(&c[2], f[2])), d(1.0) / det);
            let k: M = [[d(0.0), -delta[2], delta[1]], [delta[2], d(0.0), -delta[0]], [-delta[1], delta[0], d(0.0)]];
            let k2 = mm(&k, &k);
            let step: M = std::array::from_fn(|i| {
                std::array::from_fn(|j| d(if i == j { 1.0 } else { 0.0 }) + k[i][j] + k2[i][j] / d(2.0))
            });
            r = mm(&step, &r);
        }
        r
    }

    /// `(tan(alpha/2), tan(beta/2))` of `r` against the nominal `r0`.
    fn half_tangents(&self, r0: &M, r: &M) -> (D, D) {
        let (d0, d1) = (mv(r0, &self.axis), mv(r, &self.axis));
        let tilt = dot(&cross(&d0, &d1), &cross(&d0, &d1)).sqrt() / (d(1.0) + dot(&d0, &d1));
        let columns = |m: &M| [0, 1, 2].map(|j| column(m, j));
        let (c0, c1) = (columns(r0), columns(r));
        let trace = (0..3).fold(d(0.0), |t, j| t + dot(&c0[j], &c1[j]));
        let twist = (0..3).fold(d(0.0), |t, j| t + dot(&cross(&c0[j], &c1[j]), &d0));
        (tilt, twist.abs() / (d(1.0) + trace))
    }
}

fn to_matrix(r: &Rotation3<f64>) -> M {
    std::array::from_fn(|i| std::array::from_fn(|j| d(r.matrix()[(i, j)])))
}

/// `tan(x/2)` in double-double.
fn tan_half(x: f64) -> D {
    let (s, c) = sin_cos(d(x) / d(2.0));
    s / c
}

/// Every certified pixel of the slices: the exact measures at its maxima' offsets against its
/// upper bounds; the number of maxima checked and the largest relative excess of the exact value
/// over the `f64` value attained.
fn check(mechanism: &Mechanism, exact: &Exact, sigmas: &[i64], pixels: usize, eps_deg: f64) -> (usize, f64) {
    let params = SweepParams {
        sigmas_deg: sigmas.to_vec(),
        raster: Raster { pixels, theta_max: 90f64.to_radians() },
        eps: eps_deg.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: mechanism.clone(),
    };
    let (mut checked, mut excess) = (0, 0.0f64);
    for &sigma in sigmas {
        let slice = sweep_slice(&params, sigma, &Certified::default(), &|_| {});
        for (index, pixel) in slice.pixels.iter().enumerate() {
            let Pixel::Valid(m) = pixel else { continue };
            if !m.is_certified() {
                continue;
            }
            let tt = slice.tt_at(index).unwrap();
            let r0_f64 = mechanism.orientation_from_tt(tt);
            let q0_f64 = mechanism.inverse_kinematics(&r0_f64, params.mode).unwrap();
            let r0 = exact.orientation(tt.phi, tt.theta, tt.sigma);
            let q0: [D; 3] = std::array::from_fn(|i| exact.joint(i, &r0, q0_f64[i]));
            for (what, e) in [("alpha", &m.alpha), ("beta", &m.beta)] {
                let q_f64 = [0, 1, 2].map(|i| q0_f64[i] + e.offsets[i]);
                let start = mechanism.direct_kinematics_near(&q_f64, params.mode, &r0_f64).unwrap();
                let q: [D; 3] = std::array::from_fn(|i| q0[i] + d(e.offsets[i]));
                let r = exact.dk(&q, &to_matrix(&start));
                let (a, b) = exact.half_tangents(&r0, &r);
                let value = if what == "alpha" { a } else { b };
                let upper = e.upper.unwrap();
                assert!(
                    value <= tan_half(upper),
                    "{} eps {eps_deg} deg, sigma {sigma}, pixel {index}: exact {what} above its bound: \
                     tan(x/2) {:e} against {:e} (value attained {:e}, bound {:e})",
                    mechanism.name(),
                    value.hi(),
                    tan_half(upper).hi(),
                    e.value,
                    upper
                );
                let attained = tan_half(e.value);
                if attained.hi() > 0.0 {
                    excess = excess.max(((value - attained) / attained).hi());
                }
                checked += 1;
            }
        }
    }
    (checked, excess)
}

#[test]
fn certified_bounds_hold_the_exact_maxima() {
    let eye = Mechanism::agile_eye();
    let exact = Exact::agile_eye();
    let (checked, excess) = check(eye, &exact, &[0, 60, 120], 31, 0.01);
    let (more, excess_01) = check(eye, &exact, &[30, 90], 31, 0.1);
    // The exact kinematics lie above the floating-point values somewhere: the bounds' rounding
    // allowance is not vacuous.
    assert!(checked + more > 5000 && excess.max(excess_01) > 1e-14, "{checked} + {more} checked, excess {excess:e}");
    let mut rng = common::rng(64);
    for robot in [rotacc::robot::presets::preset("orbita3d").unwrap(), common::random_design(&mut rng, "design").0] {
        let mechanism = Mechanism::new(robot);
        let (checked, _) = check(&mechanism, &Exact::of(mechanism.robot()), &[0, 60], 21, 0.1);
        assert!(checked > 200, "{}: {checked} checked", mechanism.name());
    }
}

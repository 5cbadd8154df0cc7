//! Direct kinematics: the closed form with its four assembly modes, and Newton-Raphson.
//!
//! The closure equations `w_i . v_i = 0` have, generically, 8 solutions: 4 trivial ones
//! (`v_i = s_i u_i`, every leg singular) and 4 non-trivial ones, the assembly modes. If `R*`
//! is one, the others are `R* Rx(pi)`, `R* Ry(pi)`, `R* Rz(pi)`.
//!
//! Closed form: `v3 = R e1` lies in the plane normal to `w3`, spanned by `e3` (the trivial
//! root) and `m = w3 x e3`; the non-trivial root of `(c.w1)(c.w2) = w1.w2` on that circle is
//! `c ~ (B1 B2 - K) e3 - (A1 B2 + A2 B1) m`, with `A_j = w_j . e3`, `B_j = w_j . m`,
//! `K = w1 . w2`. Then `v1 ~ +-(v3 x w1)` and `v2 = v3 x v1`; the two signs give the four.
//!
//! The four lie in four distinct working modes sharing one sign product, so the assembly
//! mode of a nominal pose in working mode `m` is the one whose signs
//! `sign(w_i . (u_i x v_i))` equal `m`.

use super::{intermediate_axes, platform_axes, rotation_from_platform_axes, working_mode_of};
use crate::error::KinematicsError;
use crate::robot::{AssemblyMode, Joints, WorkingMode};
use nalgebra::{Rotation3, Vector3};

/// Below this the closed form has no well-defined non-trivial root (`|c|`) or `v1` (`|v3 x w1|`):
/// the input is at a singularity, where the direct kinematics has a continuum of solutions.
pub const DK_DEGENERATE: f64 = 1e-12;

/// The non-trivial root direction `c` (unnormalised) for intermediate axes `w`.
///
/// With `w1 = (0, -s1, c1)`, `w2 = (c2, 0, -s2)`, `w3 = (-s3, c3, 0)`: `m = (c3, s3, 0)`,
/// `B1 B2 - K = c1 s2 - s1 c2 s3 c3` and `A1 B2 + A2 B1 = c1 c2 c3 + s1 s2 s3`, written with
/// the components of `w` so that the zeros cost nothing.
#[inline(always)]
fn nontrivial_root(w: &[Vector3<f64>; 3]) -> Vector3<f64> {
    let (s1, c1) = (-w[0].y, w[0].z);
    let (c2, s2) = (w[1].x, -w[1].z);
    let (s3, c3) = (-w[2].x, w[2].y);
    let e = c1 * s2 - s1 * c2 * s3 * c3;
    let f = c1 * c2 * c3 + s1 * s2 * s3;
    Vector3::new(-f * c3, -f * s3, e)
}

/// Given `v3`, the axes `v1` and `v2 = v3 x v1` that close legs 1 and 2 (one of the two
/// sign choices): `v1 ~ v3 x w1`, or, where `v3` is nearly parallel to `w1` and that cross
/// product loses its digits, `v2 ~ v3 x w2` and `v1 = v2 x v3`. `None` where both degenerate.
#[inline(always)]
fn complete_frame(v3: &Vector3<f64>, w: &[Vector3<f64>; 3]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let n1 = v3.cross(&w[0]);
    let n2 = v3.cross(&w[1]);
    let (s1, s2) = (n1.norm_squared(), n2.norm_squared());
    if s1 >= s2 {
        if !(s1 > DK_DEGENERATE * DK_DEGENERATE) {
            return None;
        }
        let v1 = n1 / s1.sqrt();
        Some((v1, v3.cross(&v1)))
    } else {
        if !(s2 > DK_DEGENERATE * DK_DEGENERATE) {
            return None;
        }
        let v2 = n2 / s2.sqrt();
        Some((v2.cross(v3), v2))
    }
}

/// `w_i . (u_i x v_i)` for each leg: `+-|u_i x v_i|` at closure, its sign the working mode.
#[inline(always)]
pub fn mode_products(w: &[Vector3<f64>; 3], v: &[Vector3<f64>; 3]) -> [f64; 3] {
    [
        // e1 x v = (0, -vz, vy); e2 x v = (vz, 0, -vx); e3 x v = (-vy, vx, 0).
        w[0].z * v[0].y - w[0].y * v[0].z,
        w[1].x * v[1].z - w[1].z * v[1].x,
        w[2].y * v[2].x - w[2].x * v[2].y,
    ]
}

/// The inner-loop kernel: the platform axes `v` of the assembly mode in working mode
/// `signs` (`eps_i = +-1`) for intermediate axes `w`, and `min_i |u_i x v_i|` (the distance
/// to a leg singularity). `None` if the input is degenerate or no solution lies in that mode
/// (the input left the mode's sign-product class: a singularity was crossed). No allocation.
#[inline(always)]
pub fn solve_platform_axes(w: &[Vector3<f64>; 3], signs: &[f64; 3]) -> Option<([Vector3<f64>; 3], f64)> {
    let (v, p) = legs_1_and_3_matched(w, signs)?;
    // Legs 1 and 3 were matched; leg 2's sign is then fixed by the solution family.
    if p[1] * signs[1] <= 0.0 {
        return None;
    }
    let min_sine = (p[0] * signs[0]).min(p[1] * signs[1]).min(p[2] * signs[2]);
    Some((v, min_sine))
}

/// The closed form's answer where no non-trivial solution lies in a working mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutsideMode {
    /// `min_i |u_i x v_i|`, the four solutions' distance to a leg singularity (they share it).
    pub leg_sine: f64,
    /// The product of the lengths the closed form divides by (`|c|`, and the cross product
    /// that completes the frame): `c` has an absolute rounding error of a few units in
    /// `2^-52`, which the two normalisations amplify by at most their product's inverse, so
    /// the computed axes err by about `1e-15 / conditioning`.
    pub conditioning: f64,
}

/// Where no non-trivial solution for intermediate axes `w` lies in working mode `signs`:
/// the four lie in the modes of the other sign product (and the trivial ones in none, every
/// leg singular). `None` where one lies in that mode or the closed form degenerates.
pub fn outside_mode(w: &[Vector3<f64>; 3], signs: &[f64; 3]) -> Option<OutsideMode> {
    let (v, p) = legs_1_and_3_matched(w, signs)?;
    if !(p[1] * signs[1] < 0.0) {
        return None;
    }
    let frame = v[2].cross(&w[0]).norm().max(v[2].cross(&w[1]).norm());
    Some(OutsideMode {
        leg_sine: p[0].abs().min(p[1].abs()).min(p[2].abs()),
        conditioning: nontrivial_root(w).norm() * frame,
    })
}

/// The non-trivial solution for `w` whose legs 1 and 3 are in the working mode `signs`, and
/// its products `w_i . (u_i x v_i)`; `None` where the closed form degenerates.
#[inline(always)]
fn legs_1_and_3_matched(w: &[Vector3<f64>; 3], signs: &[f64; 3]) -> Option<([Vector3<f64>; 3], [f64; 3])> {
    let c = nontrivial_root(w);
    let nc = c.norm();
    if !(nc > DK_DEGENERATE) {
        return None;
    }
    let mut v3 = c / nc;
    // Leg 3 sign: w3 . (e3 x v3) = w3y v3x - w3x v3y.
    if (w[2].y * v3.x - w[2].x * v3.y) * signs[2] < 0.0 {
        v3 = -v3;
    }
    let (v1, v2) = complete_frame(&v3, w)?;
    // Leg 1 sign: w1 . (e1 x v1) = w1z v1y - w1y v1z; turning v1 over turns v2 = v3 x v1.
    let flip = if (w[0].z * v1.y - w[0].y * v1.z) * signs[0] < 0.0 { -1.0 } else { 1.0 };
    let v = [v1 * flip, v2 * flip, v3];
    let p = mode_products(w, &v);
    Some((v, p))
}

/// The four non-trivial solutions for joints `q`, each with its working mode.
///
/// ```
/// use rotacc::agile_eye::direct_kinematics;
/// use rotacc::robot::WorkingMode;
/// let sols = direct_kinematics(&[0.1, -0.2, 0.3]).unwrap();
/// let modes: Vec<_> = sols.iter().map(|s| s.mode.unwrap()).collect();
/// // Four distinct working modes, with one sign product.
/// assert!(modes.iter().all(|m| m.sign_product() == modes[0].sign_product()));
/// ```
///
/// # Errors
/// [`KinematicsError::Singular`] where the closed form degenerates (a singularity).
pub fn direct_kinematics(q: &Joints) -> Result<[AssemblyMode; 4], KinematicsError> {
    check_finite(q)?;
    let w = intermediate_axes(q);
    let c = nontrivial_root(&w);
    let nc = c.norm();
    if !(nc > DK_DEGENERATE) {
        return Err(singular_dk(q));
    }
    let v3 = c / nc;
    let (v1, v2) = complete_frame(&v3, &w).ok_or_else(|| singular_dk(q))?;
    let solution = |s3: f64, s1: f64| {
        // (v1, v2, v3) -> (s1 v1, s1 s3 v2, s3 v3) keeps v2 = v3 x v1.
        let rotation = rotation_from_platform_axes(&[v1 * s1, v2 * (s1 * s3), v3 * s3]);
        AssemblyMode { rotation, mode: working_mode_of(q, &rotation) }
    };
    Ok([solution(1.0, 1.0), solution(1.0, -1.0), solution(-1.0, 1.0), solution(-1.0, -1.0)])
}

/// The assembly mode of `q` that lies in working mode `mode`.
///
/// ```
/// use rotacc::agile_eye::{direct_kinematics_in_mode, inverse_kinematics};
/// use rotacc::robot::WorkingMode;
/// use nalgebra::Rotation3;
/// use approx::assert_relative_eq;
/// let r = Rotation3::from_euler_angles(0.2, -0.1, 0.4);
/// let mode: WorkingMode = "+-+".parse().unwrap();
/// let q = inverse_kinematics(&r, mode).unwrap();
/// assert_relative_eq!(direct_kinematics_in_mode(&q, mode).unwrap(), r, epsilon = 1e-12);
/// ```
///
/// # Errors
/// [`KinematicsError::Singular`] at a singularity, or when no solution lies in `mode`
/// (its sign product is not that of the four solutions of `q`).
pub fn direct_kinematics_in_mode(q: &Joints, mode: WorkingMode) -> Result<Rotation3<f64>, KinematicsError> {
    check_finite(q)?;
    let w = intermediate_axes(q);
    match solve_platform_axes(&w, &mode.signs()) {
        Some((v, _)) => Ok(rotation_from_platform_axes(&v)),
        None => Err(KinematicsError::Singular(format!(
            "no non-degenerate direct-kinematics solution in working mode {mode} for q = {:?} rad",
            q
        ))),
    }
}

/// Newton-Raphson on the closure equations, started from `start` (the nominal pose):
/// residuals `f_i = w_i . v_i`, steps `A omega = f`, `R <- Rot(omega) R`, with
/// `A_i = (w_i x v_i)^T`. Near a singularity `A` is ill-conditioned and the iteration may
/// converge elsewhere or not at all; away from them it converges quadratically to the
/// assembly mode of `start`.
///
/// # Errors
/// [`KinematicsError::Singular`] if `A` becomes singular, [`KinematicsError::NoConvergence`]
/// after 50 iterations.
pub fn direct_kinematics_newton(q: &Joints, start: &Rotation3<f64>) -> Result<Rotation3<f64>, KinematicsError> {
    check_finite(q)?;
    let w = intermediate_axes(q);
    let mut r = *start;
    for _ in 0..50 {
        let v = platform_axes(&r);
        let f = Vector3::from_fn(|i, _| w[i].dot(&v[i]));
        if f.amax() <= 1e-15 {
            return Ok(r);
        }
        let a = super::jacobian::a_matrix(&w, &v);
        let omega = a
            .lu()
            .solve(&f)
            .ok_or_else(|| KinematicsError::Singular("Newton-Raphson met a singular A matrix".to_owned()))?;
        r = Rotation3::from_scaled_axis(omega) * r;
        r.renormalize();
    }
    Err(KinematicsError::NoConvergence("Newton-Raphson direct kinematics did not converge in 50 iterations".to_owned()))
}

fn check_finite(q: &Joints) -> Result<(), KinematicsError> {
    if q.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(KinematicsError::NonFinite("joint angles")) }
}

fn singular_dk(q: &Joints) -> KinematicsError {
    KinematicsError::Singular(format!(
        "the direct kinematics degenerates at q = {q:?} rad (a singularity: infinitely many solutions)"
    ))
}

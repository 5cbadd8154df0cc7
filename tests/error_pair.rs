//! The error pair and T&T angles: robust forms vs the paper's literal ones, exact
//! constructions, invariances (the paper's argument), and round trips.

mod common;

use common::{random_rotation, random_small_rotation, random_unit, rng};
use nalgebra::{Rotation3, Vector3};
use rand::Rng;
use rotacc::agile_eye::camera_axis;
use rotacc::rotation_error::{
    ErrorPair, SymmetryAxis, rotation_angle as angle_between, rotation_angle, rotation_angle_literal,
};
use rotacc::tilt_torsion::TiltTorsion;
use std::f64::consts::PI;

#[test]
fn robust_pair_agrees_with_literal_eqs_1_and_2() {
    let mut rng = rng(1);
    let mut checked = 0;
    for k in 0..20_000 {
        let ee = if k % 2 == 0 { camera_axis() } else { SymmetryAxis::new(*random_unit(&mut rng)).unwrap() };
        let r0 = random_rotation(&mut rng);
        // Errors from 1e-3 rad to well past 90 deg.
        let r1 = r0 * random_small_rotation(&mut rng, if k % 3 == 0 { 3.0 } else { 0.3 });
        let robust = ee.error_pair(&r0, &r1);
        let literal = ee.error_pair_literal(&r0, &r1);
        if robust.alpha <= 1e-3 || robust.alpha > PI - 1e-3 {
            continue;
        }
        checked += 1;
        assert!((robust.alpha - literal.alpha).abs() < 1e-12, "alpha {robust:?} vs {literal:?}");
        // beta is an absolute angle wrapped to [0, pi]; compare on the circle.
        let db = (robust.beta - literal.beta).abs();
        assert!(db < 1e-12, "beta {robust:?} vs {literal:?}");
    }
    assert!(checked > 15_000, "only {checked} pairs had alpha > 1e-3");
}

/// `R1 = R0 F R_TT(phi, alpha, beta) F^T`: a tilt `alpha` of the axis and a torsion `beta`
/// about it, in the end-effector frame `F` whose z axis is the axis of symmetry.
fn construct(ee: &SymmetryAxis, r0: &Rotation3<f64>, phi: f64, alpha: f64, beta: f64) -> Rotation3<f64> {
    let f = ee.frame();
    r0 * f * TiltTorsion::new(phi, alpha, beta).rotation() * f.inverse()
}

#[test]
fn exact_construction_is_recovered_down_to_1e_9_rad() {
    let mut rng = rng(2);
    let ee = camera_axis();
    for &scale in &[1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-9] {
        for _ in 0..2_000 {
            let r0 = random_rotation(&mut rng);
            let alpha = scale * rng.random_range(0.0..1.0);
            let beta = scale * rng.random_range(-1.0..1.0);
            let phi = rng.random_range(-PI..PI);
            let r1 = construct(&ee, &r0, phi, alpha, beta);
            let e = ee.error_pair(&r0, &r1);
            // Rounding of the products is ~1e-16 absolute, whatever the scale.
            assert!((e.alpha - alpha).abs() <= 2e-15, "scale {scale}: alpha {} vs {alpha}", e.alpha);
            assert!((e.beta - beta.abs()).abs() <= 2e-15, "scale {scale}: beta {} vs {beta}", e.beta);
            if scale == 1e-9 {
                assert!((e.alpha - alpha).abs() <= 1e-6 * 1e-9 + 1e-6 * alpha);
            }
        }
    }
}

#[test]
fn literal_formulas_lose_digits_for_small_errors() {
    // The reason for the robust forms: at 1e-7 rad, acos(d0 . d1) is off by percent.
    let ee = camera_axis();
    let r0 = Rotation3::from_euler_angles(0.3, 0.2, 0.1);
    let r1 = construct(&ee, &r0, 0.4, 1e-7, 2e-7);
    let robust = ee.error_pair(&r0, &r1);
    let literal = ee.error_pair_literal(&r0, &r1);
    assert!((robust.alpha - 1e-7).abs() < 2e-15);
    assert!((literal.alpha - 1e-7).abs() > 1e-3 * 1e-7, "literal alpha {:e} unexpectedly exact", literal.alpha);
}

#[test]
fn the_scaled_quaternion_in_the_base_frame_gives_the_pair() {
    let mut rng = rng(3);
    let ee = camera_axis();
    for _ in 0..5_000 {
        let r0 = random_rotation(&mut rng);
        let r1 = r0 * random_small_rotation(&mut rng, 1.5);
        // 1 + trace of R0^T R1 and the axial vector in the base frame, sum_k R0 e_k x R1 e_k:
        // 4w times the relative unit quaternion, its vector turned into the base frame.
        let (m0, m1) = (r0.matrix(), r1.matrix());
        let v = (0..3).fold(Vector3::zeros(), |acc, k| acc + m0.column(k).cross(&m1.column(k)));
        let w = 1.0 + (0..3).map(|k| m0.column(k).dot(&m1.column(k))).sum::<f64>();
        let d0 = r0 * ee.axis().into_inner();
        let fast = ErrorPair::from_scaled_quaternion(w, &v, &d0);
        let exact = ee.error_pair(&r0, &r1);
        assert!((fast.alpha - exact.alpha).abs() < 1e-12 && (fast.beta - exact.beta).abs() < 1e-12);
    }
}

#[test]
fn beta_does_not_depend_on_the_end_effector_x_axis() {
    let mut rng = rng(4);
    for _ in 0..2_000 {
        let axis = *random_unit(&mut rng);
        let a = SymmetryAxis::new(axis).unwrap();
        let b = SymmetryAxis::with_x_hint(axis, *random_unit(&mut rng)).unwrap();
        let r0 = random_rotation(&mut rng);
        let r1 = r0 * random_small_rotation(&mut rng, 1.0);
        let (ea, eb) = (a.error_pair(&r0, &r1), b.error_pair(&r0, &r1));
        assert!((ea.alpha - eb.alpha).abs() < 1e-14 && (ea.beta - eb.beta).abs() < 1e-14);
        let (la, lb) = (a.error_pair_literal(&r0, &r1), b.error_pair_literal(&r0, &r1));
        if la.alpha > 1e-3 {
            assert!((la.beta - lb.beta).abs() < 1e-11, "literal beta depends on x: {la:?} {lb:?}");
        }
    }
}

/// ZYX Euler angles (yaw, pitch, roll) of `R = Rz(yaw) Ry(pitch) Rx(roll)`.
fn zyx(r: &Rotation3<f64>) -> [f64; 3] {
    let (roll, pitch, yaw) = r.euler_angles();
    [yaw, pitch, roll]
}

#[test]
fn pair_is_base_frame_invariant_while_euler_errors_are_not() {
    let mut rng = rng(5);
    let ee = camera_axis();
    let mut max_euler_change: f64 = 0.0;
    for _ in 0..2_000 {
        let r0 = random_rotation(&mut rng);
        let r1 = r0 * random_small_rotation(&mut rng, 1e-3);
        let g = random_rotation(&mut rng);
        let (e, eg) = (ee.error_pair(&r0, &r1), ee.error_pair(&(g * r0), &(g * r1)));
        assert!((e.alpha - eg.alpha).abs() < 1e-15 && (e.beta - eg.beta).abs() < 1e-15);
        let ang = rotation_angle(&r0, &r1);
        assert!((ang - rotation_angle(&(g * r0), &(g * r1))).abs() < 1e-15);
        // Per-angle Euler differences, in the two base frames.
        let (a0, a1, b0, b1) = (zyx(&r0), zyx(&r1), zyx(&(g * r0)), zyx(&(g * r1)));
        for k in 0..3 {
            let d = (a1[k] - a0[k]).abs();
            let dg = (b1[k] - b0[k]).abs();
            if d.max(dg) < 0.1 {
                max_euler_change = max_euler_change.max((d - dg).abs() / ang);
            }
        }
    }
    // The same physical error reads very differently in Euler angles of another frame.
    assert!(max_euler_change > 1.0, "Euler-angle errors barely depend on the frame: {max_euler_change}");
}

#[test]
fn single_angle_bounds_the_pair() {
    let mut rng = rng(6);
    let ee = camera_axis();
    for _ in 0..5_000 {
        let r0 = random_rotation(&mut rng);
        let r1 = r0 * random_small_rotation(&mut rng, 1.0);
        let e = ee.error_pair(&r0, &r1);
        let ang = rotation_angle(&r0, &r1);
        assert!((ang - rotation_angle_literal(&r0, &r1)).abs() < 1e-7);
        assert!(ang + 1e-15 >= e.alpha.max(e.beta) && ang <= e.alpha + e.beta + 1e-15);
    }
}

#[test]
fn tilt_torsion_round_trips() {
    let mut rng = rng(7);
    for _ in 0..10_000 {
        let r = random_rotation(&mut rng);
        let tt = TiltTorsion::from_rotation(&r);
        assert!((0.0..=PI).contains(&tt.theta));
        assert!(angle_between(&tt.rotation(), &r) < 1e-13);
    }
    for &theta in &[0.0, 1e-12, 1e-6, PI - 1e-6, PI - 1e-12, PI] {
        for k in 0..24 {
            let phi = -PI + k as f64 * PI / 12.0 + 0.1;
            let sigma = 1.0 - k as f64 * 0.3;
            let tt = TiltTorsion::new(phi, theta, sigma);
            let back = TiltTorsion::from_rotation(&tt.rotation());
            assert!(angle_between(&back.rotation(), &tt.rotation()) < 1e-9, "theta {theta} phi {phi}");
            assert!((back.theta - theta).abs() < 1e-9);
            if theta == 0.0 {
                // Exact: only sigma is defined, phi = 0.
                assert_eq!(back.phi, 0.0);
                assert!((back.sigma - rotacc::tilt_torsion::wrap_pi(sigma)).abs() < 1e-14);
            }
        }
    }
}

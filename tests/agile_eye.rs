//! The Agile Eye conventions (docs/conventions.md, whose numbered claims the tests name), each re-checked:
//! home, IK/DK round trips in all 8 working modes, the assembly-mode structure, Newton vs
//! closed form, the Jacobian vs finite differences, and the six singularity curves.

mod common;

use common::{random_rotation, rng};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use rand::Rng;
use rotacc::KinematicsError;
use rotacc::agile_eye::singularity::{Branch, SingularityCurve};
use rotacc::agile_eye::{
    closure_residuals, direct_kinematics, direct_kinematics_in_mode, direct_kinematics_newton, inverse_kinematics,
    jacobian, leg_sines, orientation_from_tt, tt_from_orientation, working_mode_of,
};
use rotacc::robot::WorkingMode;
use rotacc::rotation::try_rotation;
use rotacc::rotation_error::rotation_angle as angle_between;
use rotacc::tilt_torsion::TiltTorsion;
use std::f64::consts::PI;

fn min3(a: [f64; 3]) -> f64 {
    a[0].min(a[1]).min(a[2])
}

#[test]
fn claim_1_home_is_tt_0_0_60_and_q_0() {
    let home = orientation_from_tt(TiltTorsion::from_degrees(0.0, 0.0, 60.0));
    assert!(angle_between(&home, &Rotation3::identity()) < 1e-15);
    let tt = tt_from_orientation(&Rotation3::identity());
    assert!(tt.phi.abs() < 1e-15 && tt.theta.abs() < 1e-15 && (tt.sigma - PI / 3.0).abs() < 1e-15);
    let q = inverse_kinematics(&home, WorkingMode::HOME).unwrap();
    assert!(q.iter().all(|x| x.abs() < 1e-15), "{q:?}");
    assert!(closure_residuals(&[0.0; 3], &Rotation3::identity()).iter().all(|r| *r == 0.0));
    assert_eq!(working_mode_of(&[0.0; 3], &Rotation3::identity()), Some(WorkingMode::HOME));
}

#[test]
fn orientation_and_tt_round_trip() {
    let mut rng = rng(10);
    for _ in 0..5_000 {
        let r = random_rotation(&mut rng);
        let back = orientation_from_tt(tt_from_orientation(&r));
        assert!(angle_between(&back, &r) < 1e-13);
    }
}

/// Random orientations at least `margin` from every leg singularity.
fn regular_poses(seed: u64, n: usize, margin: f64) -> Vec<Rotation3<f64>> {
    let mut rng = rng(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let r = random_rotation(&mut rng);
        if min3(leg_sines(&r)) > margin {
            out.push(r);
        }
    }
    out
}

#[test]
fn ik_then_dk_round_trips_in_all_eight_modes() {
    let mut worst: f64 = 0.0;
    for r in regular_poses(11, 3_000, 1e-3) {
        for mode in WorkingMode::all() {
            let q = inverse_kinematics(&r, mode).unwrap();
            assert!(q.iter().all(|x| (-PI..=PI).contains(x)));
            assert!(closure_residuals(&q, &r).iter().all(|f| f.abs() < 1e-14));
            assert_eq!(working_mode_of(&q, &r), Some(mode));
            let back = direct_kinematics_in_mode(&q, mode).unwrap();
            worst = worst.max(angle_between(&back, &r));
            for sol in direct_kinematics(&q).unwrap() {
                let res = closure_residuals(&q, &sol.rotation);
                assert!(res.iter().all(|f| f.abs() < 1e-13), "{res:?} {:?}", leg_sines(&r));
            }
        }
    }
    assert!(worst < 1e-12, "worst IK->DK round trip {worst:e} rad");
}

#[test]
fn claim_4_four_assembly_modes_in_four_modes_of_one_sign_product() {
    let mut rng = rng(12);
    for _ in 0..2_000 {
        let q = [0, 1, 2].map(|_| rng.random_range(-PI..PI));
        let sols = direct_kinematics(&q).unwrap();
        let modes: Vec<WorkingMode> = sols.iter().map(|s| s.mode.unwrap()).collect();
        let mut distinct = modes.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), 4, "{modes:?}");
        assert!(modes.iter().all(|m| m.sign_product() == modes[0].sign_product()));
        // The others are R* Rx(pi), R* Ry(pi), R* Rz(pi).
        let r0 = sols[0].rotation;
        for axis in [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()] {
            let flipped = r0 * Rotation3::from_axis_angle(&axis, PI);
            assert!(sols.iter().any(|s| angle_between(&s.rotation, &flipped) < 1e-12));
        }
        // None of them is trivial (every v_i = +-u_i).
        assert!(sols.iter().all(|s| leg_sines(&s.rotation).iter().any(|x| *x > 1e-6)));
        // The matching one is the one direct_kinematics_in_mode returns.
        for s in &sols {
            let m = s.mode.unwrap();
            let r = direct_kinematics_in_mode(&q, m).unwrap();
            assert!(angle_between(&r, &s.rotation) < 1e-14);
        }
        // The four modes of the other sign product have no solution.
        let other = WorkingMode::all().into_iter().find(|m| m.sign_product() != modes[0].sign_product()).unwrap();
        assert!(matches!(direct_kinematics_in_mode(&q, other), Err(KinematicsError::Singular(_))));
    }
}

#[test]
fn newton_agrees_with_the_closed_form_away_from_singularities() {
    let mut rng = rng(13);
    for r in regular_poses(14, 1_000, 0.05) {
        let mode = WorkingMode::all()[rng.random_range(0..8)];
        let q0 = inverse_kinematics(&r, mode).unwrap();
        let dq = [0, 1, 2].map(|_| rng.random_range(-1e-3..1e-3));
        let q = [q0[0] + dq[0], q0[1] + dq[1], q0[2] + dq[2]];
        let closed = direct_kinematics_in_mode(&q, mode).unwrap();
        let newton = direct_kinematics_newton(&q, &r).unwrap();
        assert!(angle_between(&closed, &newton) < 1e-12);
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let mut rng = rng(15);
    let h = 1e-6;
    for r in regular_poses(16, 500, 0.05) {
        let mode = WorkingMode::all()[rng.random_range(0..8)];
        let q = inverse_kinematics(&r, mode).unwrap();
        let jac = jacobian(&q, &r);
        let j = jac.joint_to_angular_velocity().unwrap();
        for i in 0..3 {
            // Central difference of the angular displacement (base frame) for joint i.
            let (mut qp, mut qm) = (q, q);
            qp[i] += h;
            qm[i] -= h;
            let rp = direct_kinematics_in_mode(&qp, mode).unwrap();
            let rm = direct_kinematics_in_mode(&qm, mode).unwrap();
            // For a rotation of ~1e-6 rad, 2 vec(q) is its scaled axis to 1e-13 relative.
            let dq = UnitQuaternion::from_rotation_matrix(&(rp * rm.inverse()));
            let omega = dq.vector() * (2.0 * dq.w.signum() / (2.0 * h));
            let col = j.column(i);
            assert!((omega - col).norm() < 1e-8 * (1.0 + col.norm()), "{omega} vs {col}");
        }
        assert!(jac.det_a().abs() > 0.0 && jac.det_b().abs() > 0.0);
        assert!(jac.inverse_condition() > 0.0 && jac.inverse_condition() <= 1.0 + 1e-12);
    }
    // Home is isotropic: J = -I? Whatever its sign, all singular values are equal.
    let jac = jacobian(&[0.0; 3], &Rotation3::identity());
    assert!((jac.inverse_condition() - 1.0).abs() < 1e-12);
}

#[test]
fn claim_5_points_of_the_six_curves_are_singular() {
    use rotacc::agile_eye::{base_axis, joint_from_intermediate_axis, platform_axes};
    let mut checked = 0;
    for curve in SingularityCurve::all() {
        let i = curve.leg;
        let side = if curve.branch == Branch::Plus { 1.0 } else { -1.0 };
        for (k, tt) in curve.sample(721).into_iter().enumerate() {
            assert!((0.0..=PI).contains(&tt.theta), "{} point {k}: theta {}", curve.name(), tt.theta);
            let r = orientation_from_tt(tt);
            let v = platform_axes(&r);
            // The curve named for leg i is where v_i = +u_i (C_i+) or -u_i (C_i-).
            assert!((v[i] - base_axis(i) * side).norm() < 1e-9, "{} point {k} {tt:?}: v = {}", curve.name(), v[i]);
            // There any joint angle closes leg i (w_i is normal to u_i = +-v_i); the other legs
            // by their IK, except at the ends, where every leg is singular (trivial poses). B
            // and A are both singular: Type 1 and Type 2 coincide.
            if (0..3).any(|j| j != i && base_axis(j).cross(&v[j]).norm() < 1e-6) {
                continue;
            }
            let mut q = [0.4; 3];
            for j in (0..3).filter(|&j| j != i) {
                q[j] = joint_from_intermediate_axis(j, &base_axis(j).cross(&v[j]).normalize());
            }
            assert!(closure_residuals(&q, &r).iter().all(|f| f.abs() < 1e-9));
            let jac = jacobian(&q, &r);
            assert!(jac.det_b().abs() < 1e-9 && jac.det_a().abs() < 1e-9, "{} point {k}: {jac:?}", curve.name());
            checked += 1;
        }
    }
    assert!(checked > 6 * 700, "only {checked} points checked");
}

#[test]
fn random_poses_off_the_curves_are_regular() {
    let mut rng = rng(17);
    let mut min_seen = f64::INFINITY;
    for _ in 0..20_000 {
        let tt = TiltTorsion::new(rng.random_range(-PI..PI), rng.random_range(0.0..PI), rng.random_range(-PI..PI));
        let r = orientation_from_tt(tt);
        let s = min3(leg_sines(&r));
        min_seen = min_seen.min(s);
        let q = inverse_kinematics(&r, WorkingMode::HOME).unwrap();
        let jac = jacobian(&q, &r);
        assert!(jac.det_a().abs() > 0.0);
    }
    assert!(min_seen > 1e-9, "a random pose came within {min_seen:e} of a singularity");
}

#[test]
fn slices_meet_the_plus_curves_in_points_and_contain_the_minus_curves_at_120_deg() {
    for sigma_deg in [0.0, 30.0, 60.0, 90.0, 120.0, 200.0, -45.0] {
        let sigma = f64::to_radians(sigma_deg);
        for curve in SingularityCurve::all() {
            match curve.branch {
                Branch::Plus => {
                    let p = curve.slice_point(sigma).unwrap();
                    assert!(rotacc::tilt_torsion::wrap_pi(p.sigma - sigma).abs() < 1e-12);
                    assert!(leg_sines(&orientation_from_tt(p))[curve.leg] < 1e-9);
                }
                Branch::Minus => {
                    assert!(curve.slice_point(sigma).is_none());
                    assert_eq!(curve.lies_in_slice(sigma), sigma_deg == 120.0);
                }
            }
        }
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    assert!(matches!("+*+".parse::<WorkingMode>(), Err(KinematicsError::BadModeLabel(_))));
    assert!(matches!("++++".parse::<WorkingMode>(), Err(KinematicsError::BadModeLabel(_))));
    assert!("".parse::<WorkingMode>().is_err());
    let skew = Matrix3::new(1.0, 1e-6, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(matches!(try_rotation(&skew), Err(KinematicsError::NotARotation { .. })));
    assert!(matches!(try_rotation(&Matrix3::from_element(f64::NAN)), Err(KinematicsError::NonFinite(_))));
    let nearly = Matrix3::new(1.0, 1e-11, 0.0, -1e-11, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(try_rotation(&nearly).is_ok());
    // A pose on C1+ has leg 1 singular: IK cannot give a unique joint angle.
    let on_curve = orientation_from_tt(SingularityCurve::all()[0].point(0.3));
    assert!(matches!(inverse_kinematics(&on_curve, WorkingMode::HOME), Err(KinematicsError::Singular(_))));
    // A trivial solution (v_i = u_i): the DK degenerates or leaves the mode, never NaN.
    assert!(direct_kinematics(&[f64::NAN, 0.0, 0.0]).is_err());
}

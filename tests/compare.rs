//! The paper's argument as tests on the sweep's pixels: Euler-angle errors change with the
//! base frame, the error pair does not, and the single angle lies between max(alpha, beta)
//! and alpha + beta.

use rotacc::robot::WorkingMode;
use rotacc::sweep::compare::{CompareMax, CompareSlice, compare_slice};
use rotacc::sweep::{Corners, Pixel, Raster, SweepParams, sweep_slice};

fn params() -> SweepParams {
    SweepParams {
        sigmas_deg: vec![0, 30, 60, 90, 120],
        raster: Raster { pixels: 31, theta_max: 90f64.to_radians() },
        eps: 0.01f64.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    }
}

#[test]
fn euler_errors_depend_on_the_frame_and_the_pair_does_not() {
    let p = params();
    let mut largest_euler_change = [0f64; 2];
    let mut compared = 0;
    for &sigma in &p.sigmas_deg {
        let sweep = sweep_slice(&p, sigma, &Corners, &|_| {});
        let cmp = compare_slice(&p, sigma, &sweep.pixels);
        for (px, c) in sweep.pixels.iter().zip(&cmp.pixels) {
            let (Pixel::Valid(m), Some(c)) = (px, c) else { continue };
            compared += 1;
            for (change, e) in largest_euler_change.iter_mut().zip(&c.euler) {
                for (x, y) in e[0].iter().zip(&e[1]) {
                    *change = change.max((x - y).abs() / x.max(*y));
                }
            }
            for k in 0..2 {
                let (x, y) = (c.pair[0][k], c.pair[1][k]);
                assert!((x - y).abs() <= 1e-12 * x.max(y), "pair differs between frames: {x:e} vs {y:e}");
            }
            // The same maxima as the sweep's corners method (another formula: rounding only).
            assert!(
                (c.pair[0][0] - m.alpha.value).abs() <= 1e-9 * m.alpha.value,
                "{:e} vs {:e}",
                c.pair[0][0],
                m.alpha.value
            );
            assert!(
                (c.pair[0][1] - m.beta.value).abs() <= 1e-9 * m.beta.value,
                "{:e} vs {:e}",
                c.pair[0][1],
                m.beta.value
            );
        }
    }
    assert!(compared > 3000, "{compared} pixels compared");
    for (conv, change) in ["ZYX", "ZYZ"].iter().zip(largest_euler_change) {
        assert!(change > 0.1, "{conv} Euler errors change by at most {change} between frames");
    }
}

#[test]
fn single_angle_lies_between_the_larger_of_the_pair_and_their_sum() {
    let p = params();
    for &sigma in &p.sigmas_deg {
        let sweep = sweep_slice(&p, sigma, &Corners, &|_| {});
        for c in compare_slice(&p, sigma, &sweep.pixels).pixels.iter().flatten() {
            let (a, b) = (c.pair[0][0], c.pair[0][1]);
            assert!(c.rotation_angle >= a.max(b) * (1.0 - 1e-12), "{} < max({a}, {b})", c.rotation_angle);
            assert!(c.rotation_angle <= (a + b) * (1.0 + 1e-12), "{} > {a} + {b}", c.rotation_angle);
            assert!((0.0..=1.0).contains(&c.tilt_share));
        }
    }
}

#[test]
fn the_compare_summary_holds_the_slices_figures() {
    let p = params();
    let sweep = sweep_slice(&p, 0, &Corners, &|_| {});
    let cmp = compare_slice(&p, 0, &sweep.pixels);
    let s = cmp.summary();
    let valid: Vec<&CompareMax> = cmp.pixels.iter().flatten().collect();
    assert_eq!((s.sigma_deg, s.pixels), (0, valid.len()));
    assert!(s.pixels > 500, "{} pixels", s.pixels);
    for (ci, angles) in s.euler.iter().enumerate() {
        for (a, e) in angles.iter().enumerate() {
            for f in 0..2 {
                // A maximum is some pixel's value, and no pixel's is above it.
                assert!(valid.iter().any(|m| m.euler[ci][f][a] == e.max[f]), "euler {ci} {f} {a}");
                assert!(valid.iter().all(|m| m.euler[ci][f][a] <= e.max[f]), "euler {ci} {f} {a}");
            }
            assert!(e.pixels_changing <= s.pixels);
            assert_eq!(e.pixels_changing > 0, e.largest_change > 0.1, "euler {ci} {a}: {e:?}");
        }
    }
    // The paper's point: Euler-angle errors change with the frame at many pixels, the pair
    // only by rounding.
    assert!(s.euler.iter().flatten().any(|e| e.pixels_changing > s.pixels / 10), "{:?}", s.euler);
    assert!(s.pair_change < 1e-12, "{:e}", s.pair_change);
    assert!(valid.iter().any(|m| m.rotation_angle == s.rotation_angle_max));
    assert!(valid.iter().all(|m| m.rotation_angle <= s.rotation_angle_max));
    let (lo, hi) = valid.iter().fold((1f64, 0f64), |(lo, hi), m| (lo.min(m.tilt_share), hi.max(m.tilt_share)));
    assert!(lo <= s.mean_tilt_share && s.mean_tilt_share <= hi && lo < hi, "{lo} {} {hi}", s.mean_tilt_share);
}

#[test]
fn the_compare_summary_of_no_pixel_is_zero() {
    let raster = Raster { pixels: 3, theta_max: 1.0 };
    let s = CompareSlice { sigma_deg: -30, raster, pixels: vec![None; 9] }.summary();
    assert_eq!((s.sigma_deg, s.pixels), (-30, 0));
    assert_eq!((s.pair_change, s.rotation_angle_max, s.mean_tilt_share), (0.0, 0.0, 0.0));
    assert!(s.euler.iter().flatten().all(|e| e.max == [0.0; 2] && e.largest_change == 0.0 && e.pixels_changing == 0));
}

#[test]
fn the_compare_note_states_the_summarys_numbers() {
    let p = params();
    let sweep = sweep_slice(&p, 30, &Corners, &|_| {});
    let s = compare_slice(&p, 30, &sweep.pixels).summary();
    let md = rotacc::record::compare_markdown(&s);
    let zyz3 = &s.euler[1][2];
    for figure in [
        "σ = 30°".to_owned(),
        format!(
            "| ZYX angle 1 | {:.4} | {:.4} |",
            s.euler[0][0].max[0].to_degrees(),
            s.euler[0][0].max[1].to_degrees()
        ),
        format!(
            "| ZYZ angle 3 | {:.4} | {:.4} | {:.0} % | {} |",
            zyz3.max[0].to_degrees(),
            zyz3.max[1].to_degrees(),
            100.0 * zyz3.largest_change,
            zyz3.pixels_changing
        ),
        format!("{:.1e} over {} pixels", s.pair_change, s.pixels),
        format!(
            "reaches {:.4}° at most; on average {:.0} %",
            s.rotation_angle_max.to_degrees(),
            100.0 * s.mean_tilt_share
        ),
    ] {
        assert!(md.contains(&figure), "{figure:?} not in the note:\n{md}");
    }
}

#[test]
fn which_maps_share_the_three_fold_symmetry() {
    use rotacc::sweep::compare::compare_pixel;
    use rotacc::tilt_torsion::TiltTorsion;
    let eps = 0.01f64.to_radians();
    let turn = 120f64.to_radians();
    let rel = |a: f64, b: f64| (a - b).abs() / a.max(b);
    // [zyx robot, zyx tt, zyz robot, zyz tt] largest change under phi -> phi + 120 deg.
    let mut euler_change = [0f64; 4];
    for k in 0..30 {
        let (phi, theta, sigma) =
            (0.3 + 0.77 * k as f64, (8.0 + 2.5 * k as f64).to_radians(), (13.0 * k as f64).to_radians());
        let a = compare_pixel(TiltTorsion::new(phi, theta, sigma), eps, WorkingMode::HOME).unwrap();
        let b = compare_pixel(TiltTorsion::new(phi + turn, theta, sigma), eps, WorkingMode::HOME).unwrap();
        // Shared: the pair, the single angle and its tilt share (intrinsic to the robot).
        for (x, y) in [
            (a.pair[0][0], b.pair[0][0]),
            (a.pair[0][1], b.pair[0][1]),
            (a.rotation_angle, b.rotation_angle),
            (a.tilt_share, b.tilt_share),
        ] {
            assert!(rel(x, y) < 1e-9, "{x} vs {y}");
        }
        for (slot, (conv, frame)) in [(0, 0), (0, 1), (1, 0), (1, 1)].into_iter().enumerate() {
            for angle in 0..3 {
                euler_change[slot] =
                    euler_change[slot].max(rel(a.euler[conv][frame][angle], b.euler[conv][frame][angle]));
            }
        }
    }
    // None of the Euler-angle maps shares it, in either base frame (the platform frame is the
    // robot's, which the symmetry turns): the frame, not the robot, sets their values.
    for (name, change) in ["ZYX robot", "ZYX T&T", "ZYZ robot", "ZYZ T&T"].iter().zip(&euler_change) {
        assert!(*change > 0.1, "{name} Euler errors look 3-fold periodic ({change:e})");
    }
}

#[test]
fn the_comparison_calls_the_same_poses_singular_as_the_sweep() {
    // Nominal poses whose box has a corner about 3e-12 from a singularity of leg 1 (where
    // its `|u1 x v1|` vanishes), with the whole box on one side of it: the direct kinematics
    // solves every corner in the working mode, but the sweep's samples refuse the one that
    // close (SAMPLE_SINGULAR_SINE), so the comparison must too, and agree elsewhere.
    use rotacc::agile_eye::singularity::SingularityCurve;
    use rotacc::agile_eye::{
        base_axis, direct_kinematics, joint_from_intermediate_axis, orientation_from_tt, platform_axes,
        tt_from_orientation,
    };
    use rotacc::rotation_error::rotation_angle;
    use rotacc::sweep::compare::compare_pixel;
    use rotacc::sweep::{Maximizer, nominal_at};
    let eps = 0.01f64.to_radians();
    let (mut singular, mut regular) = (0, 0);
    for k in 0..8 {
        let on_curve = orientation_from_tt(SingularityCurve::all()[0].point(-1.2 + 0.3 * k as f64));
        let v = platform_axes(&on_curve);
        // Leg 1 is singular there (v1 = +-u1): any joint angle closes it; legs 2 and 3 by their IK.
        let q2 = joint_from_intermediate_axis(1, &base_axis(1).cross(&v[1]).normalize());
        let q3 = joint_from_intermediate_axis(2, &base_axis(2).cross(&v[2]).normalize());
        // The corner (1, s2, s3) of the box just off the singular configuration, the box on
        // the side where leg 1 keeps its sign.
        for (offset, s2, s3) in [(1e-11, -1.0, 1.0), (-1e-11, 1.0, -1.0)] {
            let q0 = [0.3 - eps, q2 + offset - s2 * eps, q3 - s3 * eps];
            // The assembly mode nearest the singular pose, and its working mode.
            let Ok(solutions) = direct_kinematics(&q0) else { continue };
            let nearest = |a: &&rotacc::robot::AssemblyMode| rotation_angle(&a.rotation, &on_curve);
            let Some(near) = solutions.iter().min_by(|a, b| nearest(a).total_cmp(&nearest(b))) else { continue };
            let Some(mode) = near.mode else { continue };
            let tt = tt_from_orientation(&near.rotation);
            let Some(n) = nominal_at(tt, eps, mode) else { continue };
            let sweep_says = Corners.maximize(&n).is_ok();
            assert_eq!(compare_pixel(tt, eps, mode).is_some(), sweep_says, "pose {k}, offset {offset:e}: {tt:?}");
            if sweep_says { regular += 1 } else { singular += 1 }
        }
    }
    assert!(singular > 0 && regular > 0, "{singular} singular and {regular} regular poses");
}

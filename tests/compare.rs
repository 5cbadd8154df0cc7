//! The paper's argument as tests on the sweep's pixels: Euler-angle errors change with the
//! base frame, the error pair does not, and the single angle lies between max(alpha, beta)
//! and alpha + beta.

use rotacc::agile_eye::WorkingMode;
use rotacc::sweep::compare::compare_slice;
use rotacc::sweep::{Corners, Pixel, Raster, SweepParams, sweep_slice};

fn params() -> SweepParams {
    SweepParams {
        sigmas_deg: vec![0, 30, 60, 90, 120],
        raster: Raster { pixels: 31, theta_max: 90f64.to_radians() },
        eps: 0.01f64.to_radians(),
        mode: WorkingMode::HOME,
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
fn the_compare_note_states_this_sweeps_numbers() {
    let p = params();
    let sweep = sweep_slice(&p, 0, &Corners, &|_| {});
    let md = rotacc::record::compare_markdown(&compare_slice(&p, 0, &sweep.pixels));
    if std::env::var("SHOW_NOTE").is_ok() {
        let mut big = p.clone();
        big.raster.pixels = 181;
        for s in [0, 30, 60, 90, 120] {
            let sw = sweep_slice(&big, s, &Corners, &|_| {});
            println!("{}", rotacc::record::compare_markdown(&compare_slice(&big, s, &sw.pixels)));
        }
    }
    assert!(md.contains("σ = 0°") && md.contains("ZYX angle 1") && md.contains("ZYZ angle 3"));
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

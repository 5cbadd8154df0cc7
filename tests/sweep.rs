//! The sweep engine: pixels against an independent slow path, corners vs grid, the raster
//! mapping, and thread-count invariance.

use rotacc::agile_eye::{camera_axis, direct_kinematics_newton, inverse_kinematics, orientation_from_tt};
use rotacc::robot::WorkingMode;
use rotacc::sweep::{BoxLocation, Corners, Grid, Maximizer, Pixel, Raster, SweepParams, sweep_slice};
use rotacc::tilt_torsion::TiltTorsion;

fn params(pixels: usize, eps_deg: f64, mode: WorkingMode) -> SweepParams {
    SweepParams {
        sigmas_deg: vec![0],
        raster: Raster { pixels, theta_max: 90f64.to_radians() },
        eps: eps_deg.to_radians(),
        mode,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    }
}

fn run(p: &SweepParams, sigma_deg: i64, m: &dyn Maximizer) -> rotacc::sweep::Slice {
    sweep_slice(p, sigma_deg, m, &|_| {})
}

/// The slow path: Newton DK from the nominal pose and the paper's literal eqs. 1-2.
fn slow_max(tt: TiltTorsion, eps: f64, n: usize, mode: WorkingMode) -> (f64, f64) {
    let r0 = orientation_from_tt(tt);
    let q0 = inverse_kinematics(&r0, mode).unwrap();
    let ee = camera_axis();
    let (mut a, mut b) = (0f64, 0f64);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let d = [i, j, k].map(|x| Grid::offset(eps, x, n));
                let q = [q0[0] + d[0], q0[1] + d[1], q0[2] + d[2]];
                let r1 = direct_kinematics_newton(&q, &r0).unwrap();
                let e = ee.error_pair_literal(&r0, &r1);
                a = a.max(e.alpha);
                b = b.max(e.beta);
            }
        }
    }
    (a, b)
}

#[test]
fn pixels_agree_with_newton_and_the_literal_formulas() {
    // eps = 0.5 deg keeps alpha above 1e-3 rad, where eqs. 1-2 are accurate to ~1e-12.
    for mode in [WorkingMode::HOME, "-+-".parse().unwrap()] {
        let p = params(15, 0.5, mode);
        for sigma_deg in [0, 90] {
            let slice = run(&p, sigma_deg, &Grid { samples: 5 });
            let mut checked = 0;
            for (index, px) in slice.pixels.iter().enumerate().step_by(7) {
                let Pixel::Valid(m) = px else { continue };
                let tt = slice.tt_at(index).unwrap();
                let (a, b) = slow_max(tt, p.eps, 5, mode);
                assert!((m.alpha.value - a).abs() < 1e-9 * a.max(1e-3), "alpha at {tt:?}: {} vs {a}", m.alpha.value);
                assert!((m.beta.value - b).abs() < 1e-9 * b.max(1e-3), "beta at {tt:?}: {} vs {b}", m.beta.value);
                checked += 1;
            }
            assert!(checked >= 15, "only {checked} pixels checked");
        }
    }
}

#[test]
fn corners_never_exceed_the_grid_and_match_it_where_the_grid_peaks_at_a_corner() {
    let p = params(31, 0.01, WorkingMode::HOME);
    for sigma_deg in [0, 60, 120] {
        let grid = run(&p, sigma_deg, &Grid { samples: 7 });
        let corners = run(&p, sigma_deg, &Corners);
        let mut equal = 0;
        for (g, c) in grid.pixels.iter().zip(&corners.pixels) {
            match (g, c) {
                (Pixel::Valid(g), Pixel::Valid(c)) => {
                    assert!(c.alpha.value <= g.alpha.value && c.beta.value <= g.beta.value);
                    assert_eq!(c.alpha.location, BoxLocation::Corner);
                    if g.alpha.location == BoxLocation::Corner {
                        assert_eq!(c.alpha.value, g.alpha.value);
                        assert_eq!(c.alpha.offsets, g.alpha.offsets);
                        equal += 1;
                    }
                    if g.beta.location == BoxLocation::Corner {
                        assert_eq!(c.beta.value, g.beta.value);
                    }
                }
                (Pixel::Outside, Pixel::Outside) => {}
                // The grid samples more poses, so it can only be singular more often.
                (Pixel::Singular, _) => {}
                (g, c) => panic!("grid {g:?} but corners {c:?}"),
            }
        }
        assert!(equal > 100, "sigma {sigma_deg}: only {equal} corner maxima");
    }
}

#[test]
fn grid_counts_evaluations_and_classifies_locations() {
    let p = params(9, 0.01, WorkingMode::HOME);
    let slice = run(&p, 30, &Grid { samples: 4 });
    for px in &slice.pixels {
        if let Pixel::Valid(m) = px {
            assert_eq!(m.evaluations, 64);
            // With 4 samples per joint the offsets are +-eps (the ends) and +-eps/3.
            let ends = m.alpha.offsets.iter().filter(|d| d.abs() > p.eps / 2.0).count();
            let expected = [BoxLocation::Inside, BoxLocation::Face, BoxLocation::Edge, BoxLocation::Corner][ends];
            assert_eq!(expected, m.alpha.location);
        }
    }
}

#[test]
fn raster_maps_pixels_to_the_disc_and_back() {
    for (pixels, theta_max_deg) in [(3usize, 90.0), (181, 90.0), (101, 170.0), (7, 10.0)] {
        let r = Raster { pixels, theta_max: f64::to_radians(theta_max_deg) };
        let c = pixels / 2;
        assert_eq!(r.phi_theta(c, c), Some((0.0, 0.0)));
        for row in 0..pixels {
            for col in 0..pixels {
                let (x, y) = r.center_xy(col, row);
                // y is up: rows above the center have y > 0.
                assert_eq!(y > 0.0, row < c);
                assert_eq!(x > 0.0, col > c);
                if let Some((phi, theta)) = r.phi_theta(col, row) {
                    assert!(theta <= r.theta_max);
                    assert_eq!(r.pixel_of(phi, theta), Some((col, row)));
                    let (u, v) = r.image_coords(phi, theta);
                    assert!((u - (col as f64 + 0.5)).abs() < 1e-9 && (v - (row as f64 + 0.5)).abs() < 1e-9);
                } else {
                    assert!(x.hypot(y) > r.theta_max);
                }
            }
        }
    }
    // The rightmost pixel of the middle row is phi = 0, the top one phi = 90 deg.
    let r = Raster { pixels: 11, theta_max: 1.0 };
    let (phi, theta) = r.phi_theta(10, 5).unwrap();
    assert!(phi.abs() < 1e-15 && (theta - 10.0 / 11.0).abs() < 1e-15);
    let (phi, _) = r.phi_theta(5, 0).unwrap();
    assert!((phi - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn results_are_bitwise_identical_for_one_and_two_threads_and_across_runs() {
    // The certified method keeps per-thread and per-pixel caches: they must not show. At
    // eps = 10 deg and sigma = 120, with a budget of 256 regions, its pixels take all three
    // statuses.
    let small_budget = rotacc::sweep::Certified { budget: 256, ..Default::default() };
    let cases: [(f64, &dyn Maximizer); 5] = [
        (0.01, &Grid { samples: 5 }),
        (0.01, &rotacc::sweep::Certified::default()),
        (1.0, &rotacc::sweep::Certified::default()),
        (10.0, &rotacc::sweep::Certified::default()),
        (10.0, &small_budget),
    ];
    for (eps_deg, m) in cases {
        let p = params(41, eps_deg, WorkingMode::HOME);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let a = one.install(|| run(&p, 120, m));
        let b = two.install(|| run(&p, 120, m));
        let c = two.install(|| run(&p, 120, m));
        let bits = |s: &rotacc::sweep::Slice| -> Vec<u32> {
            s.alpha_max_deg().iter().chain(s.beta_max_deg().iter()).map(|x| x.to_bits()).collect()
        };
        assert_eq!(bits(&a), bits(&b), "{}", m.name());
        assert_eq!(bits(&b), bits(&c), "{}", m.name());
        assert_eq!(a.pixels, b.pixels, "{}", m.name());
        assert_eq!(a.stats(), b.stats(), "{}", m.name());
        if eps_deg == 10.0 && std::ptr::addr_eq(m, &small_budget) {
            let counts = a.stats().pixels.status.unwrap();
            assert!(counts.certified > 0 && counts.singular_in_box > 0 && counts.unresolved > 0, "{counts:?}");
        }
    }
}

#[test]
fn singular_pixels_are_nan_and_counted_never_numbers() {
    // At sigma = 120 deg the slice contains the C- curves: some pixels must be singular.
    let p = params(181, 0.01, WorkingMode::HOME);
    let slice = run(&p, 120, &Corners);
    let stats = slice.stats();
    assert!(stats.pixels.singular > 0);
    let alpha = slice.alpha_max_deg();
    for (px, a) in slice.pixels.iter().zip(&alpha) {
        assert_eq!(matches!(px, Pixel::Valid(_)), a.is_finite());
    }
    assert_eq!(stats.pixels.valid + stats.pixels.singular + stats.pixels.outside, 181 * 181);
    assert_eq!(alpha.iter().filter(|a| a.is_finite()).count(), stats.pixels.valid);
}

#[test]
fn the_sweeps_nominal_poses_are_nominal_at_to_the_bit() {
    // The sweep keeps each raster's angles and sines for all its slices; every pixel must
    // still be the pose `nominal_at` gives, to the bit, whichever raster came before.
    use rotacc::sweep::{Certified, nominal_at};
    for pixels in [21, 15, 21] {
        let p = params(pixels, 0.01, WorkingMode::HOME);
        for sigma_deg in [0, 120] {
            for m in [&Corners as &dyn Maximizer, &Certified::default()] {
                let slice = run(&p, sigma_deg, m);
                let mut compared = 0;
                for (i, pixel) in slice.pixels.iter().enumerate() {
                    let Pixel::Valid(got) = pixel else { continue };
                    let n = nominal_at(slice.tt_at(i).unwrap(), p.eps, p.mode).unwrap();
                    assert_eq!(*got, m.maximize(&n).unwrap(), "pixel {i} of sigma {sigma_deg}");
                    compared += 1;
                }
                assert!(compared > pixels * pixels / 2, "only {compared} pixels compared");
            }
        }
    }
}

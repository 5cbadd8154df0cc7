//! The maps against the robot's symmetries: the same map for every working mode, periodic
//! in phi with period 120 deg, and mirror images of each other between the slices sigma and
//! 240 deg - sigma (so symmetric only at sigma = 120 deg).

use rotacc::robot::WorkingMode;
use rotacc::sweep::symmetry::check;
use rotacc::sweep::{Corners, Grid};

fn poses() -> Vec<(f64, f64)> {
    // A spread of azimuths and tilts, away from the exact singular points.
    (0..40).map(|k| (0.37 + 0.71 * k as f64, (5.0 + 2.1 * k as f64).to_radians())).collect()
}

#[test]
fn every_working_mode_gives_the_same_120_deg_periodic_map_mirrored_in_240_minus_sigma() {
    let eps = 0.01f64.to_radians();
    for sigma_deg in [0.0f64, 45.0, 120.0] {
        for mode in WorkingMode::all() {
            let c = check(&poses(), sigma_deg.to_radians(), eps, mode, &Corners);
            assert!(c.poses >= 30, "{mode}: {} poses", c.poses);
            assert!(c.turned < 1e-9, "{mode} sigma {sigma_deg}: not 120-deg periodic ({:e})", c.turned);
            assert!(c.across_modes < 1e-9, "{mode} sigma {sigma_deg}: differs from +++ by {:e}", c.across_modes);
            // A mirror relates the slices sigma and 240 deg - sigma: only sigma = 120 deg is
            // mirror-symmetric itself.
            assert!(c.mirror_slice < 1e-9, "{mode} sigma {sigma_deg}: no mirror to 240 - sigma ({:e})", c.mirror_slice);
            if sigma_deg == 120.0 {
                assert!(c.mirror < 1e-9, "{mode}: sigma 120 is not mirror-symmetric ({:e})", c.mirror);
            } else {
                assert!(c.mirror > 1e-2, "{mode} sigma {sigma_deg} looks mirror-symmetric ({:e})", c.mirror);
            }
        }
    }
    // The same holds for the paper's grid.
    let c = check(&poses(), 0.0, eps, "+-+".parse().unwrap(), &Grid { samples: 5 });
    assert!(c.turned < 1e-9 && c.across_modes < 1e-9 && c.mirror > 1e-2 && c.mirror_slice < 1e-9);
}

#[test]
fn the_symmetry_permutes_the_modes_cyclically() {
    let fixed: Vec<String> =
        WorkingMode::all().into_iter().filter(|m| m.rotated() == *m).map(|m| m.to_string()).collect();
    assert_eq!(fixed, ["+++", "---"]);
    for m in WorkingMode::all() {
        assert_eq!(m.rotated().rotated().rotated(), m);
    }
}

#[test]
fn the_modes_check_poses_spread_inside_the_disc() {
    let theta_max = 1.3;
    let poses = rotacc::sweep::symmetry::poses(theta_max);
    assert_eq!(poses.len(), 40);
    assert!(poses.iter().all(|&(_, theta)| theta > 0.0 && theta < theta_max));
    let mut phis: Vec<f64> = poses.iter().map(|(phi, _)| phi.rem_euclid(std::f64::consts::TAU)).collect();
    phis.sort_by(f64::total_cmp);
    assert!(phis.windows(2).all(|w| w[1] - w[0] > 1e-3), "repeated azimuths: {phis:?}");
}

#[test]
fn every_working_mode_sweeps_the_main_map() {
    use rotacc::sweep::{Raster, SweepParams, modes::sweep_modes, sweep_slice, symmetry::poses};
    let eps = 0.01f64.to_radians();
    let raster = Raster { pixels: 15, theta_max: 90f64.to_radians() };
    let params = SweepParams {
        sigmas_deg: vec![45],
        raster,
        eps,
        mode: WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    };
    let main = sweep_slice(&params, 45, &Corners, &|_| {});
    let m = sweep_modes(&params, &main, &Corners);
    assert_eq!((m.sigma_deg, m.raster), (45, raster));
    assert_eq!(m.maps.iter().map(|x| x.mode).collect::<Vec<_>>(), WorkingMode::all());
    for maps in &m.maps {
        for (x, y) in
            maps.alpha_max_deg.iter().zip(main.alpha_max_deg()).chain(maps.beta_max_deg.iter().zip(main.beta_max_deg()))
        {
            assert_eq!(x.is_finite(), y.is_finite(), "mode {}", maps.mode);
        }
    }
    assert!(main.alpha_max_deg().iter().filter(|x| x.is_finite()).count() > 100);
    // The same maps to f32 rounding, and the symmetry check of the slice's own poses.
    assert!(m.largest_difference < 1e-6, "{:e}", m.largest_difference);
    assert_eq!(m.symmetry, check(&poses(raster.theta_max), 45f64.to_radians(), eps, WorkingMode::HOME, &Corners));
    assert!(m.symmetry.poses >= 30 && m.symmetry.turned < 1e-9 && m.symmetry.mirror > 1e-2, "{:?}", m.symmetry);
}

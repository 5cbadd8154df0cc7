//! The maps against the robot's symmetries: the same map for every working mode, periodic
//! in phi with period 120 deg, and mirror images of each other between the slices sigma and
//! 240 deg - sigma (so symmetric only at sigma = 120 deg).

use rotacc::agile_eye::WorkingMode;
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

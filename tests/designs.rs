//! Random designs of the symmetric form, which no other test names (`common::random_design`):
//! what the certified method claims of them rests on proofs.

mod common;

use rotacc::mechanism::Mechanism;
use rotacc::robot::WorkingMode;
use rotacc::sweep::{Certified, Pixel, Raster, SweepParams, sweep_slice};

#[test]
fn a_pixel_is_singular_only_where_its_nominal_is() {
    // The sweep's rule (docs/method.md): singular where the nominal pose is, singular in the box
    // with a witness, unresolved otherwise; never singular because some sample failed. Large
    // joint errors, where samples of regular pixels fail most.
    let mut rng = common::rng(27);
    let (mut singular, mut failed_samples, mut valid) = (0, 0, 0);
    for k in 0..8 {
        let (robot, text) = common::random_design(&mut rng, &format!("design-{k}"));
        let mechanism = Mechanism::new(robot);
        for eps_deg in [2.0f64, 5.0] {
            let params = SweepParams {
                sigmas_deg: vec![0, 60],
                raster: Raster { pixels: 21, theta_max: 90f64.to_radians() },
                eps: eps_deg.to_radians(),
                mode: WorkingMode::HOME,
                mechanism: mechanism.clone(),
            };
            for &sigma in &params.sigmas_deg {
                let slice = sweep_slice(&params, sigma, &Certified::default(), &|_| {});
                for (index, pixel) in slice.pixels.iter().enumerate() {
                    let Some(tt) = slice.tt_at(index) else { continue };
                    let r0 = mechanism.orientation_from_tt(tt);
                    let nominal = mechanism.nominal(&r0, params.eps, WorkingMode::HOME.signs());
                    match pixel {
                        Pixel::Singular => {
                            assert!(nominal.is_err(), "{text}eps {eps_deg} deg, sigma {sigma}, pixel {index}");
                            singular += 1;
                        }
                        Pixel::Valid(m) => {
                            valid += 1;
                            // A grid sample of the box that fails: the old ground for `singular`.
                            let grid = rotacc::sweep::Grid { samples: 11 };
                            let n = nominal.expect("a valid pixel has a regular nominal");
                            if rotacc::sweep::Maximizer::maximize(&grid, &n).is_err() {
                                failed_samples += 1;
                                assert!(m.status.is_some(), "a status for every certified pixel");
                            }
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    assert!(valid > 3000 && failed_samples > 0, "{valid} valid, {failed_samples} with a failed grid sample");
    eprintln!("{valid} valid, {singular} singular, {failed_samples} valid with a failed grid sample");
    assert_eq!(rotacc::sweep::certified::contradictions(), 0, "a sample above a proven bound");
}

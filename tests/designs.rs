//! Random designs of the symmetric form, which no other test names (`common::random_design`):
//! what the certified method claims of them rests on proofs.

mod common;

use rotacc::mechanism::Mechanism;
use rotacc::robot::WorkingMode;
use rotacc::sweep::{Certified, Corners, Grid, Maximizer, Pixel, Raster, SweepParams, sweep_slice};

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
                            let n = nominal.expect("a valid pixel has a regular nominal");
                            if (Grid { samples: 11 }).maximize(&n).is_err() {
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

/// The DK's branch of `mechanism` continued from the nominal `(q0, r0)` along the segment to
/// joint offsets `d`: `steps` Newton solves, each from the last solution, each within 0.05 rad
/// of it and in `mode` (every leg product of its sign); `None` where it cannot be followed so.
fn follow(
    mechanism: &Mechanism,
    mode: WorkingMode,
    q0: &[f64; 3],
    r0: &nalgebra::Rotation3<f64>,
    d: &[f64; 3],
    steps: usize,
) -> Option<nalgebra::Rotation3<f64>> {
    let robot = mechanism.robot();
    let signs = mode.signs();
    let mut r = *r0;
    for k in 1..=steps {
        let t = k as f64 / steps as f64;
        let q = [0, 1, 2].map(|j| q0[j] + t * d[j]);
        let next = rotacc::robot::dk::newton(robot, &q, &r).ok()?;
        let w = robot.intermediate_axes(&q);
        let in_mode =
            (0..3).all(|i| signs[i] * w[i].dot(&robot.legs[i].u.cross(&(next * robot.legs[i].v_platform))) > 0.0);
        if !in_mode || rotacc::rotation_error::rotation_angle(&r, &next) > 0.05 {
            return None;
        }
        r = next;
    }
    Some(r)
}

#[test]
fn every_value_lies_on_the_branch_followed_from_the_nominal() {
    // At joint errors up to 5 deg, where samples solved alone from the nominal can land on
    // another assembly mode of the same working mode: each pixel's reported alpha and beta,
    // whatever its status, are the pair of the branch followed from the nominal to their
    // offsets by an independent continuation (where that can be followed).
    let mut rng = common::rng(2027);
    let (mut checked, mut unfollowed) = (0, 0);
    for k in 0..6 {
        let (robot, text) = common::random_design(&mut rng, &format!("design-{k}"));
        let mechanism = Mechanism::new(robot);
        let axis = rotacc::rotation_error::SymmetryAxis::new(mechanism.axis_platform()).unwrap();
        for eps_deg in [1.0f64, 5.0] {
            let params = SweepParams {
                sigmas_deg: vec![0, 90],
                raster: Raster { pixels: 15, theta_max: 90f64.to_radians() },
                eps: eps_deg.to_radians(),
                mode: WorkingMode::HOME,
                mechanism: mechanism.clone(),
            };
            let methods: [&dyn Maximizer; 3] = [&Certified::default(), &Grid { samples: 7 }, &Corners];
            for (&sigma, method) in params.sigmas_deg.iter().flat_map(|s| methods.iter().map(move |m| (s, m))) {
                let slice = sweep_slice(&params, sigma, *method, &|_| {});
                for (index, pixel) in slice.pixels.iter().enumerate() {
                    let Pixel::Valid(m) = pixel else { continue };
                    let r0 = mechanism.orientation_from_tt(slice.tt_at(index).unwrap());
                    let q0 = mechanism.inverse_kinematics(&r0, params.mode).unwrap();
                    for (what, e) in [("alpha", &m.alpha), ("beta", &m.beta)] {
                        let Some(r) = follow(&mechanism, params.mode, &q0, &r0, &e.offsets, 400) else {
                            unfollowed += 1;
                            continue;
                        };
                        let pair = axis.error_pair(&r0, &r);
                        let truth = if what == "alpha" { pair.alpha } else { pair.beta };
                        assert!(
                            (truth - e.value).abs() <= 1e-9 + 1e-7 * truth,
                            "{text}eps {eps_deg} deg, sigma {sigma}, pixel {index} ({}, {:?}): {what} {} deg reported \
                             at {:?}, the branch gives {} deg",
                            method.name(),
                            m.status,
                            e.value.to_degrees(),
                            e.offsets,
                            truth.to_degrees()
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 6000, "{checked} values checked, {unfollowed} not followed");
    eprintln!("{checked} values checked, {unfollowed} whose segment could not be followed");
}

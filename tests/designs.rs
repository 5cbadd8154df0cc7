//! Random designs of the symmetric form, which no other test names (`common::random_design`):
//! what the certified method claims of them rests on proofs.

mod common;

use rotacc::mechanism::Mechanism;
use rotacc::robot::WorkingMode;
use rotacc::sweep::{Certified, Corners, Grid, Maximizer, Pixel, Raster, SweepParams, sweep_slice};

/// The sweep of `mechanism` on the slices `sigmas_deg`, P x P pixels over the 90 deg disc, joint
/// errors within `eps_deg`, in working mode `+++`.
fn params(mechanism: &Mechanism, sigmas_deg: &[i64], pixels: usize, eps_deg: f64) -> SweepParams {
    SweepParams {
        sigmas_deg: sigmas_deg.to_vec(),
        raster: Raster { pixels, theta_max: 90f64.to_radians() },
        eps: eps_deg.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: mechanism.clone(),
    }
}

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
            let params = params(&mechanism, &[0, 60], 21, eps_deg);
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
    let (mut checked, mut unfollowed, mut witnesses) = (0, 0, 0);
    for k in 0..6 {
        let (robot, text) = common::random_design(&mut rng, &format!("design-{k}"));
        let mechanism = Mechanism::new(robot);
        let axis = rotacc::rotation_error::SymmetryAxis::new(mechanism.axis_platform()).unwrap();
        for eps_deg in [1.0f64, 5.0] {
            let params = params(&mechanism, &[0, 90], 15, eps_deg);
            let methods: [&dyn Maximizer; 3] = [&Certified::default(), &Grid { samples: 7 }, &Corners];
            for (&sigma, method) in params.sigmas_deg.iter().flat_map(|s| methods.iter().map(move |m| (s, m))) {
                let slice = sweep_slice(&params, sigma, *method, &|_| {});
                for (index, pixel) in slice.pixels.iter().enumerate() {
                    let Pixel::Valid(m) = pixel else { continue };
                    let r0 = mechanism.orientation_from_tt(slice.tt_at(index).unwrap());
                    let q0 = mechanism.inverse_kinematics(&r0, params.mode).unwrap();
                    if let Some(rotacc::sweep::Status::SingularInBox { witness }) = m.status {
                        // The witness re-solved: the branch cannot be followed to it.
                        let followed = follow(&mechanism, params.mode, &q0, &r0, &witness, 2000);
                        assert!(
                            followed.is_none(),
                            "{text}eps {eps_deg} deg, pixel {index}: witness {witness:?} followed"
                        );
                        witnesses += 1;
                    }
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
    assert!(
        checked > 6000 && witnesses > 0,
        "{checked} values checked, {unfollowed} not followed, {witnesses} witnesses"
    );
    eprintln!(
        "{checked} values checked, {unfollowed} whose segment could not be followed, {witnesses} witnesses re-solved"
    );
}

/// The bars of the certified method's coverage on designs no test tunes to: at most 0.1 % of
/// any default slice's valid pixels unresolved at eps = 0.01 and 0.1 deg, at most 1 % at 1 deg,
/// over 50 random designs of the symmetric form (P = 61). Slow: run it with
/// `cargo test --release --test designs -- --ignored --nocapture`; it prints each design's worst
/// slice and the table that docs/benchmarks.md gives.
#[test]
#[ignore]
fn coverage_of_fifty_random_designs() {
    let mut rng = common::rng(50);
    let mut failures = Vec::new();
    let mut worst: [(f64, String); 3] = Default::default();
    for k in 0..50 {
        let (robot, text) = common::random_design(&mut rng, &format!("design-{k}"));
        let mechanism = Mechanism::new(robot);
        for (e, (eps_deg, bar)) in [(0.01f64, 1e-3), (0.1, 1e-3), (1.0, 1e-2)].into_iter().enumerate() {
            let params = params(&mechanism, &[0, 30, 60, 90, 120], 61, eps_deg);
            let start = std::time::Instant::now();
            let (mut share, mut singular_in_box) = (0.0f64, 0);
            for &sigma in &params.sigmas_deg {
                let pixels = sweep_slice(&params, sigma, &Certified::default(), &|_| {}).stats().pixels;
                let status = pixels.status.unwrap_or_default();
                share = share.max(status.unresolved as f64 / pixels.valid.max(1) as f64);
                singular_in_box += status.singular_in_box;
            }
            let seconds = start.elapsed().as_secs_f64();
            let line = format!(
                "design-{k} eps {eps_deg}: worst slice {:.3} % unresolved, {singular_in_box} singular in the box, {seconds:.2} s",
                100.0 * share
            );
            eprintln!("{line}");
            if share > worst[e].0 {
                worst[e] = (share, format!("{line}\n{text}"));
            }
            if share > bar {
                failures.push(line);
            }
        }
    }
    for (share, line) in &worst {
        eprintln!("worst: {:.3} %: {line}", 100.0 * share);
    }
    assert!(failures.is_empty(), "{} of 150 sweeps above the bar:\n{}", failures.len(), failures.join("\n"));
}

/// The Agile Eye turned by one rotation of its base: the same robot, through the general path.
const AGILE_EYE_TURNED: &str = include_str!("common/agile-eye-turned.toml");

/// The bar of the general path on the Agile Eye's own geometry: at every pixel of the default
/// slices (P = 61) at eps 0.01, 0.1 and 1 deg, the turned Agile Eye gets the closed form's
/// status and its maxima to 1e-9 relative. Slow: run it with
/// `cargo test --release --test designs -- --ignored --nocapture`.
#[test]
#[ignore]
fn the_turned_agile_eye_gets_the_closed_forms_statuses_and_maxima() {
    let turned = Mechanism::new(rotacc::robot::file::parse(AGILE_EYE_TURNED, "agile-eye-turned").unwrap());
    assert!(!turned.closed_form());
    let eye = Mechanism::agile_eye().clone();
    let mut differ = Vec::new();
    for eps_deg in [0.01f64, 0.1, 1.0] {
        let slices = [0, 30, 60, 90, 120];
        let (p, q) = (params(&eye, &slices, 61, eps_deg), params(&turned, &slices, 61, eps_deg));
        for &sigma in &p.sigmas_deg {
            let (a, b) = (
                sweep_slice(&p, sigma, &Certified::default(), &|_| {}),
                sweep_slice(&q, sigma, &Certified::default(), &|_| {}),
            );
            let (mut statuses, mut values) = (0, 0);
            for (x, y) in a.pixels.iter().zip(&b.pixels) {
                match (x, y) {
                    (Pixel::Valid(x), Pixel::Valid(y)) => {
                        statuses += (std::mem::discriminant(&x.status) != std::mem::discriminant(&y.status)
                            || x.status.map(|s| s.name()) != y.status.map(|s| s.name()))
                            as usize;
                        let close = |u: f64, v: f64| (u - v).abs() <= 1e-9 * u.abs().max(v.abs());
                        values += !(close(x.alpha.value, y.alpha.value) && close(x.beta.value, y.beta.value)) as usize;
                    }
                    (x, y) => statuses += (std::mem::discriminant(x) != std::mem::discriminant(y)) as usize,
                }
            }
            let line = format!("eps {eps_deg} deg, sigma {sigma}: {statuses} statuses and {values} maxima differ");
            eprintln!("{line}");
            if statuses + values > 0 {
                differ.push(line);
            }
        }
    }
    assert!(differ.is_empty(), "{}", differ.join("\n"));
}

#[test]
fn dense_sampling_of_random_designs_never_beats_the_certified_bounds() {
    // Every certified pixel of coarse slices of random designs: a 4^3 grid and 20 random offsets
    // of its box, each the branch followed from the nominal (not a sample solved alone, which may
    // land on another assembly mode), never above the proven bounds; some within 1e-3 of them.
    let mut rng = common::rng(4096);
    let (mut checked, mut closest) = (0, f64::INFINITY);
    for k in 0..4 {
        let (robot, text) = common::random_design(&mut rng, &format!("design-{k}"));
        let mechanism = Mechanism::new(robot);
        let axis = rotacc::rotation_error::SymmetryAxis::new(mechanism.axis_platform()).unwrap();
        for eps_deg in [0.1f64, 1.0] {
            let params = params(&mechanism, &[30], 15, eps_deg);
            let slice = sweep_slice(&params, 30, &Certified::default(), &|_| {});
            for (index, pixel) in slice.pixels.iter().enumerate() {
                let Pixel::Valid(m) = pixel else { continue };
                if !m.is_certified() {
                    continue;
                }
                let r0 = mechanism.orientation_from_tt(slice.tt_at(index).unwrap());
                let q0 = mechanism.inverse_kinematics(&r0, params.mode).unwrap();
                let (ua, ub) = (m.alpha.upper.unwrap(), m.beta.upper.unwrap());
                let grid = (0..64).map(|n| [n % 4, n / 4 % 4, n / 16].map(|j| Grid::offset(params.eps, j, 4)));
                let random: Vec<[f64; 3]> = (0..20)
                    .map(|_| [0, 1, 2].map(|_| rand::Rng::random_range(&mut rng, -params.eps..=params.eps)))
                    .collect();
                for d in grid.chain(random) {
                    let r = follow(&mechanism, params.mode, &q0, &r0, &d, 100).unwrap_or_else(|| {
                        panic!("{text}pixel {index}: a certified box the branch does not cover at {d:?}")
                    });
                    let pair = axis.error_pair(&r0, &r);
                    assert!(
                        pair.alpha <= ua * (1.0 + 1e-12) && pair.beta <= ub * (1.0 + 1e-12),
                        "{text}eps {eps_deg} deg, pixel {index}: {pair:?} at {d:?} above ({ua:e}, {ub:e})"
                    );
                    closest = closest.min((ua - pair.alpha) / ua).min((ub - pair.beta) / ub);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 300 && closest < 1e-3, "{checked} pixels checked, closest {closest:e}");
    assert_eq!(rotacc::sweep::certified::contradictions(), 0, "a sample above a proven bound");
}

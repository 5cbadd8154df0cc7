//! The certified method's bars: never below the grid, and an upper bound that dense
//! sampling of the box never beats, including next to singularities.

mod common;

use rand::Rng;
use rotacc::robot::WorkingMode;
use rotacc::sweep::{
    Certified, Grid, Maximizer, Nominal, Pixel, PixelMax, Raster, Slice, SweepParams, nominal_at, sweep_slice,
};

fn params(pixels: usize, eps_deg: f64) -> SweepParams {
    SweepParams {
        sigmas_deg: vec![],
        raster: Raster { pixels, theta_max: 90f64.to_radians() },
        eps: eps_deg.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    }
}

fn valid(s: &Slice) -> Vec<(usize, PixelMax)> {
    s.pixels
        .iter()
        .enumerate()
        .filter_map(|(i, p)| if let Pixel::Valid(m) = p { Some((i, *m)) } else { None })
        .collect()
}

#[test]
fn certified_is_never_below_the_grid() {
    let mut certified_pixels = 0;
    for (eps_deg, sigma_deg) in [(0.01, 0), (0.01, 120), (0.01, 60), (0.5, 30)] {
        let p = params(21, eps_deg);
        let cert = sweep_slice(&p, sigma_deg, &Certified::default(), &|_| {});
        for n in [5, 11, 21] {
            let grid = sweep_slice(&p, sigma_deg, &Grid { samples: n }, &|_| {});
            for (i, c) in valid(&cert) {
                let Pixel::Valid(g) = grid.pixels[i] else { continue };
                for (ce, ge) in [(c.alpha, g.alpha), (c.beta, g.beta)] {
                    let upper = ce.upper.unwrap();
                    assert!(upper >= ge.value * (1.0 - 1e-12), "pixel {i}: upper {upper:e} below grid {:e}", ge.value);
                    if c.is_certified() {
                        assert!(upper >= ce.value);
                        assert!(upper - ce.value <= 1e-4 * ce.value * (1.0 + 1e-9), "gap above tol at {i}");
                        assert!(
                            ce.value >= ge.value * (1.0 - 1e-12),
                            "eps {eps_deg} sigma {sigma_deg} N {n} pixel {i}: lower {:e} below grid {:e}",
                            ce.value,
                            ge.value
                        );
                    }
                }
            }
        }
        certified_pixels += valid(&cert).iter().filter(|(_, m)| m.is_certified()).count();
    }
    assert!(certified_pixels > 1000, "only {certified_pixels} certified pixels");
}

/// Samples the box of certified pixel `i` (nominal `n`, maxima `m`) at `random` random joint
/// errors and on a `9^3` grid: every sample solves, and none beats the upper bounds.
fn sample_densely(n: &Nominal, m: &PixelMax, i: usize, random: usize, rng: &mut rand::rngs::StdRng) {
    let (ua, ub) = (m.alpha.upper.unwrap(), m.beta.upper.unwrap());
    let check = |dq: [f64; 3]| {
        let (a, b) = n.error_at(&dq).unwrap_or_else(|_| panic!("pixel {i}: no solution at {dq:?}"));
        assert!(a <= ua * (1.0 + 1e-12), "pixel {i}: alpha {a:e} above its bound {ua:e} at {dq:?}");
        assert!(b <= ub * (1.0 + 1e-12), "pixel {i}: beta {b:e} above its bound {ub:e} at {dq:?}");
    };
    for _ in 0..random {
        check([0, 1, 2].map(|_| rng.random_range(-n.eps..=n.eps)));
    }
    let k = 9;
    for a in 0..k {
        for b in 0..k {
            for c in 0..k {
                check([a, b, c].map(|x| Grid::offset(n.eps, x, k)));
            }
        }
    }
}

#[test]
fn dense_sampling_never_beats_the_upper_bound() {
    let mut rng = common::rng(40);
    let p = params(41, 0.01);
    let (mut checked, mut bisected, mut near) = (0, 0, 0);
    // sigma = 0 has its singular crosses inside the disc and sigma = 120 the C- curves:
    // every pixel certified after bisection (more than 8 DK solves) is included, and every
    // one next to a pixel that is singular or could not be certified.
    for sigma_deg in [0, 90, 120] {
        let cert = sweep_slice(&p, sigma_deg, &Certified::default(), &|_| {});
        let hard = |i: usize| match cert.pixels.get(i) {
            Some(Pixel::Singular) => true,
            Some(Pixel::Valid(m)) => !m.is_certified(),
            _ => false,
        };
        let width = p.raster.pixels;
        for (k, (i, m)) in valid(&cert).into_iter().enumerate() {
            // Within two pixels of a hard one, along either axis or diagonally.
            let next_to_hard = (-2..=2i64)
                .flat_map(|dy| (-2..=2i64).map(move |dx| i as i64 + dy * width as i64 + dx))
                .any(|j| j >= 0 && j as usize != i && hard(j as usize));
            if !m.is_certified() || !(k % 23 == 0 || m.evaluations > 8 || next_to_hard) {
                continue;
            }
            bisected += (m.evaluations > 8) as usize;
            near += next_to_hard as usize;
            let tt = cert.tt_at(i).unwrap();
            let n = nominal_at(tt, p.eps, p.mode).unwrap();
            sample_densely(&n, &m, i, 2000, &mut rng);
            checked += 1;
        }
    }
    assert!(
        checked >= 60 && bisected >= 5 && near >= 20,
        "only {checked} pixels checked, {bisected} of them bisected, {near} next to hard ones"
    );
    assert_eq!(rotacc::sweep::certified::contradictions(), 0, "a sample above a proven bound");
}

#[test]
fn near_singularities_every_pixel_is_certified_or_singular_in_its_box() {
    // At sigma = 120 deg the slice contains the C- curves: next to them the joint-space
    // searches cannot close, and the closed-form stage settles the pixels; those whose box
    // holds a singularity are said so, with their witnesses.
    let p = params(61, 0.01);
    let cert = sweep_slice(&p, 120, &Certified::default(), &|_| {});
    let stats = cert.stats();
    let counts = stats.pixels.status.unwrap();
    assert!(counts.unresolved == 0 && counts.singular_in_box > 0, "{counts:?} of {}", stats.pixels.valid);
    assert_eq!(counts.certified + counts.singular_in_box, stats.pixels.valid);
    for (_, m) in valid(&cert) {
        if let Some(rotacc::sweep::Status::SingularInBox { witness }) = m.status {
            assert!(witness.iter().all(|d| d.abs() <= p.eps) && m.alpha.upper == Some(f64::INFINITY));
        }
    }
}

#[test]
fn large_errors_are_bounded_honestly_too() {
    // At the largest joint errors the CLI takes (10 deg), with a deep bisection: boxes far
    // from the nominal and strong nonlinearity, where no bound may be below a sample.
    let mut rng = common::rng(41);
    let p = params(15, 10.0);
    let mut checked = 0;
    for sigma_deg in [0, 60] {
        let cert = sweep_slice(&p, sigma_deg, &Certified { budget: 4096, ..Certified::default() }, &|_| {});
        for (i, m) in valid(&cert) {
            let n = nominal_at(cert.tt_at(i).unwrap(), p.eps, p.mode).unwrap();
            let (ua, ub) = (m.alpha.upper.unwrap(), m.beta.upper.unwrap());
            assert!(ua >= m.alpha.value && ub >= m.beta.value);
            for _ in 0..300 {
                let dq = [0, 1, 2].map(|_| rng.random_range(-p.eps..=p.eps));
                let Ok((a, b)) = n.error_at(&dq) else { continue };
                assert!(
                    a <= ua * (1.0 + 1e-12),
                    "pixel {i}: alpha {:.3} deg above its bound {:.3} deg",
                    a.to_degrees(),
                    ua.to_degrees()
                );
                assert!(
                    b <= ub * (1.0 + 1e-12),
                    "pixel {i}: beta {:.3} deg above its bound {:.3} deg",
                    b.to_degrees(),
                    ub.to_degrees()
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} pixels checked");
}

#[test]
fn small_budgets_still_search() {
    // Below the first progress check (16 regions) a budget still buys bisection: some
    // pixels the whole box does not settle are certified within 8 regions.
    let p = params(41, 0.01);
    let m = Certified { budget: 8, ..Certified::default() };
    let (mut searched, mut certified) = (0, 0);
    for i in 0..p.raster.len() {
        let Some((phi, theta)) = p.raster.phi_theta_at(i) else { continue };
        let tt = rotacc::tilt_torsion::TiltTorsion::new(phi, theta, 120f64.to_radians());
        let Some(n) = nominal_at(tt, p.eps, p.mode) else { continue };
        if rotacc::sweep::certified::settled_on_whole_box(&n) {
            continue;
        }
        searched += 1;
        if let Ok(max) = m.maximize(&n) {
            certified += max.is_certified() as usize;
        }
    }
    assert!(searched > 20 && certified > 0, "{certified} of {searched} searched pixels certified");
}

#[test]
fn the_slice_note_gives_the_worst_pixels_their_status() {
    // At sigma = 120 the worst pixels lie next to the C- curves, where some joint error of
    // the box drives the robot through a singularity: the note says so and gives the witness.
    let p = params(41, 0.01);
    let stats = sweep_slice(&p, 120, &Certified::default(), &|_| {}).stats();
    let worst = stats.worst_alpha.as_ref().unwrap();
    assert_eq!(worst.status, Some("singular_in_box"), "{worst:?}");
    assert_eq!(worst.upper_deg, Some(f64::INFINITY), "{worst:?}");
    let witness = worst.witness_deg.expect("a singular-in-box pixel keeps its witness");
    assert!(witness.iter().all(|q| q.abs() <= 0.01 + 1e-12), "{witness:?}");
    let note = rotacc::record::slice_markdown(&stats);
    let line = note.lines().find(|l| l.starts_with("Worst α:")).unwrap();
    assert!(line.contains("singular in the box: no finite maximum"), "{line}");
    let certified = note.lines().find(|l| l.starts_with("Worst certified α:")).unwrap();
    assert!(certified.ends_with(", certified."), "{certified}");
}

/// The sweeps with pixels singular in the box: next to the singular crosses at sigma = 0
/// and along the C- curves at sigma = 120, at joint errors of 0.1 and 1 deg.
fn sweeps_with_singular_boxes() -> Vec<(SweepParams, Slice)> {
    [(0.1, 120), (1.0, 0), (1.0, 120)]
        .into_iter()
        .map(|(eps_deg, sigma_deg)| {
            let p = params(81, eps_deg);
            let slice = sweep_slice(&p, sigma_deg, &Certified::default(), &|_| {});
            (p, slice)
        })
        .collect()
}

fn witness(m: &PixelMax) -> Option<[f64; 3]> {
    m.status.and_then(|s| s.witness())
}

#[test]
fn every_witness_re_solved_independently_leaves_the_working_mode() {
    // Re-solved by the public closed form (all four solutions, their modes read from the
    // rotation) and tracked by Newton's method from the nominal pose along the segment of
    // joint errors: no solution of the witness lies in the nominal's working mode, and the
    // branch continued from the nominal is lost, leaves the mode or meets a leg singularity
    // on the way (it may run into the trivial solutions, every leg singular).
    let mut witnesses = 0;
    for (p, slice) in sweeps_with_singular_boxes() {
        for (i, m) in valid(&slice) {
            let Some(dq) = witness(&m) else { continue };
            witnesses += 1;
            assert!(dq.iter().all(|d| d.abs() <= p.eps), "pixel {i}: witness {dq:?} outside the box");
            let r0 = rotacc::agile_eye::orientation_from_tt(slice.tt_at(i).unwrap());
            let q0 = rotacc::agile_eye::inverse_kinematics(&r0, p.mode).unwrap();
            let q = [0, 1, 2].map(|k| q0[k] + dq[k]);
            for s in rotacc::agile_eye::direct_kinematics(&q).unwrap() {
                let residual = rotacc::agile_eye::closure_residuals(&q, &s.rotation).map(f64::abs);
                assert!(residual.iter().all(|r| *r < 1e-12), "pixel {i}: not a solution, {residual:?}");
                assert_ne!(s.mode, Some(p.mode), "pixel {i}: a solution of the witness {dq:?} lies in the mode");
                let sine = rotacc::agile_eye::leg_sines(&s.rotation).into_iter().fold(f64::INFINITY, f64::min);
                assert!(sine > 0.5 * rotacc::sweep::nominal::WITNESS_SINE, "pixel {i}: leg sine {sine:e}");
            }
            let steps = 2000;
            let mut r = r0;
            let singular = |r: &nalgebra::Rotation3<f64>| rotacc::agile_eye::leg_sines(r).iter().any(|s| *s < 1e-9);
            let met = (1..=steps).any(|k| {
                let t = k as f64 / steps as f64;
                let qt = [0, 1, 2].map(|j| q0[j] + t * dq[j]);
                match rotacc::agile_eye::direct_kinematics_newton(&qt, &r) {
                    Ok(next) if !singular(&next) && rotacc::agile_eye::working_mode_of(&qt, &next) == Some(p.mode) => {
                        r = next;
                        false
                    }
                    _ => true,
                }
            });
            assert!(met, "pixel {i}: Newton followed a regular branch to the witness {dq:?} inside the mode");
        }
    }
    assert!(witnesses >= 20, "only {witnesses} witnesses");
}

#[test]
fn dense_sampling_next_to_singular_boxes_never_beats_the_upper_bound() {
    // The certified pixels nearest to those whose box holds a singularity (within three
    // pixels; the closest are mostly unresolved): the branch exists over the whole box (every
    // sample solves), and no sample, on a 9^3 grid or random, beats the bounds.
    let mut rng = common::rng(42);
    let mut checked = 0;
    for (p, slice) in sweeps_with_singular_boxes() {
        let width = p.raster.pixels as i64;
        let at = |i: usize| (i as i64 / width, i as i64 % width);
        let singular_boxes: Vec<(i64, i64)> =
            valid(&slice).into_iter().filter(|(_, m)| witness(m).is_some()).map(|(i, _)| at(i)).collect();
        for (i, m) in valid(&slice) {
            let (row, col) = at(i);
            let near = singular_boxes.iter().any(|&(r, c)| (r - row).abs().max((c - col).abs()) <= 3);
            if !m.is_certified() || !near {
                continue;
            }
            let n = nominal_at(slice.tt_at(i).unwrap(), p.eps, p.mode).unwrap();
            sample_densely(&n, &m, i, 3000, &mut rng);
            checked += 1;
        }
    }
    assert!(checked >= 200, "only {checked} certified pixels near singular boxes");
    assert_eq!(rotacc::sweep::certified::contradictions(), 0, "a sample above a proven bound");
}

#[test]
fn no_pixel_is_below_the_papers_grid_even_at_ten_degrees() {
    // At the largest joint errors accepted, a certified pixel's bound is never below the
    // grid's (N = 11) value, and a pixel left unresolved (here by a budget of 16 regions, as
    // the default certifies every pixel of this slice that holds no singularity) never has a
    // value below it.
    let p = params(41, 10.0);
    let grid = sweep_slice(&p, 0, &Grid { samples: 11 }, &|_| {});
    let (mut open, mut certified) = (0, 0);
    for budget in [Certified::DEFAULT_BUDGET as usize, 16] {
        let cert = sweep_slice(&p, 0, &Certified { budget, ..Certified::default() }, &|_| {});
        for (i, c) in valid(&cert) {
            let Pixel::Valid(g) = grid.pixels[i] else { continue };
            for (ce, ge) in [(c.alpha, g.alpha), (c.beta, g.beta)] {
                if c.is_certified() {
                    assert!(ce.upper.unwrap() >= ge.value * (1.0 - 1e-12), "pixel {i}: bound below the grid");
                } else {
                    assert!(ce.value >= ge.value, "pixel {i}: {:e} below the grid's {:e}", ce.value, ge.value);
                }
            }
            open += !c.is_certified() as usize;
            certified += c.is_certified() as usize;
        }
    }
    assert!(open >= 500 && certified >= 500, "{open} pixels not certified, {certified} certified");
}

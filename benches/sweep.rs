//! `cargo bench`: the sweep's inner loop (direct kinematics + error pair), through the Agile
//! Eye's closed form and through the general path, and the default sweep (5 slices, P = 181,
//! eps = 0.01 deg), per method, certified at eps = 1 deg, and for the orbita3d preset. Evaluations per second come
//! from divan's item counter: one item is one DK + error-pair evaluation.

use divan::counter::ItemsCount;
use rotacc::robot::WorkingMode;
use rotacc::sweep::{Corners, Grid, Maximizer, Pixel, Raster, SweepParams, sweep_slice};

fn main() {
    divan::main();
}

fn params(pixels: usize) -> SweepParams {
    SweepParams {
        sigmas_deg: vec![0, 30, 60, 90, 120],
        raster: Raster { pixels, theta_max: 90f64.to_radians() },
        eps: 0.01f64.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    }
}

/// The sweep alone (no statistics): the DK evaluations it spent.
fn run(p: &SweepParams, m: &dyn Maximizer) -> u64 {
    let evaluations = |pixel: &Pixel| if let Pixel::Valid(max) = pixel { max.evaluations } else { 0 };
    p.sigmas_deg.iter().map(|&s| sweep_slice(p, s, m, &|_| {}).pixels.iter().map(evaluations).sum::<u64>()).sum()
}

/// The Agile Eye in symmetric form: the same robot in its T&T frame, which the sweep solves
/// through the general path (the robot's IK, Newton's DK from the nominal for every sample).
const AGILE_EYE_SYMMETRIC: &str = include_str!("../tests/common/agile-eye-symmetric.toml");

/// [`grid_inner_loop`] through the general path, on the same robot: the cost of Newton's DK
/// against the closed form, side by side.
#[divan::bench(sample_count = 10)]
fn grid_inner_loop_general_path(bencher: divan::Bencher) {
    let mut p = params(61);
    p.sigmas_deg = vec![0];
    p.mechanism = rotacc::mechanism::Mechanism::new(
        rotacc::robot::file::parse(AGILE_EYE_SYMMETRIC, "agile-eye-symmetric").unwrap(),
    );
    let evaluations = run(&p, &Grid { samples: 11 });
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &Grid { samples: 11 }));
}

/// The default sweep, certified, through the general path on the same robot as
/// `default_sweep_certified` (the Agile Eye in symmetric form), as many samples as that one
/// so that the two medians compare.
#[divan::bench(sample_count = 15, sample_size = 1)]
fn default_sweep_certified_general_path(bencher: divan::Bencher) {
    let mut p = params(181);
    p.mechanism = rotacc::mechanism::Mechanism::new(
        rotacc::robot::file::parse(AGILE_EYE_SYMMETRIC, "agile-eye-symmetric").unwrap(),
    );
    let m = rotacc::sweep::Certified::default();
    let evaluations = run(&p, &m);
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &m));
}

/// The default sweep of the `orbita3d` preset, certified with the defaults.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn orbita3d_sweep_certified(bencher: divan::Bencher) {
    let mut p = params(181);
    p.mechanism = rotacc::mechanism::Mechanism::new(rotacc::robot::presets::preset("orbita3d").unwrap());
    let m = rotacc::sweep::Certified::default();
    let evaluations = run(&p, &m);
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &m));
}

/// The default slices, raster and eps for the `orbita3d` preset, on the box's corners.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn orbita3d_sweep_corners(bencher: divan::Bencher) {
    let mut p = params(181);
    p.mechanism = rotacc::mechanism::Mechanism::new(rotacc::robot::presets::preset("orbita3d").unwrap());
    let evaluations = run(&p, &Corners);
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &Corners));
}

/// Grid N = 11 on one 61 x 61 slice (sigma = 0): the inner loop's rate.
#[divan::bench(sample_count = 10)]
fn grid_inner_loop(bencher: divan::Bencher) {
    let mut p = params(61);
    p.sigmas_deg = vec![0];
    let evaluations = run(&p, &Grid { samples: 11 });
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &Grid { samples: 11 }));
}

/// The default sweep with the paper's grid, N = 11 (about 1.7e8 evaluations).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn default_sweep_grid_n11(bencher: divan::Bencher) {
    let p = params(181);
    let evaluations = run(&p, &Grid { samples: 11 });
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &Grid { samples: 11 }));
}

/// The default sweep on the 8 corners only. (15 samples: on this shared 2-core machine
/// single runs of a 0.1 s sweep vary by 20 % and more.)
#[divan::bench(sample_count = 15, sample_size = 1)]
fn default_sweep_corners(bencher: divan::Bencher) {
    let p = params(181);
    let evaluations = run(&p, &Corners);
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &Corners));
}

/// The default sweep, certified to a relative gap of 1e-4 (the same box as the grid's),
/// with the default budget of 65,536 regions per measure and pixel (a limit no search
/// reaches), and with 256. Like the others, one untimed sweep first (it counts the DK
/// solves): the first sweep of a process also builds the raster's table of pixel angles,
/// which the timed ones share.
#[divan::bench(sample_count = 15, sample_size = 1, args = [65536, 256])]
fn default_sweep_certified(bencher: divan::Bencher, budget: usize) {
    let p = params(181);
    let m = rotacc::sweep::Certified { budget, ..rotacc::sweep::Certified::default() };
    let evaluations = run(&p, &m);
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &m));
}

/// The default sweep's slices and raster at eps = 1 deg, certified with the defaults: boxes
/// 100 times wider, most of the work next to the singularities.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn eps1_sweep_certified(bencher: divan::Bencher) {
    let p = SweepParams { eps: 1f64.to_radians(), ..params(181) };
    let m = rotacc::sweep::Certified::default();
    let evaluations = run(&p, &m);
    bencher.counter(ItemsCount::new(evaluations)).bench(|| run(&p, &m));
}

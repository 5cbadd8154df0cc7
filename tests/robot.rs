//! Robots of any geometry (`crate::robot`): the agile-eye preset is today's Agile Eye, the
//! general IK and DK agree with its closed forms, every preset round-trips, the DK finds
//! every solution that Newton's method finds from many starts, and bad robot files fail with
//! one line and exit status 2.

use assert_cmd::Command;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rotacc::agile_eye;
use rotacc::robot::WorkingMode;
use rotacc::robot::{Robot, dk, file, ik, presets};
use rotacc::tilt_torsion::TiltTorsion;
use std::f64::consts::PI;

fn random_rotation(rng: &mut StdRng) -> Rotation3<f64> {
    let q = nalgebra::Quaternion::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    UnitQuaternion::from_quaternion(q).to_rotation_matrix()
}

/// Random orientations of `robot` at least `margin` from its leg singularities and with
/// `|det A| >= margin` in `mode`, with their joints there.
fn regular_poses(robot: &Robot, seed: u64, n: usize, margin: f64) -> Vec<(Rotation3<f64>, [f64; 3])> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let r = random_rotation(&mut rng);
        let Ok(q) = ik::inverse_kinematics(robot, &r, robot.home_mode().unwrap()) else { continue };
        let j = robot.jacobian(&q, &r);
        if robot.leg_sines(&r).iter().all(|s| *s > margin) && j.det_a().abs() > margin && j.det_b().abs() > margin {
            out.push((r, q));
        }
    }
    out
}

fn max_entry(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    (a.matrix() - b.matrix()).amax()
}

/// `a - b` reduced to `(-pi, pi]`.
fn angle_gap(a: f64, b: f64) -> f64 {
    rotacc::tilt_torsion::wrap_pi(a - b).abs()
}

#[test]
fn the_agile_eye_preset_is_the_agile_eye() {
    let eye = presets::agile_eye();
    assert!(rotacc::mechanism::Mechanism::new(eye.clone()).closed_form());
    for i in 0..3 {
        assert_eq!(eye.legs[i].u, agile_eye::base_axis(i));
        assert_eq!(eye.legs[i].w0, agile_eye::intermediate_axis(i, 0.0));
        assert_eq!(eye.legs[i].v_platform, agile_eye::platform_axes(&Rotation3::identity())[i]);
    }
    assert!((eye.tt_frame.matrix() - agile_eye::tt_frame().matrix()).amax() <= 2e-16);
    assert!((eye.sigma0 - agile_eye::SIGMA0).abs() <= 4e-16);
    assert_eq!(eye.home_mode(), Some(WorkingMode::HOME));
    let mut rng = StdRng::seed_from_u64(1);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let tt = TiltTorsion::new(rng.random_range(-PI..PI), rng.random_range(0.0..PI), rng.random_range(-PI..PI));
        let (general, closed) = (eye.orientation_from_tt(tt), agile_eye::orientation_from_tt(tt));
        worst = worst.max(max_entry(&general, &closed));
        let back = eye.tt_from_orientation(&closed);
        assert!(max_entry(&agile_eye::orientation_from_tt(back), &closed) < 1e-12);
    }
    assert!(worst < 1e-14, "T&T conventions differ by {worst:e}");
    // Any other geometry is not taken for the Agile Eye.
    let mut moved = eye.clone();
    moved.legs[2].w0 = Rotation3::from_axis_angle(&Vector3::z_axis(), 1e-9) * moved.legs[2].w0;
    assert!(!rotacc::mechanism::Mechanism::new(moved).closed_form());
}

#[test]
fn the_general_ik_agrees_with_the_agile_eyes_closed_form() {
    let eye = presets::agile_eye();
    let mut worst = 0.0f64;
    for (r, _) in regular_poses(eye, 2, 2000, 1e-3) {
        for mode in WorkingMode::all() {
            let closed = agile_eye::inverse_kinematics(&r, mode).unwrap();
            let general = ik::inverse_kinematics(eye, &r, mode).unwrap();
            for i in 0..3 {
                worst = worst.max(angle_gap(closed[i], general[i]));
            }
        }
    }
    assert!(worst < 1e-12, "joints differ by {worst:e} rad");
}

#[test]
fn the_general_dk_finds_the_agile_eyes_four_assembly_modes_and_its_trivial_solutions() {
    let eye = presets::agile_eye();
    let mut worst = 0.0f64;
    for (_, q) in regular_poses(eye, 3, 300, 1e-2) {
        let closed = agile_eye::direct_kinematics(&q).unwrap();
        let general = dk::assembly_modes(eye, &q).unwrap();
        let with_mode: Vec<_> = general.iter().filter(|s| s.mode.is_some()).collect();
        assert_eq!(with_mode.len(), 4, "{q:?}: {general:?}");
        for c in &closed {
            let same = with_mode.iter().find(|g| g.mode == c.mode).expect("each closed-form mode found");
            worst = worst.max(max_entry(&same.rotation, &c.rotation));
        }
        // The four trivial solutions, every leg singular (v_i = +-u_i), have no mode.
        assert_eq!(general.len(), 8, "{q:?}");
        for trivial in general.iter().filter(|s| s.mode.is_none()) {
            assert!(eye.leg_sines(&trivial.rotation).iter().all(|s| *s < 1e-9));
        }
    }
    assert!(worst < 1e-12, "solutions differ by {worst:e}");
}

/// The Agile Eye in symmetric form: its base frame is the T&T frame.
const AGILE_EYE_SYMMETRIC: &str = include_str!("common/agile-eye-symmetric.toml");

#[test]
fn the_symmetric_form_describes_the_agile_eye() {
    // Same joints at every T&T pose and working mode: the same robot in another base frame.
    let sym = file::parse(AGILE_EYE_SYMMETRIC, "agile-eye-symmetric.toml").unwrap();
    assert!(!rotacc::mechanism::Mechanism::new(sym.clone()).closed_form(), "another base frame");
    let mut rng = StdRng::seed_from_u64(4);
    let (mut worst, mut compared) = (0.0f64, 0);
    while compared < 2000 {
        let tt = TiltTorsion::new(rng.random_range(-PI..PI), rng.random_range(0.0..2.5), rng.random_range(-PI..PI));
        let r = agile_eye::orientation_from_tt(tt);
        if agile_eye::leg_sines(&r).iter().any(|s| *s < 1e-3) {
            continue;
        }
        for mode in WorkingMode::all() {
            let a = agile_eye::inverse_kinematics(&r, mode).unwrap();
            let b = ik::inverse_kinematics(&sym, &sym.orientation_from_tt(tt), mode).unwrap();
            worst = (0..3).map(|i| angle_gap(a[i], b[i])).fold(worst, f64::max);
        }
        compared += 1;
    }
    assert!(worst < 1e-12, "joints differ by {worst:e} rad");
}

#[test]
fn every_preset_round_trips_through_ik_and_dk() {
    for (name, _) in presets::PRESETS {
        let robot = presets::preset(name).unwrap();
        let (mut ik_worst, mut dk_worst) = (0.0f64, 0.0f64);
        for (r, q) in regular_poses(&robot, 5, 2000, 1e-2) {
            // The IK closes every leg; the DK of its joints holds the pose.
            ik_worst = robot.closure_residuals(&q, &r).iter().fold(ik_worst, |m, x| m.max(x.abs()));
            let solutions = dk::assembly_modes(&robot, &q).unwrap();
            assert!(solutions.len() <= 8, "{name}: {} solutions", solutions.len());
            let nearest = solutions.iter().map(|s| max_entry(&s.rotation, &r)).fold(f64::INFINITY, f64::min);
            dk_worst = dk_worst.max(nearest);
            for s in &solutions {
                assert!(robot.closure_residuals(&q, &s.rotation).iter().all(|x| x.abs() < 1e-13), "{name}");
            }
        }
        assert!(ik_worst < 1e-12 && dk_worst < 1e-12, "{name}: IK {ik_worst:e}, DK {dk_worst:e}");
    }
}

#[test]
fn the_dk_finds_every_solution_newton_finds_from_many_starts() {
    let mut rng = StdRng::seed_from_u64(6);
    for (name, _) in presets::PRESETS {
        let robot = presets::preset(name).unwrap();
        let (mut newton_found, mut most) = (0, 0);
        for (_, q) in regular_poses(&robot, 7, 40, 1e-2) {
            let solutions = dk::assembly_modes(&robot, &q).unwrap();
            most = most.max(solutions.len());
            for _ in 0..300 {
                let Ok(r) = dk::newton(&robot, &q, &random_rotation(&mut rng)) else { continue };
                newton_found += 1;
                let nearest = solutions.iter().map(|s| max_entry(&s.rotation, &r)).fold(f64::INFINITY, f64::min);
                assert!(nearest < 1e-9, "{name}: Newton found a solution the DK missed at {q:?}: {r:?}");
            }
        }
        assert!(newton_found > 4000, "{name}: Newton converged only {newton_found} times");
        assert_eq!(most, 8, "{name}: some joints have all eight solutions");
    }
}

#[test]
fn unreachable_poses_are_told_apart() {
    // Orbita3d tilted by 90 deg: some platform axis comes within 36 deg of the actuators' axis,
    // where no intermediate axis at 126 deg from u and normal to v exists. Checked by brute
    // force: no joint angle of that leg comes near closing it.
    let robot = presets::preset("orbita3d").unwrap();
    let mut unreachable = 0;
    for phi in (0..360).step_by(15) {
        let r = robot.orientation_from_tt(TiltTorsion::from_degrees(phi as f64, 90.0, 0.0));
        match ik::inverse_kinematics(&robot, &r, WorkingMode::HOME) {
            Err(rotacc::KinematicsError::Unreachable(why)) => {
                unreachable += 1;
                let v = robot.platform_axes(&r);
                let leg: usize = why.split_whitespace().nth(1).unwrap().parse().unwrap();
                let (l, v) = (&robot.legs[leg - 1], v[leg - 1]);
                let closest = (0..3600)
                    .map(|k| (l.intermediate_axis(k as f64 * PI / 1800.0).dot(&v) - l.alpha2.cos()).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(closest > 1e-3, "phi {phi}: leg {leg} comes within {closest:e} of closing");
            }
            Err(e) => panic!("phi {phi}: {e}"),
            Ok(q) => assert!(robot.closure_residuals(&q, &r).iter().all(|x| x.abs() < 1e-12)),
        }
    }
    assert!(unreachable >= 12, "only {unreachable} of 24 unreachable");
}

fn rotacc() -> Command {
    Command::cargo_bin("rotacc").unwrap()
}

#[test]
fn robot_list_and_show() {
    let out = rotacc().args(["robot", "list"]).assert().success().get_output().stdout.clone();
    let names: Vec<String> = String::from_utf8(out).unwrap().lines().map(str::to_owned).collect();
    assert_eq!(names, presets::PRESETS.iter().map(|(n, _)| n.to_string()).collect::<Vec<_>>());
    let out = rotacc().args(["robot", "show", "agile-eye", "--json"]).assert().success().get_output().stdout.clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["name"], "agile-eye");
    assert_eq!(v["legs"].as_array().unwrap().len(), 3);
    assert_eq!(v["legs"][0]["u"], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(v["legs"][0]["w0"], serde_json::json!([0.0, 0.0, 1.0]));
    assert_eq!(v["legs"][2]["v_platform"], serde_json::json!([1.0, 0.0, 0.0]));
    assert!((v["legs"][1]["alpha2_deg"].as_f64().unwrap() - 90.0).abs() < 1e-12);
    assert!((v["sigma0_deg"].as_f64().unwrap() - 60.0).abs() < 1e-12);
    let z = v["tt_frame"]["z"].as_array().unwrap();
    assert!(z.iter().all(|c| (c.as_f64().unwrap() - 3f64.sqrt().recip()).abs() < 1e-15));
    assert!(v["checks"].as_array().unwrap().iter().all(|c| c["ok"] == true));
    assert_eq!(v["home"]["mode"], "+++");
}

#[test]
fn pose_takes_a_robot() {
    // The agile-eye preset through --robot is today's report; another robot lists up to eight
    // assembly modes, its own pose among them.
    let json = |args: &[&str]| -> serde_json::Value {
        let out = rotacc().arg("pose").args(args).arg("--json").assert().success().get_output().stdout.clone();
        serde_json::from_slice(&out).unwrap()
    };
    let default = json(&["--tt", "10,20,30"]);
    assert_eq!(json(&["--tt", "10,20,30", "--robot", "agile-eye"]), default);
    let orbita = json(&["--tt", "30,20,10", "--robot", "orbita3d"]);
    assert_eq!(orbita["robot"], "orbita3d");
    let asm = orbita["assembly_modes"].as_array().unwrap();
    assert!(asm.len() > 4 && asm.len() <= 8);
    let own = asm.iter().filter(|a| a["mode"] == "+++").any(|a| {
        let tt: Vec<f64> = a["tt_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        (tt[0] - 30.0).abs() < 1e-9 && (tt[1] - 20.0).abs() < 1e-9 && (tt[2] - 10.0).abs() < 1e-9
    });
    assert!(own, "{asm:?}");
    // Unreachable in every mode: no joints, no assembly modes, still a report.
    let far = json(&["--tt", "0,90,0", "--robot", "orbita3d"]);
    assert!(far["working_modes"].as_array().unwrap().iter().all(|m| m["joints_deg"].is_null()));
}

/// A valid explicit robot file (the Agile Eye written out), to break one way at a time.
const GOOD: &str = r#"name = "test"
sigma0_deg = 60
axis_platform = [1, 1, 1]
[[legs]]
u = [1, 0, 0]
w0 = [0, 0, 1]
v_platform = [0, 1, 0]
[[legs]]
u = [0, 1, 0]
w0 = [1, 0, 0]
v_platform = [0, 0, 1]
[[legs]]
u = [0, 0, 1]
w0 = [0, 1, 0]
v_platform = [1, 0, 0]
"#;

#[test]
fn bad_robot_files_get_one_line_naming_the_place_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.toml");
    std::fs::write(&good, GOOD).unwrap();
    rotacc().args(["robot", "show"]).arg(&good).assert().success();
    let last_leg = GOOD.rfind("[[legs]]").unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("missing leg", GOOD[..last_leg].to_owned(), "expected 3 legs, found 2"),
        ("zero axis", GOOD.replacen("u = [0, 1, 0]", "u = [0, 0, 0]", 1), "leg 2, u: zero vector"),
        ("inconsistent closure", GOOD.replacen("v_platform = [0, 1, 0]", "v_platform = [0, 1, 0]\nalpha2_deg = 80", 1), "do not close the leg"),
        ("unknown key", GOOD.replacen("sigma0_deg", "sigma_zero_deg", 1), "unknown field"),
        ("wrong units", GOOD.replacen("sigma0_deg = 60", "sigma0 = 1.047", 1), "unknown field `sigma0`"),
        ("a vector of two", GOOD.replacen("w0 = [0, 0, 1]", "w0 = [0, 1]", 1), "leg 1, w0: invalid length 2"),
        ("a key given twice", GOOD.replacen("sigma0_deg = 60", "sigma0_deg = 60\nsigma0_deg = 30", 1), "sigma0_deg: given twice"),
        ("a top-level key in a table", "[symmetric]\nalpha1_deg = 90\nalpha2_deg = 90\nbase_cone_deg = 50\nplatform_cone_deg = 50\nsigma0_deg = 30\n".to_owned(), "sigma0_deg belongs at the top of the file"),
        ("a vector of four", GOOD.replacen("w0 = [0, 0, 1]", "w0 = [0, 0, 1, 5]", 1), "leg 1, w0: invalid length 4"),
        ("four azimuths", "[symmetric]\nalpha1_deg = 90\nalpha2_deg = 90\nbase_cone_deg = 50\nplatform_cone_deg = 50\nazimuths_deg = [0, 120, 240, 360]\n".to_owned(), "azimuths_deg: invalid length 4"),
        ("a string for a fourth azimuth", "[symmetric]\nalpha1_deg = 90\nalpha2_deg = 90\nbase_cone_deg = 50\nplatform_cone_deg = 50\nazimuths_deg = [0, 120, 240, \"x\"]\n".to_owned(), "azimuths_deg"),
        ("not a number", GOOD.replacen("u = [1, 0, 0]", "u = [1, \"x\", 0]", 1), "leg 1, u: invalid type"),
        ("not finite", GOOD.replacen("u = [1, 0, 0]", "u = [1, nan, 0]", 1), "non-finite"),
        ("legs alike", GOOD.replacen("u = [0, 1, 0]\nw0 = [1, 0, 0]\nv_platform = [0, 0, 1]", "u = [1, 0, 0]\nw0 = [0, 0, 1]\nv_platform = [0, 1, 0]", 1), "the same leg"),
        ("singular at home", GOOD.replacen("w0 = [0, 0, 1]", "w0 = [1, 1, 0]", 1), "leg 1 is singular at home"),
        ("syntax", GOOD.replacen("name = \"test\"", "name = test\"", 1), "test.toml"),
        ("both forms", format!("{GOOD}[symmetric]\nalpha1_deg = 90\nalpha2_deg = 90\nbase_cone_deg = 50\nplatform_cone_deg = 50\n"), "either [[legs]] or [symmetric]"),
        ("no legs", "name = \"x\"\n".to_owned(), "no legs"),
        ("cones that do not meet", "[symmetric]\nalpha1_deg = 10\nalpha2_deg = 10\nbase_cone_deg = 80\nplatform_cone_deg = 10\n".to_owned(), "cannot close at home"),
        ("angle out of range", "[symmetric]\nalpha1_deg = 200\nalpha2_deg = 90\nbase_cone_deg = 50\nplatform_cone_deg = 50\n".to_owned(), "outside (0, 180)"),
        ("bad home mode", "[symmetric]\nalpha1_deg = 90\nalpha2_deg = 90\nbase_cone_deg = 50\nplatform_cone_deg = 50\nhome_mode = \"++\"\n".to_owned(), "home_mode"),
        ("tt_x along the axis", GOOD.replacen("axis_platform = [1, 1, 1]", "axis_platform = [1, 1, 1]\ntt_x = [2, 2, 2]", 1), "tt_x: along the axis"),
    ];
    for (what, text, needle) in cases {
        let path = dir.path().join("test.toml");
        std::fs::write(&path, &text).unwrap();
        for args in [vec!["robot", "show"], vec!["pose", "--tt", "0,0,0", "--robot"]] {
            let out = rotacc().args(&args).arg(&path).assert().code(2).get_output().clone();
            let err = String::from_utf8(out.stderr).unwrap();
            assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
            assert!(err.contains(needle), "{what}: {err}");
            assert!(err.contains("test.toml:"), "{what}: the file is named: {err}");
            assert!(
                regex_lite::Regex::new(r"test\.toml:\d+:\d+: ").unwrap().is_match(&err),
                "{what}: line and column: {err}"
            );
            assert!(out.stdout.is_empty(), "{what}");
        }
    }
    let out = rotacc().args(["robot", "show", "no-such-robot"]).assert().code(2).get_output().clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("no preset and no file") && err.contains("agile-eye"), "{err}");
}

#[test]
fn a_vector_has_its_direction_at_any_scale() {
    // Components of 1e155 overflow the squared norm, of 1e-160 underflow it: the same robot.
    let robot = |text: &str| file::parse(text, "test.toml").map(|r| r.legs);
    let reference = robot(GOOD).unwrap();
    for scale in ["1e155", "1e-160", "1e-13"] {
        let text = GOOD
            .replace("[1, 0, 0]", &format!("[{scale}, 0, 0]"))
            .replace("[1, 1, 1]", &format!("[{scale}, {scale}, {scale}]"));
        assert_eq!(robot(&text).unwrap_or_else(|e| panic!("{scale}: {e}")), reference, "{scale}");
    }
}

#[test]
fn a_robot_file_is_a_small_regular_file() {
    // Devices and pipes are refused before they are opened (reading /dev/zero never ends, and
    // opening a pipe blocks until a writer comes), and so is a file over a megabyte, each in one
    // line with exit status 2, within the timeout.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.toml");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let large = dir.path().join("large.toml");
    std::fs::write(&large, format!("name = \"large\"\n{}", "# padding\n".repeat(120_000))).unwrap();
    let cases = [
        ("/dev/zero".to_owned(), "not a regular file"),
        ("/dev/urandom".to_owned(), "not a regular file"),
        (fifo.display().to_string(), "not a regular file"),
        (large.display().to_string(), "too large for a robot file"),
    ];
    // Not UTF-8: the line of the first bad byte.
    let latin1 = dir.path().join("latin1.toml");
    std::fs::write(&latin1, b"name = \"x\"\n# caf\xe9\n").unwrap();
    let out = rotacc().args(["robot", "show"]).arg(&latin1).assert().code(2).get_output().clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("latin1.toml:2: not UTF-8 text"));
    for (path, needle) in &cases {
        for args in
            [vec!["robot", "show"], vec!["pose", "--tt", "0,0,0", "--robot"], vec!["--no-file", "--stdout", "--robot"]]
        {
            let out = rotacc()
                .args(&args)
                .arg(path)
                .timeout(std::time::Duration::from_secs(20))
                .assert()
                .code(2)
                .get_output()
                .clone();
            let err = String::from_utf8(out.stderr).unwrap();
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?} {path}: {err}");
            assert!(err.contains(needle), "{args:?} {path}: {err}");
        }
    }
}

mod sweeps {
    use super::*;
    use rotacc::sweep::{Grid, Maximizer, Nominal, Pixel, Raster, SweepParams, sweep_slice};

    #[test]
    fn the_general_path_on_the_agile_eye_agrees_with_its_closed_form() {
        // Every pixel of a coarse slice, both ways: the closed-form nominal and the general
        // one (the robot's IK, Newton's DK for every sample), on the paper's grid.
        let eye = presets::agile_eye();
        let eps = 0.5f64.to_radians();
        let axis = agile_eye::camera_axis().axis().into_inner();
        let (mut compared, mut worst) = (0, 0.0f64);
        let raster = Raster { pixels: 31, theta_max: 80f64.to_radians() };
        for index in 0..raster.len() {
            let Some((phi, theta)) = raster.phi_theta_at(index) else { continue };
            let r0 = agile_eye::orientation_from_tt(TiltTorsion::new(phi, theta, 0.5));
            let Ok(closed) = Nominal::new(&r0, eps, WorkingMode::HOME.signs(), &axis) else { continue };
            let general = Nominal::of_robot(eye, &r0, eps, WorkingMode::HOME.signs()).unwrap();
            let grid = Grid { samples: 5 };
            let (Ok(a), Ok(b)) = (grid.maximize(&closed), grid.maximize(&general)) else { continue };
            for (x, y) in [(a.alpha.value, b.alpha.value), (a.beta.value, b.beta.value)] {
                worst = worst.max((x - y).abs() / x.max(1e-300));
            }
            compared += 1;
        }
        assert!(compared > 600, "{compared}");
        assert!(worst < 1e-9, "relative difference {worst:e}");
    }

    #[test]
    fn the_general_paths_certified_maxima_on_the_agile_eye_are_its_closed_forms() {
        // Both nominals of every pixel of coarse slices, certified: where both prove their
        // maxima exactly (at a vertex) they find the same vertex and values within 1e-12
        // relative; elsewhere their brackets [value, upper] meet. Most of the general path's
        // pixels are settled exactly, by the Taylor model at the nominal.
        let eye = presets::agile_eye();
        let axis = agile_eye::camera_axis().axis().into_inner();
        let m = rotacc::sweep::Certified::default();
        let raster = Raster { pixels: 31, theta_max: 90f64.to_radians() };
        let (mut exact, mut both, mut same_vertex, mut bracketed, mut worst) = (0, 0, 0, 0, 0.0f64);
        for (eps_deg, sigma) in [(0.01, 0.0), (0.01, 2.1), (0.1, 1.0)] {
            let eps = f64::to_radians(eps_deg);
            for index in 0..raster.len() {
                let Some((phi, theta)) = raster.phi_theta_at(index) else { continue };
                let r0 = agile_eye::orientation_from_tt(TiltTorsion::new(phi, theta, sigma));
                let Ok(closed) = Nominal::new(&r0, eps, WorkingMode::HOME.signs(), &axis) else { continue };
                let general = Nominal::of_robot(eye, &r0, eps, WorkingMode::HOME.signs()).unwrap();
                let (Ok(a), Ok(b)) = (m.maximize(&closed), m.maximize(&general)) else { continue };
                // Proven at a vertex: the bound is the value but for its rounding allowance (of
                // order 1e-10 relative here; the tolerance is 1e-4).
                let settled = |e: &rotacc::sweep::Extremum| e.upper.unwrap() - e.value <= 1e-9 * e.value;
                exact += usize::from(settled(&b.alpha) && settled(&b.beta));
                for (x, y) in [(a.alpha, b.alpha), (a.beta, b.beta)] {
                    if !(a.is_certified() && b.is_certified()) {
                        continue;
                    }
                    if settled(&x) && settled(&y) {
                        // The same vertex, or one whose value ties with it.
                        same_vertex += usize::from(x.offsets == y.offsets);
                        worst = worst.max((x.value - y.value).abs() / x.value);
                        both += 1;
                    } else {
                        // Both DKs exact to rounding, amplified next to singularities by the
                        // conditioning of Newton's solution: within 1e-11 relative.
                        let meet =
                            x.value <= y.upper.unwrap() * (1.0 + 1e-11) && y.value <= x.upper.unwrap() * (1.0 + 1e-11);
                        assert!(meet, "pixel {index} at eps {eps_deg}: {x:?} against {y:?}");
                        bracketed += 1;
                    }
                }
            }
        }
        assert!(
            both > 3000 && same_vertex * 100 > both * 99 && exact > 1900,
            "{both} exact both ways, {same_vertex} at the same vertex, {exact} pixels exact, {bracketed} bracketed"
        );
        // Both DKs are exact to rounding, about 1e-15 rad: relative to maxima of 1e-4 rad, a
        // few 1e-12.
        assert!(worst < 1e-11, "relative difference {worst:e}");
    }

    fn orbita_slice(pixels: usize) -> rotacc::sweep::Slice {
        let mechanism = rotacc::mechanism::Mechanism::new(presets::preset("orbita3d").unwrap());
        let params = SweepParams {
            sigmas_deg: vec![30],
            raster: Raster { pixels, theta_max: 90f64.to_radians() },
            eps: 0.2f64.to_radians(),
            mode: WorkingMode::HOME,
            mechanism,
        };
        sweep_slice(&params, 30, &Grid { samples: 3 }, &|_| {})
    }

    #[test]
    fn another_robots_sweep_counts_unreachable_pixels_and_its_values_are_its_own_kinematics() {
        let robot = presets::preset("orbita3d").unwrap();
        let slice = orbita_slice(41);
        let count = |f: fn(&Pixel) -> bool| slice.pixels.iter().filter(|p| f(p)).count();
        let unreachable = count(|p| matches!(p, Pixel::Unreachable));
        let valid = count(|p| matches!(p, Pixel::Valid(_)));
        assert!(unreachable > 100 && valid > 100, "unreachable {unreachable}, valid {valid}");
        let alpha = slice.alpha_max_deg();
        let mut checked = 0;
        for (index, pixel) in slice.pixels.iter().enumerate() {
            match pixel {
                Pixel::Valid(m) => {
                    // Re-solved independently: the robot's IK, the joint offsets of the maximum,
                    // Newton's DK from the nominal, and the error pair of rotation_error.rs.
                    if index % 7 != 0 {
                        continue;
                    }
                    let tt = slice.tt_at(index).unwrap();
                    let r0 = robot.orientation_from_tt(tt);
                    let q0 = ik::inverse_kinematics(&robot, &r0, WorkingMode::HOME).unwrap();
                    let d = m.alpha.offsets;
                    let r1 = dk::newton(&robot, &[q0[0] + d[0], q0[1] + d[1], q0[2] + d[2]], &r0).unwrap();
                    let axis = rotacc::rotation_error::SymmetryAxis::new(robot.axis_platform).unwrap();
                    let pair = axis.error_pair(&r0, &r1);
                    assert!((pair.alpha - m.alpha.value).abs() <= 1e-9 * m.alpha.value, "{index}: {pair:?} {m:?}");
                    checked += 1;
                }
                Pixel::Unreachable => {
                    assert!(alpha[index].is_nan());
                    let r0 = robot.orientation_from_tt(slice.tt_at(index).unwrap());
                    assert!(matches!(
                        ik::inverse_kinematics(&robot, &r0, WorkingMode::HOME),
                        Err(rotacc::KinematicsError::Unreachable(_))
                    ));
                }
                _ => {}
            }
        }
        assert!(checked > 20, "{checked}");
        // Coaxial actuators: turning the whole robot by 90 deg about z is a common joint
        // offset, and turns T&T (phi, theta, sigma) into (phi + 90, theta, sigma + 90): the
        // slice sigma + 90 is this one turned by 90 deg, pixel (col, row) at (row, P - 1 - col).
        let turned = {
            let params = SweepParams {
                sigmas_deg: vec![120],
                raster: slice.raster,
                eps: slice.eps,
                mode: WorkingMode::HOME,
                mechanism: rotacc::mechanism::Mechanism::new(robot.clone()),
            };
            sweep_slice(&params, 120, &Grid { samples: 3 }, &|_| {})
        };
        let (a, b, p) = (slice.alpha_max_deg(), turned.alpha_max_deg(), slice.raster.pixels);
        let (mut same, mut differs) = (0, 0);
        for (index, x) in a.iter().enumerate() {
            let (col, row) = (index % p, index / p);
            let y = b[row + (p - 1 - col) * p];
            if x.is_nan() || y.is_nan() {
                differs += usize::from(x.is_nan() != y.is_nan());
            } else if (x - y).abs() <= 1e-5 * x.abs() {
                same += 1;
            } else {
                differs += 1;
            }
        }
        assert!(differs == 0 && same > 100, "{differs} pixels differ, {same} agree");
    }

    #[test]
    fn sweep_takes_a_robot_on_the_command_line() {
        let dir = tempfile::tempdir().unwrap();
        let summary = dir.path().join("s.json");
        rotacc()
            .args(["sweep", "-q", "--no-file", "--robot", "orbita3d", "--method", "grid", "--samples", "3"])
            .args(["--pixels", "21", "--sigma", "0", "--summary"])
            .arg(&summary)
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
        assert_eq!(v["parameters"]["robot"], "orbita3d");
        assert_eq!(v["parameters"]["robot_hash"].as_str().unwrap().len(), 16);
        let px = &v["slices"][0]["pixels"];
        let total: u64 = ["valid", "outside", "singular", "unreachable"].iter().map(|k| px[k].as_u64().unwrap()).sum();
        assert_eq!(total, 21 * 21);
        assert!(px["unreachable"].as_u64().unwrap() > 0);
        // The Agile Eye reaches every orientation: no such key.
        let eye = dir.path().join("e.json");
        rotacc()
            .args(["sweep", "-q", "--no-file", "--pixels", "11", "--sigma", "0", "--summary"])
            .arg(&eye)
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&eye).unwrap()).unwrap();
        assert!(v["slices"][0]["pixels"].get("unreachable").is_none());
        assert_eq!(v["parameters"]["robot"], "agile-eye");
        // The default method, certified, on another robot: every valid pixel has a status.
        let certified = dir.path().join("c.json");
        rotacc()
            .args(["sweep", "-q", "--no-file", "--robot", "orbita3d", "--pixels", "21", "--sigma", "0", "--summary"])
            .arg(&certified)
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&certified).unwrap()).unwrap();
        let px = &v["slices"][0]["pixels"];
        let statuses: u64 =
            ["certified", "singular_in_box", "unresolved"].iter().map(|k| px[k].as_u64().unwrap()).sum();
        assert_eq!(statuses, px["valid"].as_u64().unwrap());
        assert_eq!(px["certified"], px["valid"], "orbita3d at eps = 0.01 deg: every valid pixel certified");
        // --compare is the Agile Eye's: one line, exit 2, nothing written.
        let out = rotacc()
            .args(["sweep", "--robot", "orbita3d", "--compare", "-o"])
            .arg(dir.path().join("x.rrd"))
            .assert()
            .code(2)
            .get_output()
            .clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1);
        assert!(err.contains("--compare is available for the Agile Eye only"), "{err}");
        assert!(!dir.path().join("x.rrd").exists());
        let out = rotacc()
            .args(["sweep", "--robot", "orbita3d", "--mode", "all", "--no-file", "--summary", "m.json"])
            .assert()
            .code(2)
            .get_output()
            .clone();
        assert!(String::from_utf8(out.stderr).unwrap().contains("--mode all is available for the Agile Eye only"));
    }
}

mod singularities {
    use super::*;
    use rotacc::agile_eye::singularity::SingularityCurve;
    use rotacc::robot::singularity::{Kind, slice_singularities};

    /// Distance between two points of the disc's plane `(theta cos phi, theta sin phi)`.
    fn gap(a: (f64, f64), b: (f64, f64)) -> f64 {
        (a.1 * a.0.cos() - b.1 * b.0.cos()).hypot(a.1 * a.0.sin() - b.1 * b.0.sin())
    }

    #[test]
    fn on_the_agile_eye_the_general_search_finds_its_closed_form_curves() {
        // (A disc of 100 deg: some slices meet a curve at theta = 90 deg exactly.)
        let eye = presets::agile_eye();
        let theta_max = 100f64.to_radians();
        for sigma_deg in [0.0f64, 30.0, 75.0] {
            let sigma = sigma_deg.to_radians();
            let found = slice_singularities(eye, WorkingMode::HOME, sigma, theta_max, 121);
            // No curve: the Agile Eye's singularities are its legs' points alone.
            assert!(found.segments.is_empty(), "sigma {sigma_deg}: {} segments", found.segments.len());
            let expected: Vec<(f64, f64)> = SingularityCurve::all()
                .iter()
                .filter_map(|c| c.slice_point(sigma))
                .filter(|tt| tt.theta <= theta_max)
                .map(|tt| (tt.phi, tt.theta))
                .collect();
            assert_eq!(
                found.points.len(),
                expected.len(),
                "sigma {sigma_deg}: {:?} against {expected:?}",
                found.points
            );
            for p in &found.points {
                let nearest = expected.iter().map(|e| gap(*e, p.at)).fold(f64::INFINITY, f64::min);
                assert!(nearest < 1e-6, "sigma {sigma_deg}: {p:?} is {nearest:e} rad from the closed-form points");
            }
        }
        // At sigma = 120 deg the C- curves lie in the slice: every point found lies on one.
        let sigma = 120f64.to_radians();
        let found = slice_singularities(eye, WorkingMode::HOME, sigma, theta_max, 121);
        let curve: Vec<(f64, f64)> = SingularityCurve::all()
            .iter()
            .filter(|c| c.lies_in_slice(sigma))
            .flat_map(|c| c.sample(20001))
            .map(|tt| (tt.phi, tt.theta))
            .collect();
        assert!(found.points.len() > 100, "{}", found.points.len());
        for p in &found.points {
            let (phi, theta) = p.at;
            let r = eye.orientation_from_tt(TiltTorsion::new(phi, theta, sigma));
            let v = eye.platform_axes(&r)[p.leg];
            assert!(eye.legs[p.leg].u.cross(&v).norm() < 1e-9);
            let nearest = curve.iter().map(|c| gap(*c, p.at)).fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-3, "{p:?} is {nearest:e} from the C- curves (sampled every 1e-4 rad)");
        }
    }

    #[test]
    fn another_robots_curves_are_zeros_of_their_determinants() {
        for (name, text) in [("orbita3d", None), ("bai-2009", None), ("my-wrist", Some(MY_WRIST))] {
            let robot = match text {
                None => presets::preset(name).unwrap(),
                Some(t) => file::parse(t, name).unwrap(),
            };
            let sigma = 0.3;
            let found = slice_singularities(&robot, WorkingMode::HOME, sigma, 90f64.to_radians(), 91);
            let serial = found.segments.iter().filter(|s| matches!(s.kind, Kind::Serial { .. })).count();
            assert!(serial > 50, "{name}: {serial} serial segments");
            let mut worst = 0.0f64;
            for s in &found.segments {
                for (phi, theta) in s.ends {
                    let r = robot.orientation_from_tt(TiltTorsion::new(phi, theta, sigma));
                    let value = match s.kind {
                        Kind::Serial { leg } => {
                            let l = &robot.legs[leg];
                            let v = r * l.v_platform;
                            let along = l.u.dot(&l.w0);
                            let a = (l.w0 - l.u * along).dot(&v);
                            let b = l.u.cross(&l.w0).dot(&v);
                            let c = l.alpha2.cos() - along * l.u.dot(&v);
                            a * a + b * b - c * c
                        }
                        Kind::Parallel => {
                            let q = ik::inverse_kinematics(&robot, &r, WorkingMode::HOME).unwrap();
                            robot.jacobian(&q, &r).det_a()
                        }
                    };
                    worst = worst.max(value.abs());
                }
            }
            assert!(worst < 1e-9, "{name}: a segment end is {worst:e} from its zero");
            if name == "my-wrist" {
                let parallel = found.segments.len() - serial;
                assert!(parallel > 10, "{name}: {parallel} parallel segments");
            }
        }
    }

    /// The README's symmetric example.
    const MY_WRIST: &str = r#"
name = "my-wrist"
[symmetric]
alpha1_deg = 60
alpha2_deg = 90
base_cone_deg = 50
platform_cone_deg = 70
platform_offset_deg = 60
"#;
}

mod designs {
    use super::*;

    #[test]
    fn designs_side_by_side_share_the_common_disc() {
        let dir = tempfile::tempdir().unwrap();
        let summary = dir.path().join("s.json");
        let out = rotacc()
            .args(["sweep", "--no-file", "--robot", "agile-eye", "--robot", "orbita3d", "--method", "corners"])
            .args(["--pixels", "31", "--sigma", "0,45", "--eps", "0.1", "--summary"])
            .arg(&summary)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let report = String::from_utf8(out).unwrap();
        assert!(report.contains("designs side by side") && report.contains("orbita3d"), "{report}");
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
        let names: Vec<&str> =
            v["parameters"]["designs"].as_array().unwrap().iter().map(|d| d["name"].as_str().unwrap()).collect();
        assert_eq!(names, ["agile-eye", "orbita3d"]);
        let designs = v["designs"].as_array().unwrap();
        assert_eq!(designs.len(), 2);
        let slices = |d: usize| designs[d]["slices"].as_array().unwrap().clone();
        assert_eq!(slices(0).len(), 2);
        for (a, b) in slices(0).iter().zip(&slices(1)) {
            let common = a["common_pixels"].as_u64().unwrap();
            assert_eq!(common, b["common_pixels"].as_u64().unwrap());
            assert!(common > 100);
            for d in [a, b] {
                let n = |key: &str| d[key].as_u64().unwrap();
                assert!(n("valid") >= common);
                assert_eq!(n("reachable"), n("valid") + n("singular"));
                assert!(d["alpha_max_deg"]["mean"].as_f64().unwrap() <= d["alpha_max_deg"]["max"].as_f64().unwrap());
            }
            // The Agile Eye reaches the whole disc; the common disc is orbita3d's valid pixels.
            assert_eq!(a["unreachable"].as_u64().unwrap(), 0);
            assert_eq!(common, b["valid"].as_u64().unwrap());
        }
        // The first design's slices are those of a sweep of it alone.
        assert_eq!(v["slices"][0]["pixels"]["valid"], designs[0]["slices"][0]["valid"]);
    }

    #[test]
    fn designs_are_refused_where_they_cannot_be_told_apart_or_shown() {
        let refused = |extra: &[&str], needle: &str| {
            let out = rotacc()
                .args(["sweep", "--no-file", "--summary", "/tmp/never-written.json", "--method", "corners"])
                .args(extra)
                .assert()
                .code(2)
                .get_output()
                .clone();
            let err = String::from_utf8(out.stderr).unwrap();
            assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
            assert!(err.contains(needle), "{extra:?}: {err}");
        };
        refused(&["--robot", "orbita3d", "--robot", "orbita3d"], "two designs are called");
        refused(&["--robot", "agile-eye", "--robot", "orbita3d", "--mode", "all"], "--mode all");
        let five: Vec<&str> = ["a", "b", "c", "d", "e"].iter().flat_map(|_| ["--robot", "agile-eye"]).collect();
        refused(&five, "at most 4 designs");
        assert!(!std::path::Path::new("/tmp/never-written.json").exists());
    }
}

#[test]
fn designs_export_their_rows_one_design_after_the_other() {
    use arrow_array::{Array, StringArray};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    rotacc()
        .args(["sweep", "-q", "--no-file", "--robot", "agile-eye", "--robot", "orbita3d", "--method", "corners"])
        .args(["--pixels", "11", "--sigma", "0,30", "--export"])
        .arg(&path)
        .assert()
        .success();
    let file = std::fs::File::open(&path).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap().build().unwrap();
    let mut robots: Vec<String> = Vec::new();
    let mut statuses: Vec<String> = Vec::new();
    for batch in reader {
        let batch = batch.unwrap();
        let column =
            |name: &str| batch.column_by_name(name).unwrap().as_any().downcast_ref::<StringArray>().unwrap().clone();
        let (r, st) = (column("robot"), column("status"));
        robots.extend((0..r.len()).map(|i| r.value(i).to_owned()));
        statuses.extend((0..st.len()).map(|i| st.value(i).to_owned()));
    }
    // Two designs, two slices, 11 x 11 pixels each, the Agile Eye's first.
    assert_eq!(robots.len(), 2 * 2 * 121);
    assert!(robots[..242].iter().all(|r| r == "agile-eye") && robots[242..].iter().all(|r| r == "orbita3d"));
    assert!(statuses[242..].iter().any(|s| s == "unreachable") && !statuses[..242].iter().any(|s| s == "unreachable"));
}

mod certified {
    use super::*;
    use rotacc::rotation_error::SymmetryAxis;
    use rotacc::sweep::{Certified, Pixel, Raster, Status, SweepParams, sweep_slice};

    /// The README's symmetric example, which has parallel singularities inside its disc.
    const MY_WRIST: &str = "name = \"my-wrist\"\n[symmetric]\nalpha1_deg = 60\nalpha2_deg = 90\n\
                            base_cone_deg = 50\nplatform_cone_deg = 70\nplatform_offset_deg = 60\n";

    #[test]
    fn another_robots_witnesses_re_solved_independently_cross_a_leg_singularity() {
        // The README's symmetric example at eps = 1 deg, where boxes cross its serial
        // singularities: each witness is a corner of the box, and Newton's method, tracking the
        // branch from the nominal along the segment of joint errors in 2,000 steps, meets a
        // leg product of the wrong sign (or loses the branch) on the way.
        let robot = file::parse(MY_WRIST, "my-wrist").unwrap();
        let eps = 1f64.to_radians();
        let params = SweepParams {
            sigmas_deg: vec![90],
            raster: Raster { pixels: 61, theta_max: 90f64.to_radians() },
            eps,
            mode: WorkingMode::HOME,
            mechanism: rotacc::mechanism::Mechanism::new(robot.clone()),
        };
        let slice = sweep_slice(&params, 90, &Certified::default(), &|_| {});
        let mut witnesses = 0;
        for (index, pixel) in slice.pixels.iter().enumerate() {
            let Pixel::Valid(m) = pixel else { continue };
            let Some(Status::SingularInBox { witness: d }) = m.status else { continue };
            witnesses += 1;
            assert!(d.iter().all(|x| x.abs() == eps), "pixel {index}: witness {d:?} not a corner");
            assert_eq!(m.alpha.upper, Some(f64::INFINITY));
            let r0 = robot.orientation_from_tt(slice.tt_at(index).unwrap());
            let q0 = ik::inverse_kinematics(&robot, &r0, WorkingMode::HOME).unwrap();
            let signs = WorkingMode::HOME.signs();
            let products_positive = |q: &[f64; 3], r: &Rotation3<f64>| {
                let w = robot.intermediate_axes(q);
                (0..3).all(|i| signs[i] * w[i].dot(&robot.legs[i].u.cross(&(r * robot.legs[i].v_platform))) > 0.0)
            };
            assert!(products_positive(&q0, &r0));
            let steps = 2000;
            let mut r = r0;
            let met = (1..=steps).any(|k| {
                let t = k as f64 / steps as f64;
                let q = [0, 1, 2].map(|j| q0[j] + t * d[j]);
                match dk::newton(&robot, &q, &r) {
                    Ok(next)
                        if products_positive(&q, &next)
                            && rotacc::robot::angle_between(&(next * Vector3::x()), &(r * Vector3::x())) < 0.05 =>
                    {
                        r = next;
                        false
                    }
                    _ => true,
                }
            });
            assert!(met, "pixel {index}: Newton followed the branch to the witness {d:?} inside the mode");
        }
        assert!(witnesses >= 20, "only {witnesses} witnesses");
    }

    #[test]
    fn another_robots_certified_bounds_are_never_beaten_by_dense_sampling() {
        // Every certified pixel of a coarse slice, at eps = 0.2 deg: a 7^3 grid and 100 random
        // offsets of its box, each solved by Newton's method from the nominal and measured by
        // rotation_error.rs, never above the proven bounds; and some come within the tolerance.
        let mut rng = StdRng::seed_from_u64(0xb0a7);
        let wrist = file::parse(MY_WRIST, "my-wrist").unwrap();
        let orbita = presets::preset("orbita3d").unwrap();
        let bai = presets::preset("bai-2009").unwrap();
        // The Agile Eye as a file at sigma = 120 deg: pixels next to the curves C_i-, of gains
        // in the hundreds, certified by the implicit stage's oriented boxes.
        let agile_eye = file::parse(AGILE_EYE_SYMMETRIC, "agile-eye-symmetric.toml").unwrap();
        for (robot, sigma, eps_deg, least) in [
            (orbita.clone(), 30, 0.2, 300),
            (orbita, 30, 1.0, 200),
            (bai.clone(), 30, 0.2, 80),
            (bai, 30, 1.0, 35),
            (wrist.clone(), 30, 0.2, 150),
            (wrist, 30, 0.5, 30),
            (agile_eye.clone(), 120, 0.01, 600),
            (agile_eye, 120, 0.1, 550),
        ] {
            let eps = f64::to_radians(eps_deg);
            let params = SweepParams {
                sigmas_deg: vec![sigma],
                raster: Raster { pixels: 31, theta_max: 80f64.to_radians() },
                eps,
                mode: WorkingMode::HOME,
                mechanism: rotacc::mechanism::Mechanism::new(robot.clone()),
            };
            let slice = sweep_slice(&params, sigma, &Certified::default(), &|_| {});
            let axis = SymmetryAxis::new(robot.axis_platform).unwrap();
            let closure = dk::Closure::of(&robot);
            let (mut certified, mut closest, mut next_to_open) = (0, f64::INFINITY, 0);
            let p = slice.raster.pixels;
            let open = |i: usize| match &slice.pixels[i] {
                Pixel::Valid(m) => m.status != Some(Status::Certified),
                Pixel::Singular => true,
                _ => false,
            };
            for (index, pixel) in slice.pixels.iter().enumerate() {
                let Pixel::Valid(m) = pixel else { continue };
                if m.status != Some(Status::Certified) {
                    continue;
                }
                certified += 1;
                let (col, row) = (index % p, index / p);
                let neighbours = [(0, 1), (2, 1), (1, 0), (1, 2)]
                    .iter()
                    .filter_map(|&(dc, dr)| Some((col + dc).checked_sub(1)? + ((row + dr).checked_sub(1)?) * p))
                    .filter(|&i| i < slice.pixels.len());
                next_to_open += usize::from(neighbours.into_iter().any(open));
                let (alpha_up, beta_up) = (m.alpha.upper.unwrap(), m.beta.upper.unwrap());
                assert!(alpha_up <= m.alpha.value * (1.0 + 1e-4) && beta_up <= m.beta.value * (1.0 + 1e-4));
                let r0 = robot.orientation_from_tt(slice.tt_at(index).unwrap());
                let q0 = ik::inverse_kinematics(&robot, &r0, WorkingMode::HOME).unwrap();
                let grid = (0..343usize).map(|k| [k % 7, k / 7 % 7, k / 49].map(|t| -eps + 2.0 * eps * t as f64 / 6.0));
                let random: Vec<[f64; 3]> =
                    (0..100).map(|_| std::array::from_fn(|_| rng.random_range(-eps..=eps))).collect();
                for d in grid.chain(random) {
                    let q = [q0[0] + d[0], q0[1] + d[1], q0[2] + d[2]];
                    // Newton's solution to its tolerance, then one more step, which leaves it exact
                    // to rounding as the sweep's samples are (next to the singular curves the
                    // tolerance alone leaves it 1e-13 rad off).
                    let r = dk::newton(&robot, &q, &r0).unwrap();
                    let r = closure.step(&robot.intermediate_axes(&q), &r, None);
                    // Newton's solution from the nominal, checked against the branch followed in
                    // 64 steps from it where it lands far (next to the singularities, where the
                    // certified method now settles pixels of large gain).
                    if rotacc::robot::angle_between(&(r * Vector3::x()), &(r0 * Vector3::x())) >= 0.1 {
                        let mut branch = r0;
                        for k in 1..=64 {
                            let q = std::array::from_fn(|j| q0[j] + d[j] * k as f64 / 64.0);
                            branch = dk::newton(&robot, &q, &branch).unwrap();
                        }
                        let apart = rotacc::robot::angle_between(&(r * Vector3::x()), &(branch * Vector3::x()));
                        assert!(apart < 1e-9, "{}: Newton's solution {apart} off the branch", robot.name);
                    }
                    let pair = axis.error_pair(&r0, &r);
                    // Two solutions exact to rounding differ by the rounding times the DK's
                    // condition, in the hundreds next to the curves C_i-: by up to 1.1e-14 rad there.
                    let limit = |up: f64| up * (1.0 + 1e-12) + 1e-13;
                    assert!(
                        pair.alpha <= limit(alpha_up),
                        "{}: alpha {} above {alpha_up} at {d:?}",
                        robot.name,
                        pair.alpha
                    );
                    assert!(pair.beta <= limit(beta_up), "{}: beta {} above {beta_up} at {d:?}", robot.name, pair.beta);
                    closest = closest.min((alpha_up - pair.alpha) / alpha_up);
                }
            }
            assert!(certified >= least, "{} at {eps_deg} deg: {certified} certified pixels", robot.name);
            if robot.name == "my-wrist" {
                assert!(next_to_open > 10, "{}: only {next_to_open} certified pixels next to open ones", robot.name);
            }
            assert!(closest < 1e-4, "{}: no sample within the tolerance of its bound: {closest:e}", robot.name);
        }
        assert_eq!(rotacc::sweep::certified::contradictions(), 0, "a sample above a proven bound");
    }
}

#[test]
fn another_robots_certified_slices_are_bitwise_identical_for_one_and_two_threads() {
    use rotacc::sweep::{Certified, Raster, SweepParams, sweep_slice};
    let params = SweepParams {
        sigmas_deg: vec![30],
        raster: Raster { pixels: 25, theta_max: 80f64.to_radians() },
        eps: 0.3f64.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(presets::preset("orbita3d").unwrap()),
    };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| sweep_slice(&params, 30, &Certified::default(), &|_| {}))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one, two);
    let bits = |s: &rotacc::sweep::Slice| s.alpha_max_deg().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
}

#[test]
// The example's values as printed, 0.70711 among them.
#[allow(clippy::approx_constant)]
fn bai_2009_has_the_eight_solutions_of_its_example() {
    // The numerical example of Bai, Hansen & Angeles (2009): at q = 0 the eight assembly modes,
    // each given by its platform axes (v1, v2, v3) in the base frame to about 5 digits and a
    // label R or L per leg. Every one is one of the DK's solutions, each solution is matched
    // once, and the labels are the working modes' signs, leg by leg, through one fixed map.
    let robot = presets::preset("bai-2009").unwrap();
    let example: [(&str, [[f64; 3]; 3]); 8] = [
        ("RLR", [[-0.6494, -0.5377, -0.5377], [0.28874, -0.73259, 0.61635], [0.76948, -0.06107, -0.63575]]),
        ("RRR", [[-0.70711, 0.5, 0.5], [0.78656, 0.36233, 0.50003], [-0.079461, -0.86235, 0.49999]]),
        ("RLL", [[-0.4901, 0.61635, 0.61635], [-0.79038, -0.29356, -0.53772], [0.33185, 0.69686, -0.6358]]),
        ("LRR", [[0.4901, 0.61635, 0.61635], [-0.33183, 0.69686, -0.6358], [0.79038, -0.29356, -0.53772]]),
        ("RRL", [[-0.43757, -0.6358, -0.6358], [-0.14094, 0.83129, -0.53769], [-0.77886, 0.11627, 0.61633]]),
        ("LRL", [[0.43758, -0.6358, -0.6358], [0.77885, 0.11627, 0.61633], [0.1409, 0.83127, -0.53771]]),
        ("LLR", [[0.64949, -0.53765, -0.53765], [-0.76941, -0.06112, -0.6358], [-0.28873, -0.73261, 0.61633]]),
        ("LLL", [[0.7071, 0.5, 0.5], [0.079402, -0.86236, 0.50008], [-0.78658, 0.36239, 0.49997]]),
    ];
    let solutions = dk::assembly_modes(&robot, &[0.0; 3]).unwrap();
    assert_eq!(solutions.len(), 8);
    let mut matched = [false; 8];
    let mut letter_sign: [Option<(char, f64)>; 3] = [None; 3];
    for (label, v) in example {
        let gap = |s: &rotacc::robot::AssemblyMode| {
            let axes = robot.platform_axes(&s.rotation);
            (0..3)
                .flat_map(|i| (0..3).map(move |k| (i, k)))
                .map(|(i, k)| (axes[i][k] - v[i][k]).abs())
                .fold(0.0, f64::max)
        };
        let (k, best) = solutions.iter().map(gap).enumerate().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert!(best < 2e-4, "{label}: no solution within {best:e}");
        assert!(!matched[k], "{label}: a solution matched twice");
        matched[k] = true;
        let mode = solutions[k].mode.expect("every example solution is regular");
        for (leg, letter) in label.chars().enumerate() {
            let sign = mode.signs()[leg] * if letter == 'R' { 1.0 } else { -1.0 };
            let seen = letter_sign[leg].get_or_insert((letter, sign));
            assert_eq!(seen.1, sign, "{label}: leg {leg}'s R and L are not one sign each");
        }
    }
}

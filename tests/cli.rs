//! The command line, run as a user would: `rotacc pose`, `rotacc sweep --summary` and
//! `--export` (read back with the `parquet` crate), bad input (exit status 2, one line on
//! stderr, nothing written). How outputs fail and are interrupted: tests/outputs.rs.

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;

fn rotacc() -> Command {
    Command::cargo_bin("rotacc").unwrap()
}

fn pose_json(args: &[&str]) -> Value {
    let out = rotacc().arg("pose").args(args).arg("--json").assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "exactly one JSON object: {text}");
    serde_json::from_str(&text).unwrap()
}

#[test]
fn pose_json_has_the_documented_fields() {
    let v = pose_json(&["--tt=-30,40,20"]);
    assert_eq!(v["tt_deg"], serde_json::json!([-30.0, 40.0, 20.0]));
    assert_eq!(v["rotation"].as_array().unwrap().len(), 3);
    let modes = v["working_modes"].as_array().unwrap();
    assert_eq!(modes.len(), 8);
    for m in modes {
        let q = m["joints_deg"].as_array().unwrap();
        assert!(q.iter().all(|x| {
            let x = x.as_f64().unwrap();
            x > -180.0 && x <= 180.0
        }));
    }
    let labels: Vec<&str> = modes.iter().map(|m| m["mode"].as_str().unwrap()).collect();
    assert!(labels.contains(&"+++") && labels.contains(&"-+-"));
    let asm = v["assembly_modes"].as_array().unwrap();
    assert_eq!(asm.len(), 4);
    // One of the four is the pose itself, in the requested mode.
    let own = asm.iter().find(|a| a["mode"] == "+++").unwrap();
    let tt: Vec<f64> = own["tt_deg"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((tt[0] + 30.0).abs() < 1e-9 && (tt[1] - 40.0).abs() < 1e-9 && (tt[2] - 20.0).abs() < 1e-9, "{tt:?}");
    let s = &v["singularity"];
    assert!(s["det_a"].as_f64().unwrap().abs() > 1e-3 && s["min_leg_sine"].as_f64().unwrap() > 1e-3);
    // The separate-argument form gives the same answer.
    assert_eq!(pose_json(&["--tt", "-30,40,20"]), v);
}

#[test]
fn home_pose_is_q_zero_in_mode_plus() {
    let v = pose_json(&["--tt", "0,0,60"]);
    let home = v["working_modes"].as_array().unwrap().iter().find(|m| m["mode"] == "+++").unwrap();
    for q in home["joints_deg"].as_array().unwrap() {
        assert!(q.as_f64().unwrap().abs() < 1e-12);
    }
}

#[test]
fn pose_text_report() {
    let out =
        rotacc().args(["pose", "--tt", "10,20,30", "--mode", "+-+"]).assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("inverse kinematics") && text.contains("<- this pose") && text.contains("det A"));
}

/// Asserts exit status 2, one line on stderr holding `needle`, nothing on stdout; the line.
fn assert_usage_error(args: &[&str], needle: &str) -> String {
    let out = rotacc().args(args).assert().code(2).get_output().clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line for {args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(out.stdout.is_empty());
    err
}

#[test]
fn bad_pose_input_exits_2_with_one_line() {
    assert_usage_error(&["pose", "--tt", "1,2"], "three numbers");
    assert_usage_error(&["pose", "--tt", "1,200,3"], "theta must be in [0, 180]");
    assert_usage_error(&["pose", "--tt", "a,2,3"], "not a number");
    assert_usage_error(&["pose", "--tt", "1,2,3", "--mode", "+x+"], "invalid working mode");
    assert_usage_error(&["pose", "--tt", "1,nan,3"], "finite");
}

#[test]
fn bad_sweep_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.rrd");
    let sum = dir.path().join("x.json");
    let base = ["sweep", "-o", out.to_str().unwrap(), "--summary", sum.to_str().unwrap()];
    for (extra, needle) in [
        (vec!["--eps", "0"], "eps"),
        (vec!["--eps", "-1"], "eps"),
        (vec!["--eps", "inf"], "eps"),
        (vec!["--samples", "1"], "samples"),
        (vec!["--pixels", "100"], "odd"),
        (vec!["--pixels", "1"], "pixels"),
        (vec!["--pixels", "100001"], "pixels"),
        (vec!["--theta-max", "180"], "theta-max"),
        (vec!["--theta-max", "0"], "theta-max"),
        (vec!["--sigma", ""], "empty"),
        (vec!["--sigma", "0:0:10"], "never reaches"),
        (vec!["--sigma", "0,x"], "not a number"),
        (vec!["--sigma", "0.5"], "whole number of degrees"),
        (vec!["--sigma", "1,1"], "repeats"),
        (vec!["--mode", "++"], "invalid working mode"),
        (vec!["--method", "magic"], "magic"),
    ] {
        let args: Vec<&str> = base.iter().copied().chain(extra.iter().copied()).collect();
        assert_usage_error(&args, needle);
    }
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "something was written");
}

fn summary(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn sweep_summary_has_the_documented_schema() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    rotacc()
        .args([
            "sweep",
            "--no-file",
            "--quiet",
            "--sigma=-30,0,120",
            "--pixels",
            "21",
            "--method",
            "grid",
            "--samples",
            "3",
        ])
        .args(["--summary", sum.to_str().unwrap()])
        .assert()
        .success();
    let v = summary(&sum);
    assert_eq!(v["parameters"]["sigma_deg"], serde_json::json!([-30, 0, 120]));
    assert_eq!(v["parameters"]["samples"], 3);
    let slices = v["slices"].as_array().unwrap();
    assert_eq!(slices.len(), 3);
    for s in slices {
        for key in ["alpha_max_deg", "beta_max_deg"] {
            for stat in ["max", "mean", "median"] {
                assert!(s[key][stat].as_f64().unwrap() > 0.0, "{key}.{stat}");
            }
            assert!(s[key]["max"].as_f64() >= s[key]["median"].as_f64());
        }
        for key in ["worst_alpha", "worst_beta"] {
            assert_eq!(s[key]["tt_deg"].as_array().unwrap().len(), 3);
            assert_eq!(s[key]["joint_offsets_deg"].as_array().unwrap().len(), 3);
            assert_eq!(
                s[key]["value_deg"],
                s[if key == "worst_alpha" { "alpha_max_deg" } else { "beta_max_deg" }]["max"]
            );
        }
        let px = &s["pixels"];
        let total: u64 = ["valid", "outside", "singular"].iter().map(|k| px[k].as_u64().unwrap()).sum();
        assert_eq!(total, 21 * 21);
        for m in ["alpha", "beta"] {
            let n: u64 = ["corner", "edge", "face", "inside"].iter().map(|k| s["argmax"][m][k].as_u64().unwrap()).sum();
            assert_eq!(n, px["valid"].as_u64().unwrap());
        }
        assert!(s["wall_s"].as_f64().unwrap() >= 0.0);
    }
    assert_eq!(slices[2]["sigma_deg"], 120.0);
    // A sampling method proves nothing: its worst pixels carry no status of their own.
    for key in ["status", "upper_deg", "witness_deg"] {
        assert!(slices[0]["worst_alpha"].get(key).is_none(), "{key}");
    }
    for key in ["worst_certified", "worst_singular_in_box", "gap"] {
        assert!(slices[0].get(key).is_none(), "{key}");
    }
    for key in ["certified", "singular_in_box", "unresolved"] {
        assert!(slices[0]["pixels"].get(key).is_none(), "{key}");
    }
    assert_eq!(v["parameters"]["compare"], false);
}

/// Runs a quiet sweep with `args` and `--summary`; its summary.
fn sweep_summary(args: &[&str]) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    rotacc().args(["sweep", "--quiet"]).args(args).args(["--summary", sum.to_str().unwrap()]).assert().success();
    summary(&sum)
}

#[test]
fn torsions_are_written_as_the_whole_numbers_they_are() {
    // sigma = 30 deg, through radians and back, is 29.999999999999996.
    let v = sweep_summary(&["--no-file", "--sigma", "30", "--pixels", "11", "--method", "corners"]);
    let s = &v["slices"][0];
    assert!(s["sigma_deg"].is_i64() && s["sigma_deg"] == 30, "{}", s["sigma_deg"]);
    for key in ["worst_alpha", "worst_beta"] {
        let sigma = &s[key]["tt_deg"][2];
        assert!(sigma.is_i64() && *sigma == 30, "{key}: {sigma}");
    }
}

#[test]
fn headline_figures_carry_their_status() {
    let tol = 1e-4;
    // At eps = 3 deg and a budget of 16 regions the worst pixel of the 21 x 21 map of
    // sigma = 0 is unresolved; at the default eps every pixel of sigma = 30 is certified.
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str], name: &str| {
        let sum = dir.path().join(name);
        let mut all = vec!["--no-file", "--pixels", "21", "--summary", sum.to_str().unwrap()];
        all.extend_from_slice(args);
        let out = rotacc().args(&all).assert().success().get_output().stdout.clone();
        (summary(&sum), String::from_utf8(out).unwrap())
    };
    let ((open, open_report), (closed, closed_report)) =
        (run(&["--eps", "3", "--sigma", "0", "--budget", "16"], "open.json"), run(&["--sigma", "30"], "closed.json"));
    let (open, closed) = (&open["slices"][0], &closed["slices"][0]);
    for key in ["alpha", "beta"] {
        let (worst, best_proven) = (&open[format!("worst_{key}")], &open["worst_certified"][key]);
        assert_eq!(worst["status"], "unresolved", "{key}");
        assert!(worst.get("upper_deg").is_some(), "{key}: an unbounded pixel's bound is null, not absent");
        assert_eq!(best_proven["status"], "certified");
        let (value, proven) = (worst["value_deg"].as_f64().unwrap(), best_proven["value_deg"].as_f64().unwrap());
        assert!(proven < value, "{key}: {proven} against {value}");
        let upper = best_proven["upper_deg"].as_f64().unwrap();
        assert!(upper >= proven && upper <= proven * (1.0 + tol) * (1.0 + 1e-12), "{key}: {upper} {proven}");
        let worst = &closed[format!("worst_{key}")];
        assert_eq!(worst["status"], "certified", "{key}");
        assert_eq!(closed["worst_certified"][key], *worst, "{key}: the worst pixel is the worst certified one");
    }
    let line = |report: &str, prefix: &str| report.lines().find(|l| l.starts_with(prefix)).unwrap().to_owned();
    assert!(open_report.contains("max certified: proven to within --tol"), "no legend: {open_report}");
    let proven = open["worst_certified"]["alpha"]["value_deg"].as_f64().unwrap();
    let first = line(&open_report, "σ =    0°");
    assert!(first.contains(&format!("unresolved (certified max {proven:.4}°)")), "{first}");
    let second = line(&closed_report, "σ =   30°");
    assert!(second.contains("α_max: max 0.2371° certified"), "{second}");
}

#[test]
fn the_summary_holds_the_comparison_and_the_modes_without_a_recording() {
    let v = sweep_summary(&["--no-file", "--sigma", "0", "--pixels", "11", "--compare", "--mode", "all"]);
    assert_eq!(v["parameters"]["compare"], true);
    let s = &v["slices"][0];
    let c = &s["compare"];
    let compared = c["pixels"].as_u64().unwrap();
    assert!(compared > 0 && compared <= s["pixels"]["valid"].as_u64().unwrap());
    for conv in ["zyx", "zyz"] {
        let angles = c["euler"][conv].as_array().unwrap();
        assert_eq!(angles.len(), 3, "{conv}");
        for a in angles {
            for frame in ["robot_base", "tt_base"] {
                assert!(a["max_deg"][frame].as_f64().unwrap() > 0.0, "{conv} {frame}");
            }
            assert!(a["largest_change"].as_f64().unwrap() >= 0.0 && a["pixels_changing"].is_u64());
        }
    }
    assert!(c["pair_change"].as_f64().unwrap() < 1e-6, "the pair does not depend on the frame");
    assert!(c["rotation_angle_max_deg"].as_f64().unwrap() > 0.0);
    assert!((0.0..=1.0).contains(&c["mean_tilt_share"].as_f64().unwrap()));
    let m = &s["modes"];
    assert!(m["largest_difference"].as_f64().unwrap() < 1e-5, "the modes' maps are one map");
    let sym = &m["symmetry"];
    assert!(sym["poses"].as_u64().unwrap() > 0);
    for key in ["turned", "across_modes", "mirror", "mirror_slice"] {
        assert!(sym[key].as_f64().unwrap() >= 0.0, "{key}");
    }
}

#[test]
fn the_default_method_is_certified() {
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    rotacc()
        .args(["--no-file", "--quiet", "--sigma", "0", "--pixels", "21", "--summary", sum.to_str().unwrap()])
        .assert()
        .success();
    let v = summary(&sum);
    assert_eq!(v["parameters"]["method"], "certified");
    assert_eq!(v["parameters"]["tol"], 1e-4);
    assert_eq!(v["parameters"]["budget"], 65536);
    assert!(v["parameters"]["samples"].is_null());
    let s = &v["slices"][0];
    // Every valid pixel has one of the three statuses; a few next to the singular crosses
    // stay unresolved.
    let n = |k: &str| s["pixels"][k].as_u64().unwrap();
    assert_eq!(n("certified") + n("singular_in_box") + n("unresolved"), n("valid"));
    assert!(n("unresolved") < n("valid") / 20 && n("certified") > n("valid") / 2, "{}", s["pixels"]);
}

#[test]
fn a_failed_run_leaves_earlier_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.rrd");
    std::fs::write(&out, b"earlier").unwrap();
    // The summary's or the export's directory does not exist: the run fails before writing anything.
    let bad = dir.path().join("missing").join("s.json");
    for output in ["--summary", "--export"] {
        rotacc()
            .args(["-q", "--pixels", "5", "--sigma", "0", "-o", out.to_str().unwrap(), output, bad.to_str().unwrap()])
            .assert()
            .failure();
        assert_eq!(std::fs::read(&out).unwrap(), b"earlier");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left behind");
    }
}

#[test]
fn pose_reduces_huge_angles_exactly_in_degrees() {
    let without_tt = |mut v: Value| {
        v.as_object_mut().unwrap().remove("tt_deg");
        v
    };
    let reduced = without_tt(pose_json(&["--tt=280,90,280"]));
    assert_eq!(without_tt(pose_json(&["--tt=1e17,90,1e17"])), reduced);
    assert_eq!(without_tt(pose_json(&["--tt=-80,90,-80"])), reduced);
    assert_eq!(without_tt(pose_json(&["--tt=-1e17,90,-1e17"])), without_tt(pose_json(&["--tt=80,90,80"])));
    // The angles are stated as given.
    assert_eq!(pose_json(&["--tt=1e17,90,1e17"])["tt_deg"], serde_json::json!([1e17, 90.0, 1e17]));
}

#[test]
fn clap_errors_keep_their_whole_message_on_one_line() {
    for (args, needle) in [
        (vec!["pose"], "not provided: --tt <PHI,THETA,SIGMA>"),
        (vec!["--method", "GRID"], "[possible values: grid, corners, certified]"),
        (vec!["--sigm", "0"], "tip: a similar argument exists: '--sigma'"),
        (vec!["swep"], "tip: a similar subcommand exists: 'sweep'"),
        // A value holding line breaks still gives one line.
        (vec!["--method", "a\n\nb\r\nc"], r"invalid value 'a\n\nb\r\nc' for '--method <METHOD>' [possible values"),
    ] {
        let err = assert_usage_error(&args, needle);
        assert!(!err.contains("Usage: rotacc") && !err.contains("try '--help'"), "{args:?}: {err}");
    }
}

#[test]
fn numeric_options_give_their_range_error_for_negative_values() {
    for (option, needle) in [
        ("--tol", "tol must be in [1e-12, 1], got -1"),
        ("--budget", "-1 is not in 1..=1000000"),
        ("--samples", "samples must be in [2, 501], got -1"),
        ("--pixels", "pixels must be odd and in [3, 2001], got -1"),
        ("--threads", "-1 is not in 1..=1024"),
        ("--eps", "eps must be in [0.001, 10] degrees"),
        ("--theta-max", "theta-max must be in (0, 180) degrees, got -1"),
        ("--color-max", "must be positive, got -1"),
    ] {
        assert_usage_error(&[option, "-1"], needle);
    }
}

#[test]
fn limits_are_named_and_numbers_quoted_as_given() {
    assert_usage_error(&["--sigma", "1e7"], "torsion 1e7 is outside [-1000000, 1000000] degrees");
    assert_usage_error(&["--sigma", "0:1:1e7"], "torsion 1e7 is outside [-1000000, 1000000] degrees");
    assert_usage_error(&["--sigma", "1e-300"], "torsion 1e-300 is not a whole number of degrees");
    assert_usage_error(&["--sigma", "0:1:721"], "has 722 slices, more than 721");
    assert_usage_error(&["--pixels", "2.5"], "pixels 2.5 is not a whole number");
    // Every one of these is out of range, so nothing runs; the message quotes the text.
    for option in ["--sigma", "--eps", "--pixels", "--samples", "--tol"] {
        for value in ["1e-300", "1e300", "-1e300"] {
            let out = rotacc().args([option, value]).assert().code(2).get_output().clone();
            let err = String::from_utf8(out.stderr).unwrap();
            assert!(err.len() < 200 && err.contains(value), "{option} {value}: {err}");
        }
    }
    assert_usage_error(&["pose", "--tt", "0,1e300,0"], "theta must be in [0, 180] degrees, got 1e300");
}

#[test]
fn no_file_without_anywhere_for_the_results_is_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--no-file", "-o", "x.rrd"], "'--no-file' cannot be used with '--output <FILE.rrd>'"),
        (vec!["sweep", "--no-file", "--output=x.rrd", "--stdout"], "cannot be used with"),
        (vec!["--no-file"], "--no-file leaves the results nowhere"),
        (vec!["sweep", "--no-file", "-q", "--pixels", "3"], "--no-file leaves the results nowhere"),
    ] {
        let out = rotacc().current_dir(dir.path()).args(&args).assert().code(2).get_output().clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle) && out.stdout.is_empty(), "{args:?}: {err}");
    }
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "something was written");
    // With a stream it runs, and writes nothing but the stream.
    let out = rotacc()
        .current_dir(dir.path())
        .args(["--no-file", "--stdout", "-q", "--sigma", "0", "--pixels", "3", "--method", "corners"])
        .assert()
        .success()
        .get_output()
        .clone();
    assert!(!out.stdout.is_empty());
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "a file was written");
}

/// Random argument lists, options and values chosen to provoke the edge cases: parsing never
/// panics, every error renders as one line, and every accepted sweep is configured and every
/// accepted pose reported without a panic (nothing is swept).
#[test]
fn random_argument_lists_never_panic_and_errors_are_one_line() {
    use rand::{Rng, SeedableRng};
    use rotacc::cli::{Cli, Command, one_line};
    const OPTIONS: &[&str] = &[
        "sweep",
        "pose",
        "--sigma",
        "--theta-max",
        "--pixels",
        "--eps",
        "--samples",
        "--method",
        "--tol",
        "--budget",
        "--mode",
        "--compare",
        "--threads",
        "--summary",
        "-o",
        "--no-file",
        "--spawn",
        "--connect",
        "--stdout",
        "--recording-id",
        "--color-max",
        "-q",
        "--tt",
        "--json",
        "--help",
        "--sigm",
        "robot",
        "show",
        "list",
        "--robot",
    ];
    const VALUES: &[&str] = &[
        "-1",
        "0",
        "-0",
        "1",
        "2",
        "3",
        "181",
        "2001",
        "2003",
        "0.5",
        "1e-300",
        "1e300",
        "-1e300",
        "5e-324",
        "nan",
        "-inf",
        "0:30:120",
        "0:0:0",
        "120:-30:0",
        "-1000000:1:-999281",
        "1,1",
        "-30,40,20",
        "1e17,90,1e17",
        "0,180,0",
        "+++",
        "all",
        "++",
        "-+-",
        "grid",
        "GRID",
        "agile-eye",
        "orbita3d",
        "corners",
        "",
        " ",
        "\n",
        "a\n\nb",
        "é",
        "0.001",
        "10",
        "1e6",
        "x.rrd",
        "s.json",
    ];
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    for _ in 0..3000 {
        let mut args = vec!["rotacc".to_owned()];
        for _ in 0..rng.random_range(1..=7) {
            let (option, value) =
                (OPTIONS[rng.random_range(0..OPTIONS.len())], VALUES[rng.random_range(0..VALUES.len())]);
            match rng.random_range(0..4) {
                0 => args.push(option.into()),
                1 => args.push(value.into()),
                2 => args.push(format!("{option}={value}")),
                _ => args.extend([option.into(), value.into()]),
            }
        }
        let checked = std::panic::catch_unwind(|| match Cli::try_parse_checked_from(&args) {
            Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => {}
            Err(e) => {
                let line = one_line(e);
                assert!(!line.contains(['\n', '\r']), "{args:?}: {line}");
            }
            Ok(cli) => match &cli.command {
                Some(Command::Pose(p)) => {
                    if let Ok(robot) = rotacc::input::load_robot(&p.robot) {
                        let report =
                            rotacc::pose::PoseReport::new(&rotacc::mechanism::Mechanism::new(robot), p.tt, p.mode);
                        let _ = (report.to_text(), serde_json::to_string(&report).unwrap());
                    }
                }
                Some(Command::Robot(r)) => {
                    if let rotacc::cli::RobotCommand::Show(show) = &r.command
                        && let Ok(robot) = rotacc::input::load_robot(&show.robot)
                    {
                        drop(rotacc::robot::report::RobotReport::new(&robot).to_text());
                    }
                }
                Some(Command::Sweep(s)) => drop(rotacc::options::SweepOptions::from_cli_arguments(s)),
                Some(Command::Measure(m)) => drop(rotacc::measure::MeasureOptions::from_cli_arguments(m)),
                None => drop(rotacc::options::SweepOptions::from_cli_arguments(&cli.sweep)),
            },
        });
        assert!(checked.is_ok(), "panic for {args:?}");
    }
}

#[test]
fn eps_is_accepted_from_its_lower_limit_and_refused_below() {
    use rotacc::cli::EPS_MIN_DEG;
    let below = f64::from_bits(EPS_MIN_DEG.to_bits() - 1);
    for value in [format!("{below:e}"), "1e-20".into(), "5e-324".into(), "0".into()] {
        assert_usage_error(&["--eps", &value], "eps must be in [0.001, 10] degrees");
    }
    let dir = tempfile::tempdir().unwrap();
    let sum = dir.path().join("s.json");
    rotacc()
        .args(["--no-file", "-q", "--sigma", "0", "--pixels", "5", "--eps", &format!("{EPS_MIN_DEG:e}")])
        .args(["--summary", sum.to_str().unwrap()])
        .assert()
        .success();
    assert_eq!(summary(&sum)["parameters"]["eps_deg"], EPS_MIN_DEG);
}

/// The maxima of one slice at `eps_deg` on a 21 x 21 raster of the default disc.
fn slice_at(eps_deg: f64, sigma_deg: i64, method: &dyn rotacc::sweep::Maximizer) -> Vec<rotacc::sweep::Pixel> {
    use rotacc::sweep::{Raster, SweepParams, sweep_slice};
    let params = SweepParams {
        sigmas_deg: vec![sigma_deg],
        raster: Raster { pixels: 21, theta_max: 90f64.to_radians() },
        eps: eps_deg.to_radians(),
        mode: rotacc::robot::WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    };
    sweep_slice(&params, sigma_deg, method, &|_| {}).pixels
}

/// At the smallest eps accepted the results are accurate: the certified upper bounds are
/// never below sampled values (at 1e-6 deg they are, at a few pixels per slice), and the
/// amplification max / eps matches that at eps = 1e-6 deg, where rounding is small, to within
/// its genuine change with eps (at most 0.71 eps_deg relative, measured at sigma = 0 and 60
/// deg; rounding adds about 1.5e-14 deg / eps, more than that bound below 1e-7 deg).
#[test]
fn at_the_lower_eps_limit_bounds_hold_and_the_amplification_is_accurate() {
    use rotacc::cli::EPS_MIN_DEG;
    use rotacc::sweep::{Certified, Corners, Grid, Pixel};
    let certified = Certified { tol: 1e-4, budget: 256 };
    for sigma in [0, 60, 120] {
        let bounds = slice_at(EPS_MIN_DEG, sigma, &certified);
        let samples = slice_at(EPS_MIN_DEG, sigma, &Grid { samples: 7 });
        for (i, (b, s)) in bounds.iter().zip(&samples).enumerate() {
            if let (Pixel::Valid(b), Pixel::Valid(s)) = (b, s)
                && b.is_certified()
            {
                assert!(s.alpha.value <= b.alpha.upper.unwrap(), "sigma {sigma} pixel {i}: alpha above its bound");
                assert!(s.beta.value <= b.beta.upper.unwrap(), "sigma {sigma} pixel {i}: beta above its bound");
            }
        }
    }
    let (reference_deg, slope) = (1e-6, 1.0);
    for sigma in [0, 60] {
        let at_limit = slice_at(EPS_MIN_DEG, sigma, &Corners);
        let reference = slice_at(reference_deg, sigma, &Corners);
        let mut compared = 0;
        for (a, r) in at_limit.iter().zip(&reference) {
            if let (Pixel::Valid(a), Pixel::Valid(r)) = (a, r) {
                for (x, y) in [(a.alpha.value, r.alpha.value), (a.beta.value, r.beta.value)] {
                    let (x, y) = (x / EPS_MIN_DEG.to_radians(), y / reference_deg.to_radians());
                    assert!(((x - y) / y).abs() <= slope * EPS_MIN_DEG, "sigma {sigma}: amplification {x} against {y}");
                }
                compared += 1;
            }
        }
        assert!(compared > 300, "{compared} pixels compared");
    }
}

#[test]
fn the_readme_names_every_key_of_the_summary() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme.split("### The summary").nth(1).unwrap().split("\n### ").next().unwrap();
    let words: std::collections::BTreeSet<&str> =
        section.split(|c: char| !(c.is_alphanumeric() || c == '_')).filter(|w| !w.is_empty()).collect();
    fn keys(v: &Value, out: &mut std::collections::BTreeSet<String>) {
        match v {
            Value::Object(m) => m.iter().for_each(|(k, v)| {
                out.insert(k.clone());
                keys(v, out)
            }),
            Value::Array(a) => a.iter().for_each(|v| keys(v, out)),
            _ => {}
        }
    }
    let mut written = std::collections::BTreeSet::new();
    keys(&sweep_summary(&["--no-file", "--sigma", "0", "--pixels", "11", "--compare", "--mode", "all"]), &mut written);
    keys(&sweep_summary(&["--no-file", "--sigma", "0", "--pixels", "5", "--method", "grid"]), &mut written);
    let missing: Vec<&String> = written.iter().filter(|k| !words.contains(k.as_str())).collect();
    assert!(missing.is_empty(), "summary keys the README does not name: {missing:?}");
    assert!(section.contains("`row * P + col`"), "the pixel index is documented");
}

/// A Parquet file's record batches and its schema's metadata, read with the `parquet` crate.
struct Table {
    schema: arrow_schema::SchemaRef,
    batches: Vec<arrow_array::RecordBatch>,
}

impl Table {
    fn read(path: &Path) -> Self {
        let file = std::fs::File::open(path).unwrap();
        let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
        let schema = builder.schema().clone();
        let reader = builder.build().unwrap();
        Table { schema, batches: reader.map(Result::unwrap).collect() }
    }

    fn column<T>(&self, name: &str, f: impl Fn(&dyn arrow_array::Array) -> Vec<T>) -> Vec<T> {
        self.batches
            .iter()
            .flat_map(|b| f(b.column_by_name(name).unwrap_or_else(|| panic!("no column {name}"))))
            .collect()
    }

    fn f64s(&self, name: &str) -> Vec<Option<f64>> {
        use arrow_array::cast::AsArray;
        self.column(name, |a| a.as_primitive::<arrow_array::types::Float64Type>().iter().collect())
    }

    fn i64s(&self, name: &str) -> Vec<i64> {
        use arrow_array::cast::AsArray;
        self.column(name, |a| a.as_primitive::<arrow_array::types::Int64Type>().iter().map(Option::unwrap).collect())
    }

    fn strings(&self, name: &str) -> Vec<Option<String>> {
        use arrow_array::cast::AsArray;
        self.column(name, |a| a.as_string::<i32>().iter().map(|s| s.map(str::to_owned)).collect())
    }
}

#[test]
fn the_export_holds_every_pixel_as_the_summary_counts_them() {
    let (p, sigmas) = (21usize, [0i64, 30]);
    let dir = tempfile::tempdir().unwrap();
    let (sum, table) = (dir.path().join("s.json"), dir.path().join("t.parquet"));
    rotacc()
        .args(["-q", "--no-file", "--sigma", "0,30", "--pixels", "21"])
        .args(["--summary", sum.to_str().unwrap(), "--export", table.to_str().unwrap()])
        .assert()
        .success();
    let (v, t) = (summary(&sum), Table::read(&table));
    let names: Vec<&str> = t.schema.fields().iter().map(|f| f.name().as_str()).collect();
    let documented: Vec<String> = rotacc::export::fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, documented);
    let parameters: Value = serde_json::from_str(&t.schema.metadata()[rotacc::export::PARAMETERS_KEY]).unwrap();
    assert_eq!(parameters, v["parameters"]);
    let (sigma, row, col, pixel) = (t.i64s("sigma_deg"), t.i64s("row"), t.i64s("col"), t.i64s("pixel"));
    assert_eq!(sigma.len(), sigmas.len() * p * p);
    let (status, alpha, upper) = (t.strings("status"), t.f64s("alpha_deg"), t.f64s("alpha_upper_deg"));
    let (phi, theta) = (t.f64s("phi_deg"), t.f64s("theta_deg"));
    for (k, (&s, slice)) in sigmas.iter().zip(v["slices"].as_array().unwrap()).enumerate() {
        let rows = k * p * p..(k + 1) * p * p;
        let count = |what: &str| rows.clone().filter(|&i| status[i].as_deref() == Some(what)).count() as u64;
        assert_eq!(count("outside"), slice["pixels"]["outside"].as_u64().unwrap());
        assert_eq!(count("singular"), slice["pixels"]["singular"].as_u64().unwrap());
        for what in ["certified", "singular_in_box", "unresolved"] {
            assert_eq!(count(what), slice["pixels"][what].as_u64().unwrap(), "{what}");
        }
        assert_eq!(
            count("certified") + count("singular_in_box") + count("unresolved"),
            slice["pixels"]["valid"].as_u64().unwrap()
        );
        for (j, i) in rows.clone().enumerate() {
            assert_eq!((sigma[i], pixel[i], row[i] * p as i64 + col[i]), (s, j as i64, j as i64), "row {i}");
            assert_eq!(
                alpha[i].is_some(),
                matches!(status[i].as_deref(), Some("certified" | "singular_in_box" | "unresolved"))
            );
            assert!(upper[i].is_none_or(|u| u >= alpha[i].unwrap()), "row {i}");
        }
        let max = rows.clone().filter_map(|i| alpha[i]).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max, slice["alpha_max_deg"]["max"].as_f64().unwrap(), "the summary's maximum, to the bit");
        let worst = &slice["worst_alpha"];
        let i = rows.start + worst["pixel"].as_u64().unwrap() as usize;
        // JSON has no infinity: a singular-in-box pixel's upper bound is null there.
        let finite_upper = upper[i].filter(|u| u.is_finite());
        assert_eq!((alpha[i], finite_upper), (worst["value_deg"].as_f64(), worst["upper_deg"].as_f64()));
        assert_eq!((phi[i], theta[i]), (worst["tt_deg"][0].as_f64(), worst["tt_deg"][1].as_f64()));
        assert_eq!(status[i].as_deref(), worst["status"].as_str());
        assert_eq!(t.strings("alpha_location")[i].as_deref(), worst["location"].as_str());
        let offset = |n: usize| t.f64s(&format!("alpha_offset{n}_deg"))[i];
        assert_eq!(
            [offset(1), offset(2), offset(3)].map(Option::unwrap),
            [0, 1, 2].map(|j| worst["joint_offsets_deg"][j].as_f64().unwrap())
        );
    }
}

#[test]
fn a_sampling_methods_export_has_no_upper_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("t.parquet");
    rotacc()
        .args(["-q", "--no-file", "--sigma", "60", "--pixels", "5", "--method", "corners"])
        .args(["--export", table.to_str().unwrap()])
        .assert()
        .success();
    let t = Table::read(&table);
    let status = t.strings("status");
    assert!(status.iter().all(|s| matches!(s.as_deref(), Some("sampled" | "outside"))), "{status:?}");
    assert!(t.f64s("beta_upper_deg").iter().all(Option::is_none));
    assert_eq!(t.i64s("pixel"), (0..25).collect::<Vec<i64>>());
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names, ["t.parquet"], "no temporary file left behind");
}

#[test]
fn the_readme_documents_the_export_schema_in_order() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let export = readme.split("### Parquet export").nth(1).expect("an export section");
    let table = export.split("\n\n").find(|p| p.starts_with("| column")).expect("the schema table");
    let documented: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| `"))
        .flat_map(|row| row.split('|').nth(1).unwrap().split('`').skip(1).step_by(2))
        .collect();
    let fields: Vec<String> = rotacc::export::fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(documented, fields, "the README's columns, in order");
}

#[test]
fn a_command_without_its_subcommand_and_a_viewer_not_found_get_one_line() {
    let out = Command::cargo_bin("rotacc").unwrap().arg("robot").assert().code(2).get_output().clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end(), "rotacc: robot needs a command: list or show (rotacc robot --help)");
    // No viewer on PATH: one line, not the SDK's installation advice.
    let out = Command::cargo_bin("rotacc")
        .unwrap()
        .args(["--spawn", "--no-file", "-q", "--pixels", "5", "--sigma", "0"])
        .env("PATH", "/nonexistent")
        .assert()
        .code(1)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.trim_end().lines().count() == 1 && err.contains("cannot start a Rerun viewer"), "{err}");
}

#[test]
fn the_help_states_the_ranges_and_the_columns_the_readme_gives() {
    let help = |args: &[&str]| {
        let out = Command::cargo_bin("rotacc").unwrap().args(args).assert().success().get_output().stdout.clone();
        String::from_utf8(out).unwrap().split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let sweep = help(&["--help"]);
    for needle in [
        "at most 721 slices",
        "within +-1000000",
        "in [1e-12, 1]",
        "per pixel and measure, 1 to 1000000",
        "Worker threads, 1 to 1024",
        "--compare and --mode all are for the Agile Eye alone",
    ] {
        assert!(sweep.contains(needle), "rotacc --help lacks {needle:?}");
    }
    let measure = help(&["measure", "--help"]);
    for needle in
        ["q1_deg,q2_deg,q3_deg", "nominal_qw", "nominal_phi_deg", "measured_r11", "measured_a", "xyz, xzy, yxz"]
    {
        assert!(measure.contains(needle), "rotacc measure --help lacks {needle:?}");
    }
}

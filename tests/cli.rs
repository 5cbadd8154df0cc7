//! The command line, run as a user would: `rotacc pose`, `rotacc sweep --summary`, bad
//! input (exit status 2, one line on stderr, nothing written). How outputs fail and are
//! interrupted: tests/outputs.rs.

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

fn assert_usage_error(args: &[&str], needle: &str) {
    let out = rotacc().args(args).assert().code(2).get_output().clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line for {args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(out.stdout.is_empty());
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
    assert_eq!(v["parameters"]["budget"], 256);
    assert!(v["parameters"]["samples"].is_null());
    let s = &v["slices"][0];
    // A few pixels next to the singular crosses are left uncertified, and counted.
    let (uncertified, valid) = (s["uncertified"].as_u64().unwrap(), s["pixels"]["valid"].as_u64().unwrap());
    assert!(uncertified < valid / 20, "{uncertified} of {valid}");
}

#[test]
fn a_failed_run_leaves_earlier_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.rrd");
    std::fs::write(&out, b"earlier").unwrap();
    // The summary's directory does not exist: the run fails before writing anything.
    let bad = dir.path().join("missing").join("s.json");
    rotacc()
        .args(["-q", "--pixels", "5", "--sigma", "0", "-o", out.to_str().unwrap(), "--summary", bad.to_str().unwrap()])
        .assert()
        .failure();
    assert_eq!(std::fs::read(&out).unwrap(), b"earlier");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left behind");
}

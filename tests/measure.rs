//! `rotacc measure` from the command line: the example file, bad inputs (one line, exit 2,
//! nothing written), a registration the poses cannot determine (exit 1).

use assert_cmd::Command;
use std::path::Path;

fn rotacc() -> Command {
    Command::cargo_bin("rotacc").unwrap()
}

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/measure_example.csv");

#[test]
fn the_example_is_measured_with_its_frames_registered() {
    let dir = tempfile::tempdir().unwrap();
    let (summary, rows) = (dir.path().join("s.json"), dir.path().join("rows.csv"));
    let out = rotacc()
        .args(["measure", EXAMPLE, "--euler", "intrinsic-zyx", "--register", "base+tool", "--summary"])
        .arg(&summary)
        .arg("--per-sample")
        .arg(&rows)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let report = String::from_utf8(out).unwrap();
    assert!(report.contains("24 samples, 8 poses") && report.contains("base+tool"), "{report}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    // The example's tracker is 30 deg from the base, its marker 5 deg from the tool; its true
    // errors are about 0.05 deg, its noise 0.002 deg.
    let x = v["registration"]["base_in_instrument"]["angle_deg"].as_f64().unwrap();
    let y = v["registration"]["marker_in_tool"]["angle_deg"].as_f64().unwrap();
    assert!((x - 30.0).abs() < 0.05 && (y - 5.0).abs() < 0.05, "{x} {y}");
    let alpha = v["alpha_deg"]["max"].as_f64().unwrap();
    assert!(alpha > 0.02 && alpha < 0.1, "{alpha}");
    assert_eq!(v["poses"].as_array().unwrap().len(), 8);
    assert_eq!((v["input"]["nominal"].as_str(), v["input"]["measured"].as_str()), (Some("quaternion"), Some("euler")));
    assert_eq!(v["parameters"]["euler"], "intrinsic-zyx");
    assert_eq!(v["poses"][0]["visits"], 3);
    assert!(v["poses"][0]["repeatability"]["tilt_deg"]["max"].as_f64().unwrap() < 0.02);
    let text = std::fs::read_to_string(&rows).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 25);
    assert!(lines[0].ends_with(",alpha_deg,beta_deg,angle_deg,flags") && lines[0].starts_with("pose,"), "{}", lines[0]);
    let cells: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(cells.len(), 12);
    let a: f64 = cells[8].parse().unwrap();
    assert!(a > 0.0 && a < 0.1);
}

/// `rotacc measure` on `text` with `extra` arguments: exit status 2, one line on stderr
/// containing `needle`, and neither output written (nor an existing one touched).
fn refused(text: &str, extra: &[&str], needle: &str, status: i32) {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("m.csv");
    std::fs::write(&input, text).unwrap();
    let (summary, rows) = (dir.path().join("s.json"), dir.path().join("rows.csv"));
    std::fs::write(&summary, "earlier").unwrap();
    let out = rotacc()
        .arg("measure")
        .arg(&input)
        .args(extra)
        .arg("--summary")
        .arg(&summary)
        .arg("--per-sample")
        .arg(&rows)
        .assert()
        .code(status)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{text:?}: {err}");
    assert!(err.contains(needle), "{text:?}: expected {needle:?} in {err}");
    assert_eq!(std::fs::read_to_string(&summary).unwrap(), "earlier");
    assert!(!Path::new(&rows).exists(), "{text:?}: the per-sample file was written");
    let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(leftovers, 2, "{text:?}: temporaries left behind");
}

const Q: &str = "pose,nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_qw,measured_qx,measured_qy,measured_qz\n";

#[test]
fn bad_inputs_get_one_line_naming_the_row_and_the_column_and_exit_2() {
    let ok = "p1,1,0,0,0,1,0,0,0\n";
    refused("", &[], "m.csv: empty", 2);
    refused("# nothing but a comment\n", &[], "empty", 2);
    refused(Q, &[], "no samples", 1);
    refused("pose,measured_qw,measured_qx,measured_qy,measured_qz\np,1,0,0,0\n", &[], "no nominal orientation", 2);
    refused("pose,nominal_qw,nominal_qx,nominal_qy,nominal_qz\np,1,0,0,0\n", &[], "no measured orientation", 2);
    refused(
        "nominal_qw,nominal_qx,nominal_qy,nominal_qz,nominal_phi_deg,nominal_theta_deg,nominal_sigma_deg,measured_a,measured_b,measured_c\n",
        &["--euler", "intrinsic-zyx"],
        "ambiguous nominal",
        2,
    );
    refused("nominal_qw,nominal_qx,nominal_qy,measured_a,measured_b,measured_c\n", &[], "without nominal_qz", 2);
    refused(
        &format!("{Q}{ok}p2,1,0,0,0,1,zero,0,0\n"),
        &[],
        "m.csv:3: column measured_qx: \"zero\" is not a number",
        2,
    );
    refused(&format!("{Q}{ok}p2,1,0,0,0,1,0,0\n"), &[], "m.csv:3: 8 cells", 2);
    refused(&format!("{Q}p1,1,0,0,0,1,0.05,0,0\n"), &[], "m.csv:2: column measured_qw: quaternion of norm 1.001249", 2);
    refused(&format!("{Q}p1,0.9,0,0,0,1,0,0,0\n"), &[], "m.csv:2: column nominal_qw: quaternion of norm", 2);
    let euler = "pose,nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_a,measured_b,measured_c\np,1,0,0,0,1,2,3\n";
    refused(euler, &[], "need --euler", 2);
    refused(euler, &["--euler", "zyx"], "unknown Euler convention", 2);
    refused(euler, &["--euler", "intrinsic-zzy"], "unknown Euler convention", 2);
    let matrix = "nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_r11,measured_r12,measured_r13,measured_r21,measured_r22,measured_r23,measured_r31,measured_r32,measured_r33\n";
    refused(&format!("{matrix}1,0,0,0,1,0,0,0,1,0,0,0,2\n"), &[], "not a rotation matrix", 2);
    refused(&format!("{matrix}1,0,0,0,1,0,0,0,1,0,0,0,-1\n"), &[], "a reflection", 2);
    let joints = "q1_deg,q2_deg,q3_deg,measured_qw,measured_qx,measured_qy,measured_qz\n0,0,0,1,0,0,0\n";
    refused(joints, &[], "need --robot", 2);
    refused(
        "nominal_phi_deg,nominal_theta_deg,nominal_sigma_deg,measured_qw,measured_qx,measured_qy,measured_qz\n0,0,0,1,0,0,0\n",
        &[],
        "need --robot",
        2,
    );
    refused(&format!("{Q}{ok}"), &["--axis", "0,0,0"], "has no direction", 2);
    // Poses turned about one axis only: the marker's offset about it is not determined.
    let one_axis: String = (0..6)
        .map(|k| {
            let t = 0.2 * k as f64;
            format!("p{k},{},0,0,{},{},0,0,{}\n", t.cos(), t.sin(), t.cos(), t.sin())
        })
        .collect();
    refused(&format!("{Q}{one_axis}"), &["--register", "base+tool"], "turn about one axis only", 1);
}

#[test]
fn an_output_over_the_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("m.csv");
    std::fs::write(&input, format!("{Q}p1,1,0,0,0,1,0,0,0\n")).unwrap();
    let out = rotacc().arg("measure").arg(&input).arg("--per-sample").arg(&input).assert().code(2).get_output().clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("the same file"));
    assert!(std::fs::read_to_string(&input).unwrap().starts_with("pose,"));
}

#[test]
fn commanded_joints_go_through_the_robots_direct_kinematics() {
    // The Agile Eye at home (q = 0, R = I): measured as the identity, every error is zero; a
    // measurement turned by 0.1 deg about the camera axis is a pure torsion.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("j.csv");
    let t = 0.05f64.to_radians();
    let s3 = 1.0 / 3f64.sqrt();
    std::fs::write(
        &input,
        format!(
            "q1_deg,q2_deg,q3_deg,measured_qw,measured_qx,measured_qy,measured_qz\n0,0,0,1,0,0,0\n0,0,0,{},{},{},{}\n",
            t.cos(),
            t.sin() * s3,
            t.sin() * s3,
            t.sin() * s3
        ),
    )
    .unwrap();
    let summary = dir.path().join("s.json");
    rotacc()
        .arg("measure")
        .arg(&input)
        .args(["--robot", "agile-eye", "-q", "--summary"])
        .arg(&summary)
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert!(v["alpha_deg"]["max"].as_f64().unwrap() < 1e-9);
    assert!((v["beta_deg"]["max"].as_f64().unwrap() - 0.1).abs() < 1e-9, "{}", v["beta_deg"]);
}

#[test]
fn samples_beyond_the_certified_envelope_are_flagged() {
    // The Agile Eye at three poses: visits whose joints err within 0.9 eps lie inside the
    // certified worst case for eps; visits at three times eps, at every corner, go beyond it.
    use rotacc::agile_eye::{direct_kinematics, inverse_kinematics, orientation_from_tt};
    use rotacc::robot::WorkingMode;
    use rotacc::tilt_torsion::TiltTorsion;
    let eps = 0.1f64.to_radians();
    let mut text = String::from("pose,q1_deg,q2_deg,q3_deg,measured_qw,measured_qx,measured_qy,measured_qz\n");
    let mut expected_inside = Vec::new();
    for (p, tt) in [(0.3, 0.4, 0.2), (-1.0, 0.7, 1.1), (2.0, 0.2, -0.5)].iter().enumerate() {
        let q0 =
            inverse_kinematics(&orientation_from_tt(TiltTorsion::new(tt.0, tt.1, tt.2)), WorkingMode::HOME).unwrap();
        let mut offsets: Vec<([f64; 3], bool)> =
            (0..6).map(|k| ([0, 1, 2].map(|j| 0.9 * eps * ((k * 3 + j) as f64 * 1.7).sin()), true)).collect();
        for s in 0..8 {
            offsets.push(([0, 1, 2].map(|j| if s >> j & 1 == 1 { 3.0 * eps } else { -3.0 * eps }), false));
        }
        for (d, inside) in offsets {
            let q = [0, 1, 2].map(|j| q0[j] + d[j]);
            let actual =
                direct_kinematics(&q).unwrap().into_iter().find(|a| a.mode == Some(WorkingMode::HOME)).unwrap();
            let m = nalgebra::UnitQuaternion::from_rotation_matrix(&actual.rotation);
            let q0_deg = q0.map(f64::to_degrees);
            text += &format!("P{p},{},{},{},{},{},{},{}\n", q0_deg[0], q0_deg[1], q0_deg[2], m.w, m.i, m.j, m.k);
            expected_inside.push(inside);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("e.csv");
    std::fs::write(&input, text).unwrap();
    let (summary, rows) = (dir.path().join("s.json"), dir.path().join("r.csv"));
    rotacc()
        .arg("measure")
        .arg(&input)
        .args(["--robot", "agile-eye", "--eps", "0.1", "-q", "--summary"])
        .arg(&summary)
        .arg("--per-sample")
        .arg(&rows)
        .assert()
        .success();
    let flagged: Vec<bool> =
        std::fs::read_to_string(&rows).unwrap().lines().skip(1).map(|l| l.ends_with("outside_envelope")).collect();
    assert_eq!(flagged.len(), expected_inside.len());
    for (k, (flag, inside)) in flagged.iter().zip(&expected_inside).enumerate() {
        if *inside {
            assert!(!flag, "sample {k}: joint errors within eps, flagged outside the envelope");
        }
    }
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(v["envelope"]["poses_outside"], 3, "{}", v["envelope"]);
    for p in v["poses"].as_array().unwrap() {
        assert_eq!(p["envelope"]["status"], "certified");
        let upper = p["envelope"]["alpha_upper_deg"].as_f64().unwrap();
        assert!(p["alpha_deg"]["max"].as_f64().unwrap() > upper && upper > 0.01, "{p}");
    }
    // --eps needs the robot, and the robot's own axis.
    let out = rotacc().arg("measure").arg(&input).args(["--eps", "0.1"]).assert().code(2).get_output().clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("--robot"));
    let out = rotacc()
        .arg("measure")
        .arg(&input)
        .args(["--robot", "agile-eye", "--eps", "0.1", "--axis", "0,0,1"])
        .assert()
        .code(2)
        .get_output()
        .clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("its own axis"));
}

#[test]
fn angles_many_turns_away_are_reduced_exactly() {
    // The same samples with whole turns added to every angle in degrees (2^40 of them, 4e14 deg,
    // exact in f64): the same per-sample pair to 1e-9 deg. Converted before it is reduced, such an
    // angle errs by 0.02 deg.
    let dir = tempfile::tempdir().unwrap();
    let header = "pose,nominal_phi_deg,nominal_theta_deg,nominal_sigma_deg,measured_a,measured_b,measured_c";
    let rows = [[10.0, 30.0, 60.0, 20.0, -15.0, 40.0], [100.0, 50.0, 90.0, -70.0, 25.0, 130.0]];
    let turns = 360.0 * 2f64.powi(40);
    let pair = |shift: f64, name: &str| -> Vec<(f64, f64)> {
        let mut text = format!("{header}\n");
        for (k, r) in rows.iter().enumerate() {
            let cells: Vec<String> = r.iter().map(|x| format!("{}", x + shift)).collect();
            text += &format!("P{k},{}\n", cells.join(","));
        }
        let (input, out) = (dir.path().join(format!("{name}.csv")), dir.path().join(format!("{name}-rows.csv")));
        std::fs::write(&input, text).unwrap();
        rotacc()
            .args(["measure", "--robot", "agile-eye", "--euler", "intrinsic-zyx", "-q", "--per-sample"])
            .arg(&out)
            .arg(&input)
            .assert()
            .success();
        let written = std::fs::read_to_string(&out).unwrap();
        let names: Vec<&str> = written.lines().next().unwrap().split(',').collect();
        let (a, b) = (
            names.iter().position(|n| *n == "alpha_deg").unwrap(),
            names.iter().position(|n| *n == "beta_deg").unwrap(),
        );
        written
            .lines()
            .skip(1)
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                (cells[a].parse().unwrap(), cells[b].parse().unwrap())
            })
            .collect()
    };
    let (plain, turned) = (pair(0.0, "plain"), pair(turns, "turned"));
    for ((a, b), (c, d)) in plain.iter().zip(&turned) {
        assert!((a - c).abs() < 1e-9 && (b - d).abs() < 1e-9, "{a} {b} against {c} {d}");
    }
    // In radians, an angle beyond 1e4 rad is refused in one line, exit 2.
    let input = dir.path().join("radians.csv");
    std::fs::write(&input, format!("{header}\nP0,10,30,60,1e5,0,0\n")).unwrap();
    let out = rotacc()
        .args(["measure", "--robot", "agile-eye", "--euler", "intrinsic-zyx", "--radians", "-q"])
        .arg(&input)
        .assert()
        .code(2)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("beyond 1e4 rad") && err.trim_end().lines().count() == 1, "{err}");
}

#[test]
fn a_file_with_no_line_breaks_is_refused_not_read_whole() {
    // Endless zeros, and a regular file of one 2 MB line: one line, exit 2, at once.
    let dir = tempfile::tempdir().unwrap();
    let long = dir.path().join("long.csv");
    std::fs::write(&long, "x".repeat(2_000_000)).unwrap();
    for input in [Path::new("/dev/zero"), long.as_path()] {
        let out = rotacc()
            .args(["measure", "--euler", "intrinsic-zyx"])
            .arg(input)
            .timeout(std::time::Duration::from_secs(20))
            .assert()
            .code(2)
            .get_output()
            .clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains("a line longer than 65536 bytes") && err.trim_end().lines().count() == 1, "{err}");
    }
}

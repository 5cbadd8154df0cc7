//! `rotacc pose`: everything about one platform orientation, as a serialisable report.

use crate::mechanism::Mechanism;
use crate::robot::{AssemblyMode, WorkingMode};
use crate::tilt_torsion::{TiltTorsion, wrap_pi};
use nalgebra::Rotation3;
use serde::Serialize;
use std::fmt::Write;

/// Joints of one working mode; `None` where the pose is singular for that mode.
#[derive(Debug, Serialize)]
pub struct ModeJoints {
    pub mode: String,
    pub joints_deg: Option<[f64; 3]>,
}

/// One direct-kinematics solution.
#[derive(Debug, Serialize)]
pub struct AssemblySolution {
    /// Its working mode, or `null` if a leg is exactly singular.
    pub mode: Option<String>,
    pub rotation: [[f64; 3]; 3],
    pub tt_deg: [f64; 3],
}

/// Distance to singularity at the pose, for the requested working mode.
#[derive(Debug, Serialize)]
pub struct Singularity {
    pub det_a: Option<f64>,
    pub det_b: Option<f64>,
    pub min_leg_sine: f64,
    pub inverse_condition: Option<f64>,
}

/// The report of `rotacc pose`.
#[derive(Debug, Serialize)]
pub struct PoseReport {
    /// The robot's name.
    pub robot: String,
    pub tt_deg: [f64; 3],
    pub mode: String,
    pub rotation: [[f64; 3]; 3],
    pub working_modes: Vec<ModeJoints>,
    /// The direct kinematics' solutions for the joints of `mode` (for the Agile Eye its four
    /// non-trivial ones); empty if those joints are undefined.
    pub assembly_modes: Vec<AssemblySolution>,
    pub singularity: Singularity,
}

/// The report's entries for direct-kinematics solutions, with their T&T angles by `tt`.
fn solutions(sols: &[AssemblyMode], tt: &dyn Fn(&Rotation3<f64>) -> TiltTorsion) -> Vec<AssemblySolution> {
    sols.iter()
        .map(|s| AssemblySolution {
            mode: s.mode.map(|m| m.to_string()),
            rotation: rows(&s.rotation),
            tt_deg: tt(&s.rotation).to_degrees(),
        })
        .collect()
}

fn rows(r: &Rotation3<f64>) -> [[f64; 3]; 3] {
    let m = r.matrix();
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// Angles in `(-180, 180]` degrees.
fn degrees(q: [f64; 3]) -> [f64; 3] {
    q.map(|x| {
        let d = wrap_pi(x).to_degrees();
        if d <= -180.0 { d + 360.0 } else { d }
    })
}

/// `x` degrees reduced to `(-180, 180]`, exactly: `%` is exact in floating point, and so is the
/// shift by 360 (both operands lie within a factor 2 of each other, Sterbenz). Identity on
/// `(-180, 180]`. Reducing after the conversion to radians would not be exact: the conversion
/// rounds to a relative 2^-53 or so, up to about 0.2 rad at 1e17 deg.
pub fn reduce_degrees(x: f64) -> f64 {
    let r = x % 360.0;
    if r > 180.0 {
        r - 360.0
    } else if r <= -180.0 {
        r + 360.0
    } else {
        r
    }
}

impl PoseReport {
    /// For T&T angles in degrees (stated as given, computed on as reduced by
    /// [`reduce_degrees`]) and a working mode, through the mechanism's kinematics.
    pub fn new(mechanism: &Mechanism, tt_deg: [f64; 3], mode: WorkingMode) -> Self {
        let [phi, theta, sigma] = tt_deg.map(reduce_degrees);
        let r = mechanism.orientation_from_tt(TiltTorsion::from_degrees(phi, theta, sigma));
        let ik = |m| mechanism.inverse_kinematics(&r, m).ok();
        let working_modes = WorkingMode::all()
            .into_iter()
            .map(|m| ModeJoints { mode: m.to_string(), joints_deg: ik(m).map(degrees) })
            .collect();
        let q = ik(mode);
        let tt = |r: &Rotation3<f64>| mechanism.tt_from_orientation(r);
        let assembly_modes =
            q.and_then(|q| mechanism.assembly_modes(&q).ok()).map(|sols| solutions(&sols, &tt)).unwrap_or_default();
        let sines = mechanism.leg_sines(&r);
        let jac = q.map(|q| mechanism.jacobian(&q, &r));
        let singularity = Singularity {
            det_a: jac.map(|j| j.det_a()),
            det_b: jac.map(|j| j.det_b()),
            min_leg_sine: sines[0].min(sines[1]).min(sines[2]),
            inverse_condition: jac.map(|j| j.inverse_condition()),
        };
        PoseReport {
            robot: mechanism.name().to_owned(),
            tt_deg,
            mode: mode.to_string(),
            rotation: rows(&r),
            working_modes,
            assembly_modes,
            singularity,
        }
    }

    /// The human-readable report.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let [p, t, g] = self.tt_deg;
        let _ = writeln!(s, "robot {}, T&T angles (phi, theta, sigma): ({p}, {t}, {g}) deg", self.robot);
        let _ = writeln!(s, "rotation R (platform to base):");
        for row in &self.rotation {
            let _ = writeln!(s, "  [{:>10.6} {:>10.6} {:>10.6}]", row[0], row[1], row[2]);
        }
        let _ = writeln!(s, "inverse kinematics (q1, q2, q3 in deg):");
        for m in &self.working_modes {
            match m.joints_deg {
                Some(q) => {
                    let _ = writeln!(s, "  {}  {:>11.6} {:>11.6} {:>11.6}", m.mode, q[0], q[1], q[2]);
                }
                None => {
                    let _ = writeln!(s, "  {}  unreachable or singular (a leg's joint is undefined)", m.mode);
                }
            }
        }
        let n = self.assembly_modes.len();
        let _ = writeln!(s, "direct kinematics of the {} joints ({n} assembly modes):", self.mode);
        if self.assembly_modes.is_empty() {
            let _ = writeln!(s, "  none: the pose is singular or unreachable in this mode");
        }
        for a in &self.assembly_modes {
            let [p, t, g] = a.tt_deg;
            let label = a.mode.as_deref().unwrap_or("???");
            // The pose itself: its mode and its rotation (another robot may have two solutions
            // in one working mode).
            let same =
                a.rotation.iter().flatten().zip(self.rotation.iter().flatten()).all(|(x, y)| (x - y).abs() < 1e-9);
            let mark = if a.mode.as_deref() == Some(self.mode.as_str()) && same { "  <- this pose" } else { "" };
            let _ = writeln!(s, "  {label}  T&T ({p:.6}, {t:.6}, {g:.6}) deg{mark}");
        }
        let sg = &self.singularity;
        let fmt = |x: Option<f64>| x.map_or("undefined".to_owned(), |x| format!("{x:.6e}"));
        let _ = writeln!(
            s,
            "singularity: det A = {}, det B = {}, min |u_i x v_i| = {:.6e}, 1/cond(J) = {}",
            fmt(sg.det_a),
            fmt(sg.det_b),
            sg.min_leg_sine,
            fmt(sg.inverse_condition)
        );
        s
    }
}

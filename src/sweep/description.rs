//! What a sweep is, as its outputs state it: the parameters as given (degrees), the designs,
//! and the colour scales every slice's maps share. Built once by `crate::options` from the
//! arguments; the recording, the summary and the export read it and nothing of the command
//! line.

use serde::Serialize;

/// The parameters as the summary and the recording state them (degrees, as given).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Parameters {
    pub sigma_deg: Vec<i64>,
    pub theta_max_deg: f64,
    pub pixels: usize,
    pub eps_deg: f64,
    pub method: &'static str,
    /// Grid samples per joint (`grid` only).
    pub samples: Option<usize>,
    /// Relative tolerance and per-pixel budget (`certified` only).
    pub tol: Option<f64>,
    pub budget: Option<u32>,
    pub mode: String,
    /// `--compare`.
    pub compare: bool,
    pub threads: usize,
    /// The robot's name and the FNV-1a hash of its file, 16 hex digits (the first design's,
    /// where there are several).
    pub robot: String,
    pub robot_hash: String,
    /// Every design, where `--robot` is given several times.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub designs: Vec<Design>,
}

/// One design of a sweep of several: its robot's name and file hash.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Design {
    pub name: String,
    pub hash: String,
}

impl Parameters {
    /// What the recording shows, as the viewer's list of recordings names it: the robot, the
    /// joint errors, the method and the slices.
    pub fn recording_name(&self) -> String {
        let slices = match self.sigma_deg.as_slice() {
            [one] => format!("σ {one}°"),
            many => format!("{} slices, σ {}° to {}°", many.len(), many[0], many[many.len() - 1]),
        };
        let robot = match self.designs.as_slice() {
            [] if self.robot == "agile-eye" => "Agile Eye".to_owned(),
            [] => self.robot.clone(),
            designs => designs.iter().map(|d| d.name.as_str()).collect::<Vec<_>>().join(" vs "),
        };
        format!("{robot}, ε ±{}°, {}, {slices}", self.eps_deg, self.method)
    }

    /// A stable id: equal parameters give equal recordings (thread count excluded: results
    /// do not depend on it).
    pub fn recording_id(&self) -> String {
        let mut key = format!(
            "{:?}|{}|{}|{}|{}|{:?}|{}|{:?}",
            self.sigma_deg,
            self.theta_max_deg,
            self.pixels,
            self.eps_deg,
            self.method,
            self.samples,
            self.mode,
            (self.tol, self.budget)
        );
        // The default robot alone is keyed by the parameters only.
        if self.robot != "agile-eye" || !self.designs.is_empty() {
            key += &format!("|{}|{}", self.robot, self.robot_hash);
        }
        for d in &self.designs {
            key += &format!("|{}|{}", d.name, d.hash);
        }
        let hash = crate::fnv::fnv1a(key.as_bytes());
        format!("rotacc-{hash:016x}")
    }
}

/// The colour scales of the maps, the same on every slice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorScales {
    /// Upper end of the range shared by the maps in degrees (alpha, beta, the comparison's).
    pub color_max_deg: f64,
    /// Upper end of the shared amplification range.
    pub amplification_max: f64,
    /// Upper end of the gap maps' range (the certifying method's tolerance); `None`: no gap maps.
    pub gap_max: Option<f64>,
}

//! How long a sweep will take and how large its recording will be, estimated from its
//! parameters before it starts, so that a run of hours or days is announced and one whose
//! recording cannot fit on its disk is refused.
//!
//! The size counts the f32 maps' pixels inside the disc, 4 bytes each, which compression
//! hardly shrinks, and adds what compresses well (the gap maps, mostly zeros; outside the
//! disc; the masks and argmax maps) and the static scene at their measured rates. The time
//! is a per-pixel cost by method, measured on the machine of docs/benchmarks.md
//! ("Estimates"); another machine, another budget or the pixels next to singularities change
//! it. Both are estimates, and the messages say so.

use crate::options::{Method, SweepOptions};
use std::path::{Path, PathBuf};

/// Seconds of one thread per direct-kinematics and error-pair evaluation (the grid's rate).
const EVALUATION_S: f64 = 5.8e-8;
/// How many times longer an evaluation takes through the general path (a robot other than
/// the Agile Eye: Newton's DK from the nominal).
const GENERAL_FACTOR: f64 = 2.9;
/// Seconds of one thread per pixel of `certified` for a robot other than the Agile Eye (its
/// Taylor and implicit stages), at eps = 0 and per degree of eps: above the default sweeps of
/// `orbita3d`, `bai-2009` and the Agile Eye through its file at eps = 0.01, 0.1 and 1 deg
/// (docs/benchmarks.md, "Estimates").
const CERTIFIED_GENERAL_S: (f64, f64) = (7.0e-6, 3.1e-4);
/// Seconds of one thread per pixel of `certified`, at eps = 0 and per degree of eps.
const CERTIFIED_S: (f64, f64) = (1.0e-6, 4.3e-5);
/// Seconds of one thread per pixel of `--compare`.
const COMPARE_S: f64 = 5.0e-6;
/// Value maps (f32) per slice: the alpha and beta maps and their amplifications; the
/// comparison's Euler, pair, single-angle and tilt-share maps (`--compare`); alpha and beta
/// of each of the 8 working modes (`--mode all`).
const MAPS: usize = 4;
const COMPARE_MAPS: usize = 2 * 3 * 3 + 4 + 2;
const MODE_MAPS: usize = 8 * 2;
/// Bytes per disc pixel of the two gap maps (`certified`), per pixel of the square of the
/// mask and argmax maps, and of the static scene.
const GAP_BYTES: f64 = 1.0;
const MASK_BYTES: f64 = 0.15;
const STATIC_BYTES: f64 = 3.5e5;
/// A run is announced from this long on, or from this large a recording on.
const LONG_S: f64 = 600.0;
const LARGE_BYTES: f64 = 1e9;
/// The share of the estimated size that a recording takes at least (its value maps'
/// pixels, uncompressed): one that would not fit even so is refused.
const AT_LEAST: f64 = 0.9;

/// A recording that cannot fit on its disk.
#[derive(Debug, thiserror::Error)]
#[error(
    "the recording would take about {} (an estimate from the parameters) and {} has {} free: not started",
    bytes(*.needed),
    .dir.display(),
    bytes(*.free)
)]
pub struct WouldNotFit {
    pub needed: f64,
    pub free: f64,
    pub dir: PathBuf,
}

/// The estimates of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Wall time on the run's threads, seconds.
    pub seconds: f64,
    pub threads: usize,
    /// The recording's size, bytes.
    pub recording_bytes: f64,
    /// The memory the run holds at its peak, bytes: a slice being computed (every working
    /// mode's with `--mode all`), the pixels' angles, and what designs side by side keep of
    /// every slice for their comparison.
    pub memory_bytes: f64,
}

/// Bytes per pixel of the table of the pixels' angles (`sweep::pixel_angles`).
const ANGLE_BYTES: f64 = 96.0;
/// What a process holds beside the slices: its code, the recording's buffers, the threads.
const BASE_BYTES: f64 = 2e8;

impl Estimate {
    /// From the parameters of `o`.
    pub fn of(o: &SweepOptions) -> Self {
        let raster = o.sweep.raster;
        let disc = (0..raster.len()).filter(|&i| raster.phi_theta_at(i).is_some()).count() as f64;
        let slices = o.sweep.sigmas_deg.len() as f64;
        let per_pixel = match o.method {
            Method::Grid { samples } => (samples as f64).powi(3) * EVALUATION_S,
            Method::Corners => 8.0 * EVALUATION_S,
            Method::Certified { .. } => CERTIFIED_S.0 + CERTIFIED_S.1 * o.parameters.eps_deg,
        };
        // Every design of a side-by-side sweep, each at its own path's rate.
        let general = match o.method {
            Method::Certified { .. } => CERTIFIED_GENERAL_S.0 + CERTIFIED_GENERAL_S.1 * o.parameters.eps_deg,
            _ => per_pixel * GENERAL_FACTOR,
        };
        let cost = |m: &crate::mechanism::Mechanism| if m.closed_form() { per_pixel } else { general };
        let per_pixel = o.designs.iter().map(cost).sum::<f64>().max(per_pixel);
        let sweeps = if o.all_modes { 9.0 } else { 1.0 };
        let compare = if o.compare { COMPARE_S } else { 0.0 };
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = o.threads.min(cores).max(1);
        let maps = MAPS + if o.compare { COMPARE_MAPS } else { 0 } + if o.all_modes { MODE_MAPS } else { 0 };
        let gaps = if matches!(o.method, Method::Certified { .. }) { GAP_BYTES } else { 0.0 };
        let slice_bytes = disc * (4.0 * maps as f64 + gaps) + MASK_BYTES * raster.len() as f64;
        let pixels = raster.len() as f64;
        let computed = std::mem::size_of::<crate::sweep::Pixel>() as f64 * pixels * sweeps;
        let kept = if o.designs.len() > 1 {
            std::mem::size_of::<crate::sweep::designs::Kept>() as f64 * pixels * slices * o.designs.len() as f64
        } else {
            0.0
        };
        Estimate {
            seconds: disc * slices * (sweeps * per_pixel + compare) / threads as f64,
            threads,
            recording_bytes: STATIC_BYTES + slices * slice_bytes * o.designs.len().max(1) as f64,
            memory_bytes: BASE_BYTES + computed + ANGLE_BYTES * pixels + kept,
        }
    }

    /// Long or large enough to be announced before it starts.
    pub fn is_long(&self, writes_file: bool) -> bool {
        self.seconds >= LONG_S || (writes_file && self.recording_bytes >= LARGE_BYTES)
    }

    /// The announcement.
    pub fn describe(&self, writes_file: bool) -> String {
        let size = if writes_file {
            format!(" and to write a recording of about {}", bytes(self.recording_bytes))
        } else {
            String::new()
        };
        format!(
            "this run is estimated to take about {} on {} thread{}{size} (estimates from the parameters, see docs/benchmarks.md)",
            duration(self.seconds),
            self.threads,
            if self.threads == 1 { "" } else { "s" }
        )
    }

    /// Refuses a run whose memory would exceed `available` bytes (the machine's available
    /// memory), in one line, before it starts.
    pub fn check_memory(&self, available: f64) -> Result<(), crate::input::InputError> {
        if self.memory_bytes > available {
            return Err(crate::input::InputError(format!(
                "the run would hold about {} of memory (an estimate from the parameters) and {} is available: \
                 not started (fewer pixels, or fewer slices with designs side by side)",
                bytes(self.memory_bytes),
                bytes(available)
            )));
        }
        Ok(())
    }

    /// Refuses a recording in `dir` that would not fit in `free` bytes.
    pub fn check_room(&self, dir: &Path, free: f64) -> Result<(), WouldNotFit> {
        if AT_LEAST * self.recording_bytes > free {
            return Err(WouldNotFit { needed: self.recording_bytes, free, dir: dir.to_path_buf() });
        }
        Ok(())
    }
}

/// The machine's available memory, bytes (`MemAvailable` of `/proc/meminfo`), where known.
pub fn available_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb = info.lines().find_map(|l| l.strip_prefix("MemAvailable:"))?;
    Some(kb.trim().trim_end_matches("kB").trim().parse::<f64>().ok()? * 1024.0)
}

/// The bytes free for an unprivileged user on the file system of `dir`.
pub fn free_space(dir: &Path) -> std::io::Result<f64> {
    let s = rustix::fs::statvfs(dir)?;
    Ok(s.f_bavail as f64 * s.f_frsize as f64)
}

/// Three significant digits, in kB, MB, GB or TB.
fn bytes(b: f64) -> String {
    if b < 1e3 {
        return format!("{b:.0} B");
    }
    let (v, unit) = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB")]
        .into_iter()
        .find(|(u, _)| b >= *u)
        .map_or((b / 1e3, "kB"), |(u, n)| (b / u, n));
    let decimals = if v < 10.0 {
        2
    } else if v < 100.0 {
        1
    } else {
        0
    };
    format!("{v:.decimals$} {unit}")
}

fn duration(s: f64) -> String {
    match s {
        s if s >= 2.0 * 86400.0 => format!("{:.0} days", s / 86400.0),
        s if s >= 2.0 * 3600.0 => format!("{:.0} hours", s / 3600.0),
        s if s >= 120.0 => format!("{:.0} minutes", s / 60.0),
        s => format!("{s:.0} s"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::Cli;
    use clap::Parser;

    fn estimate(args: &str) -> Estimate {
        let cli = Cli::parse_from(format!("rotacc --threads 2 {args}").split_whitespace());
        Estimate::of(&SweepOptions::from_cli_arguments(&cli.sweep).unwrap())
    }

    #[test]
    fn a_run_holds_one_slice_at_a_time_unless_designs_keep_theirs() {
        let one = estimate("--pixels 2001 --sigma 0:1:260");
        let three = estimate("--pixels 2001 --sigma 0:1:260 --robot agile-eye --robot orbita3d --robot bai-2009");
        assert!(one.memory_bytes < 2e9, "{one:?}");
        assert!(three.memory_bytes > 5e10 && three.check_memory(24e9).is_err(), "{three:?}");
        assert!(estimate("").memory_bytes < 3e8);
    }

    #[test]
    fn the_default_run_is_short_and_the_largest_runs_are_announced() {
        let default = estimate("");
        assert!(!default.is_long(true), "{default:?}");
        // The default recording's size, docs/benchmarks.md.
        assert!((2.4e6..2.8e6).contains(&default.recording_bytes), "{default:?}");
        let grid = estimate("--method grid --samples 501 --pixels 2001");
        assert!(grid.seconds > 30.0 * 86400.0 && grid.is_long(false), "{grid:?}");
        assert!(grid.describe(true).contains("days"));
        let all = estimate("--pixels 2001 --sigma 0:1:720 --mode all --compare");
        assert!((3.0e11..5.0e11).contains(&all.recording_bytes), "{all:?}");
    }

    #[test]
    fn a_recording_that_cannot_fit_is_refused() {
        let all = estimate("--pixels 2001 --sigma 0:1:720 --mode all --compare");
        let e = all.check_room(Path::new("/data"), 46e9).unwrap_err();
        assert!(e.to_string().contains("about 402 GB") && e.to_string().contains("/data has 46.0 GB free"), "{e}");
        assert!(all.check_room(Path::new("/data"), 500e9).is_ok());
        assert!(estimate("").check_room(Path::new("/data"), 3e6).is_ok());
    }
}

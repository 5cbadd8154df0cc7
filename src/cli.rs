//! The command line: argument types, their validation, and the two commands.
//!
//! Every validation error is a clap error, so bad input always gives one line on stderr
//! and exit status 2 before anything is computed or written.

use crate::agile_eye::WorkingMode;
use clap::error::ErrorKind;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// Rotational accuracy of the Agile Eye: maps of the maximal tilt (alpha) and torsion
/// (beta) errors of its camera axis, after Briot & Bonev, written as a Rerun recording.
///
/// With no command, runs `sweep` (the paper's Fig. 3) and writes agile_eye.rrd.
#[derive(Debug, Parser)]
#[command(name = "rotacc", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub sweep: SweepArgs,
}

impl Cli {
    /// The command line of this process; or, when it asks for help or the version, that
    /// printed and exit status 0, and when it is wrong, one line on stderr and status 2.
    pub fn parse_or_exit() -> Result<Self, ExitCode> {
        Cli::try_parse().map_err(|e| {
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line: clap's first, without its usage and tip paragraphs.
            let text = e.render().to_string();
            let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("invalid arguments");
            eprintln!("rotacc: {}", line.trim_start_matches("error: "));
            ExitCode::from(2)
        })
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Sweep torsion slices: maximal alpha and beta over the joint-error box at every pixel.
    Sweep(SweepArgs),
    /// Look at one pose: rotation, IK in all working modes, DK assembly modes, singularity.
    Pose(PoseArgs),
}

/// How to maximise over the joint-error box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// The paper's: --samples values per joint, both ends included (N^3 solves per pixel).
    Grid,
    /// The 8 corners of the box only.
    Corners,
    /// Proven maxima: attained lower and proven upper bounds within --tol (see docs/method.md).
    Certified,
}

#[derive(Clone, Debug, Args)]
pub struct SweepArgs {
    /// Torsion slices, whole degrees: START:STEP:STOP (inclusive) or a list A,B,C.
    #[arg(long, default_value = "0:30:120", value_parser = parse_sigmas, allow_hyphen_values = true)]
    pub sigma: Sigmas,
    /// Radius of the (phi, theta) disc: largest tilt swept, degrees, in (0, 180).
    #[arg(long, default_value_t = 90.0, value_parser = parse_theta_max, allow_hyphen_values = true)]
    pub theta_max: f64,
    /// Map size P (P x P pixels), odd, 3 to 2001.
    #[arg(long, default_value_t = 181, value_parser = parse_pixels)]
    pub pixels: usize,
    /// Joint-error half-width eps, degrees: each actuated joint errs within +-eps.
    #[arg(long, default_value_t = 0.01, value_parser = parse_eps, allow_hyphen_values = true)]
    pub eps: f64,
    /// Grid samples per joint N (both ends included), 2 to 501 (`--method grid`).
    #[arg(long, default_value_t = 11, value_parser = parse_samples)]
    pub samples: usize,
    /// Maximisation method.
    #[arg(long, value_enum, default_value_t = MethodArg::Certified)]
    pub method: MethodArg,
    /// Relative gap (upper - lower) / lower that `certified` closes at every pixel it certifies.
    #[arg(long, default_value_t = 1e-4, value_parser = parse_tol)]
    pub tol: f64,
    /// Upper limit on the work `certified` spends per pixel and measure (regions of the
    /// joint-error box analysed). More certifies more pixels next to singularities, and takes
    /// longer; pixels it does not close within --tol are reported uncertified.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub budget: u32,
    /// Working mode of the whole map: three signs, leg 1 first (home is +++), or `all`: one
    /// map set per working mode under `modes/<label>/` (and `+++` in `maps/`).
    #[arg(long, default_value = "+++", value_parser = parse_modes, allow_hyphen_values = true)]
    pub mode: Modes,
    /// Also compare, on the same pixels, per-angle Euler errors (ZYX, ZYZ) in two base frames,
    /// the error pair in both, and the single rotation angle (recording entities `compare/...`).
    #[arg(long)]
    pub compare: bool,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
    /// Also write the per-slice statistics as one JSON object to FILE.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
    /// The recording to write.
    #[arg(short, long, default_value = "agile_eye.rrd", value_name = "FILE.rrd")]
    pub output: PathBuf,
    /// Do not write the recording file (use with --spawn, --connect or --stdout).
    #[arg(long)]
    pub no_file: bool,
    /// Also stream to a new Rerun viewer started from PATH.
    #[arg(long)]
    pub spawn: bool,
    /// Also stream to a running Rerun viewer (default rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy",
          value_parser = crate::record::check_viewer_url)]
    pub connect: Option<String>,
    /// Seconds a viewer (--spawn, --connect) may take to answer, to take data or to close
    /// the stream before streaming to it is given up (the other outputs are still written).
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0, value_parser = parse_timeout)]
    pub viewer_timeout: f64,
    /// Stream the recording to stdout (pipe into `rerun -`); the text report goes to stderr.
    #[arg(long)]
    pub stdout: bool,
    /// Recording id (default: derived from the parameters, so equal runs give equal recordings).
    #[arg(long)]
    pub recording_id: Option<String>,
    /// Upper end of the shared colour scale of the alpha and beta maps, degrees (default 6 eps).
    #[arg(long, value_name = "DEG", value_parser = parse_positive, allow_hyphen_values = true)]
    pub color_max: Option<f64>,
    /// No progress bar and no report.
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(Clone, Debug, Args)]
pub struct PoseArgs {
    /// T&T angles PHI,THETA,SIGMA of the platform, degrees (THETA in [0, 180]).
    #[arg(long, value_name = "PHI,THETA,SIGMA", value_parser = parse_tt, allow_hyphen_values = true)]
    pub tt: [f64; 3],
    /// Working mode whose joints feed the direct kinematics.
    #[arg(long, default_value = "+++", value_parser = parse_mode, allow_hyphen_values = true)]
    pub mode: WorkingMode,
    /// One JSON object on stdout instead of the text report.
    #[arg(long)]
    pub json: bool,
}

/// Torsion slices, whole degrees, in the order given.
#[derive(Clone, Debug, PartialEq)]
pub struct Sigmas(pub Vec<i64>);

/// At most this many slices in one run.
pub const MAX_SLICES: usize = 721;

fn parse_number(s: &str, what: &str) -> Result<f64, String> {
    let x: f64 = s.trim().parse().map_err(|_| format!("{what} {s:?} is not a number"))?;
    if x.is_finite() { Ok(x) } else { Err(format!("{what} must be finite, got {s}")) }
}

fn whole_degrees(x: f64) -> Result<i64, String> {
    if x.fract() != 0.0 || x.abs() > 1e6 {
        return Err(format!(
            "torsion {x} is not a whole number of degrees (the recording's timeline sigma_deg counts whole degrees)"
        ));
    }
    Ok(x as i64)
}

/// `START:STEP:STOP` (inclusive, STEP > 0 and START <= STOP, or STEP < 0 and START >= STOP)
/// or `A,B,C`.
pub fn parse_sigmas(s: &str) -> Result<Sigmas, String> {
    let s = s.trim();
    if s.is_empty() {
        return Err("empty torsion list".into());
    }
    let values: Vec<i64> = if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        let [a, b, c] = parts[..] else {
            return Err(format!("torsion range {s:?} is not START:STEP:STOP"));
        };
        let (start, step, stop) = (
            whole_degrees(parse_number(a, "torsion")?)?,
            whole_degrees(parse_number(b, "torsion step")?)?,
            whole_degrees(parse_number(c, "torsion")?)?,
        );
        if step == 0 || (stop - start).signum() * step.signum() < 0 {
            return Err(format!("torsion range {s:?} never reaches {stop} from {start} in steps of {step}"));
        }
        let n = (stop - start) / step + 1;
        if n as usize > MAX_SLICES {
            return Err(format!("torsion range {s:?} has {n} slices, more than {MAX_SLICES}"));
        }
        (0..n).map(|k| start + k * step).collect()
    } else {
        s.split(',').map(|p| parse_number(p, "torsion").and_then(whole_degrees)).collect::<Result<_, _>>()?
    };
    if values.len() > MAX_SLICES {
        return Err(format!("{} torsion slices, more than {MAX_SLICES}", values.len()));
    }
    let mut seen = values.clone();
    seen.sort_unstable();
    seen.dedup();
    if seen.len() != values.len() {
        return Err(format!("torsion list {s:?} repeats a slice"));
    }
    Ok(Sigmas(values))
}

fn parse_theta_max(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "theta-max")?;
    if x > 0.0 && x < 180.0 { Ok(x) } else { Err(format!("theta-max must be in (0, 180) degrees, got {x}")) }
}

/// The largest map side accepted.
pub const MAX_PIXELS: usize = 2001;

fn parse_pixels(s: &str) -> Result<usize, String> {
    let p: usize = s.trim().parse().map_err(|_| format!("pixels {s:?} is not a whole number"))?;
    if !(3..=MAX_PIXELS).contains(&p) || p.is_multiple_of(2) {
        return Err(format!("pixels must be odd and in [3, {MAX_PIXELS}], got {p}"));
    }
    Ok(p)
}

fn parse_eps(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "eps")?;
    if x > 0.0 && x <= 10.0 { Ok(x) } else { Err(format!("eps must be in (0, 10] degrees, got {x}")) }
}

fn parse_tol(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "tol")?;
    if (1e-12..=1.0).contains(&x) { Ok(x) } else { Err(format!("tol must be in [1e-12, 1], got {x}")) }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "value")?;
    if x > 0.0 { Ok(x) } else { Err(format!("must be positive, got {x}")) }
}

fn parse_timeout(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "timeout")?;
    if x > 0.0 && x <= 3600.0 { Ok(x) } else { Err(format!("timeout must be in (0, 3600] seconds, got {x}")) }
}

/// The largest grid accepted per joint.
pub const MAX_SAMPLES: usize = 501;

fn parse_samples(s: &str) -> Result<usize, String> {
    let n: usize = s.trim().parse().map_err(|_| format!("samples {s:?} is not a whole number"))?;
    if !(2..=MAX_SAMPLES).contains(&n) {
        return Err(format!("samples must be in [2, {MAX_SAMPLES}], got {n}"));
    }
    Ok(n)
}

/// One working mode, or all eight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Modes {
    One(WorkingMode),
    All,
}

impl Modes {
    /// The mode of the main maps: the one given, or `+++` for `all`.
    pub fn main(self) -> WorkingMode {
        match self {
            Modes::One(m) => m,
            Modes::All => WorkingMode::HOME,
        }
    }
}

impl std::fmt::Display for Modes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Modes::One(m) => write!(f, "{m}"),
            Modes::All => f.write_str("all"),
        }
    }
}

fn parse_modes(s: &str) -> Result<Modes, String> {
    if s == "all" { Ok(Modes::All) } else { parse_mode(s).map(Modes::One) }
}

fn parse_mode(s: &str) -> Result<WorkingMode, String> {
    s.parse().map_err(|e: crate::KinematicsError| e.to_string())
}

fn parse_tt(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [a, b, c] = parts[..] else {
        return Err(format!("expected three numbers PHI,THETA,SIGMA in degrees, got {s:?}"));
    };
    let tt = [parse_number(a, "phi")?, parse_number(b, "theta")?, parse_number(c, "sigma")?];
    if !(0.0..=180.0).contains(&tt[1]) {
        return Err(format!("theta must be in [0, 180] degrees, got {}", tt[1]));
    }
    Ok(tt)
}

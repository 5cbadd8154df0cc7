//! The command line: argument types, their validation, and the two commands.
//!
//! Every validation error is a clap error, so bad input always gives one line on stderr
//! and exit status 2 before anything is computed or written.

use crate::robot::WorkingMode;
use crate::sweep::Certified;
use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

/// Rotational accuracy of spherical 3-RRR robots (the Agile Eye by default, any other from
/// a robot file): maps of the maximal tilt (alpha) and torsion (beta) errors of the
/// end-effector's axis of symmetry, after Briot & Bonev, written as a Rerun recording; and the
/// same pair for measured orientations of a built robot (`measure`).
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
        Cli::try_parse_checked_from(std::env::args_os()).map_err(|e| {
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                eprintln!("rotacc: {}", missing_subcommand());
                return ExitCode::from(2);
            }
            eprintln!("rotacc: {}", one_line(e));
            ExitCode::from(2)
        })
    }

    /// `args` (the program's name first) parsed, and checked against [`Cli::check`].
    pub fn try_parse_checked_from<I, T>(args: I) -> Result<Self, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<OsString> + Clone,
    {
        let cli = Cli::try_parse_from(args)?;
        cli.check()?;
        Ok(cli)
    }

    /// The rules between arguments that clap's attributes cannot state.
    fn check(&self) -> Result<(), clap::Error> {
        let sweep = match &self.command {
            Some(Command::Measure(_)) => return Ok(()),
            Some(Command::Pose(_) | Command::Robot(_)) => return Ok(()),
            Some(Command::Sweep(args)) => args,
            None => &self.sweep,
        };
        let elsewhere =
            sweep.spawn || sweep.connect.is_some() || sweep.stdout || sweep.summary.is_some() || sweep.export.is_some();
        check_designs(sweep)?;
        if sweep.no_file && !elsewhere {
            let message =
                "--no-file leaves the results nowhere: add --spawn, --connect, --stdout, --summary or --export";
            return Err(clap::Error::raw(ErrorKind::MissingRequiredArgument, message));
        }
        Ok(())
    }
}

/// The line for a command given without its subcommand (`rotacc robot`): the subcommands.
fn missing_subcommand() -> String {
    use clap::CommandFactory;
    let cli = Cli::command();
    let parent =
        std::env::args().skip(1).find_map(|a| cli.find_subcommand(&a).filter(|c| c.has_subcommands()).cloned());
    match parent {
        Some(c) => {
            let names: Vec<&str> = c.get_subcommands().map(|s| s.get_name()).filter(|n| *n != "help").collect();
            format!("{} needs a command: {} (rotacc {} --help)", c.get_name(), names.join(" or "), c.get_name())
        }
        None => "a command is missing (rotacc --help)".to_owned(),
    }
}

/// At most this many designs side by side.
pub const MAX_DESIGNS: usize = 4;

/// Several `--robot`: at most [`MAX_DESIGNS`], and none of the analyses of one design alone
/// (their names, read from their files, are checked by `crate::options`).
fn check_designs(sweep: &SweepArgs) -> Result<(), clap::Error> {
    let robots = &sweep.robot;
    if robots.len() < 2 {
        return Ok(());
    }
    let conflict = |message: String| Err(clap::Error::raw(ErrorKind::ArgumentConflict, message));
    if robots.len() > MAX_DESIGNS {
        return conflict(format!("--robot given {} times: at most {MAX_DESIGNS} designs side by side", robots.len()));
    }
    let single = [(sweep.compare, "--compare"), (sweep.mode == Modes::All, "--mode all")];
    match single.iter().find(|(given, _)| *given) {
        Some((_, what)) => conflict(format!("{what} describes one design: give --robot once with it")),
        None => Ok(()),
    }
}

/// The last paragraph of clap's error text, a hint that says nothing about the input.
const HELP_HINT: &str = "For more information, try '--help'.";

/// clap's error text as one line, whole: the message with its lists (missing arguments,
/// possible values) and its tips (a similar argument or value), without the usage and
/// [`HELP_HINT`], which only point elsewhere. The input it quotes has its control characters
/// escaped; clap's own lines are joined by a space and its paragraphs by "; ".
pub fn one_line(mut e: clap::Error) -> String {
    let quoted: Vec<(ContextKind, ContextValue)> = e
        .context()
        .filter_map(|(kind, value)| match value {
            ContextValue::String(s) => Some((kind, ContextValue::String(escape_controls(s)))),
            ContextValue::Strings(v) => {
                Some((kind, ContextValue::Strings(v.iter().map(|s| escape_controls(s)).collect())))
            }
            _ => None,
        })
        .collect();
    for (kind, value) in quoted {
        e.insert(kind, value);
    }
    e.insert(ContextKind::Usage, ContextValue::None);
    let text = e.render().to_string();
    let text = text.trim().strip_prefix("error: ").unwrap_or(text.trim());
    let text = text.strip_suffix(HELP_HINT).unwrap_or(text);
    let paragraphs: Vec<String> = text
        .split("\n\n")
        .map(|p| p.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" "))
        .filter(|p| !p.is_empty())
        .collect();
    // Escaped again: a message with no context (a raw one) may quote input too.
    let line = if paragraphs.is_empty() { "invalid arguments".to_owned() } else { paragraphs.join("; ") };
    escape_controls(&line)
}

/// `s` with its control characters (line breaks among them) escaped as Rust writes them.
fn escape_controls(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() { out.extend(c.escape_default()) } else { out.push(c) }
    }
    out
}

// Built once per process: the size of its largest variant costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Sweep torsion slices: maximal alpha and beta over the joint-error box at every pixel.
    Sweep(SweepArgs),
    /// Look at one pose: rotation, IK in all working modes, DK assembly modes, singularity.
    Pose(PoseArgs),
    /// The robots: the presets, and the derived geometry and checks of a preset or file.
    Robot(RobotArgs),
    /// Measured orientations of a built robot: the error pair per sample, registered frames,
    /// per-pose accuracy and repeatability, ISO 9283's per-angle figures in two frames.
    Measure(MeasureArgs),
}

/// What `--register` estimates before the pair is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RegisterArg {
    /// Nothing: the measurements are the tool's orientations in the base's frame.
    None,
    /// The base's orientation in the instrument's frame.
    Base,
    /// That and the marker's orientation in the tool's frame.
    #[value(name = "base+tool")]
    BaseTool,
}

#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// The measurements: CSV with a header row (README, "Measured orientations"): `pose`
    /// (optional); the nominal as q1_deg,q2_deg,q3_deg (with --robot), nominal_qw,nominal_qx,
    /// nominal_qy,nominal_qz, or nominal_phi_deg,nominal_theta_deg,nominal_sigma_deg (with --robot);
    /// the measured orientation as measured_qw..measured_qz, measured_r11..measured_r33, or
    /// measured_a,measured_b,measured_c (with --euler).
    #[arg(value_name = "FILE.csv")]
    pub input: PathBuf,
    /// The robot, for nominals given as joints or T&T angles: a preset's name or a robot file.
    #[arg(long, value_name = "NAME|FILE")]
    pub robot: Option<String>,
    /// Working mode of the direct kinematics of commanded joints.
    #[arg(long, default_value = "+++", value_parser = parse_mode, allow_hyphen_values = true)]
    pub mode: WorkingMode,
    /// The axis of symmetry in the tool frame (default: the robot's, or z).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_axis, allow_hyphen_values = true)]
    pub axis: Option<[f64; 3]>,
    /// The constant rotations estimated between the robot's frames and the instrument's.
    #[arg(long, value_enum, default_value_t = RegisterArg::None)]
    pub register: RegisterArg,
    /// The convention of measured_a, measured_b, measured_c: `intrinsic-` or `extrinsic-`
    /// followed by one of the 12 axis sequences (xyz, xzy, yxz, yzx, zxy, zyx, xyx, xzx, yxy,
    /// yzy, zxz, zyz); for example intrinsic-zyx, extrinsic-xyz, intrinsic-zxz.
    #[arg(long, value_name = "CONVENTION", value_parser = parse_sequence)]
    pub euler: Option<crate::euler::Sequence>,
    /// measured_a, measured_b, measured_c in degrees (the default).
    #[arg(long, conflicts_with = "radians")]
    pub degrees: bool,
    /// measured_a, measured_b, measured_c in radians.
    #[arg(long)]
    pub radians: bool,
    /// The Euler convention of ISO 9283's per-angle figures.
    #[arg(long, value_name = "CONVENTION", default_value = "extrinsic-xyz", value_parser = parse_sequence)]
    pub iso: crate::euler::Sequence,
    /// Joint errors within +-eps (degrees, 0.001 to 10): each sample is compared with the
    /// robot's certified worst case at its pose (needs --robot).
    #[arg(long, value_parser = parse_eps, allow_hyphen_values = true, requires = "robot")]
    pub eps: Option<f64>,
    /// Also write the figures as one JSON object to FILE.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
    /// Also write the input's rows with alpha, beta, the rotation angle and flags appended.
    #[arg(long, value_name = "FILE.csv")]
    pub per_sample: Option<PathBuf>,
    /// Also write a recording: the pair and its envelope per sample (timeline `sample`), the
    /// bullseye of the axis's tilts, the axes in 3D, the notes.
    #[arg(short, long, value_name = "FILE.rrd")]
    pub output: Option<PathBuf>,
    /// No text report.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `url` if it is a viewer's URL (`rerun+http://HOST:PORT/proxy`); for the command line.
fn check_viewer_url(url: &str) -> Result<String, String> {
    url.parse::<rerun::external::re_uri::ProxyUri>()
        .map(|_| url.to_owned())
        .map_err(|e| format!("not a viewer URL such as rerun+http://127.0.0.1:9876/proxy: {e}"))
}

fn parse_sequence(s: &str) -> Result<crate::euler::Sequence, String> {
    s.parse().map_err(|e: crate::euler::UnknownSequence| e.to_string())
}

/// A direction `X,Y,Z`, not zero, normalised.
fn parse_axis(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [a, b, c] = parts[..] else { return Err(format!("expected three numbers X,Y,Z, got {s:?}")) };
    let v = [parse_number(a, "x")?, parse_number(b, "y")?, parse_number(c, "z")?];
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(n > 1e-9 && n.is_finite()) {
        return Err(format!("the axis {s:?} has no direction"));
    }
    Ok(v.map(|x| x / n))
}

#[derive(Debug, Args)]
pub struct RobotArgs {
    #[command(subcommand)]
    pub command: RobotCommand,
}

#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// Print the presets' names, one a line.
    List,
    /// Print a robot's vectors, link angles, T&T frame, home pose and the checks of its file.
    Show(RobotShowArgs),
}

#[derive(Debug, Args)]
pub struct RobotShowArgs {
    /// A preset's name (`rotacc robot list`) or a robot file (TOML; README, "Describing your
    /// own robot").
    #[arg(value_name = "NAME|FILE")]
    pub robot: String,
    /// One JSON object on stdout instead of the text report.
    #[arg(long)]
    pub json: bool,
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

// Numeric options take values that start with a hyphen, so that a negative number gets its
// range error rather than "unexpected argument".
#[derive(Clone, Debug, Args)]
pub struct SweepArgs {
    /// Torsion slices, whole degrees within +-1000000: START:STEP:STOP (inclusive) or a list
    /// A,B,C, at most 721 slices.
    #[arg(long, default_value = "0:30:120", value_parser = parse_sigmas, allow_hyphen_values = true)]
    pub sigma: Sigmas,
    /// Radius of the (phi, theta) disc: largest tilt swept, degrees, in (0, 180).
    #[arg(long, default_value_t = 90.0, value_parser = parse_theta_max, allow_hyphen_values = true)]
    pub theta_max: f64,
    /// Map size P (P x P pixels), odd, 3 to 2001.
    #[arg(long, default_value_t = 181, value_parser = parse_pixels, allow_hyphen_values = true)]
    pub pixels: usize,
    /// Joint-error half-width eps, degrees, 0.001 to 10: each actuated joint errs within +-eps.
    #[arg(long, default_value_t = 0.01, value_parser = parse_eps, allow_hyphen_values = true)]
    pub eps: f64,
    /// Grid samples per joint N (both ends included), 2 to 501 (`--method grid`).
    #[arg(long, default_value_t = 11, value_parser = parse_samples, allow_hyphen_values = true)]
    pub samples: usize,
    /// Maximisation method.
    #[arg(long, value_enum, default_value_t = MethodArg::Certified)]
    pub method: MethodArg,
    /// The robot: a preset's name (`rotacc robot list`) or a robot file (README, "Describing
    /// your own robot"). Given several times, each design is swept and recorded side by side (at
    /// most 4). --compare and --mode all are for the Agile Eye alone.
    #[arg(long, value_name = "NAME|FILE", default_value = "agile-eye", action = clap::ArgAction::Append)]
    pub robot: Vec<String>,
    /// Relative gap (upper - lower) / lower that `certified` closes at every pixel it certifies,
    /// in [1e-12, 1].
    #[arg(long, default_value_t = Certified::DEFAULT_TOL, value_parser = parse_tol, allow_hyphen_values = true)]
    pub tol: f64,
    /// Most regions of the joint-error box `certified` searches per pixel and measure, 1 to
    /// 1000000. Pixels it does not close within --tol are reported singular in the box or
    /// unresolved.
    #[arg(long, default_value_t = Certified::DEFAULT_BUDGET, value_parser = clap::value_parser!(u32).range(1..=1_000_000), allow_hyphen_values = true)]
    pub budget: u32,
    /// Working mode of the whole map: three signs, leg 1 first (home is +++), or `all`: one
    /// map set per working mode under `modes/<label>/` (and `+++` in `maps/`).
    #[arg(long, default_value = "+++", value_parser = parse_modes, allow_hyphen_values = true)]
    pub mode: Modes,
    /// Also compare, on the same pixels, per-angle Euler errors (ZYX, ZYZ) in two base frames,
    /// the error pair in both, and the single rotation angle (recording entities `compare/...`).
    #[arg(long)]
    pub compare: bool,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024), allow_hyphen_values = true)]
    pub threads: Option<u16>,
    /// Also write the per-slice statistics as one JSON object to FILE.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
    /// Also write every pixel of every slice as a Parquet table to FILE (README: "Parquet export").
    #[arg(long, value_name = "FILE.parquet")]
    pub export: Option<PathBuf>,
    /// The recording to write.
    #[arg(short, long, default_value = "agile_eye.rrd", value_name = "FILE.rrd")]
    pub output: PathBuf,
    /// Do not write the recording file. The results must go somewhere else (--spawn,
    /// --connect, --stdout, --summary or --export), and -o names no file.
    #[arg(long, conflicts_with = "output")]
    pub no_file: bool,
    /// Also stream to a new Rerun viewer started from PATH.
    #[arg(long)]
    pub spawn: bool,
    /// Also stream to a running Rerun viewer (default rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy",
          value_parser = check_viewer_url)]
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
    /// The robot: a preset's name (`rotacc robot list`) or a robot file.
    #[arg(long, value_name = "NAME|FILE", default_value = "agile-eye")]
    pub robot: String,
    /// One JSON object on stdout instead of the text report.
    #[arg(long)]
    pub json: bool,
}

/// Torsion slices, whole degrees, in the order given.
#[derive(Clone, Debug, PartialEq)]
pub struct Sigmas(pub Vec<i64>);

/// At most this many slices in one run.
pub const MAX_SLICES: usize = 721;

/// The largest torsion accepted, whole degrees, either sign. Within it every torsion, every
/// difference of two and every slice count is exact in both `i64` and `f64`, and the
/// conversion to radians errs by about `1e6 (pi / 180) 2^-53`, 2e-12 rad, a ten-millionth of
/// the smallest `eps`.
pub const MAX_TORSION_DEG: i64 = 1_000_000;

/// The smallest joint error accepted, degrees. The closed-form kinematics round to about
/// 2e-16 rad, so the error pair's relative rounding is about `1.5e-14 deg / eps`, and the
/// certified bounds hold only while that stays far below their relative margin of 1e-9. The
/// limit keeps a factor 100 from the joint error at which dense sampling first beats a
/// certified bound (docs/method.md, section 3.10).
pub const EPS_MIN_DEG: f64 = 1e-3;

/// The largest joint error accepted, degrees: the largest at which the certified bounds are
/// checked against dense sampling (`tests/certified.rs`).
pub const EPS_MAX_DEG: f64 = 10.0;

/// A finite number. Messages quote the text as given: the shortest decimal form of a number
/// such as 1e-300 runs to hundreds of digits.
fn parse_number(s: &str, what: &str) -> Result<f64, String> {
    let x: f64 = s.trim().parse().map_err(|_| format!("{what} {s:?} is not a number"))?;
    if x.is_finite() { Ok(x) } else { Err(format!("{what} must be finite, got {}", s.trim())) }
}

/// A number with no fractional part, in any notation a number takes (`2e2` is 200).
fn parse_whole(s: &str, what: &str) -> Result<f64, String> {
    let x = parse_number(s, what)?;
    if x.fract() == 0.0 { Ok(x) } else { Err(format!("{what} {} is not a whole number", s.trim())) }
}

/// A torsion: whole degrees within [`MAX_TORSION_DEG`]; the range is checked first, since
/// every number that large is whole.
fn parse_torsion(s: &str, what: &str) -> Result<i64, String> {
    let x = parse_number(s, what)?;
    if x.abs() > MAX_TORSION_DEG as f64 {
        return Err(format!("{what} {} is outside [-{MAX_TORSION_DEG}, {MAX_TORSION_DEG}] degrees", s.trim()));
    }
    if x.fract() != 0.0 {
        return Err(format!(
            "{what} {} is not a whole number of degrees (the recording's timeline sigma_deg counts whole degrees)",
            s.trim()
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
        let (start, step, stop) =
            (parse_torsion(a, "torsion")?, parse_torsion(b, "torsion step")?, parse_torsion(c, "torsion")?);
        if step == 0 || (stop - start).signum() * step.signum() < 0 {
            return Err(format!("torsion range {s:?} never reaches {stop} from {start} in steps of {step}"));
        }
        let n = (stop - start) / step + 1;
        if n as usize > MAX_SLICES {
            return Err(format!("torsion range {s:?} has {n} slices, more than {MAX_SLICES}"));
        }
        (0..n).map(|k| start + k * step).collect()
    } else {
        s.split(',').map(|p| parse_torsion(p, "torsion")).collect::<Result<_, _>>()?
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
    if x > 0.0 && x < 180.0 { Ok(x) } else { Err(format!("theta-max must be in (0, 180) degrees, got {}", s.trim())) }
}

/// The largest map side accepted.
pub const MAX_PIXELS: usize = 2001;

fn parse_pixels(s: &str) -> Result<usize, String> {
    let p = parse_whole(s, "pixels")?;
    if !(3.0..=MAX_PIXELS as f64).contains(&p) || p % 2.0 == 0.0 {
        return Err(format!("pixels must be odd and in [3, {MAX_PIXELS}], got {}", s.trim()));
    }
    Ok(p as usize)
}

fn parse_eps(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "eps")?;
    if (EPS_MIN_DEG..=EPS_MAX_DEG).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "eps must be in [{EPS_MIN_DEG}, {EPS_MAX_DEG}] degrees (below {EPS_MIN_DEG} rounding spoils the certified bounds), got {}",
            s.trim()
        ))
    }
}

fn parse_tol(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "tol")?;
    if (1e-12..=1.0).contains(&x) { Ok(x) } else { Err(format!("tol must be in [1e-12, 1], got {}", s.trim())) }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "value")?;
    if x > 0.0 { Ok(x) } else { Err(format!("must be positive, got {}", s.trim())) }
}

fn parse_timeout(s: &str) -> Result<f64, String> {
    let x = parse_number(s, "timeout")?;
    if x > 0.0 && x <= 3600.0 { Ok(x) } else { Err(format!("timeout must be in (0, 3600] seconds, got {x}")) }
}

/// The largest grid accepted per joint.
pub const MAX_SAMPLES: usize = 501;

fn parse_samples(s: &str) -> Result<usize, String> {
    let n = parse_whole(s, "samples")?;
    if !(2.0..=MAX_SAMPLES as f64).contains(&n) {
        return Err(format!("samples must be in [2, {MAX_SAMPLES}], got {}", s.trim()));
    }
    Ok(n as usize)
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
        return Err(format!("theta must be in [0, 180] degrees, got {}", b.trim()));
    }
    Ok(tt)
}

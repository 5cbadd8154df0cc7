//! `rotacc measure`: the options from the arguments, the outputs staged and put in place
//! together once the figures are complete (a bad row leaves every earlier output alone), and
//! the text report.

use super::paths::{Output, PathError, resolve};
use super::staged::{self, Staged};
use crate::cli::{MeasureArgs, RegisterArg};
use crate::input::{InputError, load_robot};
use crate::measure::{FileInput, MeasureOptions, Register, Report, Sample, SampleResult};
use crate::mechanism::Mechanism;
use anyhow::{Context, Result};
use nalgebra::Vector3;
use std::io::Write;

impl MeasureOptions {
    /// The options of `rotacc measure` as given, with its robot read.
    ///
    /// # Errors
    /// Where the robot cannot be read, or `--eps` is given with an axis other than the
    /// robot's (its envelope is for its own axis of symmetry).
    pub fn from_cli_arguments(args: &MeasureArgs) -> Result<Self, InputError> {
        let robot = args.robot.as_deref().map(load_robot).transpose()?.map(Mechanism::new);
        let axis = match (&args.axis, &robot) {
            (Some(a), _) => Vector3::from(*a),
            (None, Some(robot)) => robot.axis_platform(),
            (None, None) => Vector3::z(),
        };
        if let (Some(_), Some(given), Some(robot)) = (args.eps, args.axis, &robot) {
            let a = robot.axis_platform();
            if (Vector3::from(given) - a).norm() > 1e-9 {
                return Err(InputError(format!(
                    "--eps compares with the envelope of robot {:?} about its own axis of symmetry ({:.6},{:.6},{:.6}): drop --axis or give that one",
                    robot.name(),
                    a.x,
                    a.y,
                    a.z
                )));
            }
        }
        Ok(MeasureOptions {
            axis,
            register: match args.register {
                RegisterArg::None => Register::None,
                RegisterArg::Base => Register::Base,
                RegisterArg::BaseTool => Register::BaseAndTool,
            },
            euler: args.euler,
            radians: args.radians,
            robot,
            mode: args.mode,
            iso: args.iso,
            eps: args.eps.map(f64::to_radians),
        })
    }
}

/// The columns the per-sample output appends to the input's.
pub const APPENDED: &str = "alpha_deg,beta_deg,angle_deg,flags";

/// `rotacc measure`.
pub fn measure(args: &MeasureArgs) -> Result<()> {
    let options = MeasureOptions::from_cli_arguments(args)?;
    let input = FileInput { path: args.input.clone(), name: args.input.display().to_string() };
    let (summary, per_sample, recording) = plan(args)?;
    // The header first: a bad one is reported before any output is created.
    let layout = crate::measure::layout_of(&input)?;
    let create = |o: &Output| Staged::create(o, staged::READER_WAIT);
    let mut staged_summary = summary.as_ref().map(create).transpose()?;
    let mut staged_rows = per_sample.as_ref().map(create).transpose()?;
    let mut staged_recording = recording.as_ref().map(create).transpose()?;
    let mut log = staged_recording.as_ref().map(|_| crate::record::measure::MeasureLog::default());
    let mut rows = staged_rows.as_ref().map(|f| RowsWriter::new(f, &layout.names)).transpose()?;
    let report = crate::measure::measure(&input, &options, |s: &Sample, r: &SampleResult| {
        if let Some(log) = log.as_mut() {
            log.add(r);
        }
        if let Some(rows) = rows.as_mut() {
            rows.write(s, r);
        }
    })?;
    if let Some(rows) = rows {
        rows.finish().with_context(|| format!("cannot write {}", args.per_sample.as_ref().expect("rows").display()))?;
    }
    if let Some(file) = staged_summary.as_mut() {
        let summary = Summary::new(args, &options, &input, &layout, &report);
        let mut json = serde_json::to_vec_pretty(&summary).context("cannot write JSON")?;
        json.push(b'\n');
        file.write_all(&json)?;
    }
    if let (Some(file), Some(log)) = (staged_recording.as_ref(), log.as_ref()) {
        write_recording(file, &input, log, &report)?;
    }
    let mut all: Vec<Staged> =
        staged_summary.into_iter().chain(staged_rows.take()).chain(staged_recording.take()).collect();
    staged::commit(&mut all)?;
    if !args.quiet {
        std::io::stdout().lock().write_all(text(&report).as_bytes())?;
    }
    Ok(())
}

/// The summary: what was read and how, then the report.
#[derive(serde::Serialize)]
struct Summary<'r> {
    input: InputFigures,
    parameters: Parameters,
    #[serde(flatten)]
    report: &'r Report,
}

#[derive(serde::Serialize)]
struct InputFigures {
    file: String,
    /// The column sets: `joints`, `quaternion` or `tilt_torsion`; `quaternion`, `matrix` or `euler`.
    nominal: &'static str,
    measured: &'static str,
    has_pose_column: bool,
}

#[derive(serde::Serialize)]
struct Parameters {
    register: &'static str,
    euler: Option<String>,
    angles_in: &'static str,
    iso_convention: String,
    robot: Option<String>,
    mode: String,
}

impl<'r> Summary<'r> {
    fn new(
        args: &MeasureArgs,
        options: &MeasureOptions,
        input: &FileInput,
        layout: &crate::measure::csv::Layout,
        report: &'r Report,
    ) -> Self {
        Summary {
            input: InputFigures {
                file: input.name.clone(),
                nominal: layout.nominal.kind(),
                measured: layout.measured.kind(),
                has_pose_column: layout.pose.is_some(),
            },
            parameters: Parameters {
                register: report.registration.register,
                euler: args.euler.map(|e| e.to_string()),
                angles_in: if args.radians { "radians" } else { "degrees" },
                iso_convention: args.iso.to_string(),
                robot: options.robot.as_ref().map(|m| m.name().to_owned()),
                mode: args.mode.to_string(),
            },
            report,
        }
    }
}

/// The per-sample output: the input's header and rows with [`APPENDED`]; the first failed
/// write is kept and reported at the end (the callback cannot return it).
struct RowsWriter {
    out: std::io::BufWriter<std::fs::File>,
    failed: Option<std::io::Error>,
}

impl RowsWriter {
    fn new(file: &Staged, header: &[String]) -> Result<Self> {
        let mut out = std::io::BufWriter::with_capacity(1 << 16, file.file()?);
        let failed = writeln!(out, "{},{APPENDED}", header.join(",")).err();
        Ok(RowsWriter { out, failed })
    }

    fn write(&mut self, s: &Sample, r: &SampleResult) {
        if self.failed.is_some() {
            return;
        }
        let flags: Vec<&str> = [(s.normalised, "normalised"), (r.outside, "outside_envelope")]
            .iter()
            .filter(|f| f.0)
            .map(|f| f.1)
            .collect();
        let (a, b, angle) = (r.alpha.to_degrees(), r.beta.to_degrees(), r.angle.to_degrees());
        self.failed = writeln!(self.out, "{},{a},{b},{angle},{}", s.row.text, flags.join(";")).err();
    }

    fn finish(mut self) -> std::io::Result<()> {
        match self.failed.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        }
    }
}

/// The recording of a measurement, written whole to `file` (closed before the outputs are put
/// in place).
fn write_recording(
    file: &Staged,
    input: &FileInput,
    log: &crate::record::measure::MeasureLog,
    report: &Report,
) -> Result<()> {
    let sinks = crate::record::Sinks {
        file: Some((file.file()?, file.name())),
        spawn: false,
        connect: None,
        stdout: false,
        viewer_timeout: std::time::Duration::from_secs(10),
    };
    let contents = crate::record::Contents { measure: true, ..Default::default() };
    let id = format!("rotacc-measure-{}", input.name);
    let Some(rec) = crate::record::Recording::open(sinks, &id, &contents)? else { return Ok(()) };
    let notes = format!("# rotacc measure: {}\n\n```\n{}```\n", input.name, text(report));
    crate::record::measure::log_measurement(&rec, log, &notes)?;
    rec.close()?;
    Ok(())
}

/// The outputs' targets: writable, none the same file as another or as the input.
fn plan(args: &MeasureArgs) -> Result<(Option<Output>, Option<Output>, Option<Output>)> {
    let output = |option: &'static str, p: &Option<std::path::PathBuf>| -> Result<Option<Output>> {
        p.as_deref().map(|p| Ok(Output { option, given: p.to_path_buf(), target: resolve(p)? })).transpose()
    };
    let (summary, per_sample) = (output("--summary", &args.summary)?, output("--per-sample", &args.per_sample)?);
    let recording = output("-o", &args.output)?;
    let input = resolve(&args.input).ok();
    let outputs: Vec<&Output> = [&summary, &per_sample, &recording].into_iter().flatten().collect();
    for (k, o) in outputs.iter().enumerate() {
        if input.as_ref().is_some_and(|i| o.target.same_file(i)) {
            let first = format!("{} {}", o.option, o.given.display());
            return Err(PathError::SameFile { first, second: format!("the input {}", args.input.display()) }.into());
        }
        if let Some(other) = outputs[k + 1..].iter().find(|p| p.target.same_file(&o.target)) {
            let (first, second) =
                (format!("{} {}", o.option, o.given.display()), format!("{} {}", other.option, other.given.display()));
            return Err(PathError::SameFile { first, second }.into());
        }
    }
    Ok((summary, per_sample, recording))
}

/// The text report.
fn text(r: &Report) -> String {
    let mut t = String::new();
    let g = &r.registration;
    t += &format!(
        "rotacc measure: {} samples, {} poses ({} values normalised)\n",
        r.samples, r.poses_count, r.normalised
    );
    t += &format!("registration: {}\n", g.register);
    if g.register != "none" {
        let x = &g.base_in_instrument;
        t += &format!(
            "  base in instrument: {:.6} deg about {:?}\n",
            x.angle_deg,
            x.axis.map(|v| (v * 1e6).round() / 1e6)
        );
        if g.register == "base+tool" {
            let y = &g.marker_in_tool;
            t += &format!(
                "  marker in tool:     {:.6} deg about {:?}\n",
                y.angle_deg,
                y.axis.map(|v| (v * 1e6).round() / 1e6)
            );
        }
        t += &format!("  residual angles: rms {:.6} deg, max {:.6} deg\n", g.residual_deg.rms, g.residual_deg.max);
    }
    for (name, s) in [("alpha", &r.alpha_deg), ("beta", &r.beta_deg), ("angle", &r.angle_deg)] {
        t += &format!("{name:>5} (deg): max {:.6}  mean {:.6}  rms {:.6}  p95 {:.6}\n", s.max, s.mean, s.rms, s.p95);
    }
    let iso = &r.iso_9283;
    t += &format!(
        "ISO 9283 orientation accuracy ({}), largest |a|, |b|, |c| over the poses (deg):\n  base frame:       {:.6} {:.6} {:.6}\n  instrument frame: {:.6} {:.6} {:.6}\n",
        iso.convention,
        iso.base_max_abs_deg[0],
        iso.base_max_abs_deg[1],
        iso.base_max_abs_deg[2],
        iso.instrument_max_abs_deg[0],
        iso.instrument_max_abs_deg[1],
        iso.instrument_max_abs_deg[2]
    );
    if let Some(e) = &r.envelope {
        t += &format!(
            "envelope (joint errors within {} deg, certified): {} samples beyond it, at {} of {} poses ({} poses unbounded)\n",
            e.eps_deg, e.outside_samples, e.poses_outside, r.poses_count, e.poses_unbounded
        );
    }
    t
}

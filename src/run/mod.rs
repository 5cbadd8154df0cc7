//! Running the commands: `sweep` (the sweep and its outputs: recording, summary, report)
//! and `pose`. Only orchestration: the configuration is [`crate::options`], the
//! computation [`crate::sweep`], the recording [`crate::record`].

pub mod estimate;
mod export_file;
pub mod interrupt;
pub mod measure;
pub mod paths;
mod progress;
pub mod staged;
mod stdout;
pub mod summary;

pub use interrupt::{end, on_signal, say};

use crate::cli::{Cli, Command, PoseArgs, RobotArgs, RobotCommand, SweepArgs};
use crate::mechanism::Mechanism;
use crate::options::{Method, Outputs, SweepOptions};
use crate::pose::PoseReport;
use crate::record::{self, Contents, Recording, Sinks};
use crate::robot::report::RobotReport;
use crate::robot::singularity::slice_singularities;
use crate::sweep::compare::compare_slice;
use crate::sweep::designs::{KeptSlice, compare_designs};
use crate::sweep::modes::sweep_modes;
use crate::sweep::worst_pose::worst_pose;
use crate::sweep::{Maximizer, Slice, SweepParams, sweep_slice};
use anyhow::{Context, Result};
use estimate::Estimate;
use export_file::ExportTable;
use paths::{Plan, Target};
use progress::Progress;
use staged::Staged;
use std::io::Write;
use std::time::Instant;
use summary::{CompareFigures, DesignSummary, ModesFigures, SliceSummary, Summary};

/// Runs the command of `cli` (`sweep` when none is given).
pub fn run(cli: &Cli) -> Result<()> {
    match &cli.command {
        Some(Command::Pose(args)) => pose(args),
        Some(Command::Robot(args)) => robot(args),
        Some(Command::Measure(args)) => measure::measure(args),
        Some(Command::Sweep(args)) => sweep(args),
        None => sweep(&cli.sweep),
    }
}

/// The exit status of a failed run: 2 for bad input (a robot that cannot be read, an output
/// path that cannot be written, found before anything is computed), 1 for anything else.
pub fn exit_status(e: &anyhow::Error) -> u8 {
    let bad_input = e.downcast_ref::<paths::PathError>().is_some()
        || e.downcast_ref::<crate::input::InputError>().is_some()
        || matches!(e.downcast_ref::<crate::measure::MeasureError>(), Some(crate::measure::MeasureError::Input(_)));
    if bad_input { 2 } else { 1 }
}

/// The error and its causes on one line, `error: cause: cause`, a cause left out where the text
/// before it already ends with it (a library's error that repeats its source's message).
pub fn describe(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.is_empty() {
            line = text;
        } else if !line.ends_with(&text) {
            line = format!("{line}: {text}");
        }
    }
    line
}

/// `rotacc sweep`: the outputs are checked and staged before anything is computed, and put
/// in place together once all are complete.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let options = SweepOptions::from_cli_arguments(args)?;
    let plan = Plan::check(&options.outputs)?;
    announce(&options, &plan)?;
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(options.threads).build().context("cannot start worker threads")?;
    let create = |o: &paths::Output| Staged::create(o, options.outputs.viewer_timeout);
    let mut recording_file = plan.recording.as_ref().map(create).transpose()?;
    let mut summary_file = plan.summary.as_ref().map(create).transpose()?;
    let mut export_file = plan.export.as_ref().map(create).transpose()?;
    let recording = open_recording(&options, recording_file.as_ref())?;
    if options.outputs.stdout {
        stdout::watch();
    }
    let robots: Vec<&Mechanism> = options.designs.iter().collect();
    if let Some(rec) = &recording {
        record::log_static_scene(rec, &options.parameters, &options.sweep.raster, &options.scales, &robots)?;
    }
    let mut export = export_file.as_ref().map(|f| ExportTable::create(f, &options.parameters)).transpose()?;
    let method = options.method.maximizer();
    let pixels = options.sweep.raster.len() * options.sweep.sigmas_deg.len() * robots.len();
    let progress = Progress::new(pixels as u64, options.outputs.quiet);
    let files = [&recording_file, &summary_file, &export_file];
    let shared = SliceShared {
        pool: &pool,
        method: method.as_ref(),
        progress: &progress,
        recording: recording.as_ref(),
        // With no other output, a viewer that fails leaves nothing to compute for.
        viewer_is_all: files.iter().all(|f| f.is_none()) && !options.outputs.stdout,
    };
    let (slices, designs) = sweep_designs(&options, &robots, &shared, export.as_mut())?;
    progress.finish();
    let viewer_failure = recording.map(Recording::close).transpose()?.and_then(|c| c.viewer_failure);
    if let Some(table) = export {
        table.finish()?;
    }
    let summary = Summary { parameters: options.parameters.clone(), slices, designs };
    if let Some(file) = &mut summary_file {
        let json = serde_json::to_string_pretty(&summary).context("cannot serialise the summary")?;
        file.write_all(json.as_bytes())?;
    }
    let mut staged: Vec<Staged> =
        recording_file.take().into_iter().chain(summary_file.take()).chain(export_file.take()).collect();
    staged::commit(&mut staged)?;
    print_report(&options.outputs, plan.writes_stdout, &summary);
    viewer_failure.map_or(Ok(()), |e| Err(e.into()))
}

/// Prints the estimates of a long run, and refuses one whose recording cannot fit on its disk
/// or whose memory cannot fit in the machine's.
fn announce(options: &SweepOptions, plan: &Plan) -> Result<()> {
    let estimate = Estimate::of(options);
    let file = plan.recording.as_ref().and_then(|o| match &o.target {
        Target::Replace { path, .. } => path.parent(),
        Target::InPlace { .. } => None,
    });
    if let Some(dir) = file
        && let Ok(free) = estimate::free_space(dir)
    {
        estimate.check_room(dir, free)?;
    }
    if let Some(available) = estimate::available_memory() {
        estimate.check_memory(available)?;
    }
    if estimate.is_long(file.is_some()) {
        say(&format!("rotacc: {}", estimate.describe(file.is_some())));
    }
    Ok(())
}

/// Opens the recording on the sinks of `o`, its file being `file`; `None` when there is none.
fn open_recording(o: &SweepOptions, file: Option<&Staged>) -> Result<Option<Recording>> {
    let file = match file {
        Some(f) => Some((f.file()?, f.name())),
        None => None,
    };
    let sinks = Sinks {
        file,
        spawn: o.outputs.spawn,
        connect: o.outputs.connect.as_deref(),
        stdout: o.outputs.stdout,
        viewer_timeout: o.outputs.viewer_timeout,
    };
    let contents = Contents {
        gaps: matches!(o.method, Method::Certified { .. }),
        compare: o.compare,
        modes: o.all_modes,
        other_robot: !o.sweep.mechanism.closed_form(),
        designs: if o.designs.len() > 1 {
            o.designs.iter().map(|m| (m.name().to_owned(), record::design_path(m.name()))).collect()
        } else {
            Vec::new()
        },
        measure: false,
    };
    Ok(Recording::open(sinks, &o.outputs.recording_id, &contents)?)
}

/// What every slice of a sweep (of one design) shares.
struct SliceRun<'a> {
    options: &'a SweepOptions,
    /// The sweep of this design: `options.sweep` with its robot.
    params: &'a SweepParams,
    /// Its subtree of the recording, where there are several designs.
    scope: Option<String>,
    shared: &'a SliceShared<'a>,
}

/// What the slices of every design share.
struct SliceShared<'a> {
    pool: &'a rayon::ThreadPool,
    method: &'a dyn Maximizer,
    progress: &'a Progress,
    recording: Option<&'a Recording>,
    /// The viewers are the only output: a failed one ends the run.
    viewer_is_all: bool,
}

/// Every design's slices, one design after another (each in its subtree of the recording where
/// there are several): the first design's summaries, and with several the designs' table.
fn sweep_designs(
    options: &SweepOptions,
    robots: &[&Mechanism],
    shared: &SliceShared,
    mut export: Option<&mut ExportTable>,
) -> Result<(Vec<SliceSummary>, Vec<DesignSummary>)> {
    // Designs side by side keep what their comparison needs of each slice; one design keeps
    // nothing of a slice once it is recorded, exported and summarised.
    let keep = robots.len() > 1;
    let mut designs: Vec<(Vec<SliceSummary>, Vec<KeptSlice>)> = Vec::new();
    for mechanism in &options.designs {
        let params = SweepParams { mechanism: mechanism.clone(), ..options.sweep.clone() };
        let runner = SliceRun { options, params: &params, scope: record::design_scope(robots, mechanism), shared };
        let run = options
            .sweep
            .sigmas_deg
            .iter()
            .map(|&s| runner.run(s, export.as_deref_mut(), keep))
            .collect::<Result<Vec<_>>>()?;
        let (summaries, kept): (Vec<SliceSummary>, Vec<Option<KeptSlice>>) = run.into_iter().unzip();
        designs.push((summaries, kept.into_iter().flatten().collect()));
    }
    let slices: Vec<Vec<KeptSlice>> = designs.iter_mut().map(|(_, s)| std::mem::take(s)).collect();
    let table = if robots.len() > 1 {
        robots
            .iter()
            .zip(compare_designs(&slices))
            .map(|(m, slices)| DesignSummary {
                robot: m.name().to_owned(),
                robot_hash: format!("{:016x}", m.robot().fingerprint),
                slices,
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok((designs.into_iter().next().map(|(s, _)| s).unwrap_or_default(), table))
}

impl SliceRun<'_> {
    /// Sweeps the slice `sigma_deg`, records it and exports it with what else was asked for;
    /// its summary, timed on the sweep alone, and where `keep`, what the designs' comparison
    /// needs of it.
    fn run(
        &self,
        sigma_deg: i64,
        export: Option<&mut ExportTable>,
        keep: bool,
    ) -> Result<(SliceSummary, Option<KeptSlice>)> {
        let (o, p) = (self.options, self.params);
        let name = self.scope.as_ref().map_or(String::new(), |_| format!("{}: ", p.mechanism.name()));
        self.shared.progress.message(format!("{name}σ = {sigma_deg}°"));
        let start = Instant::now();
        let slice = self
            .shared
            .pool
            .install(|| sweep_slice(p, sigma_deg, self.shared.method, &|n| self.shared.progress.inc(n)));
        let wall_s = start.elapsed().as_secs_f64();
        let stats = slice.stats();
        if let Some(rec) = self.shared.recording {
            let mechanism = &p.mechanism;
            let pose = stats.worst_alpha.as_ref().and_then(|w| worst_pose(&slice, w, p.mode, mechanism));
            // Singularities not known in closed form are traced on a grid twice as fine as the
            // map (at most 721 nodes a side).
            let found = mechanism.singularity_curves().is_none().then(|| {
                let nodes = (2 * p.raster.pixels + 1).min(721);
                let sigma = crate::sweep::torsion(sigma_deg);
                let robot = mechanism.robot();
                self.shared.pool.install(|| slice_singularities(robot, p.mode, sigma, p.raster.theta_max, nodes))
            });
            rec.in_scope(self.scope.as_deref(), || {
                record::log_slice(rec, &o.scales, &slice, &stats, pose.as_ref(), mechanism, found.as_ref())
            })?;
        }
        let compare = o.compare.then(|| self.compare(&slice)).transpose()?;
        let modes = o.all_modes.then(|| self.modes(&slice)).transpose()?;
        if let Some(rec) = self.shared.recording {
            // Slices go out as they finish, so a live viewer fills in during the sweep.
            rec.flush()?;
            if self.shared.viewer_is_all
                && let Some(e) = rec.viewer_failure()
            {
                return Err(e.into());
            }
        }
        if let Some(table) = export {
            table.write(&slice, p.mechanism.name())?;
        }
        Ok((SliceSummary { stats, wall_s, compare, modes }, keep.then(|| KeptSlice::of(&slice))))
    }

    /// `--compare` on `slice`, recorded if there is a recording; its figures.
    fn compare(&self, slice: &Slice) -> Result<CompareFigures> {
        let cmp = self.shared.pool.install(|| compare_slice(&self.options.sweep, slice.sigma_deg, &slice.pixels));
        let summary = cmp.summary();
        if let Some(rec) = self.shared.recording {
            record::log_compare(rec, &self.options.scales, &cmp, &summary)?;
        }
        Ok(CompareFigures::from(&summary))
    }

    /// `--mode all` on `slice`, recorded if there is a recording; its figures.
    fn modes(&self, slice: &Slice) -> Result<ModesFigures> {
        let modes = self.shared.pool.install(|| sweep_modes(&self.options.sweep, slice, self.shared.method));
        if let Some(rec) = self.shared.recording {
            record::log_modes(rec, &self.options.scales, &modes)?;
        }
        Ok(ModesFigures::from(&modes))
    }
}

/// The text report, one line per slice (on stderr when an output is stdout).
fn print_report(outputs: &Outputs, writes_stdout: bool, summary: &Summary) {
    if outputs.quiet {
        return;
    }
    let mut out: Box<dyn Write> = if writes_stdout { Box::new(std::io::stderr()) } else { Box::new(std::io::stdout()) };
    let report = summary::report(&summary.slices);
    let _ = out.write_all(report.as_bytes());
    if !summary.designs.is_empty() {
        let _ = out.write_all(summary::designs_report(&summary.designs).as_bytes());
    }
    if let Some(path) = &outputs.recording {
        let _ = writeln!(out, "wrote {}", path.display());
    }
}

/// `rotacc pose`.
pub fn pose(args: &PoseArgs) -> Result<()> {
    let report = PoseReport::new(&Mechanism::new(crate::input::load_robot(&args.robot)?), args.tt, args.mode);
    write_report(&report, args.json, || report.to_text())
}

/// A report on stdout: one JSON object on a line, or its text.
fn write_report(report: &impl serde::Serialize, json: bool, text: impl FnOnce() -> String) -> Result<()> {
    let mut out = std::io::stdout().lock();
    if json {
        serde_json::to_writer(&mut out, report).context("cannot write JSON")?;
        writeln!(out)?;
    } else {
        out.write_all(text().as_bytes())?;
    }
    Ok(())
}

/// `rotacc robot list` and `rotacc robot show`.
pub fn robot(args: &RobotArgs) -> Result<()> {
    match &args.command {
        RobotCommand::List => {
            let mut out = std::io::stdout().lock();
            for (name, _) in crate::robot::presets::PRESETS {
                writeln!(out, "{name}")?;
            }
            Ok(())
        }
        RobotCommand::Show(show) => {
            let report = RobotReport::new(&crate::input::load_robot(&show.robot)?);
            write_report(&report, show.json, || report.to_text())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_that_repeats_the_message_before_it_is_left_out() {
        let full = || std::io::Error::from_raw_os_error(28);
        // A library's error whose text is its source's, under the run's context.
        #[derive(Debug)]
        struct Repeats(std::io::Error);
        impl std::fmt::Display for Repeats {
            fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "{}", self.0)
            }
        }
        impl std::error::Error for Repeats {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let e = anyhow::Error::new(Repeats(full())).context("cannot write t.parquet");
        let text = full().to_string();
        assert_eq!(describe(&e), format!("cannot write t.parquet: {text}"));
        let plain = anyhow::Error::new(full()).context("cannot write t.json");
        assert_eq!(describe(&plain), format!("cannot write t.json: {text}"));
    }
}

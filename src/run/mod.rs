//! Running the commands: `sweep` (the sweep and its outputs: recording, summary, report)
//! and `pose`. Only orchestration: the configuration is [`crate::options`], the
//! computation [`crate::sweep`], the recording [`crate::record`].

mod export_file;
mod progress;
pub mod staged;
pub mod summary;

pub use staged::remove_partial_files;

use crate::cli::{Cli, Command, PoseArgs, SweepArgs};
use crate::options::{Method, Outputs, SweepOptions};
use crate::pose::PoseReport;
use crate::record::{self, Contents, Recording, Sinks};
use crate::sweep::compare::compare_slice;
use crate::sweep::modes::sweep_modes;
use crate::sweep::worst_pose::worst_pose;
use crate::sweep::{Maximizer, Slice, sweep_slice};
use anyhow::{Context, Result};
use export_file::ExportFile;
use progress::Progress;
use staged::{Staged, write_atomic};
use std::io::Write;
use std::time::Instant;
use summary::{CompareFigures, ModesFigures, SliceSummary, Summary};

/// Runs the command of `cli` (`sweep` when none is given).
pub fn run(cli: &Cli) -> Result<()> {
    match &cli.command {
        Some(Command::Pose(args)) => pose(args),
        Some(Command::Sweep(args)) => sweep(args),
        None => sweep(&cli.sweep),
    }
}

/// `rotacc sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let options = SweepOptions::from_cli_arguments(args);
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(options.threads).build().context("cannot start worker threads")?;
    // Nothing is created before the summary's and the export's directories are known to exist.
    for path in [&options.outputs.summary, &options.outputs.export].into_iter().flatten() {
        staged::target_dir(path)?;
    }
    let recording = RecordingOutput::open(&options)?;
    if let Some(r) = &recording {
        record::log_static_scene(&r.rec, &options.parameters, &options.sweep.raster, &options.scales)?;
    }
    let method = options.method.maximizer();
    let pixels = options.sweep.raster.len() * options.sweep.sigmas_deg.len();
    let progress = Progress::new(pixels as u64, options.outputs.quiet);
    let runner = SliceRun {
        options: &options,
        pool: &pool,
        method: method.as_ref(),
        progress: &progress,
        recording: recording.as_ref().map(|r| &r.rec),
    };
    let mut export =
        options.outputs.export.as_deref().map(|p| ExportFile::create(p, &options.parameters)).transpose()?;
    let slices =
        options.sweep.sigmas_deg.iter().map(|&s| runner.run(s, export.as_mut())).collect::<Result<Vec<_>>>()?;
    progress.finish();
    if let Some(r) = recording {
        r.close()?;
    }
    if let Some(e) = export {
        e.commit()?;
    }
    let summary = Summary { parameters: options.parameters.clone(), slices };
    if let Some(path) = &options.outputs.summary {
        let json = serde_json::to_string_pretty(&summary).context("cannot serialise the summary")?;
        write_atomic(path, json.as_bytes())?;
    }
    print_report(&options.outputs, &summary.slices);
    Ok(())
}

/// The recording and the file it is staged in.
struct RecordingOutput {
    rec: Recording,
    file: Option<Staged>,
}

impl RecordingOutput {
    /// Opens the recording on the sinks of `o`; `None` when there is none.
    fn open(o: &SweepOptions) -> Result<Option<Self>> {
        let file = o.outputs.recording.as_deref().map(Staged::new).transpose()?;
        let sinks = Sinks {
            file: file.as_ref().map(Staged::temp),
            spawn: o.outputs.spawn,
            connect: o.outputs.connect.as_deref(),
            stdout: o.outputs.stdout,
        };
        let contents =
            Contents { gaps: matches!(o.method, Method::Certified { .. }), compare: o.compare, modes: o.all_modes };
        Ok(Recording::open(&sinks, &o.outputs.recording_id, &contents)?.map(|rec| RecordingOutput { rec, file }))
    }

    /// Closes the recording, then moves its file onto the target.
    fn close(self) -> Result<()> {
        self.rec.close()?;
        self.file.map_or(Ok(()), Staged::commit)
    }
}

/// What every slice of a sweep shares.
struct SliceRun<'a> {
    options: &'a SweepOptions,
    pool: &'a rayon::ThreadPool,
    method: &'a dyn Maximizer,
    progress: &'a Progress,
    recording: Option<&'a Recording>,
}

impl SliceRun<'_> {
    /// Sweeps the slice `sigma_deg`, computes what else was asked for, records and exports
    /// it; its summary, timed on the sweep alone.
    fn run(&self, sigma_deg: i64, export: Option<&mut ExportFile>) -> Result<SliceSummary> {
        let o = self.options;
        self.progress.message(format!("σ = {sigma_deg}°"));
        let start = Instant::now();
        let slice = self.pool.install(|| sweep_slice(&o.sweep, sigma_deg, self.method, &|n| self.progress.inc(n)));
        let wall_s = start.elapsed().as_secs_f64();
        let stats = slice.stats();
        if let Some(rec) = self.recording {
            let pose = stats.worst_alpha.as_ref().and_then(|w| worst_pose(&slice, w, o.sweep.mode));
            record::log_slice(rec, &o.scales, &slice, &stats, pose.as_ref())?;
        }
        let compare = o.compare.then(|| self.compare(&slice)).transpose()?;
        let modes = o.all_modes.then(|| self.modes(&slice)).transpose()?;
        if let Some(rec) = self.recording {
            // Slices go out as they finish, so a live viewer fills in during the sweep.
            rec.flush()?;
        }
        if let Some(e) = export {
            e.write(&slice)?;
        }
        Ok(SliceSummary { stats, wall_s, compare, modes })
    }

    /// `--compare` on `slice`, recorded if there is a recording; its figures.
    fn compare(&self, slice: &Slice) -> Result<CompareFigures> {
        let cmp = self.pool.install(|| compare_slice(&self.options.sweep, slice.sigma_deg, &slice.pixels));
        let summary = cmp.summary();
        if let Some(rec) = self.recording {
            record::log_compare(rec, &self.options.scales, &cmp, &summary)?;
        }
        Ok(CompareFigures::from(&summary))
    }

    /// `--mode all` on `slice`, recorded if there is a recording; its figures.
    fn modes(&self, slice: &Slice) -> Result<ModesFigures> {
        let modes = self.pool.install(|| sweep_modes(&self.options.sweep, slice, self.method));
        if let Some(rec) = self.recording {
            record::log_modes(rec, &self.options.scales, &modes)?;
        }
        Ok(ModesFigures::from(&modes))
    }
}

/// The text report, one line per slice (on stderr when the recording streams to stdout).
fn print_report(outputs: &Outputs, slices: &[SliceSummary]) {
    if outputs.quiet {
        return;
    }
    let mut out: Box<dyn Write> =
        if outputs.stdout { Box::new(std::io::stderr()) } else { Box::new(std::io::stdout()) };
    let report = summary::report(slices);
    let _ = out.write_all(report.as_bytes());
    if let Some(path) = &outputs.recording {
        let _ = writeln!(out, "wrote {}", path.display());
    }
}

/// `rotacc pose`.
pub fn pose(args: &PoseArgs) -> Result<()> {
    let report = PoseReport::new(args.tt, args.mode);
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &report).context("cannot write JSON")?;
        writeln!(out)?;
    } else {
        out.write_all(report.to_text().as_bytes())?;
    }
    Ok(())
}

//! Running the commands: the sweep with its outputs (recording, summary, report), and pose.
//! Outputs are written to a temporary file beside the target and renamed when complete, so
//! a failed or interrupted run never truncates or clobbers an earlier result.

use crate::cli::{MethodArg, Modes, PoseArgs, SweepArgs};
use crate::pose::PoseReport;
use crate::record::{self, Layout};
use crate::sweep::{Certified, Corners, Grid, Maximizer, Raster, SliceStats, SweepParams, sweep_slice};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The parameters as the summary and the recording state them (degrees).
#[derive(Clone, Debug, Serialize)]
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
    pub threads: usize,
}

/// One slice of the summary.
#[derive(Debug, Serialize)]
pub struct SliceSummary {
    #[serde(flatten)]
    pub stats: SliceStats,
    pub wall_s: f64,
}

/// The summary JSON: `{"parameters": ..., "slices": [...]}`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub parameters: Parameters,
    pub slices: Vec<SliceSummary>,
}

impl Parameters {
    /// From the validated arguments.
    pub fn of(args: &SweepArgs, threads: usize) -> Self {
        Parameters {
            sigma_deg: args.sigma.0.clone(),
            theta_max_deg: args.theta_max,
            pixels: args.pixels,
            eps_deg: args.eps,
            method: match args.method {
                MethodArg::Grid => "grid",
                MethodArg::Corners => "corners",
                MethodArg::Certified => "certified",
            },
            samples: (args.method == MethodArg::Grid).then_some(args.samples),
            tol: (args.method == MethodArg::Certified).then_some(args.tol),
            budget: (args.method == MethodArg::Certified).then_some(args.budget),
            mode: args.mode.to_string(),
            threads,
        }
    }

    /// A markdown list.
    pub fn markdown(&self) -> String {
        let mut samples = self
            .samples
            .map_or(String::new(), |n| format!(", N = {n} samples per joint ({} solves per pixel)", n * n * n));
        if let (Some(tol), Some(budget)) = (self.tol, self.budget) {
            samples = format!(", relative tolerance {tol:e}, budget {budget} regions per pixel and measure");
        }
        format!(
            "- torsion slices σ: {:?} deg\n- disc: θ ≤ {}°, {} x {} pixels\n- joint errors: ±{}° on each actuated joint\n\
             - method: {}{samples}\n- working mode: {}\n",
            self.sigma_deg, self.theta_max_deg, self.pixels, self.pixels, self.eps_deg, self.method, self.mode
        )
    }

    /// A stable id: equal parameters give equal recordings (thread count excluded: results
    /// do not depend on it).
    pub fn recording_id(&self) -> String {
        let key = format!(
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
        // FNV-1a, 64 bits: stable across platforms and Rust versions.
        let hash = key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
        format!("rotacc-{hash:016x}")
    }
}

/// Temporary files of [`Staged`] writes in progress, removed by [`remove_partial_files`]
/// when the run is interrupted.
static PARTIAL_FILES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes every temporary file of a write in progress (for a Ctrl-C handler: the targets
/// are untouched, and no partial file is left behind).
pub fn remove_partial_files() {
    if let Ok(files) = PARTIAL_FILES.lock() {
        for f in files.iter() {
            let _ = std::fs::remove_file(f);
        }
    }
}

fn forget_partial_file(path: &Path) {
    if let Ok(mut files) = PARTIAL_FILES.lock() {
        files.retain(|f| f != path);
    }
}

/// A file written under a temporary name beside its target, renamed on [`Staged::commit`];
/// removed if dropped uncommitted or if the run is interrupted.
pub struct Staged {
    target: PathBuf,
    temp: PathBuf,
    committed: bool,
}

impl Staged {
    /// Plans a write of `target`; checks that its directory exists.
    pub fn new(target: &Path) -> Result<Self> {
        let dir = target_dir(target)?;
        let name = target.file_name().context("output path has no file name")?.to_string_lossy();
        let temp = dir.join(format!(".{name}.partial-{}", std::process::id()));
        if let Ok(mut files) = PARTIAL_FILES.lock() {
            files.push(temp.clone());
        }
        Ok(Staged { target: target.to_path_buf(), temp, committed: false })
    }

    /// The temporary path to write to.
    pub fn temp(&self) -> &Path {
        &self.temp
    }

    /// Renames the temporary file onto the target.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.temp, &self.target)
            .with_context(|| format!("cannot move {} to {}", self.temp.display(), self.target.display()))?;
        forget_partial_file(&self.temp);
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temp);
            forget_partial_file(&self.temp);
        }
    }
}

/// The directory `target` will be written in, which must exist.
fn target_dir(target: &Path) -> Result<PathBuf> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        anyhow::bail!("cannot write {}: directory {} does not exist", target.display(), dir.display());
    }
    Ok(dir)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let staged = Staged::new(path)?;
    let mut f =
        std::fs::File::create(staged.temp()).with_context(|| format!("cannot create {}", staged.temp().display()))?;
    f.write_all(bytes)
        .and_then(|_| f.sync_all())
        .with_context(|| format!("cannot write {}", staged.temp().display()))?;
    staged.commit()
}

fn make_method(args: &SweepArgs) -> Box<dyn Maximizer> {
    match args.method {
        MethodArg::Grid => Box::new(Grid { samples: args.samples }),
        MethodArg::Corners => Box::new(Corners),
        MethodArg::Certified => Box::new(Certified { tol: args.tol, budget: args.budget as usize }),
    }
}

/// A progress bar on stderr that appears only once a run has lasted a second, and never
/// when stderr is not a terminal or `quiet`.
struct Progress {
    bar: Option<ProgressBar>,
    start: Instant,
}

impl Progress {
    fn new(total: u64, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:40} {percent}% slice {msg} (eta {eta})",
                )
                .expect("valid template"),
            );
            bar
        });
        Progress { bar, start: Instant::now() }
    }

    fn inc(&self, n: u64) {
        if let Some(bar) = &self.bar {
            if bar.is_hidden() && self.start.elapsed() > Duration::from_secs(1) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
            }
            bar.inc(n);
        }
    }

    fn message(&self, m: String) {
        if let Some(bar) = &self.bar {
            bar.set_message(m);
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The sinks of the recording.
struct Recording {
    rec: rerun::RecordingStream,
    file: Option<Staged>,
}

fn open_recording(args: &SweepArgs, params: &Parameters) -> Result<Option<Recording>> {
    use rerun::sink::{FileSink, GrpcSink, LogSink};
    let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
    let file = if args.no_file { None } else { Some(Staged::new(&args.output)?) };
    if let Some(f) = &file {
        sinks.push(Box::new(FileSink::new(f.temp()).with_context(|| format!("cannot create {}", f.temp().display()))?));
    }
    if args.spawn {
        let info = rerun::spawn(&rerun::SpawnOptions::default())
            .context("cannot start a Rerun viewer (is `rerun` on PATH?)")?;
        let uri = format!("rerun+http://127.0.0.1:{}/proxy", info.port).parse().context("viewer address")?;
        sinks.push(Box::new(GrpcSink::new(uri)));
    }
    if let Some(url) = &args.connect {
        let uri = url.parse().map_err(|e| anyhow::anyhow!("invalid viewer URL {url:?}: {e}"))?;
        sinks.push(Box::new(GrpcSink::new(uri)));
    }
    if args.stdout {
        if std::io::stdout().is_terminal() {
            anyhow::bail!("--stdout would write binary data to a terminal: pipe it, e.g. `rotacc --stdout | rerun -`");
        }
        sinks.push(Box::new(FileSink::stdout().context("cannot stream to stdout")?));
    }
    if sinks.is_empty() {
        return Ok(None);
    }
    let id = args.recording_id.clone().unwrap_or_else(|| params.recording_id());
    let rec = rerun::RecordingStreamBuilder::new(record::APP_ID)
        .recording_id(id)
        .batcher_config(rerun::log::ChunkBatcherConfig::NEVER)
        .with_blueprint(record::blueprint(args.method == MethodArg::Certified, args.compare, args.mode == Modes::All))
        .set_sinks(sinks)
        .context("cannot open the recording")?;
    rec.set_log_time_enabled(false);
    Ok(Some(Recording { rec, file }))
}

fn send_properties(rec: &rerun::RecordingStream, p: &Parameters) -> Result<()> {
    let mut values = rerun::AnyValues::default()
        .with_component::<rerun::components::Text>("sigma_deg", [format!("{:?}", p.sigma_deg)])
        .with_component::<rerun::components::Scalar>("theta_max_deg", [p.theta_max_deg])
        .with_component::<rerun::components::Scalar>("pixels", [p.pixels as f64])
        .with_component::<rerun::components::Scalar>("eps_deg", [p.eps_deg])
        .with_component::<rerun::components::Text>("method", [p.method])
        .with_component::<rerun::components::Text>("mode", [p.mode.clone()]);
    if let Some(n) = p.samples {
        values = values.with_component::<rerun::components::Scalar>("samples", [n as f64]);
    }
    if let (Some(tol), Some(budget)) = (p.tol, p.budget) {
        values = values
            .with_component::<rerun::components::Scalar>("tol", [tol])
            .with_component::<rerun::components::Scalar>("budget", [budget as f64]);
    }
    rec.send_property("parameters", &values)?;
    Ok(())
}

/// `rotacc sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let threads = args.threads.map_or_else(rayon::current_num_threads, |t| t as usize);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("cannot start worker threads")?;
    let params = Parameters::of(args, threads);
    let raster = Raster { pixels: args.pixels, theta_max: args.theta_max.to_radians() };
    let sweep_params = SweepParams {
        sigmas_deg: args.sigma.0.clone(),
        raster,
        eps: args.eps.to_radians(),
        mode: args.mode.main(),
    };
    let layout = Layout {
        raster,
        color_max_deg: args.color_max.unwrap_or(6.0 * args.eps),
        amplification_max: args.color_max.map_or(6.0, |c| c / args.eps),
        tol: (args.method == MethodArg::Certified).then_some(args.tol),
    };
    // Nothing is created before the summary's directory is known to exist.
    if let Some(path) = &args.summary {
        target_dir(path)?;
    }
    let recording = open_recording(args, &params)?;
    if let Some(r) = &recording {
        send_properties(&r.rec, &params)?;
        record::log_static_scene(&r.rec, &layout, &record::about_markdown(&params.markdown(), &layout))?;
    }
    let method = make_method(args);
    let progress = Progress::new((raster.len() * sweep_params.sigmas_deg.len()) as u64, args.quiet);
    let mut slices = Vec::new();
    let mut report = String::new();
    for &sigma in &sweep_params.sigmas_deg {
        progress.message(format!("σ = {sigma}°"));
        let start = Instant::now();
        let slice = pool.install(|| sweep_slice(&sweep_params, sigma, method.as_ref(), &|n| progress.inc(n)));
        let wall_s = start.elapsed().as_secs_f64();
        let stats = slice.stats();
        if let Some(r) = &recording {
            record::log_slice(&r.rec, &layout, &slice, &stats, args.mode.main())?;
            if args.compare {
                let cmp = pool.install(|| crate::sweep::compare::compare_slice(&sweep_params, sigma, &slice.pixels));
                record::log_compare(&r.rec, &layout, &cmp)?;
            }
            if args.mode == Modes::All {
                log_all_modes(&r.rec, &layout, &pool, &sweep_params, sigma, &slice, method.as_ref())?;
            }
            // Slices go out as they finish, so a live viewer fills in during the sweep.
            r.rec.flush_blocking().context("cannot write the recording")?;
        }
        report.push_str(&report_line(&stats, wall_s));
        slices.push(SliceSummary { stats, wall_s });
    }
    progress.finish();
    if let Some(Recording { rec, file }) = recording {
        rec.flush_blocking().context("cannot write the recording")?;
        // Dropping the last handle writes the file's footer; only then is it complete.
        drop(rec);
        if let Some(f) = file {
            f.commit()?;
        }
    }
    if let Some(path) = &args.summary {
        let summary = Summary { parameters: params, slices };
        let json = serde_json::to_string_pretty(&summary).context("cannot serialise the summary")?;
        write_atomic(path, json.as_bytes())?;
    }
    if !args.quiet {
        let mut out: Box<dyn Write> =
            if args.stdout { Box::new(std::io::stderr()) } else { Box::new(std::io::stdout()) };
        let _ = out.write_all(report.as_bytes());
        if !args.no_file {
            let _ = writeln!(out, "wrote {}", args.output.display());
        }
    }
    Ok(())
}

/// `--mode all`: the maps of every working mode for one slice, and the note with how much
/// they differ and how they meet the robot's symmetries.
fn log_all_modes(
    rec: &rerun::RecordingStream,
    layout: &Layout,
    pool: &rayon::ThreadPool,
    params: &SweepParams,
    sigma_deg: i64,
    main: &crate::sweep::Slice,
    method: &dyn Maximizer,
) -> Result<()> {
    let (ma, mb) = (main.alpha_max_deg(), main.beta_max_deg());
    let mut across: f64 = 0.0;
    for mode in crate::agile_eye::WorkingMode::all() {
        let slice = pool.install(|| sweep_slice(&SweepParams { mode, ..params.clone() }, sigma_deg, method, &|_| {}));
        for (x, y) in slice.alpha_max_deg().iter().zip(&ma).chain(slice.beta_max_deg().iter().zip(&mb)) {
            if x.is_finite() && y.is_finite() {
                across = across.max(((x - y).abs() / x.max(*y)) as f64);
            }
        }
        record::log_mode_maps(rec, layout, mode, &slice)?;
    }
    let poses: Vec<(f64, f64)> =
        (0..40).map(|k| (0.37 + 0.71 * k as f64, layout.raster.theta_max * (0.05 + 0.023 * k as f64))).collect();
    let check =
        pool.install(|| crate::sweep::symmetry::check(&poses, crate::sweep::torsion(sigma_deg), params.eps, params.mode, method));
    rec.log("modes/notes", &rerun::TextDocument::from_markdown(record::modes_markdown(sigma_deg, across, &check)))?;
    Ok(())
}

fn report_line(s: &SliceStats, wall_s: f64) -> String {
    // Certified sweeps also count the pixels whose gap could not be closed.
    let uncertified = s.uncertified.map_or(String::new(), |u| format!("  uncertified {u:>5}"));
    format!(
        "σ = {:>4}°  α_max: max {:.4}° mean {:.4}°  β_max: max {:.4}° mean {:.4}°  singular {:>5}{uncertified}  argmax inside α {:.1}% β {:.1}%  {:.2} s\n",
        s.sigma_deg,
        s.alpha_max_deg.max,
        s.alpha_max_deg.mean,
        s.beta_max_deg.max,
        s.beta_max_deg.mean,
        s.pixels.singular,
        100.0 * s.argmax.alpha.inside_fraction(),
        100.0 * s.argmax.beta.inside_fraction(),
        wall_s
    )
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

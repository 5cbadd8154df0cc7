//! The configuration of a sweep, built once from the validated arguments: what is swept
//! (radians), by which method, the colour scales, the outputs, and the parameters as the
//! summary and the recording state them (degrees, as given).

use crate::cli::{MethodArg, Modes, SweepArgs};
use crate::input::{InputError, load_robot};
use crate::mechanism::Mechanism;
use crate::sweep::description::{ColorScales, Design, Parameters};
use crate::sweep::designs::design_key;
use crate::sweep::{Certified, Corners, Grid, Maximizer, Raster, SweepParams};
use std::path::PathBuf;

/// How to maximise over the joint-error box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// `samples` values per joint, both ends included.
    Grid { samples: usize },
    /// The 8 corners of the box.
    Corners,
    /// Proven maxima within the relative tolerance `tol`, at most `budget` regions per pixel and measure.
    Certified { tol: f64, budget: u32 },
}

impl Method {
    /// Its name on the command line and in the summary.
    pub fn name(self) -> &'static str {
        match self {
            Method::Grid { .. } => "grid",
            Method::Corners => "corners",
            Method::Certified { .. } => "certified",
        }
    }

    /// The maximiser that implements it.
    pub fn maximizer(self) -> Box<dyn Maximizer> {
        match self {
            Method::Grid { samples } => Box::new(Grid { samples }),
            Method::Corners => Box::new(Corners),
            Method::Certified { tol, budget } => Box::new(Certified { tol, budget: budget as usize }),
        }
    }
}

/// Where the results go.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// The recording file; `None` with `--no-file`.
    pub recording: Option<PathBuf>,
    /// Also stream to a new viewer.
    pub spawn: bool,
    /// Also stream to the viewer at this URL.
    pub connect: Option<String>,
    /// Also stream to stdout (the report then goes to stderr).
    pub stdout: bool,
    /// How long a viewer may take to answer, to take data or to close.
    pub viewer_timeout: std::time::Duration,
    /// The recording's id: given, or [`Parameters::recording_id`].
    pub recording_id: String,
    /// The summary JSON.
    pub summary: Option<PathBuf>,
    /// The Parquet table of every pixel.
    pub export: Option<PathBuf>,
    /// No progress bar and no report.
    pub quiet: bool,
}

/// The arguments as given, with the method and thread count they resolve to.
fn stated_parameters(args: &SweepArgs, designs: &[Mechanism], method: Method, threads: usize) -> Parameters {
    let (samples, tol, budget) = match method {
        Method::Grid { samples } => (Some(samples), None, None),
        Method::Corners => (None, None, None),
        Method::Certified { tol, budget } => (None, Some(tol), Some(budget)),
    };
    Parameters {
        sigma_deg: args.sigma.0.clone(),
        theta_max_deg: args.theta_max,
        pixels: args.pixels,
        eps_deg: args.eps,
        method: method.name(),
        samples,
        tol,
        budget,
        mode: args.mode.to_string(),
        compare: args.compare,
        threads,
        robot: designs[0].name().to_owned(),
        robot_hash: format!("{:016x}", designs[0].robot().fingerprint),
        designs: if designs.len() > 1 {
            designs
                .iter()
                .map(|m| Design { name: m.name().to_owned(), hash: format!("{:016x}", m.robot().fingerprint) })
                .collect()
        } else {
            Vec::new()
        },
    }
}

/// Everything a sweep needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    /// The slices (whole degrees), the raster and eps (radians), the main maps' working mode.
    pub sweep: SweepParams,
    pub method: Method,
    /// Also one map set per working mode (`--mode all`).
    pub all_modes: bool,
    /// Also the comparison with Euler angles and the single rotation angle.
    pub compare: bool,
    /// Worker threads.
    pub threads: usize,
    pub scales: ColorScales,
    pub outputs: Outputs,
    pub parameters: Parameters,
    /// Every robot swept, the first that of `sweep`: several are designs side by side.
    pub designs: Vec<Mechanism>,
}

impl SweepOptions {
    /// From the validated arguments, with their robots read (the thread count defaults to
    /// rayon's, all cores).
    ///
    /// # Errors
    /// Where a robot cannot be read, two designs share a name, or an analysis asked for needs
    /// kinematics in closed form that a robot lacks.
    pub fn from_cli_arguments(args: &SweepArgs) -> Result<Self, InputError> {
        let robots = args.robot.iter().map(|spec| load_robot(spec)).collect::<Result<Vec<_>, _>>()?;
        check_designs(&robots)?;
        let designs: Vec<Mechanism> = robots.into_iter().map(Mechanism::new).collect();
        // The comparison and the symmetry checks of `--mode all` rest on the closed forms.
        let closed_form_only = [(args.compare, "--compare"), (args.mode == Modes::All, "--mode all")];
        if let Some(m) = designs.iter().find(|m| !m.closed_form())
            && let Some((_, what)) = closed_form_only.iter().find(|(given, _)| *given)
        {
            return Err(InputError(format!(
                "{what} is available for the Agile Eye only, not for robot {:?}",
                m.name()
            )));
        }
        let method = match args.method {
            MethodArg::Grid => Method::Grid { samples: args.samples },
            MethodArg::Corners => Method::Corners,
            MethodArg::Certified => Method::Certified { tol: args.tol, budget: args.budget },
        };
        let threads = args.threads.map_or_else(rayon::current_num_threads, |t| t as usize);
        let parameters = stated_parameters(args, &designs, method, threads);
        let outputs = Outputs {
            recording: (!args.no_file).then(|| args.output.clone()),
            spawn: args.spawn,
            connect: args.connect.clone(),
            stdout: args.stdout,
            viewer_timeout: std::time::Duration::from_secs_f64(args.viewer_timeout),
            recording_id: args.recording_id.clone().unwrap_or_else(|| parameters.recording_id()),
            summary: args.summary.clone(),
            export: args.export.clone(),
            quiet: args.quiet,
        };
        Ok(SweepOptions {
            sweep: SweepParams {
                sigmas_deg: args.sigma.0.clone(),
                raster: Raster { pixels: args.pixels, theta_max: args.theta_max.to_radians() },
                eps: args.eps.to_radians(),
                mode: args.mode.main(),
                mechanism: designs[0].clone(),
            },
            designs,
            method,
            all_modes: args.mode == Modes::All,
            compare: args.compare,
            threads,
            // The degree scale is 6 eps unless given; amplification is its ratio to eps.
            scales: ColorScales {
                color_max_deg: args.color_max.unwrap_or(6.0 * args.eps),
                amplification_max: args.color_max.map_or(6.0, |c| c / args.eps),
                gap_max: parameters.tol,
            },
            outputs,
            parameters,
        })
    }
}

/// Designs side by side have distinct names, as the recording's subtrees name them.
fn check_designs(robots: &[crate::robot::Robot]) -> Result<(), InputError> {
    for (k, r) in robots.iter().enumerate() {
        let key = design_key(&r.name);
        if robots[..k].iter().any(|o| design_key(&o.name) == key) {
            return Err(InputError(format!("--robot: two designs are called {:?}; give them distinct names", r.name)));
        }
    }
    Ok(())
}

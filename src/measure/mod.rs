//! `rotacc measure`: the error pair of a built robot from measured orientations.
//!
//! Each sample pairs a nominal orientation `N` (tool to base, from commanded joints through the
//! robot's DK, a quaternion, or T&T angles) with a measured one `M` (marker to instrument).
//! The instrument's frame and the marker are unknown constant rotations away from the robot's
//! base and tool: `M = X R Y` for the actual tool orientation `R`, with `X` the base's
//! orientation in the instrument's frame and `Y` the marker's in the tool's. Registration
//! (`registration.rs`) estimates `X` (and `Y`) from all the samples; each sample's pair is then
//! that of `N` against `R = X^T M Y^T`, which no constant frame offset can change.
//!
//! The input is read in passes (`Input::open` gives a fresh reader each time), so that memory
//! holds the per-sample results and the per-pose figures, not the samples themselves: a census
//! of the poses (and the registration's sums), the registration's Gauss-Newton steps (none
//! for `--register none`, usually one otherwise), and the results.

pub mod csv;
mod envelope;
mod registration;
mod results;

pub use registration::{Register, Registration, RegistrationError};
pub use results::{Report, SampleResult};

use crate::euler::Sequence;
use crate::mechanism::Mechanism;
use crate::robot::WorkingMode;
use crate::tilt_torsion::TiltTorsion;
use csv::{InputError, MeasuredColumns, NominalColumns, Row, Rows};
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::io::BufRead;

/// A quaternion whose norm is farther than this from 1 is refused; a nearer one is normalised
/// (and counted where it is off by more than rounding).
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;
/// A matrix farther than this from orthonormal (`max |R^T R - I|`) is refused; a nearer one is
/// replaced by the nearest rotation.
pub const MATRIX_TOLERANCE: f64 = 1e-3;
/// Deviations below this are those of values printed to 8 decimals or more: normalised, not
/// counted.
const PRINTED: f64 = 1e-8;

/// What `measure` is asked to do.
#[derive(Clone, Debug)]
pub struct MeasureOptions {
    /// The axis of symmetry in the tool frame (unit).
    pub axis: Vector3<f64>,
    pub register: Register,
    /// The convention of `measured_a, measured_b, measured_c`, and their unit.
    pub euler: Option<Sequence>,
    pub radians: bool,
    /// The robot (for joints and T&T nominals, and the envelope) and its working mode.
    pub robot: Option<Mechanism>,
    pub mode: WorkingMode,
    /// The convention of ISO 9283's per-angle figures.
    pub iso: Sequence,
    /// Joint errors within `+-eps` (radians): the envelope each sample is compared with (needs
    /// the robot).
    pub eps: Option<f64>,
}

impl MeasureOptions {
    /// Quaternions in and out about the tool's z axis, with no robot: `register` and the
    /// defaults of the command line (ISO 9283 in `extrinsic-xyz`).
    ///
    /// ```
    /// use rotacc::measure::{MeasureOptions, Register};
    /// assert_eq!(MeasureOptions::quaternions(Register::Base).iso.to_string(), "extrinsic-xyz");
    /// ```
    pub fn quaternions(register: Register) -> Self {
        MeasureOptions {
            axis: Vector3::z(),
            register,
            euler: None,
            radians: false,
            robot: None,
            mode: WorkingMode::HOME,
            iso: Sequence { axes: [0, 1, 2], intrinsic: false },
            eps: None,
        }
    }
}

/// Where the samples come from: a reader of the whole file, opened once per pass.
pub trait Input {
    type Reader: BufRead + Sync;
    /// The file's name, for errors.
    fn name(&self) -> &str;
    /// A reader from the file's start.
    fn open(&self) -> std::io::Result<Self::Reader>;
}

/// Why `measure` stopped.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    /// The file or the options (exit status 2).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The poses do not determine the registration (exit status 1).
    #[error(transparent)]
    Registration(#[from] RegistrationError),
}

/// One sample: its row, nominal and measured orientations, and whether a value was normalised.
#[derive(Clone, Debug, Default)]
pub struct Sample {
    pub row: Row,
    pub nominal: Rotation3<f64>,
    pub measured: Rotation3<f64>,
    pub normalised: bool,
}

/// The samples of one pass over the input.
struct Samples<'o, R> {
    rows: Rows<R>,
    options: &'o MeasureOptions,
    /// Nominal orientations from joints, by their values' bits (the DK is solved once a pose).
    of_joints: std::sync::Mutex<HashMap<[u64; 3], Rotation3<f64>>>,
}

impl<'o, R: BufRead> Samples<'o, R> {
    fn open(input: &impl Input<Reader = R>, options: &'o MeasureOptions) -> Result<Self, InputError> {
        let rows = open_rows(input)?;
        let layout = &rows.layout;
        let file_error = |what: String| InputError { file: input.name().to_owned(), line: 0, column: None, what };
        let needs_robot = matches!(layout.nominal, NominalColumns::Joints(_) | NominalColumns::TiltTorsion(_));
        if needs_robot && options.robot.is_none() {
            return Err(file_error(format!("the {} columns need --robot", layout.nominal.kind())));
        }
        if matches!(layout.measured, MeasuredColumns::Euler(_)) && options.euler.is_none() {
            return Err(file_error("measured_a,measured_b,measured_c need --euler CONVENTION".to_owned()));
        }
        Ok(Samples { rows, options, of_joints: std::sync::Mutex::new(HashMap::new()) })
    }

    /// Parses the line read into `s.row` and interprets it.
    fn parse(&self, s: &mut Sample) -> Result<(), InputError> {
        self.rows.parse(&mut s.row)?;
        self.interpret(s)
    }

    fn interpret(&self, s: &mut Sample) -> Result<(), InputError> {
        let (nominal_set, measured_set) = (self.rows.layout.nominal, self.rows.layout.measured);
        let nominal_at = Some(self.rows.layout.nominal_column(0));
        let measured_at = Some(self.rows.layout.measured_column(0));
        let row = &s.row;
        let (nominal, n_normalised) = match nominal_set {
            NominalColumns::Quaternion(_) => {
                quaternion(&row.nominal).map_err(|what| self.rows.row_error(row, nominal_at, what))?
            }
            NominalColumns::TiltTorsion(_) => {
                let robot = self.options.robot.as_ref().expect("checked at open");
                let [phi, theta, sigma] = [0, 1, 2].map(|k| radians_of_degrees(row.nominal[k]));
                (robot.robot().orientation_from_tt(TiltTorsion::new(phi, theta, sigma)), false)
            }
            NominalColumns::Joints(_) => (self.nominal_of_joints(row, nominal_at)?, false),
        };
        let (measured, m_normalised) = match measured_set {
            MeasuredColumns::Quaternion(_) => quaternion(&row.measured),
            MeasuredColumns::Matrix(_) => matrix(&row.measured),
            MeasuredColumns::Euler(_) => {
                let sequence = self.options.euler.expect("checked at open");
                let angles = row.measured;
                if self.options.radians && angles[..3].iter().any(|a| !(a.abs() <= MAX_RADIANS)) {
                    Err(format!(
                        "an angle beyond {MAX_RADIANS:e} rad: give it reduced (its remainder of 2 pi is inexact)"
                    ))
                } else {
                    let unit = |x: f64| if self.options.radians { x } else { radians_of_degrees(x) };
                    Ok((sequence.rotation([0, 1, 2].map(|k| unit(angles[k]))), false))
                }
            }
        }
        .map_err(|what| self.rows.row_error(row, measured_at, what))?;
        (s.nominal, s.measured, s.normalised) = (nominal, measured, n_normalised || m_normalised);
        Ok(())
    }

    /// The robot's DK at the row's joints in the working mode: one assembly mode, or an error.
    fn nominal_of_joints(&self, row: &Row, column: Option<usize>) -> Result<Rotation3<f64>, InputError> {
        let key = [0, 1, 2].map(|k| row.nominal[k].to_bits());
        if let Some(r) = self.of_joints.lock().expect("not poisoned").get(&key) {
            return Ok(*r);
        }
        let robot = self.options.robot.as_ref().expect("checked at open");
        let q = [0, 1, 2].map(|k| radians_of_degrees(row.nominal[k]));
        let mode = self.options.mode;
        let solutions: Vec<(Rotation3<f64>, Option<WorkingMode>)> = robot
            .assembly_modes(&q)
            .map(|s| s.iter().map(|a| (a.rotation, a.mode)).collect())
            .map_err(|e| self.rows.row_error(row, column, format!("the joints have no direct kinematics: {e}")))?;
        let in_mode: Vec<Rotation3<f64>> = solutions.iter().filter(|s| s.1 == Some(mode)).map(|s| s.0).collect();
        match in_mode[..] {
            [r] => {
                self.of_joints.lock().expect("not poisoned").insert(key, r);
                Ok(r)
            }
            [] => Err(self.rows.row_error(
                row,
                column,
                format!("the joints have no assembly mode in working mode {mode}"),
            )),
            _ => Err(self.rows.row_error(
                row,
                column,
                format!(
                    "the joints have {} assembly modes in working mode {mode}: give the nominal as a quaternion",
                    in_mode.len()
                ),
            )),
        }
    }
}

/// The largest angle in radians accepted (`--radians`): beyond, reducing it by `2 pi` in
/// floating point errs by more than `1e-12` rad.
pub const MAX_RADIANS: f64 = 1e4;

/// Degrees to radians, reduced first, exactly, where beyond a turn ([`crate::pose::reduce_degrees`]):
/// `1e15 deg` converted as it is errs by 0.066 deg.
fn radians_of_degrees(x: f64) -> f64 {
    if x.abs() > 360.0 { crate::pose::reduce_degrees(x).to_radians() } else { x.to_radians() }
}

/// The rotation of a quaternion `[w, x, y, z]`, normalised where its norm is within
/// [`QUATERNION_NORM_TOLERANCE`] of 1 (and whether that changed it by more than rounding).
fn quaternion(v: &[f64]) -> Result<(Rotation3<f64>, bool), String> {
    let q = Quaternion::new(v[0], v[1], v[2], v[3]);
    let norm = q.norm();
    if !((norm - 1.0).abs() <= QUATERNION_NORM_TOLERANCE) {
        return Err(format!("quaternion of norm {norm:.6}, more than {QUATERNION_NORM_TOLERANCE} from 1"));
    }
    Ok((UnitQuaternion::from_quaternion(q).to_rotation_matrix(), (norm - 1.0).abs() > PRINTED))
}

/// The rotation nearest to a row-major matrix within [`MATRIX_TOLERANCE`] of orthonormal with
/// a positive determinant (and whether it differed by more than rounding).
fn matrix(v: &[f64]) -> Result<(Rotation3<f64>, bool), String> {
    let m = Matrix3::from_row_slice(v);
    let off = (m.transpose() * m - Matrix3::identity()).amax();
    if !(off <= MATRIX_TOLERANCE) {
        return Err(format!("not a rotation matrix: max |R^T R - I| = {off:.2e}, more than {MATRIX_TOLERANCE}"));
    }
    if !(m.determinant() > 0.0) {
        return Err("a reflection, not a rotation (determinant -1)".to_owned());
    }
    Ok((registration::nearest_rotation(&m), off > PRINTED))
}

/// Lines parsed at once, in parallel: a few megabytes of buffers, whatever the file's size.
const CHUNK: usize = 8192;

/// One pass's work on each sample: [`Pass::map`] on many samples at once, in parallel, then
/// [`Pass::fold`] on each in the file's order.
pub(crate) trait Pass: Sync {
    type Item: Send;
    fn map(&self, s: &Sample) -> Self::Item;
    fn fold(&mut self, s: &Sample, item: Self::Item);
}

/// The passes over one input: each reads the file from its start.
pub(crate) struct Passes<'a, I> {
    input: &'a I,
    options: &'a MeasureOptions,
}

impl<I: Input> Passes<'_, I> {
    /// Runs `pass` over every sample: lines are read in chunks, parsed and mapped in parallel,
    /// then folded in order; the first bad row in the file's order is the error.
    pub(crate) fn run<P: Pass>(&self, pass: &mut P) -> Result<(), InputError> {
        use rayon::prelude::*;
        let mut samples = Samples::open(self.input, self.options)?;
        let mut chunk: Vec<Sample> = (0..CHUNK).map(|_| Sample::default()).collect();
        loop {
            let mut n = 0;
            while n < CHUNK {
                match samples.rows.read_line(&mut chunk[n].row) {
                    None => break,
                    Some(read) => read?,
                }
                n += 1;
            }
            let items: Vec<Result<P::Item, InputError>> = {
                let (samples, pass) = (&samples, &*pass);
                chunk[..n].par_iter_mut().map(|s| samples.parse(s).map(|()| pass.map(s))).collect()
            };
            for (s, item) in chunk[..n].iter().zip(items) {
                pass.fold(s, item?);
            }
            if n < CHUNK {
                return Ok(());
            }
        }
    }
}

/// The rows of `input` from its start, its header read.
fn open_rows<I: Input>(input: &I) -> Result<Rows<I::Reader>, InputError> {
    let reader = input.open().map_err(|e| InputError {
        file: input.name().to_owned(),
        line: 0,
        column: None,
        what: format!("cannot read: {e}"),
    })?;
    Rows::open(reader, input.name())
}

/// The header's reading of `input`: its names as written and its column sets.
pub fn layout_of(input: &impl Input) -> Result<csv::Layout, MeasureError> {
    Ok(open_rows(input)?.layout)
}

/// Reads every sample of `input` once, for their figures, registration, results and
/// statistics (see the module); `per_sample` sees each sample's result in the file's order.
pub fn measure(
    input: &impl Input,
    options: &MeasureOptions,
    per_sample: impl FnMut(&Sample, &SampleResult) + Sync,
) -> Result<Report, MeasureError> {
    let passes = Passes { input, options };
    let mut census = results::Census::new(options.register);
    passes.run(&mut census)?;
    if census.samples == 0 {
        return Err(RegistrationError::NoSamples.into());
    }
    let registration = registration::register(options.register, census.registration.as_ref(), &passes)?;
    let envelopes = match (&options.robot, options.eps) {
        (Some(robot), Some(eps)) => {
            use rayon::prelude::*;
            Some(census.nominal.par_iter().map(|n| envelope::Envelope::at(robot, options.mode, eps, n)).collect())
        }
        _ => None,
    };
    let mut results = results::ResultsPass::new(options, &census, &registration, envelopes, per_sample);
    passes.run(&mut results)?;
    Ok(results.finish())
}

/// A file's samples, read from its start at each pass.
pub struct FileInput {
    pub path: std::path::PathBuf,
    pub name: String,
}

impl Input for FileInput {
    type Reader = std::io::BufReader<std::fs::File>;

    fn name(&self) -> &str {
        &self.name
    }

    fn open(&self) -> std::io::Result<Self::Reader> {
        Ok(std::io::BufReader::with_capacity(1 << 16, std::fs::File::open(&self.path)?))
    }
}

/// Samples held as text (tests, and input that cannot be read twice).
pub struct TextInput {
    pub text: String,
    pub name: String,
}

impl Input for TextInput {
    type Reader = std::io::Cursor<Vec<u8>>;

    fn name(&self) -> &str {
        &self.name
    }

    fn open(&self) -> std::io::Result<Self::Reader> {
        Ok(std::io::Cursor::new(self.text.clone().into_bytes()))
    }
}

#[cfg(test)]
mod tests {
    //! Synthetic measurements with known frame offsets, known true errors and noise.
    use super::*;
    use crate::rotation_error::SymmetryAxis;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    fn random_rotation(rng: &mut StdRng, scale: f64) -> Rotation3<f64> {
        let v = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        Rotation3::new(v * scale)
    }

    fn quat_cells(r: &Rotation3<f64>) -> String {
        let q = UnitQuaternion::from_rotation_matrix(r);
        format!("{:.17},{:.17},{:.17},{:.17}", q.w, q.i, q.j, q.k)
    }

    struct Synthetic {
        input: TextInput,
        x: Rotation3<f64>,
        y: Rotation3<f64>,
        /// The true pair of each sample, in the file's order.
        truth: Vec<(f64, f64)>,
    }

    /// `poses` nominal orientations from `nominal`, each visited twice by a true error of about
    /// `error` rad and twice by its inverse (so that no constant offset absorbs any of it), with
    /// measurement noise of at most `noise` rad, seen through random `X` and `Y`.
    fn synthetic(
        seed: u64,
        poses: usize,
        error: f64,
        noise: f64,
        nominal: &dyn Fn(&mut StdRng) -> Rotation3<f64>,
    ) -> Synthetic {
        let mut rng = StdRng::seed_from_u64(seed);
        let (x, y) = (random_rotation(&mut rng, 2.0), random_rotation(&mut rng, 1.0));
        let axis = SymmetryAxis::new(Vector3::z()).unwrap();
        let mut text = String::from(
            "# synthetic\npose,nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_qw,measured_qx,measured_qy,measured_qz\n",
        );
        let mut truth = Vec::new();
        for p in 0..poses {
            let n = nominal(&mut rng);
            let e = random_rotation(&mut rng, error);
            // Poses `a` and `b` command the same orientation, the robot errs one way and back.
            for (true_error, pose) in [(e, 'a'), (e.inverse(), 'b'), (e, 'a'), (e.inverse(), 'b')] {
                let actual = n * true_error;
                let pair = axis.error_pair(&n, &actual);
                let measured =
                    x * actual * y * Rotation3::new(random_unit(&mut rng) * noise * rng.random_range(0.0..1.0));
                truth.push((pair.alpha, pair.beta));
                text += &format!("p{p}{pose},{},{}\n", quat_cells(&n), quat_cells(&measured));
            }
        }
        Synthetic { input: TextInput { text, name: "synthetic.csv".into() }, x, y, truth }
    }

    fn random_unit(rng: &mut StdRng) -> Vector3<f64> {
        loop {
            let v = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            if v.norm() > 0.1 && v.norm() <= 1.0 {
                return v.normalize();
            }
        }
    }

    fn options(register: Register) -> MeasureOptions {
        MeasureOptions::quaternions(register)
    }

    fn angle(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
        crate::rotation::rotation_angle(&(a.inverse() * b))
    }

    fn registration_of(input: &TextInput, register: Register) -> Result<Registration, MeasureError> {
        let o = options(register);
        let passes = Passes { input, options: &o };
        let mut census = results::Census::new(register);
        passes.run(&mut census)?;
        registration::register(register, census.registration.as_ref(), &passes)
    }

    #[test]
    fn registration_recovers_the_frames_and_the_pair_the_true_errors_within_the_noise() {
        let noise = 2e-5;
        let s = synthetic(1, 15, 3e-3, noise, &|rng| random_rotation(rng, 1.5));
        let found = registration_of(&s.input, Register::BaseAndTool).unwrap();
        let (ex, ey) = (angle(&found.x, &s.x), angle(&found.y, &s.y));
        assert!(ex < noise && ey < noise, "X off by {ex:e}, Y by {ey:e}");
        let mut results = Vec::new();
        let mut invariant = 0.0f64;
        let report = measure(&s.input, &options(Register::BaseAndTool), |sample, r| {
            // The same pair in the instrument's frame: the registered nominal X N Y against M,
            // the axis turned into the marker's frame.
            let axis = SymmetryAxis::new(found.y.inverse() * Vector3::z()).unwrap();
            let there = axis.error_pair(&(found.x * sample.nominal * found.y), &sample.measured);
            invariant = invariant.max((there.alpha - r.alpha).abs()).max((there.beta - r.beta).abs());
            results.push(*r)
        })
        .unwrap();
        assert!(invariant < 1e-12, "the pair differs between the frames by {invariant:e}");
        assert_eq!((report.samples, report.poses_count, report.normalised), (60, 30, 0));
        let worst = results
            .iter()
            .zip(&s.truth)
            .map(|(r, t)| (r.alpha - t.0).abs().max((r.beta - t.1).abs()))
            .fold(0.0, f64::max);
        assert!(worst < 2.0 * noise, "pair off by {worst:e}");
        // The pair is the same in the instrument's frame (its axis turned by Y); ISO 9283's
        // per-angle figures are not.
        let iso = &report.iso_9283;
        let apart = (0..3).map(|k| (iso.base_max_abs_deg[k] - iso.instrument_max_abs_deg[k]).abs()).fold(0.0, f64::max);
        assert!(apart > 100.0 * noise.to_degrees(), "ISO figures {iso:?}");
        // The marker's offset is not a base offset: X alone leaves residuals far above the noise.
        let base = measure(&s.input, &options(Register::Base), |_, _| {}).unwrap();
        assert!(base.registration.residual_deg.rms > 100.0 * noise.to_degrees(), "{:?}", base.registration);
    }

    #[test]
    fn a_base_offset_alone_is_recovered_and_none_leaves_the_truth() {
        let noise = 1e-5;
        let mut s = synthetic(2, 10, 2e-3, noise, &|rng| random_rotation(rng, 1.5));
        // Regenerated with Y = I: M = X R.
        s.y = Rotation3::identity();
        let mut rng = StdRng::seed_from_u64(3);
        let x = random_rotation(&mut rng, 2.0);
        let axis = SymmetryAxis::new(Vector3::z()).unwrap();
        let mut text = String::from(
            "pose,nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_qw,measured_qx,measured_qy,measured_qz\n",
        );
        let mut truth = Vec::new();
        for p in 0..10 {
            let n = random_rotation(&mut rng, 1.5);
            let e = random_rotation(&mut rng, 2e-3);
            for true_error in [e, e.inverse()] {
                let actual = n * true_error;
                truth.push(axis.error_pair(&n, &actual));
                text += &format!("p{p},{},{}\n", quat_cells(&n), quat_cells(&(x * actual)));
            }
        }
        let input = TextInput { text, name: "base.csv".into() };
        let found = registration_of(&input, Register::Base).unwrap();
        assert!(angle(&found.x, &x) < 1e-9, "X off by {:e}", angle(&found.x, &x));
        let mut results = Vec::new();
        let report = measure(&input, &options(Register::Base), |_, r| results.push(*r)).unwrap();
        for (r, t) in results.iter().zip(&truth) {
            assert!((r.alpha - t.alpha).abs() < 1e-9 && (r.beta - t.beta).abs() < 1e-9);
        }
        assert!(report.iso_9283.base_max_abs_deg != report.iso_9283.instrument_max_abs_deg);
        // Without registration the measurements are taken as the tool's in the base's frame.
        let none = measure(&input, &options(Register::None), |_, _| {}).unwrap();
        assert!(none.alpha_deg.max > 10.0, "{:?}", none.alpha_deg);
        assert_eq!(none.iso_9283.base_max_abs_deg, none.iso_9283.instrument_max_abs_deg);
        let _ = s;
    }

    #[test]
    fn poses_turned_about_one_axis_do_not_determine_the_marker() {
        let s = synthetic(4, 8, 1e-3, 1e-5, &|rng| {
            Rotation3::from_axis_angle(&Vector3::z_axis(), rng.random_range(-3.0..3.0))
        });
        match registration_of(&s.input, Register::BaseAndTool) {
            Err(MeasureError::Registration(RegistrationError::OneAxis { conditioning })) => {
                assert!(conditioning < 1e-12)
            }
            other => panic!("{other:?}"),
        }
        assert!(registration_of(&s.input, Register::Base).is_ok());
    }

    #[test]
    fn exact_data_registers_exactly_and_every_figure_is_finite() {
        // No error and no noise: every residual is the identity to rounding (where the trace's
        // acos would leave its domain).
        let s = synthetic(6, 6, 0.0, 0.0, &|rng| random_rotation(rng, 1.5));
        let found = registration_of(&s.input, Register::BaseAndTool).unwrap();
        assert!(angle(&found.x, &s.x) < 1e-9 && angle(&found.y, &s.y) < 1e-9);
        let report = measure(&s.input, &options(Register::BaseAndTool), |_, r| {
            assert!(r.alpha.is_finite() && r.beta.is_finite() && r.angle.is_finite())
        })
        .unwrap();
        assert!(report.alpha_deg.max < 1e-6 && report.registration.residual_deg.max < 1e-6, "{:?}", report.alpha_deg);
    }

    #[test]
    fn spread_figures_are_those_of_the_values() {
        let report = measure(
            &synthetic(5, 25, 1e-3, 0.0, &|rng| random_rotation(rng, 1.0)).input,
            &options(Register::None),
            |_, _| {},
        )
        .unwrap();
        let a = &report.alpha_deg;
        assert!(a.mean <= a.rms && a.rms <= a.max && a.p95 <= a.max && a.p95 >= a.mean * 0.5, "{a:?}");
    }
}

//! The figures of a measurement: per sample the error pair and the single rotation angle of
//! the nominal `N` against the registered measurement `R = X^T M Y^T`; per pose their means
//! and largest values, the repeatability (the spread of the visits about their mean
//! orientation, as a tilt and a torsion) and ISO 9283's per-angle accuracy in two frames; over
//! all samples the largest, mean, RMS and 95th percentile.
//!
//! **ISO 9283's orientation accuracy**, per pose and Euler angle: the mean over the visits of
//! the attained angle minus the commanded one (wrapped to `(-180, 180]` deg). It is computed
//! twice: in the base's frame (`R` against `N`) and in the instrument's (`M` against `X N Y`).
//! With any registration but the identity the two differ, while the pair does not.

use super::registration::{Registration, RotationFigures};
use super::{MeasureOptions, Sample};
use crate::rotation_error::SymmetryAxis;
use crate::tilt_torsion::wrap_pi;
use nalgebra::{Matrix3, Rotation3};
use serde::Serialize;
use std::collections::HashMap;

/// One sample's figures, radians.
#[derive(Clone, Copy, Debug)]
pub struct SampleResult {
    pub alpha: f64,
    pub beta: f64,
    /// The single rotation angle of `N^T R` (the registration's residual).
    pub angle: f64,
    /// The pose's index, in the order first seen.
    pub pose: usize,
    /// Beyond the envelope (`--eps`): the error model does not explain the sample.
    pub outside: bool,
    /// The envelope's bounds of alpha and beta at the sample's pose (`--eps`), radians.
    pub envelope: Option<(f64, f64)>,
    /// The direction of the tilt in the nominal tool frame: the angle, about the axis, of the
    /// measured axis's part normal to the nominal one (from the tool frame's first axis normal
    /// to it), radians.
    pub direction: f64,
    /// The nominal and the measured (registered) axes of symmetry, base frame.
    pub axes: [[f64; 3]; 2],
}

/// Largest, mean, RMS and 95th percentile of a figure over the samples, degrees.
#[derive(Clone, Debug, Serialize)]
pub struct Spread {
    pub max: f64,
    pub mean: f64,
    pub rms: f64,
    pub p95: f64,
}

impl Spread {
    /// The spread of `values` (radians); the 95th percentile is the smallest value with at least
    /// 95 % of the samples at or below it.
    fn of(values: &mut [f64]) -> Self {
        let n = values.len().max(1) as f64;
        let mean = values.iter().sum::<f64>() / n;
        let rms = (values.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
        let max = values.iter().copied().fold(0.0, f64::max);
        let k = ((0.95 * values.len() as f64).ceil() as usize).clamp(1, values.len().max(1)) - 1;
        let p95 = if values.is_empty() { 0.0 } else { *values.select_nth_unstable_by(k, f64::total_cmp).1 };
        Spread { max: max.to_degrees(), mean: mean.to_degrees(), rms: rms.to_degrees(), p95: p95.to_degrees() }
    }
}

/// Mean and largest of a figure, degrees.
#[derive(Clone, Debug, Default, Serialize)]
pub struct MeanMax {
    pub mean: f64,
    pub max: f64,
}

/// The repeatability of a pose: its visits about their mean orientation.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Repeatability {
    pub tilt_deg: MeanMax,
    pub torsion_deg: MeanMax,
}

/// ISO 9283's per-angle orientation accuracy of a pose in both frames, degrees.
#[derive(Clone, Debug, Serialize)]
pub struct IsoAccuracy {
    pub base: [f64; 3],
    pub instrument: [f64; 3],
}

/// One pose's figures.
#[derive(Clone, Debug, Serialize)]
pub struct PoseFigures {
    pub pose: String,
    pub visits: usize,
    pub alpha_deg: MeanMax,
    pub beta_deg: MeanMax,
    pub angle_deg: MeanMax,
    pub repeatability: Repeatability,
    pub iso_9283: IsoAccuracy,
    /// The certified worst case at the pose (`--eps`).
    pub envelope: Option<super::envelope::EnvelopeFigures>,
}

/// The registration as reported.
#[derive(Clone, Debug, Serialize)]
pub struct RegistrationFigures {
    pub register: &'static str,
    /// `X`: the base's orientation in the instrument's frame.
    pub base_in_instrument: RotationFigures,
    /// `Y`: the marker's orientation in the tool's frame.
    pub marker_in_tool: RotationFigures,
    /// The residual rotation angles `angle(M^T X N Y)` (the samples' `angle`), degrees.
    pub residual_deg: Spread,
    /// `1 - sigma_max(sum N_i) / n` (`base+tool`: 0 where the poses do not determine `Y`).
    pub conditioning: Option<f64>,
}

/// ISO 9283's figures over the poses: the largest `|accuracy|` per angle, in both frames.
#[derive(Clone, Debug, Serialize)]
pub struct IsoFigures {
    pub convention: String,
    pub base_max_abs_deg: [f64; 3],
    pub instrument_max_abs_deg: [f64; 3],
}

/// Everything `measure` found.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub samples: usize,
    pub poses_count: usize,
    /// Quaternions and matrices normalised (off by more than rounding, within tolerance).
    pub normalised: usize,
    pub axis: [f64; 3],
    pub registration: RegistrationFigures,
    pub alpha_deg: Spread,
    pub beta_deg: Spread,
    pub angle_deg: Spread,
    pub iso_9283: IsoFigures,
    /// The samples beyond their pose's envelope (`--eps`).
    pub envelope: Option<EnvelopeSummary>,
    pub poses: Vec<PoseFigures>,
}

/// The envelope over all samples.
#[derive(Clone, Debug, Serialize)]
pub struct EnvelopeSummary {
    pub eps_deg: f64,
    pub outside_samples: usize,
    pub poses_outside: usize,
    /// Poses whose envelope is unbounded (the box holds a singularity, the bound stays open, or
    /// the pose is singular or unreachable in the mode).
    pub poses_unbounded: usize,
}

/// Per-pose sums of the results pass.
#[derive(Clone, Default)]
struct PoseSums {
    visits: usize,
    alpha: (f64, f64),
    beta: (f64, f64),
    angle: (f64, f64),
    /// The repeatability: tilt and torsion about the pose's mean orientation.
    tilt: (f64, f64),
    torsion: (f64, f64),
    outside: usize,
    iso_base: [f64; 3],
    iso_instrument: [f64; 3],
}

/// Pose identifiers to their indices.
pub(crate) type PoseIndex = HashMap<String, usize, std::hash::BuildHasherDefault<crate::fnv::Fnv>>;

/// The first pass: the poses in the order first seen, with each one's first nominal and the
/// sum of its measurements (so that its mean registered orientation,
/// `proj(X^T (sum M) Y^T)`, is known before the results pass whatever `X` and `Y` turn out to
/// be), and the registration's sums where it estimates anything.
pub(crate) struct Census {
    pub index: PoseIndex,
    pub names: Vec<String>,
    pub nominal: Vec<Rotation3<f64>>,
    pub sum_measured: Vec<Matrix3<f64>>,
    pub samples: usize,
    pub registration: Option<super::registration::Sums>,
}

impl Census {
    pub fn new(register: super::Register) -> Self {
        Census {
            index: PoseIndex::default(),
            names: Vec::new(),
            nominal: Vec::new(),
            sum_measured: Vec::new(),
            samples: 0,
            registration: (register != super::Register::None).then(super::registration::Sums::default),
        }
    }
}

impl super::Pass for Census {
    type Item = ();

    fn map(&self, _: &Sample) {}

    fn fold(&mut self, s: &Sample, (): ()) {
        let pose = match self.index.get(s.row.pose.as_str()) {
            Some(&pose) => pose,
            None => {
                self.index.insert(s.row.pose.clone(), self.names.len());
                self.names.push(s.row.pose.clone());
                self.nominal.push(s.nominal);
                self.sum_measured.push(Matrix3::zeros());
                self.names.len() - 1
            }
        };
        self.sum_measured[pose] += s.measured.matrix();
        self.samples += 1;
        if let Some(sums) = &mut self.registration {
            sums.add(s);
        }
    }
}

/// The results pass: each sample's figures (in parallel), then the sums, in order, and the
/// caller's `per_sample`.
pub(super) struct ResultsPass<'o, F> {
    census: &'o Census,
    registration: Registration,
    axis: SymmetryAxis,
    iso: crate::euler::Sequence,
    /// Per pose: the mean registered orientation, and the commanded ISO angles in the base's
    /// and the instrument's frames (of its first nominal).
    means: Vec<Rotation3<f64>>,
    commanded: Vec<([f64; 3], [f64; 3])>,
    alpha: Vec<f64>,
    beta: Vec<f64>,
    angle: Vec<f64>,
    normalised: usize,
    poses: Vec<PoseSums>,
    per_sample: F,
    axis_given: [f64; 3],
    envelopes: Option<Vec<super::envelope::Envelope>>,
    eps: Option<f64>,
    /// Two unit vectors normal to the axis in the tool frame: `e1` from the tool axis least
    /// aligned with it, `e2 = a x e1`.
    normal_frame: [nalgebra::Vector3<f64>; 2],
}

/// A sample's figures before the sums: the pair, the angle, the registered measurement and the
/// ISO differences in both frames.
pub(super) struct Figures {
    pose: usize,
    alpha: f64,
    beta: f64,
    angle: f64,
    tilt: f64,
    torsion: f64,
    iso_base: [f64; 3],
    iso_instrument: [f64; 3],
    outside: bool,
    direction: f64,
    axes: [[f64; 3]; 2],
}

fn mean_max((sum, max): (f64, f64), n: usize) -> MeanMax {
    MeanMax { mean: (sum / n.max(1) as f64).to_degrees(), max: max.to_degrees() }
}

fn add((sum, max): &mut (f64, f64), x: f64) {
    *sum += x;
    *max = max.max(x);
}

impl<F: FnMut(&Sample, &SampleResult) + Sync> super::Pass for ResultsPass<'_, F> {
    type Item = Figures;

    fn map(&self, s: &Sample) -> Figures {
        let pose = self.census.index[s.row.pose.as_str()];
        let (x, y) = (self.registration.x, self.registration.y);
        let attained = x.inverse() * s.measured * y.inverse();
        let pair = self.axis.error_pair(&s.nominal, &attained);
        let spread = self.axis.error_pair(&self.means[pose], &attained);
        let angle = crate::rotation::rotation_angle(&(s.nominal.inverse() * attained));
        let (base, instrument) = if s.nominal == self.census.nominal[pose] {
            self.commanded[pose]
        } else {
            commanded_angles(self.iso, &s.nominal, &self.registration)
        };
        let difference = |attained: &Rotation3<f64>, commanded: &[f64; 3]| {
            let a = self.iso.angles(attained.matrix());
            [0, 1, 2].map(|k| wrap_pi(a[k] - commanded[k]))
        };
        Figures {
            pose,
            alpha: pair.alpha,
            beta: pair.beta,
            angle,
            tilt: spread.alpha,
            torsion: spread.beta,
            iso_base: difference(&attained, &base),
            iso_instrument: difference(&s.measured, &instrument),
            outside: self.envelopes.as_ref().is_some_and(|e| e[pose].excludes(pair.alpha, pair.beta)),
            direction: {
                // The measured axis in the nominal tool frame, in the plane normal to the axis.
                let x = s.nominal.inverse() * attained * self.axis.axis().into_inner();
                let [e1, e2] = self.normal_frame;
                e2.dot(&x).atan2(e1.dot(&x))
            },
            axes: {
                let a = self.axis.axis().into_inner();
                let (d0, d1) = (s.nominal * a, attained * a);
                [[d0.x, d0.y, d0.z], [d1.x, d1.y, d1.z]]
            },
        }
    }

    fn fold(&mut self, s: &Sample, f: Figures) {
        let sums = &mut self.poses[f.pose];
        sums.visits += 1;
        add(&mut sums.alpha, f.alpha);
        add(&mut sums.beta, f.beta);
        add(&mut sums.angle, f.angle);
        add(&mut sums.tilt, f.tilt);
        add(&mut sums.torsion, f.torsion);
        sums.outside += usize::from(f.outside);
        for k in 0..3 {
            sums.iso_base[k] += f.iso_base[k];
            sums.iso_instrument[k] += f.iso_instrument[k];
        }
        self.normalised += usize::from(s.normalised);
        self.alpha.push(f.alpha);
        self.beta.push(f.beta);
        self.angle.push(f.angle);
        let result = SampleResult {
            alpha: f.alpha,
            beta: f.beta,
            angle: f.angle,
            pose: f.pose,
            outside: f.outside,
            envelope: self.envelopes.as_ref().map(|e| (e[f.pose].alpha, e[f.pose].beta)),
            direction: f.direction,
            axes: f.axes,
        };
        (self.per_sample)(s, &result);
    }
}

/// The commanded ISO angles of nominal `n` in the base's frame and in the instrument's
/// (`X n Y`).
fn commanded_angles(iso: crate::euler::Sequence, n: &Rotation3<f64>, r: &Registration) -> ([f64; 3], [f64; 3]) {
    (iso.angles(n.matrix()), iso.angles((r.x * n * r.y).matrix()))
}

impl<'o, F> ResultsPass<'o, F> {
    pub fn new(
        options: &MeasureOptions,
        census: &'o Census,
        registration: &Registration,
        envelopes: Option<Vec<super::envelope::Envelope>>,
        per_sample: F,
    ) -> Self {
        let (x, y) = (registration.x, registration.y);
        let means = census
            .sum_measured
            .iter()
            .map(|m| super::registration::nearest_rotation(&(x.inverse().matrix() * m * y.inverse().matrix())))
            .collect();
        let commanded = census.nominal.iter().map(|n| commanded_angles(options.iso, n, registration)).collect();
        let a = options.axis;
        ResultsPass {
            census,
            registration: *registration,
            axis: SymmetryAxis::new(options.axis).expect("a unit axis, checked by the options"),
            iso: options.iso,
            means,
            commanded,
            alpha: Vec::with_capacity(census.samples),
            beta: Vec::with_capacity(census.samples),
            angle: Vec::with_capacity(census.samples),
            normalised: 0,
            poses: vec![PoseSums::default(); census.names.len()],
            per_sample,
            axis_given: [a.x, a.y, a.z],
            envelopes,
            eps: options.eps,
            normal_frame: {
                let a = options.axis;
                let k = crate::rotation::least_aligned_axis(&a);
                let e1 = nalgebra::Vector3::ith(k, 1.0) - a * a[k];
                let e1 = e1.normalize();
                [e1, a.cross(&e1)]
            },
        }
    }

    /// The report.
    pub fn finish(mut self) -> Report {
        let mut poses = Vec::with_capacity(self.poses.len());
        let (mut iso_base, mut iso_instrument) = ([0.0f64; 3], [0.0f64; 3]);
        for (k, (name, sums)) in self.census.names.iter().zip(&self.poses).enumerate() {
            let n = sums.visits as f64;
            let iso = IsoAccuracy {
                base: sums.iso_base.map(|x| (x / n).to_degrees()),
                instrument: sums.iso_instrument.map(|x| (x / n).to_degrees()),
            };
            for k in 0..3 {
                iso_base[k] = iso_base[k].max(iso.base[k].abs());
                iso_instrument[k] = iso_instrument[k].max(iso.instrument[k].abs());
            }
            poses.push(PoseFigures {
                pose: name.clone(),
                visits: sums.visits,
                alpha_deg: mean_max(sums.alpha, sums.visits),
                beta_deg: mean_max(sums.beta, sums.visits),
                angle_deg: mean_max(sums.angle, sums.visits),
                repeatability: Repeatability {
                    tilt_deg: mean_max(sums.tilt, sums.visits),
                    torsion_deg: mean_max(sums.torsion, sums.visits),
                },
                iso_9283: iso,
                envelope: self.envelopes.as_ref().map(|e| e[k].figures(sums.outside)),
            });
        }
        let envelope = self.envelopes.as_ref().map(|e| EnvelopeSummary {
            eps_deg: self.eps.unwrap_or(0.0).to_degrees(),
            outside_samples: self.poses.iter().map(|p| p.outside).sum(),
            poses_outside: self.poses.iter().filter(|p| p.outside > 0).count(),
            poses_unbounded: e.iter().filter(|e| !(e.alpha.is_finite() && e.beta.is_finite())).count(),
        });
        let r = &self.registration;
        let angle_deg = Spread::of(&mut self.angle);
        Report {
            samples: self.alpha.len(),
            poses_count: poses.len(),
            normalised: self.normalised,
            axis: self.axis_given,
            registration: RegistrationFigures {
                register: r.register.name(),
                base_in_instrument: RotationFigures::of(&r.x),
                marker_in_tool: RotationFigures::of(&r.y),
                residual_deg: angle_deg.clone(),
                conditioning: r.conditioning,
            },
            alpha_deg: Spread::of(&mut self.alpha),
            beta_deg: Spread::of(&mut self.beta),
            angle_deg,
            iso_9283: IsoFigures {
                convention: self.iso.to_string(),
                base_max_abs_deg: iso_base,
                instrument_max_abs_deg: iso_instrument,
            },
            envelope,
            poses,
        }
    }
}

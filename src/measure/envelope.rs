//! The error model's envelope at a commanded pose: the certified worst case of the pair over
//! the box of joint errors `+-eps` (the sweep's `--method certified`, docs/method.md section 3),
//! at the pose's nominal orientation in the working mode. A sample beyond it is not explained
//! by joint errors of that size: a calibration problem, or a larger error source.

use crate::mechanism::Mechanism;
use crate::robot::WorkingMode;
use crate::sweep::{Certified, Maximizer, Status};
use nalgebra::Rotation3;
use serde::Serialize;

/// The envelope at one pose: proven upper bounds of alpha and beta (radians; infinite where
/// the box holds a singularity or the bound stays open), and what the certified method found.
#[derive(Clone, Copy, Debug)]
pub struct Envelope {
    pub alpha: f64,
    pub beta: f64,
    pub status: &'static str,
}

/// The envelope as the summary reports it, degrees (`null` where unbounded).
#[derive(Clone, Debug, Serialize)]
pub struct EnvelopeFigures {
    pub alpha_upper_deg: Option<f64>,
    pub beta_upper_deg: Option<f64>,
    pub status: &'static str,
    /// Visits of the pose beyond it.
    pub outside_visits: usize,
}

impl Envelope {
    /// The certified worst case of `robot` at nominal orientation `r0` in `mode` for joint
    /// errors within `eps` (radians).
    pub fn at(mechanism: &Mechanism, mode: WorkingMode, eps: f64, r0: &Rotation3<f64>) -> Self {
        let nominal = mechanism.nominal(r0, eps, mode.signs()).map_err(|e| match e {
            crate::sweep::nominal::NoNominal::Unreachable => "unreachable",
            crate::sweep::nominal::NoNominal::Singular => "singular",
        });
        let unbounded = |status| Envelope { alpha: f64::INFINITY, beta: f64::INFINITY, status };
        let nominal = match nominal {
            Ok(n) => n,
            Err(status) => return unbounded(status),
        };
        let Ok(pixel) = Certified::default().maximize(&nominal) else { return unbounded("singular") };
        let status = pixel.status.map_or("certified", |s| s.name());
        match pixel.status {
            Some(Status::Certified) => Envelope {
                alpha: pixel.alpha.upper.unwrap_or(f64::INFINITY),
                beta: pixel.beta.upper.unwrap_or(f64::INFINITY),
                status,
            },
            _ => unbounded(status),
        }
    }

    /// Whether a sample's pair lies beyond the envelope (with a margin of rounding).
    pub fn excludes(&self, alpha: f64, beta: f64) -> bool {
        alpha > self.alpha * (1.0 + 1e-9) || beta > self.beta * (1.0 + 1e-9)
    }

    pub fn figures(&self, outside_visits: usize) -> EnvelopeFigures {
        let finite = |x: f64| x.is_finite().then(|| x.to_degrees());
        EnvelopeFigures {
            alpha_upper_deg: finite(self.alpha),
            beta_upper_deg: finite(self.beta),
            status: self.status,
            outside_visits,
        }
    }
}

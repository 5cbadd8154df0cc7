//! The recording's properties: its name and the parameters as stated.

use super::{At, RecordError, Recording};
use crate::sweep::description::Parameters;
use rerun::EntityPath;

/// The recording's name (`__properties`, which the viewer lists it by), and the parameters as
/// its properties, `__properties/parameters`.
pub(super) fn log_properties(rec: &Recording, p: &Parameters) -> Result<(), RecordError> {
    // The builder's recording_name is sent only with a default recording id: logged here.
    let name = rerun::archetypes::RecordingInfo::update_fields().with_name(p.recording_name());
    rec.log(EntityPath::properties(), At::Static, &name)?;
    let mut values = rerun::AnyValues::default()
        .with_component::<rerun::components::Text>("sigma_deg", [format!("{:?}", p.sigma_deg)])
        .with_component::<rerun::components::Scalar>("theta_max_deg", [p.theta_max_deg])
        .with_component::<rerun::components::Scalar>("pixels", [p.pixels as f64])
        .with_component::<rerun::components::Scalar>("eps_deg", [p.eps_deg])
        .with_component::<rerun::components::Text>("method", [p.method])
        .with_component::<rerun::components::Text>("mode", [p.mode.clone()])
        .with_component::<rerun::components::Text>("robot", [p.robot.clone()])
        .with_component::<rerun::components::Text>("robot_hash", [p.robot_hash.clone()]);
    if let Some(n) = p.samples {
        values = values.with_component::<rerun::components::Scalar>("samples", [n as f64]);
    }
    if let (Some(tol), Some(budget)) = (p.tol, p.budget) {
        values = values
            .with_component::<rerun::components::Scalar>("tol", [tol])
            .with_component::<rerun::components::Scalar>("budget", [budget as f64]);
    }
    rec.log(EntityPath::properties().join(&EntityPath::from("parameters")), At::Static, &values)
}

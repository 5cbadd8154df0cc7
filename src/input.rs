//! The robots named on the command line, read once the arguments are parsed: a preset's name
//! or a robot file's path. Bad input is an [`InputError`]: one line, exit status 2.

use crate::robot::Robot;
use thiserror::Error;

/// Input the run cannot start from: a robot that cannot be read, or options that do not fit
/// the robots read.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// The preset called `spec`, or the robot file at the path `spec`, parsed and checked
/// (`crate::robot::file`).
///
/// # Errors
/// Where `spec` names neither, or the file cannot be read or is not a valid robot file.
pub fn load_robot(spec: &str) -> Result<Robot, InputError> {
    if let Some(robot) = crate::robot::presets::preset(spec) {
        return Ok(robot);
    }
    let path = std::path::Path::new(spec);
    if !path.exists() {
        let names: Vec<&str> = crate::robot::presets::PRESETS.iter().map(|(n, _)| *n).collect();
        return Err(InputError(format!("no preset and no file called {spec:?} (presets: {})", names.join(", "))));
    }
    let text = std::fs::read_to_string(path).map_err(|e| InputError(format!("{spec}: cannot read: {e}")))?;
    crate::robot::file::parse(&text, spec).map_err(|e| InputError(e.to_string()))
}

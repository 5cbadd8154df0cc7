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
    let cannot = |e: std::io::Error| InputError(format!("{spec}: cannot read: {e}"));
    // Checked before it is opened: a pipe or a device would block the open or never end.
    let metadata = std::fs::metadata(path).map_err(cannot)?;
    if !metadata.is_file() {
        return Err(InputError(format!("{spec}: not a regular file (a robot file is a TOML file)")));
    }
    let mut bytes = Vec::new();
    let file = std::fs::File::open(path).map_err(cannot)?;
    std::io::Read::read_to_end(&mut std::io::Read::take(file, MAX_ROBOT_FILE + 1), &mut bytes).map_err(cannot)?;
    if bytes.len() as u64 > MAX_ROBOT_FILE {
        return Err(InputError(format!("{spec}: larger than {MAX_ROBOT_FILE} bytes, too large for a robot file")));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        InputError(format!("{spec}:{line}: not UTF-8 text (a robot file is TOML, UTF-8)"))
    })?;
    crate::robot::file::parse(&text, spec).map_err(|e| InputError(e.to_string()))
}

/// The largest robot file read, bytes: a robot file is a few hundred.
pub const MAX_ROBOT_FILE: u64 = 1 << 20;

//! The commands, one file each; each returns what went wrong as a [`crate::error::CliError`].

pub mod learn;
pub mod reproduce;
pub mod run;
pub mod scale;
pub mod viz;

use std::path::Path;

use swarm_orchestrator::files::OutputError;

use crate::error::CliError;

/// The error of output `flag`: the output's own error (exit 2 for a refused path, 1 for a
/// failed write), prefixed with the flag that named it.
pub fn output(flag: &'static str) -> impl Fn(OutputError) -> CliError {
    move |e| match CliError::from(e) {
        CliError::Input(m) => CliError::Input(format!("{flag}: {m}")),
        CliError::Run(m) => CliError::Run(format!("{flag}: {m}")),
        other => other,
    }
}

/// The pre-flight check of every output file a command will write, `(flag, path)`, before
/// its work starts: an unwritable or dangerous path is refused with nothing lost.
pub fn check_outputs(files: &[(&'static str, Option<&Path>)]) -> Result<(), CliError> {
    for &(flag, path) in files {
        if let Some(path) = path {
            swarm_orchestrator::files::check_output(path).map_err(output(flag))?;
        }
    }
    Ok(())
}

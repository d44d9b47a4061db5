//! The commands, one file each; each returns what went wrong as a [`crate::error::CliError`].

pub mod bench;
pub mod export;
pub mod gateway;
pub mod help;
pub mod learn;
pub mod reproduce;
pub mod run;
pub mod scale;
pub mod viz;

use std::io::Write;
use std::path::Path;

use swarm_orchestrator::files::OutputError;
use swarm_orchestrator::Transport;

use crate::args::is_stdout;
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

/// `robots` past what `transport` runs ([`Transport::max_robots`]), refused naming `field`
/// (as the message spells it, e.g. ``"`trial.robots` (--robots)"``) and the transport that
/// runs more.
pub fn too_many_robots(field: &str, robots: u32, transport: Transport) -> String {
    format!(
        "invalid value for {field}: got {robots}; accepted: an integer in [1, {}] over --transport {transport} (up to {} with --transport inproc)",
        transport.max_robots(),
        Transport::Inproc.max_robots()
    )
}

/// The pre-flight check of every output file a command will write, `(flag, path)`, before
/// its work starts: an unwritable or dangerous path is refused with nothing lost, and so
/// is standard output (`-`) named by two flags.
pub fn check_outputs(files: &[(&'static str, Option<&Path>)]) -> Result<(), CliError> {
    let mut to_stdout = None;
    for &(flag, path) in files {
        match path {
            Some(p) if is_stdout(p) => {
                if let Some(first) = to_stdout.replace(flag) {
                    return Err(CliError::Input(format!(
                        "invalid value for `{flag}`: got -, but `{first}` already writes standard output; accepted: - for one output at most"
                    )));
                }
            }
            Some(p) => swarm_orchestrator::files::check_output(p).map_err(output(flag))?,
            None => {}
        }
    }
    Ok(())
}

/// Refuses `-` for an output flag whose output is not one stream (a folder, a file
/// written as the run goes, a format named by the extension): exit 2, saying why.
pub fn refuse_stdout(flag: &str, path: &Path, accepted: &str) -> Result<(), CliError> {
    if is_stdout(path) {
        return Err(CliError::Input(format!(
            "invalid value for `{flag}`: got - (standard output); accepted: {accepted}"
        )));
    }
    Ok(())
}

/// Writes an output: to standard output for `-`, else atomically to the file
/// ([`swarm_orchestrator::files::write_atomically`]).
pub fn write_output(flag: &'static str, path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if is_stdout(path) {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)
            .and_then(|()| out.flush())
            .map_err(|e| CliError::Run(format!("{flag}: cannot write standard output: {e}")))
    } else {
        swarm_orchestrator::files::write_atomically(path, bytes).map_err(output(flag))
    }
}

/// A CSV text: `header`, then one line per row of already formatted cells.
pub fn csv_text(header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut out = header.join(",") + "\n";
    for row in rows {
        out += &row.join(",");
        out.push('\n');
    }
    out
}

/// A measured number as a CSV cell: six significant digits, no float noise, no `-0`.
pub fn float(v: f64) -> String {
    (swarm_studies::scale::csv::round6(v) + 0.0).to_string()
}

/// An optional number as a CSV cell: empty for none.
pub fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), float)
}

//! A command's failure and the exit status it deserves, in one place: 0 success, 2 bad
//! input (a flag or config value out of range, a malformed file, or a run the machine
//! cannot hold, refused before anything started; nothing was written), 1 a failure while
//! running, 130 stopped by Ctrl-C after writing partial results.

use std::process::ExitCode;

use swarm_protocol::ConfigError;

/// A failure of a command, with the exit status it deserves.
#[derive(Debug)]
pub enum CliError {
    /// Bad input, or a run the machine cannot hold: exit status 2.
    Input(String),
    /// A failure while running: exit status 1.
    Run(String),
    /// Stopped by Ctrl-C after writing partial results: exit status 130.
    Interrupted,
    /// Stopped by Ctrl-C before there were results to write: exit status 130.
    InterruptedEarly(String),
}

impl CliError {
    /// Prints the error and gives its exit status.
    pub fn report(self) -> ExitCode {
        match self {
            CliError::Input(msg) => {
                eprintln!("error: {msg}");
                ExitCode::from(2)
            }
            CliError::Run(msg) => {
                eprintln!("error: {msg}");
                ExitCode::FAILURE
            }
            CliError::Interrupted => {
                eprintln!("interrupted: partial results");
                ExitCode::from(130)
            }
            CliError::InterruptedEarly(msg) => {
                eprintln!("{msg}");
                ExitCode::from(130)
            }
        }
    }
}

impl From<swarm_orchestrator::TrialError> for CliError {
    /// A scenario the world cannot be built from is bad input; a transport failure is not.
    fn from(e: swarm_orchestrator::TrialError) -> Self {
        match e {
            swarm_orchestrator::TrialError::World(e) => CliError::Input(e.to_string()),
            swarm_orchestrator::TrialError::Ipc(e) => e.into(),
        }
    }
}

impl From<swarm_orchestrator::ipc::IpcError> for CliError {
    /// Ctrl-C before the first tick ends a run without results (130); a run the machine
    /// cannot hold, refused before anything started, is as bad input (2): the same run
    /// fails the same way until N or the machine changes; any other failure of the
    /// transport is one while running (1).
    fn from(e: swarm_orchestrator::ipc::IpcError) -> Self {
        match e {
            e @ swarm_orchestrator::ipc::IpcError::Interrupted { .. } => {
                CliError::InterruptedEarly(e.to_string())
            }
            e if e.is_refusal() => CliError::Input(e.to_string()),
            e => CliError::Run(e.to_string()),
        }
    }
}

impl From<swarm_orchestrator::files::OutputError> for CliError {
    /// A refused output path (a link, a device, a missing or read-only folder) is bad
    /// input; a write that failed (a full disk) is not.
    fn from(e: swarm_orchestrator::files::OutputError) -> Self {
        if e.is_refusal() {
            CliError::Input(e.to_string())
        } else {
            CliError::Run(e.to_string())
        }
    }
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        let flag = match e.field.as_str() {
            "trial.robots" => " (--robots)",
            "trial.duration_s" => " (--duration)",
            "detector.d0" => " (--d0)",
            "communication.range_m" => " (--range)",
            "arena.scale" => " (--arena-scale)",
            f if f.starts_with("degradation.faults") => " (--faults / --degrade-all)",
            _ => "",
        };
        CliError::Input(format!(
            "invalid value for `{}`{flag}: got {}; accepted: {}",
            e.field, e.got, e.accepted
        ))
    }
}

impl From<swarm_studies::campaign::CampaignError> for CliError {
    fn from(e: swarm_studies::campaign::CampaignError) -> Self {
        match e {
            swarm_studies::campaign::CampaignError::Input(e) => CliError::Input(e.to_string()),
            swarm_studies::campaign::CampaignError::Run(e) => CliError::Run(e.to_string()),
        }
    }
}

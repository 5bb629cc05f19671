//! Everything that can go wrong in a command, each with its exit code.

use std::io;
use std::path::PathBuf;

use guidebot_core::ConfigError;
use guidebot_sim::ScenarioError;

use crate::exit_codes;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A scenario has problems; its display lists each as `file:line:col: field: problem`.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// The navigator rejected a scenario's configuration.
    #[error("{origin}: the navigator rejects the configuration: {source}")]
    Config {
        /// Where the scenario came from.
        origin: String,
        /// What the navigator said.
        source: ConfigError,
    },
    /// An input file could not be read.
    #[error("cannot read {}: {source}", shown(path))]
    Input {
        /// The file.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// A log is not a guidebot MCAP log, or is damaged.
    #[error("{}: {message}", shown(path))]
    BadLog {
        /// The log file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A sweep's run could not be set up (a `--vary` value the scenario rejects).
    #[error("run {run} (seed {seed}): {message}")]
    SweepRun {
        /// Index of the run.
        run: usize,
        /// Its seed.
        seed: u64,
        /// What went wrong.
        message: String,
    },
    /// An output file could not be written.
    #[error("cannot write {}: {message}", shown(path))]
    Output {
        /// The file asked for.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// An output file is there already and `--force` was not given.
    #[error("{} exists already; give --force to replace it", shown(path))]
    OutputExists {
        /// The file.
        path: PathBuf,
    },
    /// A world could not be generated.
    #[error("{0}")]
    Generate(#[from] guidebot_sim::generate::GenerateError),
    /// A suite's source names nothing, or one of its worlds cannot be made.
    #[error("{0}")]
    Suite(#[from] guidebot_sim::suite::SuiteError),
    /// The kiosk server could not listen, or stopped with an error.
    #[error("guidebot serve at {addr}: {source}")]
    Serve {
        /// The address it was to listen on.
        addr: std::net::SocketAddr,
        /// Why.
        source: io::Error,
    },
    /// The live view's server could not listen (`guidebot run --live`).
    #[error("guidebot run --live at {addr}: {message}")]
    Live {
        /// The address it was to listen on.
        addr: std::net::SocketAddr,
        /// Why.
        message: String,
    },
    /// A record `guidebot sysid` cannot identify from (a missing column, too little data).
    #[error("{}: {message}", shown(path))]
    Sysid {
        /// The record's file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Arguments that clap accepts one by one but not together.
    #[error("{0}")]
    Argument(String),
    /// Ctrl-C.
    #[error("interrupted")]
    Interrupted,
}

/// A path as printed in a message, its control characters escaped.
fn shown(path: &std::path::Path) -> String {
    guidebot_sim::scenario::printable(&path.display().to_string()).into_owned()
}

impl CliError {
    /// An output error from an I/O error.
    pub fn output(path: impl Into<PathBuf>, error: impl std::fmt::Display) -> Self {
        Self::Output { path: path.into(), message: error.to_string() }
    }

    /// The exit code the command ends with.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Scenario(_)
            | Self::Config { .. }
            | Self::Input { .. }
            | Self::BadLog { .. }
            | Self::SweepRun { .. }
            | Self::OutputExists { .. }
            | Self::Generate(_)
            | Self::Suite(_)
            | Self::Serve { .. }
            | Self::Live { .. }
            | Self::Sysid { .. }
            | Self::Argument(_) => exit_codes::BAD_INPUT,
            Self::Output { .. } => exit_codes::OUTPUT_FAILED,
            Self::Interrupted => exit_codes::INTERRUPTED,
        }
    }
}

//! The `guidebot` command's library: the binary's `main` is a call to [`main`], and the tests
//! call the same pieces.
//!
//! A command goes through three steps, each in its own module:
//! - [`args`]: the command line as clap parses it;
//! - [`plan`]: resolved into a plan (scenarios loaded, overrides applied, ranges checked), so
//!   every mistake in the input is reported before any run;
//! - [`commands`]: carried out. A run ([`run`]) or a sweep ([`sweep`]) reports events to
//!   listeners that know nothing of each other: the MCAP log and the live view ([`mcap_log`],
//!   [`live`]), the figure
//!   ([`plot`]), the summary ([`summary`]), the progress bar, the CSV and the statistics. A
//!   listener can run on a thread of its own ([`background`]): the log does.
//!
//! Output files are written through [`atomic_file`]: complete or absent, even when the process
//! is interrupted ([`interrupt`]) or killed. Every outcome maps to one of the [`exit_codes`].
#![forbid(unsafe_code)]

pub mod args;
pub mod atomic_file;
pub mod background;
pub mod commands;
pub mod error;
pub mod exit_codes;
pub mod interrupt;
pub mod live;
pub mod mcap_log;
pub mod parallel;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod run;
pub mod suite;
pub mod summary;
pub mod sweep;
pub mod sysid;
pub mod vary;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

pub use crate::error::CliError;
use crate::interrupt::Interrupt;
use crate::plan::Plan;

/// Runs the command line of this process and returns its exit code.
pub fn main() -> ExitCode {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Usage errors (exit 2) and --help / --version (exit 0), as clap prints them.
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(exit_codes::BAD_INPUT));
        }
    };
    let interrupt = Interrupt::ctrl_c();
    let mut stdout = std::io::stdout().lock();
    let outcome =
        Plan::resolve(cli).and_then(|plan| commands::execute(plan, &mut stdout, interrupt));
    let _ = stdout.flush();
    ExitCode::from(match outcome {
        Ok(code) => code,
        Err(e) => {
            report(&e);
            e.exit_code()
        }
    })
}

/// Prints an error on standard error, one `error:` line per problem.
fn report(e: &CliError) {
    let mut stderr = std::io::stderr().lock();
    for line in e.to_string().lines() {
        let _ = writeln!(stderr, "error: {line}");
    }
    if matches!(e, CliError::Interrupted) {
        let _ = writeln!(stderr, "no output file was written");
    }
}

//! The exit codes of the `guidebot` command: every outcome and every error maps to one.

/// Everything asked for was done (a run that is not a success still exits 0 unless
/// `--require-success` is given).
pub const OK: u8 = 0;
/// `--require-success` was given and a run was not a success (judged on the true position),
/// or a family of a suite fell short of `--min-success`.
pub const GOAL_NOT_REACHED: u8 = 1;
/// Bad input: a usage error, an unknown scenario or venue, a scenario or venue file with
/// problems, a file that cannot be read, a log that is not a guidebot MCAP log, or an address
/// `serve` or `run --live` cannot listen on.
pub const BAD_INPUT: u8 = 2;
/// An output file (log, plot, CSV) could not be written; nothing was left at its path.
pub const OUTPUT_FAILED: u8 = 3;
/// Interrupted by Ctrl-C (128 + SIGINT, as shells report it); no partial output was left.
pub const INTERRUPTED: u8 = 130;

/// The exit codes and environment printed at the end of `guidebot --help`.
pub(crate) const HELP: &str = "\
Exit codes:
    0    ok (a run that is not a success still exits 0 without --require-success)
    1    --require-success: a run was not a success; --min-success: a suite's family fell short
    2    bad input: usage, unknown scenario or venue, scenario or venue problems,
         unreadable file or log, an address `serve` or `run --live` cannot
         listen on (a bad address, a port in use)
    3    an output file could not be written (nothing is left at its path)
  130    interrupted (Ctrl-C); no partial output is left

Environment:
    GUIDEBOT_MAX_INPUT_BYTES    the largest input file read (scenario, world, log), in bytes
                                or with KiB, MiB, GiB (default 64MiB)";

//! The `guidebot` command's library: argument parsing, runs, logs, sweeps and plots.
#![forbid(unsafe_code)]

//! `guidebot`: run, sweep, validate and plot guide-robot scenarios (see `guidebot --help`).

fn main() -> std::process::ExitCode {
    guidebot_cli::main()
}

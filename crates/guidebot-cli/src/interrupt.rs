//! Ctrl-C as a flag the run loops poll: a signal handler cannot unwind a run safely, but a
//! loop that sees the flag can stop between ticks and let every output file drop unwritten.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the Ctrl-C handler; read between ticks.
#[derive(Debug, Default)]
pub struct Interrupt(AtomicBool);

impl Interrupt {
    /// A flag nothing has set yet (tests set it themselves).
    pub const fn new() -> Self {
        Self(AtomicBool::new(false))
    }

    /// The process-wide flag, with the Ctrl-C handler installed on first use. Should the
    /// handler not install (another one is there), Ctrl-C keeps its default: the process dies
    /// and the output files, being temporary until complete, are left unwritten.
    pub fn ctrl_c() -> &'static Interrupt {
        static FLAG: Interrupt = Interrupt::new();
        static INSTALLED: OnceLock<()> = OnceLock::new();
        INSTALLED.get_or_init(|| {
            let _ = ctrlc::set_handler(|| FLAG.set());
        });
        &FLAG
    }

    /// Raises the flag.
    pub fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag is raised.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Interrupted)` once the flag is raised.
    pub fn check(&self) -> Result<(), crate::CliError> {
        if self.is_set() { Err(crate::CliError::Interrupted) } else { Ok(()) }
    }
}

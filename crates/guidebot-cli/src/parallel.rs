//! Many runs at once: jobs on a pool of threads, their results handed back one by one, as
//! they finish, to the thread that asked for them (where the listeners live).

use std::sync::mpsc;

use rayon::prelude::*;

use crate::error::CliError;
use crate::interrupt::Interrupt;

/// Runs `job(i)` for every `i` in `0..count`, `jobs` at a time, and hands each result to
/// `report` as it comes (in any order). A job that returns `None` (it saw `interrupt`) reports
/// nothing; an error from a job or from `report` stops the jobs not yet begun and is returned.
/// Ends with `Interrupted` if `interrupt` was raised.
pub fn run<T: Send>(
    jobs: usize,
    count: usize,
    interrupt: &Interrupt,
    job: impl Fn(usize) -> Result<Option<T>, CliError> + Sync,
    mut report: impl FnMut(T) -> Result<(), CliError>,
) -> Result<(), CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Argument(format!("cannot start {jobs} threads (--jobs): {e}")))?;
    let abandon = Interrupt::new();
    let (sender, receiver) = mpsc::channel::<Result<T, CliError>>();
    let result = std::thread::scope(|scope| {
        let (abandon, job) = (&abandon, &job);
        scope.spawn(move || {
            pool.install(|| {
                (0..count).into_par_iter().for_each_with(sender, |sender, index| {
                    if interrupt.is_set() || abandon.is_set() {
                        return;
                    }
                    match job(index) {
                        Ok(Some(result)) => drop(sender.send(Ok(result))),
                        Ok(None) => {}
                        Err(e) => drop(sender.send(Err(e))),
                    }
                });
            });
        });
        for message in receiver {
            if let Err(e) = message.and_then(&mut report) {
                abandon.set();
                return Err(e);
            }
        }
        Ok(())
    });
    result?;
    interrupt.check()
}

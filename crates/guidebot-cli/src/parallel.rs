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
                // `try_`: once one index stops, rayon takes no more, so an interrupt ends a
                // sweep of 2^63 runs as soon as one of 10.
                let _stopped = (0..count).into_par_iter().try_for_each_with(sender, |sender, i| {
                    if interrupt.is_set() || abandon.is_set() {
                        return Err(());
                    }
                    match job(i) {
                        Ok(Some(result)) => drop(sender.send(Ok(result))),
                        Ok(None) => {}
                        Err(e) => drop(sender.send(Err(e))),
                    }
                    Ok(())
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

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    use super::*;

    #[test]
    fn an_interrupt_stops_a_sweep_of_any_size() {
        // 2^63 runs, interrupted after the tenth: without the early stop the pool would walk
        // every remaining index, for days. Run on a thread so that a regression fails here
        // (a liveness bound, far above the milliseconds this takes) instead of hanging.
        let (done, finished) = mpsc::channel();
        std::thread::spawn(move || {
            let interrupt = Interrupt::new();
            let started = AtomicUsize::new(0);
            let mut reported = 0;
            let result = run(
                2,
                usize::MAX / 2,
                &interrupt,
                |i| {
                    if started.fetch_add(1, Ordering::Relaxed) >= 10 {
                        interrupt.set();
                        return Ok(None);
                    }
                    Ok(Some(i))
                },
                |_| {
                    reported += 1;
                    Ok(())
                },
            );
            drop(done.send((result, started.into_inner(), reported)));
        });
        let (result, started, reported) =
            finished.recv_timeout(Duration::from_secs(60)).expect("the sweep stops");
        assert!(matches!(result, Err(CliError::Interrupted)), "{result:?}");
        assert!(started <= 12, "{started} runs begun");
        assert_eq!(reported, 10);
    }

    #[test]
    fn every_run_is_reported_once() {
        let interrupt = Interrupt::new();
        let mut seen = [false; 100];
        let result = run(
            2,
            100,
            &interrupt,
            |i| Ok(Some(i)),
            |i| {
                assert!(!seen[i], "{i} twice");
                seen[i] = true;
                Ok(())
            },
        );
        assert!(result.is_ok());
        assert!(seen.iter().all(|&s| s));
    }
}

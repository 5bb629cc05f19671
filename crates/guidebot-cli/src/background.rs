//! A run listener on a thread of its own: the run copies each tick into a batch, hands full
//! batches over and goes on simulating, so on two cores a listener as busy as the MCAP log
//! (encoding, zstd) adds little to the run's wall time. The listener sees the same ticks in
//! the same order as it would on the run's thread, so what it writes is byte for byte the same.

use std::io;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::{self, JoinHandle};

use guidebot_core::Pose2;
use guidebot_sim::Metrics;

use crate::error::CliError;
use crate::run::{RunListener, Tick};

/// Ticks per hand-over: few enough hand-overs that they cost nothing (a table2-test5 run has
/// about 90), few enough ticks that the listener starts soon and a batch stays in the cache
/// (256 made a table2-test5 run with `--out` about 2 ms slower).
const BATCH_TICKS: usize = 64;
/// Batches handed over and not yet taken: the run waits when the listener is this far behind,
/// so memory stays bounded whatever the run's length.
const BATCHES_IN_FLIGHT: usize = 8;

/// Runs a listener on its own thread; its errors come back from the next call after them.
pub struct Background {
    wants_ticks: bool,
    /// Ticks per hand-over.
    batch_ticks: usize,
    /// Closed to tell the listener's thread the run is over.
    batches: Option<SyncSender<Message>>,
    /// Batches the listener is done with, to be filled again: a run allocates only the first few.
    spent: Receiver<Batch>,
    filling: Batch,
    worker: Option<JoinHandle<Result<(), CliError>>>,
}

enum Message {
    Ticks(Batch),
    /// The run is over; the listener then finishes, as [`RunListener::finished`].
    Finished(Metrics),
}

/// Owned copies of consecutive ticks: their fields, and their slices laid end to end.
#[derive(Default)]
struct Batch {
    /// Each tick, its slices empty, with the lengths of its ranges, true ranges, lidar ranges,
    /// people and other robots.
    ticks: Vec<(Tick<'static>, [usize; 5])>,
    ranges: Vec<f32>,
    people: Vec<[f32; 2]>,
    others: Vec<Pose2>,
}

impl Background {
    /// Starts `listener` on a thread of its own, handing it ticks in batches.
    pub fn spawn<L: RunListener + Send + 'static>(listener: L) -> io::Result<Self> {
        Self::spawn_batching(listener, BATCH_TICKS)
    }

    /// Starts `listener` on a thread of its own, handing it `batch_ticks` ticks at a time (at
    /// least one): one for a live view, which must show each tick when it happens.
    pub fn spawn_batching<L: RunListener + Send + 'static>(
        listener: L,
        batch_ticks: usize,
    ) -> io::Result<Self> {
        let wants_ticks = listener.wants_ticks();
        let (batches, to_listen) = mpsc::sync_channel(BATCHES_IN_FLIGHT);
        // Room for every batch there can be (those in flight, the one being replayed and the
        // one being filled), so handing one back never blocks.
        let (give_back, spent) = mpsc::sync_channel(BATCHES_IN_FLIGHT + 2);
        let worker = thread::Builder::new()
            .name("guidebot-listener".into())
            .spawn(move || listen(listener, &to_listen, &give_back))?;
        Ok(Self {
            wants_ticks,
            batch_ticks: batch_ticks.max(1),
            batches: Some(batches),
            spent,
            filling: Batch::default(),
            worker: Some(worker),
        })
    }

    fn send(&mut self, message: Message) -> Result<(), CliError> {
        let sent = self.batches.as_ref().is_some_and(|batches| batches.send(message).is_ok());
        // The listener stops taking batches before the end only when it has failed: its
        // error says why.
        if sent { Ok(()) } else { self.join() }
    }

    fn send_filling(&mut self) -> Result<(), CliError> {
        let empty = self.spent.try_recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.filling, empty);
        self.send(Message::Ticks(full))
    }

    /// Waits for the listener's thread to end; its panic, if it had one, goes on here.
    fn join(&mut self) -> Result<(), CliError> {
        self.batches = None;
        match self.worker.take().map(JoinHandle::join) {
            None => Ok(()),
            Some(Ok(result)) => result,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
        }
    }
}

impl RunListener for Background {
    fn wants_ticks(&self) -> bool {
        self.wants_ticks
    }

    fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
        self.filling.push(tick);
        if self.filling.ticks.len() >= self.batch_ticks { self.send_filling() } else { Ok(()) }
    }

    fn finished(&mut self, metrics: &Metrics) -> Result<(), CliError> {
        if !self.filling.ticks.is_empty() {
            self.send_filling()?;
        }
        self.send(Message::Finished(*metrics))?;
        self.join()
    }
}

impl Drop for Background {
    /// A run that failed or was interrupted closes the hand-over: the listener drops what it
    /// was writing, and that is done before the process goes on.
    fn drop(&mut self) {
        self.batches = None;
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

/// The listener's thread: the ticks in order, then the end of the run, if it comes.
fn listen(
    mut listener: impl RunListener,
    batches: &Receiver<Message>,
    give_back: &SyncSender<Batch>,
) -> Result<(), CliError> {
    while let Ok(message) = batches.recv() {
        match message {
            Message::Ticks(mut batch) => {
                batch.replay(&mut listener)?;
                batch.clear();
                let _ = give_back.try_send(batch);
            }
            Message::Finished(metrics) => return listener.finished(&metrics),
        }
    }
    Ok(())
}

impl Batch {
    fn push(&mut self, tick: &Tick<'_>) {
        let lengths = [
            tick.ranges.len(),
            tick.true_ranges.len(),
            tick.lidar.len(),
            tick.people.len(),
            tick.others.len(),
        ];
        self.ranges.extend_from_slice(tick.ranges);
        self.ranges.extend_from_slice(tick.true_ranges);
        self.ranges.extend_from_slice(tick.lidar);
        self.people.extend_from_slice(tick.people);
        self.others.extend_from_slice(tick.others);
        let fields = Tick {
            index: tick.index,
            nanos: tick.nanos,
            true_pose: tick.true_pose,
            estimated_pose: tick.estimated_pose,
            setpoints: tick.setpoints,
            wheel_speeds: tick.wheel_speeds,
            behavior: tick.behavior,
            events: tick.events,
            transition: tick.transition,
            target: tick.target,
            dist_to_goal: tick.dist_to_goal,
            heading_error: tick.heading_error,
            ranges: &[],
            true_ranges: &[],
            compass: tick.compass,
            encoders: tick.encoders,
            people: &[],
            lidar: &[],
            others: &[],
            collisions: tick.collisions,
        };
        self.ticks.push((fields, lengths));
    }

    fn replay(&self, listener: &mut impl RunListener) -> Result<(), CliError> {
        let (mut floats, mut everyone, mut robots) =
            (&self.ranges[..], &self.people[..], &self.others[..]);
        for (fields, [n_ranges, n_true_ranges, n_lidar, n_people, n_others]) in &self.ticks {
            let (ranges, rest) = floats.split_at(*n_ranges);
            let (true_ranges, rest) = rest.split_at(*n_true_ranges);
            let (lidar, rest) = rest.split_at(*n_lidar);
            let (people, rest_people) = everyone.split_at(*n_people);
            let (others, rest_robots) = robots.split_at(*n_others);
            (floats, everyone, robots) = (rest, rest_people, rest_robots);
            listener.tick(&Tick { ranges, true_ranges, lidar, people, others, ..*fields })?;
        }
        Ok(())
    }

    fn clear(&mut self) {
        self.ticks.clear();
        self.ranges.clear();
        self.people.clear();
        self.others.clear();
    }
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use guidebot_sim::Scenario;

    use super::*;
    use crate::interrupt::Interrupt;
    use crate::run;

    /// Every tick it sees, as text, and the metrics it finished with.
    #[derive(Clone, Default)]
    struct Recorder(Arc<Mutex<(Vec<String>, Option<Metrics>)>>);

    impl RunListener for Recorder {
        fn wants_ticks(&self) -> bool {
            true
        }

        fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
            self.0.lock().expect("not poisoned").0.push(format!("{tick:?}"));
            Ok(())
        }

        fn finished(&mut self, metrics: &Metrics) -> Result<(), CliError> {
            self.0.lock().expect("not poisoned").1 = Some(*metrics);
            Ok(())
        }
    }

    /// Fails at its tenth tick.
    struct Failing(usize);

    impl RunListener for Failing {
        fn wants_ticks(&self) -> bool {
            true
        }

        fn tick(&mut self, _tick: &Tick<'_>) -> Result<(), CliError> {
            self.0 += 1;
            if self.0 == 10 { Err(CliError::output("x.mcap", "disk full")) } else { Ok(()) }
        }
    }

    fn scenario(seconds: f32) -> Scenario {
        let s = Scenario::builtin("table2-test5").expect("builtin");
        s.with_overrides([format!("duration={seconds}").parse().expect("valid")]).expect("valid")
    }

    fn seen_here_and_there(scenario: &Scenario) {
        let (here, there) = (Recorder::default(), Recorder::default());
        let mut direct = here.clone();
        let mut background = Background::spawn(there.clone()).expect("a thread");
        let interrupt = Interrupt::new();
        let metrics = run::run(scenario, &mut [&mut direct], &interrupt).expect("runs");
        run::run(scenario, &mut [&mut background], &interrupt).expect("runs");
        let (here, there) =
            (here.0.lock().expect("ok").clone(), there.0.lock().expect("ok").clone());
        // Several batches and a part of one.
        assert!(here.0.len() > 2 * BATCH_TICKS, "{}", here.0.len());
        assert_eq!(here.0, there.0);
        assert_eq!(there.1, Some(metrics));
    }

    #[test]
    fn a_listener_on_its_own_thread_sees_what_it_would_see_on_the_runs() {
        // Range sensors and a person.
        seen_here_and_there(&scenario(6.0));
        // A lidar and other robots.
        let world = concat!(env!("CARGO_MANIFEST_DIR"), "/../../benches/peer/worlds/r10.yaml");
        let lidar = Scenario::load(world).expect("the peer world loads");
        let lidar = lidar.with_overrides(["duration=2".parse().expect("valid")]).expect("valid");
        seen_here_and_there(&lidar);
    }

    #[test]
    fn the_listeners_error_ends_the_run() {
        let mut background = Background::spawn(Failing(0)).expect("a thread");
        let result = run::run(&scenario(6.0), &mut [&mut background], &Interrupt::new());
        assert!(matches!(result, Err(CliError::Output { .. })), "{result:?}");
    }

    #[test]
    fn an_abandoned_run_does_not_finish_the_listener() {
        let recorder = Recorder::default();
        let mut background = Background::spawn(recorder.clone()).expect("a thread");
        let interrupt = Interrupt::new();
        interrupt.set();
        let result = run::run(&scenario(1.0), &mut [&mut background], &interrupt);
        assert!(matches!(result, Err(CliError::Interrupted)));
        drop(background);
        assert_eq!(recorder.0.lock().expect("ok").1, None);
    }
}

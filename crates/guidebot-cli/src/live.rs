//! `guidebot run --live`: the run's Foxglove topics served over the Foxglove WebSocket
//! protocol by the Foxglove SDK's own server, and the run paced to real time so that a viewer
//! watches the robot drive.
//!
//! The server is one more sink on the context the MCAP log's channels are built on
//! ([`mcap_log`](crate::mcap_log)): both see the same channels and the same messages.

use std::net::SocketAddr;
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, FoxgloveError, SinkId, WebSocketServer, WebSocketServerHandle};

use crate::error::CliError;
use crate::interrupt::Interrupt;
use crate::run::{RunListener, Tick};

/// The port Foxglove's "Open connection" dialog suggests.
pub const DEFAULT_PORT: u16 = 8765;

/// Longest sleep between two looks at the Ctrl-C flag, so Ctrl-C stops a slow run at once.
const INTERRUPT_POLL: Duration = Duration::from_millis(50);

/// How long the server stays up after the run's last message while a viewer is connected:
/// the SDK drops a client's queued messages when it stops, and at real time the queue holds
/// at most a few ticks.
const DRAIN: Duration = Duration::from_millis(300);

/// Where the live view listens and how fast the run goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveOptions {
    /// The address to listen on (port 0: any free one).
    pub addr: SocketAddr,
    /// How many times real time the run goes.
    pub speed: f64,
    /// Whether the run waits for a viewer's first subscription before it starts.
    pub wait: bool,
}

/// The live view's WebSocket server; it stops when the run ends, or when dropped.
pub struct LiveServer {
    handle: Option<WebSocketServerHandle>,
    addr: SocketAddr,
    subscriptions: Arc<Subscriptions>,
}

/// What the server's clients subscribed to, shared with the server's threads.
#[derive(Default)]
struct Subscriptions {
    /// Each subscription since the last look: the client's sink and the topic.
    new: Mutex<Vec<(SinkId, String)>>,
    /// Whether any client has subscribed to anything yet.
    any: Mutex<bool>,
    /// Told when the first subscription comes.
    first: Condvar,
}

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if let Some(sink) = client.sink_id() {
            let mut new = self.new.lock().unwrap_or_else(PoisonError::into_inner);
            new.push((sink, channel.topic().to_owned()));
        }
        *self.any.lock().unwrap_or_else(PoisonError::into_inner) = true;
        self.first.notify_all();
    }
}

/// Waits for a viewer's first subscription to a live server (see [`LiveServer::waiter`]).
#[derive(Clone)]
pub struct Waiter(Arc<Subscriptions>);

impl Waiter {
    /// Blocks until a client has subscribed to a topic; `Err(Interrupted)` on Ctrl-C.
    pub fn wait(&self, interrupt: &Interrupt) -> Result<(), CliError> {
        let mut any = self.0.any.lock().unwrap_or_else(PoisonError::into_inner);
        while !*any {
            interrupt.check()?;
            any = self
                .0
                .first
                .wait_timeout(any, INTERRUPT_POLL)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        Ok(())
    }
}

impl LiveServer {
    /// Starts serving the channels of `context` at `options.addr`, advertising itself as
    /// `name`; an address that cannot be listened on is an error naming it.
    pub fn start(
        context: &Arc<Context>,
        options: &LiveOptions,
        name: &str,
    ) -> Result<Self, CliError> {
        let subscriptions = Arc::new(Subscriptions::default());
        let handle = WebSocketServer::new()
            .name(name)
            .bind(options.addr.ip().to_string(), options.addr.port())
            .context(context)
            .listener(subscriptions.clone())
            .start_blocking()
            .map_err(|e| CliError::Live {
                addr: options.addr,
                message: match e {
                    FoxgloveError::Bind(e) => format!("cannot listen there: {e}"),
                    e => e.to_string(),
                },
            })?;
        // Port 0 asks for any free port: the one given is the one to connect to.
        let addr = SocketAddr::new(options.addr.ip(), handle.port());
        Ok(Self { handle: Some(handle), addr, subscriptions })
    }

    /// The address to connect to, as Foxglove takes it: `ws://127.0.0.1:8765`.
    pub fn url(&self) -> String {
        format!("ws://{}", self.addr)
    }

    /// A handle that waits for the first subscription, usable while the server is elsewhere.
    pub fn waiter(&self) -> Waiter {
        Waiter(self.subscriptions.clone())
    }

    /// The subscriptions made since the last call: each client's sink and its topic.
    pub(crate) fn new_subscriptions(&self) -> Vec<(SinkId, String)> {
        std::mem::take(&mut *self.subscriptions.new.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Stops the server, once the connected viewers have had the last messages; each is sent
    /// a close frame.
    pub fn stop(&mut self) {
        if let Some(handle) = self.handle.take() {
            if handle.client_count() > 0 {
                std::thread::sleep(DRAIN);
            }
            handle.stop().wait_blocking();
        }
    }
}

impl Drop for LiveServer {
    /// A run that failed or was interrupted stops the server too, so viewers see it close.
    fn drop(&mut self) {
        if let Some(handle) = self.handle.take() {
            handle.stop().wait_blocking();
        }
    }
}

/// Holds each tick back until its time at `speed` times real time, counted from the first
/// tick: a run listener on the run's own thread, ahead of the others, so each tick is
/// published when it is due. A run slower than that goes as fast as it can.
pub struct Pacer<'a> {
    speed: f64,
    start: Option<Instant>,
    interrupt: &'a Interrupt,
}

impl<'a> Pacer<'a> {
    /// A pacer at `speed` times real time that stops sleeping when `interrupt` is raised.
    pub fn new(speed: f64, interrupt: &'a Interrupt) -> Self {
        Self { speed, start: None, interrupt }
    }
}

impl RunListener for Pacer<'_> {
    fn wants_ticks(&self) -> bool {
        true
    }

    fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
        let start = *self.start.get_or_insert_with(Instant::now);
        // Seconds of simulation as seconds of wall time; a speed out of range (the command
        // line allows 0.1 to 100) is no reason to panic in `Duration`.
        let wall = tick.nanos as f64 / 1e9 / self.speed;
        let due = start + Duration::try_from_secs_f64(wall).unwrap_or(Duration::ZERO);
        loop {
            self.interrupt.check()?;
            let now = Instant::now();
            if now >= due {
                return Ok(());
            }
            std::thread::sleep((due - now).min(INTERRUPT_POLL));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use guidebot_sim::Scenario;

    fn short_run(duration: f32) -> Scenario {
        let s = Scenario::builtin("table2-test5").expect("builtin");
        s.with_overrides([format!("duration={duration}").parse().expect("valid")]).expect("valid")
    }

    #[test]
    fn the_pacer_runs_at_the_speed_asked() {
        let interrupt = Interrupt::new();
        let mut pacer = Pacer::new(4.0, &interrupt);
        let began = Instant::now();
        crate::run::run(&short_run(1.0), &mut [&mut pacer], &interrupt).expect("runs");
        // 1 s of simulation at 4x: a quarter of a second, and not much more.
        let took = began.elapsed();
        assert!(took >= Duration::from_millis(230), "{took:?}");
        assert!(took < Duration::from_secs(3), "{took:?}");
    }

    #[test]
    fn ctrl_c_stops_the_pacer_and_the_wait() {
        static INTERRUPT: Interrupt = Interrupt::new();
        let raise = std::thread::spawn(|| {
            std::thread::sleep(Duration::from_millis(100));
            INTERRUPT.set();
        });
        // 10 s of simulation at a tenth of real time would take 100 s.
        let began = Instant::now();
        let mut pacer = Pacer::new(0.1, &INTERRUPT);
        let result = crate::run::run(&short_run(10.0), &mut [&mut pacer], &INTERRUPT);
        assert!(matches!(result, Err(CliError::Interrupted)));
        assert!(began.elapsed() < Duration::from_secs(2), "{:?}", began.elapsed());
        raise.join().expect("raised");
        let waiter = Waiter(Arc::new(Subscriptions::default()));
        assert!(matches!(waiter.wait(&INTERRUPT), Err(CliError::Interrupted)));
    }
}

//! A robot whose navigator runs on a board of its own: the wheel board sends each tick's
//! sensor frame over the serial line, the navigator board steps on each frame it reads and
//! sends the wheel command back, and the wheel board drives the last command it read, or
//! stops when its link watchdog trips.

use guidebot_core::link::{Decoder, LinkWatchdog, MAX_FRAME_LEN, Message, encode};
use guidebot_core::{Command, Events, Pose2, SensorFrame, Unicycle, WheelSpeeds};

use crate::controller::Controller;
use crate::serial::{LinkTally, SerialLink, Wire};

/// The streams each robot's two directions of the line draw their faults from (its sensors
/// draw from stream 0 of the same seed).
const UP_STREAM: u64 = 1;
const DOWN_STREAM: u64 = 2;

/// A robot's two boards and the line between them.
#[derive(Debug, Clone)]
pub(crate) struct Linked {
    /// Wheel board to navigator board: sensor frames.
    up: Wire,
    /// Navigator board to wheel board: commands.
    down: Wire,
    wheel_board: WheelBoard,
    navigator_board: NavigatorBoard,
}

#[derive(Debug, Clone)]
struct WheelBoard {
    decoder: Decoder,
    watchdog: LinkWatchdog,
    /// The last command read.
    wheels: WheelSpeeds,
}

#[derive(Debug, Clone)]
struct NavigatorBoard {
    decoder: Decoder,
    /// When the navigator last stepped, s.
    last_step: Option<f64>,
    /// Its last command.
    last: Option<Command>,
}

impl Linked {
    /// The boards of a robot drawing its line's faults from `seed`.
    pub(crate) fn new(link: SerialLink, seed: u64) -> Self {
        Self {
            up: Wire::new(link, seed, UP_STREAM),
            down: Wire::new(link, seed, DOWN_STREAM),
            wheel_board: WheelBoard {
                decoder: Decoder::new(),
                watchdog: LinkWatchdog::new(link.watchdog_timeout),
                wheels: WheelSpeeds::ZERO,
            },
            navigator_board: NavigatorBoard {
                decoder: Decoder::new(),
                last_step: None,
                last: None,
            },
        }
    }

    /// One control tick of `dt` s at `now` s: the wheel board reads what has come and sends
    /// this tick's frame; the navigator board steps on every frame that arrives within the
    /// tick. The command returned drives the wheels: the last one the wheel board read, or
    /// zero once its watchdog trips; its other fields are the navigator's latest, with the
    /// events of every step this tick.
    pub(crate) fn decide(
        &mut self,
        controller: &mut Controller,
        frame: &SensorFrame,
        truth: Pose2,
        now: f64,
        dt: f32,
    ) -> Command {
        let wheel = &mut self.wheel_board;
        let mut heard = false;
        while let Some((_, byte)) = self.down.receive(now) {
            match wheel.decoder.push(byte) {
                Some(Ok(Message::Command(wheels))) => {
                    wheel.wheels = wheels;
                    heard = true;
                }
                Some(Ok(_)) => heard = true,
                Some(Err(_)) | None => {}
            }
        }
        wheel.watchdog.update(dt, heard);
        let mut bytes = [0u8; MAX_FRAME_LEN];
        if let Ok(len) = encode(&Message::Sensors(*frame), &mut bytes) {
            self.up.send(now, &bytes[..len]);
        }

        let board = &mut self.navigator_board;
        let mut events = Events::empty();
        let mut transition = None;
        // Every byte that arrives by the next tick was sent by now.
        while let Some((at, byte)) = self.up.receive(now + f64::from(dt)) {
            let Some(Ok(Message::Sensors(frame))) = board.decoder.push(byte) else { continue };
            let step_dt = board.last_step.map_or(dt, |last| (at - last) as f32);
            board.last_step = Some(at);
            let command = controller.decide(&frame, truth, step_dt);
            events |= command.events;
            transition = command.transition.or(transition);
            if let Ok(len) = encode(&Message::Command(command.wheels), &mut bytes) {
                self.down.send(at, &bytes[..len]);
            }
            board.last = Some(command);
        }

        let mut command = board.last.unwrap_or_else(|| resting(controller));
        command.wheels = if self.wheel_board.watchdog.must_stop() {
            WheelSpeeds::ZERO
        } else {
            self.wheel_board.wheels
        };
        command.events = events;
        command.transition = transition;
        command
    }

    /// What the line did to the frames so far.
    pub(crate) fn tally(&self) -> LinkTally {
        LinkTally {
            bad_frames: self
                .wheel_board
                .decoder
                .bad_frames()
                .wrapping_add(self.navigator_board.decoder.bad_frames()),
            skipped_frames: self.up.skipped().wrapping_add(self.down.skipped()),
        }
    }
}

/// What stands for the navigator's command before its first step.
fn resting(controller: &Controller) -> Command {
    let pose = controller.pose();
    let nav = controller.navigator();
    let target = nav.map_or(0, |n| n.target());
    let goal = nav.and_then(|n| n.route().points().get(target).copied());
    Command {
        wheels: WheelSpeeds::ZERO,
        behavior: nav.map_or(guidebot_core::Behavior::GoToGoal, |n| n.mode().behavior()),
        events: Events::empty(),
        transition: None,
        pose,
        target,
        dist_to_goal: goal.map_or(0.0, |g| (g - pose.position()).norm()),
        desired_heading: pose.heading,
        heading_error: 0.0,
        requested: Unicycle::default(),
        measured: None,
        heading_pid: Default::default(),
        crooked_pid: Default::default(),
    }
}

//! What the kiosk tells the page: the robot's state in numbers and words, as JSON.

use guidebot_core::BlockReason;
use serde::Serialize;
use serde::ser::Serializer;

use crate::venue::Point;

/// How a trip ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The navigator stopped there and the robot's true position is within the venue's
    /// arrival tolerance of the place.
    Arrived,
    /// Stopped on request.
    Stopped,
    /// The navigator gave up.
    Blocked(BlockReason),
    /// The trip took longer than its time limit.
    TimedOut,
    /// The navigator believed it was there, but the robot's true position was this far off, m.
    StoppedShort {
        /// How far from the place, m.
        distance: f32,
    },
    /// The robot failed (its code panicked): it is out of order until the server restarts.
    Fault,
}

/// Where the guide is with its trips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// At home, no trip made yet.
    Ready,
    /// A trip under way.
    Going,
    /// The last trip ended so.
    Ended(Outcome),
}

impl Phase {
    /// Its name in the API: `ready`, `going`, `arrived`, `stopped`, `blocked`, `timed-out`,
    /// `stopped-short`, `fault`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Ready => "ready",
            Phase::Going => "going",
            Phase::Ended(Outcome::Arrived) => "arrived",
            Phase::Ended(Outcome::Stopped) => "stopped",
            Phase::Ended(Outcome::Blocked(_)) => "blocked",
            Phase::Ended(Outcome::TimedOut) => "timed-out",
            Phase::Ended(Outcome::StoppedShort { .. }) => "stopped-short",
            Phase::Ended(Outcome::Fault) => "fault",
        }
    }

    /// Whether the trip ended without getting there (blocked, timed out, stopped short, a
    /// fault).
    pub fn failed(self) -> bool {
        matches!(
            self,
            Phase::Ended(
                Outcome::Blocked(_)
                    | Outcome::TimedOut
                    | Outcome::StoppedShort { .. }
                    | Outcome::Fault
            )
        )
    }
}

impl Serialize for Phase {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// The robot's state, as `GET /api/status` and the WebSocket stream send it.
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    /// Where the guide is with its trips.
    pub phase: Phase,
    /// Whether the last trip ended without getting there: blocked, timed out, stopped short,
    /// a fault.
    pub failed: bool,
    /// The state in words, for the page.
    pub message: String,
    /// The current or last trip's destination id (`home` for home).
    pub destination: Option<String>,
    /// Its name.
    pub destination_name: Option<String>,
    /// Where the robot is, when it is at a place: a destination's id or `home`.
    pub at: Option<String>,
    /// The robot's clock, s.
    pub time: f64,
    /// The robot's true position, m.
    pub x: f32,
    /// The robot's true position, m.
    pub y: f32,
    /// The robot's true heading, rad.
    pub heading: f32,
    /// Its forward speed, m/s.
    pub speed: f32,
    /// The navigator's behavior while driving.
    pub behavior: Option<&'static str>,
    /// The people: x, y and radius, m.
    pub people: Vec<[f32; 3]>,
    /// How much of the trip's route is behind the robot, 0 to 1.
    pub progress: Option<f32>,
    /// How far is left along the route, m.
    pub distance_to_go: Option<f32>,
    /// About how long until it gets there, in real seconds (at the server's speed), while
    /// going.
    pub eta: Option<f64>,
    /// The wait in words, as the page shows it while going: "Nearly there." (under 1.5 m of
    /// the route left, or 85 % of it behind) or "About 40 s to go.".
    pub eta_text: Option<String>,
    /// Whether a person is holding the robot up.
    pub someone_in_the_way: bool,
    /// The robot's contacts with anything since it started (the simulated robot: since it was
    /// made, as the server started).
    pub contacts: u32,
    /// The current or last trip's route still ahead: its points from the one being driven to
    /// on (empty once arrived), m.
    pub route: Vec<Point>,
    /// Where the robot went on that trip, m.
    pub path: Vec<Point>,
}

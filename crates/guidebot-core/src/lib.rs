//! The navigation core of guidebot: everything a small differential-drive guide robot runs in
//! its 10 ms control loop, after "Navigation Control of an Autonomous Mobile Guide Robot"
//! (Sadeghi Nam). `no_std`, no allocation, no clock, no randomness: time and sensors are
//! inputs, wheel set-points are the output.
//!
//! The layers, bottom up:
//! - [`geometry`], [`kinematics`]: poses, frames, unicycle and differential-drive models, motor
//!   limits.
//! - [`odometry`], [`quadrature`]: the pose estimate from encoders (the compass and wall
//!   heading corrections are the navigator's own).
//! - [`sensors`]: the range-sensor layout, infrared curves, validity, obstacle points.
//! - [`pid`], [`ramp`]: the controllers.
//! - [`behaviors`]: go-to-goal, avoid-obstacles, blended, follow-wall as pure functions.
//! - [`automaton`]: events, modes and the transition table.
//! - [`Navigator`]: the whole pipeline over a route — estimate, decide, act — with the
//!   tracker that turns a reference vector into wheel set-points; [`config`] holds every
//!   parameter.
//! - `link` (cargo feature `link`): the framed messages and the watchdog of the serial line
//!   between a robot's navigator board and its wheel board.
//!
//! The root exports what a robot's firmware uses: [`Navigator`], [`Route`], [`Config`] and
//! its parts, [`SensorFrame`], [`Command`] and the geometry types. The modules above are
//! building blocks with no state of their own beyond what their types hold; the navigator's
//! machinery (its obstacle memory, look-ahead, heading fusion, tracker and watchdog) is
//! private, so its invariants are the navigator's to keep.
//!
//! ```
//! use guidebot_core::{Config, Navigator, Pose2, Route, SensorFrame, Vec2};
//!
//! let route = Route::from_points(&[Vec2::new(1.0, 0.0)]).unwrap();
//! let mut nav = Navigator::new(Config::paper_robot(), Pose2::default(), route).unwrap();
//! let frame = SensorFrame::empty(); // fill in encoders, compass and ranges each tick
//! let mut command = nav.step(&frame, 0.01);
//! // The first half second holds still to calibrate the compass; then it drives.
//! for _ in 0..60 {
//!     command = nav.step(&frame, 0.01);
//! }
//! assert!(command.wheels.left > 0.0 && command.wheels.right > 0.0);
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod math;

pub mod automaton;
pub mod behaviors;
pub mod config;
pub mod footprint;
mod free_space;
pub mod geometry;
mod heading;
pub mod kinematics;
#[cfg(feature = "link")]
pub mod link;
mod memory;
mod navigator;
pub mod odometry;
mod perception;
pub mod pid;
mod planner;
pub mod quadrature;
pub mod ramp;
pub mod sensors;
mod tracker;
mod wall_map;
mod watchdog;

pub use automaton::{Behavior, BlockReason, Blockage, Events, Mode, Transition};
pub use config::{Config, ConfigError, Mitigations};
pub use footprint::Footprint;
pub use geometry::{Pose2, Side, Vec2, wrap_angle};
pub use kinematics::{DiffDrive, MotorLimits, Unicycle, WheelSpeeds};
pub use navigator::{
    Command, FixOutcome, HeadingFix, MAX_WAYPOINTS, Navigator, NavigatorError, PositionFix, Route,
    RouteFull,
};
pub use odometry::EncoderCounts;
pub use sensors::{
    MAX_RANGE_SENSORS, SensorFrame, SensorGeometry, SensorGroup, SensorKind, SensorLayout,
    SensorSpec,
};

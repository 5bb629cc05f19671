//! The navigation core of guidebot: everything a small differential-drive guide robot runs in
//! its 10 ms control loop, after "Navigation Control of an Autonomous Mobile Guide Robot"
//! (Sadeghi Nam). `no_std`, no allocation, no clock, no randomness: time and sensors are
//! inputs, wheel set-points are the output.
//!
//! The layers, bottom up:
//! - [`geometry`], [`kinematics`]: poses, frames, unicycle and differential-drive models, motor
//!   limits.
//! - [`odometry`], [`quadrature`], [`heading`]: the pose estimate from encoders and compass.
//! - [`sensors`]: the range-sensor layout, infrared curves, validity, obstacle points.
//! - [`pid`], [`ramp`]: the controllers.
//! - [`behaviors`]: go-to-goal, avoid-obstacles, blended, follow-wall as pure functions.
//! - [`automaton`]: events, modes and the transition table.
//! - [`tracker`]: from a reference vector to wheel set-points, with the paper's field fixes.
//! - [`navigator`]: the whole pipeline over a route; [`config`] holds every parameter.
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
pub mod free_space;
pub mod geometry;
pub mod heading;
pub mod kinematics;
pub mod memory;
pub mod navigator;
pub mod odometry;
pub mod perception;
pub mod pid;
pub mod planner;
pub mod quadrature;
pub mod ramp;
pub mod sensors;
pub mod tracker;
pub mod watchdog;

pub use automaton::{Behavior, BlockReason, Blockage, Events, Mode, Transition};
pub use config::{Config, ConfigError, Mitigations};
pub use footprint::Footprint;
pub use geometry::{Pose2, Side, Vec2, wrap_angle};
pub use kinematics::{DiffDrive, MotorLimits, Unicycle, WheelSpeeds};
pub use navigator::{Command, MAX_WAYPOINTS, Navigator, Route, RouteFull};
pub use odometry::EncoderCounts;
pub use sensors::{
    MAX_RANGE_SENSORS, SensorFrame, SensorGeometry, SensorGroup, SensorKind, SensorLayout,
    SensorSpec,
};

//! The world around a guidebot robot: a rapier2d physics world with the robot's body, wheel
//! traction and motors, its infrared and ultrasonic range sensors, compass and encoders, the
//! faults the paper's field tests met (wheel skid, crooked drive, noisy sensors), fixed and
//! moving obstacles, scenario files, deterministic runs and metrics.
//!
//! The simulator talks to the navigator only through the core's [`SensorFrame`] and
//! [`Command`], exactly as a robot's firmware would.
//!
//! ```
//! use guidebot_sim::{Scenario, Simulation};
//!
//! let scenario = Scenario::builtin("paper-sim")?;
//! let outcome = Simulation::new(&scenario)?.run();
//! assert!(outcome.metrics.success && outcome.metrics.reached);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Cargo feature `irsim` (on by default): [`Scenario::from_irsim`] and `.yaml`/`.yml` scenario
//! files read IR-SIM world files; without it (and its YAML parser) they are an error saying so.
//!
//! [`SensorFrame`]: guidebot_core::SensorFrame
//! [`Command`]: guidebot_core::Command
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod avoidance;
pub mod barn;
pub mod body;
mod chassis;
mod controller;
mod crowd;
pub mod excitation;
pub mod faults;
pub mod fixes;
pub mod generate;
pub mod input;
mod instruments;
pub mod judge;
mod kinematic;
mod linked;
pub mod metrics;
pub mod motor;
mod raycast;
mod robot;
mod rvo;
pub mod scenario;
pub mod serial;
pub mod simulation;
pub mod stats;
pub mod suite;
mod surroundings;
mod tally;
pub mod trace;
pub mod world;

pub use body::{Body, BodyShape, MotorModel, TransferFunction};
pub use controller::Dash;
pub use excitation::{Excitation, ExcitationKind, ExcitedWheels};
pub use faults::Faults;
pub use fixes::{FixTally, Fixes, Marker, Positioning};
pub use instruments::Lidar;
pub use judge::{Failure, Success};
pub use kinematic::{Kinematic, Model, Wander};
pub use metrics::{MetricValue, Metrics};
pub use rvo::{Rvo, RvoMode};
pub use scenario::{ExtraRobot, Override, Problem, Scenario, ScenarioError, StartPose};
pub use serial::{LinkTally, SerialLink};
pub use simulation::{Outcome, Simulation};
pub use trace::Trace;
pub use world::{Hall, Obstacle, PathMode, Person};

//! guidebot: behavior-based, map-less navigation for small differential-drive indoor robots.
//!
//! This crate re-exports the workspace's crates for users: [`core`] is the `no_std` navigation
//! core a robot runs every control tick, [`sim`] the simulated world around it. The most used
//! types are also at the root.
//!
//! The README follows; its Rust example is compiled as a doctest.
//!
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

pub use guidebot_core as core;
pub use guidebot_core::{
    Behavior, Command, Config, EncoderCounts, Events, Navigator, Pose2, Route, SensorFrame, Vec2,
    WheelSpeeds,
};
pub use guidebot_sim as sim;

//! The guide robot's kiosk: the touch page visitors choose a destination on, and the server
//! behind it that sends the robot there, shows it on a live map and says how it is going.
//!
//! - [`venue`]: venue files (home, destinations, the world), read with located errors;
//! - [`robot`]: the [`Robot`] trait, the seam for a real robot's link; [`SimRobot`] is the
//!   simulator behind it;
//! - [`routes`]: trips along the venue's tree of routes from home;
//! - [`guide`]: one trip at a time, judged on the robot's true position ([`status`] says it
//!   in words);
//! - [`server`]: the HTTP API, WebSocket stream and embedded [`page`].
//!
//! ```no_run
//! use std::sync::Arc;
//! use guidebot_kiosk::{Guide, Server, SimRobot, Venue};
//!
//! # async fn serve() -> Result<(), Box<dyn std::error::Error>> {
//! let venue = Arc::new(Venue::builtin("museum")?);
//! let guide = Guide::new(venue.clone(), Box::new(SimRobot::new(&venue)?), 1.0);
//! let server = Server::bind("127.0.0.1:8080".parse()?, guide).await?;
//! println!("http://{}/", server.local_addr());
//! # Ok(()) }
//! ```
#![forbid(unsafe_code)]

pub mod guide;
pub mod page;
pub mod robot;
pub mod routes;
pub mod server;
pub mod sim_robot;
pub mod status;
pub mod venue;

pub use guide::{Guide, GuideError, Target};
pub use robot::{Drive, Report, Robot, RobotError};
pub use server::{Server, serve_until};
pub use sim_robot::SimRobot;
pub use status::{Outcome, Phase, Status};
pub use venue::{Destination, Venue};

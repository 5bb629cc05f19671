//! The core driving an ideal kinematic robot around a pillar to a goal, printing its path.
//!
//! `cargo run --release --example drive_to_goal`

#[path = "../tests/common/mod.rs"]
mod common;

use common::{Circle, KinematicRobot};
use guidebot::{Config, Navigator, Pose2, Route, Vec2};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = Config::paper_robot();
    let start = Pose2::new(0.0, 0.0, 0.0);
    let goal = Vec2::new(4.0, 1.0);
    let pillar = Circle { centre: Vec2::new(2.0, 0.5), radius: 0.4 };
    let route = Route::from_points(&[goal])?;
    let mut nav = Navigator::new(config.clone(), start, route)?;
    let mut robot = KinematicRobot::new(start, vec![pillar]);

    println!(
        "guidebot core: from (0, 0) to ({}, {}) past a pillar of radius {} m at ({}, {})",
        goal.x, goal.y, pillar.radius, pillar.centre.x, pillar.centre.y
    );
    println!("{:>6} {:>7} {:>7} {:>8}  behavior", "t [s]", "x [m]", "y [m]", "φ [rad]");
    let dt = 0.01;
    let mut tick = 0u32;
    let mut min_clearance = f32::INFINITY;
    while !nav.is_finished() && tick < 60_000 {
        let command = nav.step(&robot.sense(&config), dt);
        robot.advance(&config, command.wheels, dt);
        min_clearance = min_clearance.min(robot.clearance());
        if tick.is_multiple_of(50) || command.transition.is_some() {
            let p = robot.pose;
            let note =
                command.transition.map(|t| format!("  <- from {}", t.from)).unwrap_or_default();
            println!(
                "{:>6.2} {:>7.3} {:>7.3} {:>8.3}  {}{note}",
                tick as f32 * dt,
                p.x,
                p.y,
                p.heading,
                command.behavior
            );
        }
        tick += 1;
    }
    let error = (robot.pose.position() - goal).norm();
    println!(
        "{} after {:.2} s: final error {:.3} m, minimum clearance {:.3} m, {} behavior switches",
        if nav.is_finished() { "reached" } else { "NOT reached" },
        tick as f32 * dt,
        error,
        min_clearance,
        nav.switches()
    );
    Ok(())
}

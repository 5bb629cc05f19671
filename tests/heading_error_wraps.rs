//! Regression: a heading error computed without wrapping turns a robot facing 179° the long way
//! round (358°) to face -179°. The tracker wraps only the error, and the turn is the short one.

mod common;

use common::KinematicRobot;
use guidebot::{Config, Navigator, Pose2, Route, Vec2};

#[test]
fn error_across_pi_is_small_and_turns_the_short_way() {
    // Skip the start-up compass calibration: the first tick is the one under test.
    let config = Config { compass_calibration_ticks: 0, ..Config::paper_robot() };
    let start = Pose2::new(0.0, 0.0, 179f32.to_radians());
    let bearing = (-179f32).to_radians();
    let goal = Vec2::new(bearing.cos(), bearing.sin()) * 2.0;
    let route = Route::from_points(&[goal]).expect("one point");
    let mut nav = Navigator::new(config.clone(), start, route).expect("valid");
    let mut robot = KinematicRobot::new(start, vec![]);

    let first = nav.step(&robot.sense(&config), 0.01);
    assert!((first.heading_error - 2f32.to_radians()).abs() < 1e-3, "{}", first.heading_error);
    assert!(first.requested.omega > 0.0, "turn left, through ±π");

    let mut rotation = 0.0f32;
    let mut last = robot.pose.heading;
    for _ in 0..3000 {
        let c = nav.step(&robot.sense(&config), 0.01);
        robot.advance(&config, c.wheels, 0.01);
        rotation += guidebot::core::geometry::angle_between(last, robot.pose.heading).abs();
        last = robot.pose.heading;
        if nav.is_finished() {
            break;
        }
    }
    assert!(nav.is_finished());
    assert!(rotation < 0.3, "turned {rotation} rad in all to correct a 2° error");
}

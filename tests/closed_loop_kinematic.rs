//! Closed loop without the simulator: the navigator drives an ideal kinematic robot from random
//! starts to random goals, in an empty world and around one circular obstacle on the way.

mod common;

use common::{Circle, KinematicRobot, drive};
use guidebot::{Config, Navigator, Pose2, Route, Vec2};
use proptest::prelude::*;
use std::f32::consts::PI;

fn navigator(start: Pose2, goal: Vec2) -> Navigator {
    let route = Route::from_points(&[goal]).expect("one point");
    Navigator::new(Config::paper_robot(), start, route).expect("valid config")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn empty_world_reaches_every_goal(
        x in -3.0f32..3.0, y in -3.0f32..3.0, heading in -PI..PI,
        distance in 0.3f32..6.0, bearing in -PI..PI,
    ) {
        let start = Pose2::new(x, y, heading);
        let goal = start.position() + Vec2::new(bearing.cos(), bearing.sin()) * distance;
        let mut nav = navigator(start, goal);
        let mut robot = KinematicRobot::new(start, vec![]);
        let run = drive(&mut nav, &mut robot, goal, 90.0);
        prop_assert!(run.finished, "not finished: {run:?}");
        prop_assert!(run.true_error <= 0.05, "true error {}", run.true_error);
    }

    #[test]
    fn one_circle_on_the_way_is_driven_around(
        x in -3.0f32..3.0, y in -3.0f32..3.0, heading in -PI..PI,
        distance in 3.0f32..6.0, bearing in -PI..PI,
        radius in 0.2f32..0.7, offset in -0.3f32..0.3,
    ) {
        let start = Pose2::new(x, y, heading);
        let along = Vec2::new(bearing.cos(), bearing.sin());
        let goal = start.position() + along * distance;
        let across = Vec2::new(-along.y, along.x);
        let centre = start.position() + along * (distance / 2.0) + across * offset;
        let obstacle = Circle { centre, radius };
        let mut nav = navigator(start, goal);
        let mut robot = KinematicRobot::new(start, vec![obstacle]);
        let run = drive(&mut nav, &mut robot, goal, 120.0);
        prop_assert!(run.finished, "not finished: {:?}", (run.time, run.true_error, run.switches, robot.pose));
        prop_assert!(run.true_error <= 0.05, "true error {}", run.true_error);
        prop_assert!(run.min_clearance > 0.0, "contact: clearance {}", run.min_clearance);
    }
}

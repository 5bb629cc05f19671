//! Regression: a PID that differentiates its error kicks the turn rate when a behavior switch
//! makes the desired heading jump. The heading PID differentiates the measured heading instead,
//! so at the switch the P term jumps and the D term does not.

mod common;

use common::{Circle, KinematicRobot};
use guidebot::{Config, Navigator, Pose2, Route, Vec2};

#[test]
fn switch_into_follow_wall_has_no_derivative_spike() {
    let config = Config::paper_robot();
    let start = Pose2::default();
    let goal = Vec2::new(4.0, 0.0);
    let route = Route::from_points(&[goal]).expect("one point");
    let mut nav = Navigator::new(config.clone(), start, route).expect("valid");
    let mut robot =
        KinematicRobot::new(start, vec![Circle { centre: Vec2::new(2.0, 0.02), radius: 0.4 }]);
    let mut previous = None;
    let mut checked = 0;
    for _ in 0..2000 {
        let c = nav.step(&robot.sense(&config), 0.01);
        if let (Some(t), Some(prev)) = (c.transition, previous) {
            let prev: guidebot::Command = prev;
            let p_jump = (c.heading_pid.proportional - prev.heading_pid.proportional).abs();
            let d_jump = (c.heading_pid.derivative - prev.heading_pid.derivative).abs();
            // With derivative on error the kick would be kd·Δe/dt = 0.15·Δe/0.01 = 15·Δe.
            assert!(
                d_jump < 0.05 + 0.2 * p_jump / config.heading_pid.kp,
                "{t:?}: P jumped {p_jump}, D jumped {d_jump}"
            );
            if p_jump > 0.5 {
                checked += 1;
            }
        }
        robot.advance(&config, c.wheels, 0.01);
        previous = Some(c);
        if nav.is_finished() {
            break;
        }
    }
    assert!(checked > 0, "the run must include a switch that moved the desired heading");
}

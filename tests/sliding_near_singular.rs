//! Regression: with the obstacle dead ahead on the goal line, `[u_GTG u_AO]` of eq. 15 is
//! singular. Inverting it anyway gives huge σ whose signs are noise, and the side the robot
//! goes round flipped tick to tick. Whichever way round the navigator takes, it must keep it
//! as noise makes first one side, then the other look nearer.

use guidebot::{Behavior, Navigator, Pose2, Route, SensorFrame, Vec2};

fn navigator() -> Navigator {
    let route = Route::from_points(&[Vec2::new(4.0, 0.0)]).expect("one point");
    Navigator::new(config(), Pose2::default(), route).expect("valid")
}

/// A wall squarely across the goal line, `skew` m nearer on the right.
fn wall_ahead(skew: f32) -> SensorFrame {
    let mut frame = SensorFrame::empty();
    for i in 3..=8 {
        // Sensors 3-5 look left of ahead, 6-8 right.
        let right = i >= 6;
        frame.ranges[i] = 0.5 - if right { skew } else { 0.0 };
    }
    frame
}

#[test]
fn exactly_symmetric_wall_still_gets_a_way_round() {
    let mut nav = navigator();
    let mut last = None;
    for _ in 0..20 {
        last = Some(nav.step(&wall_ahead(0.0), 0.01));
    }
    let c = last.expect("stepped");
    assert!(c.wheels.is_finite());
    assert_ne!(c.behavior, Behavior::GoToGoal, "not on into the wall: {c:?}");
    assert!(c.heading_error.abs() > 0.3, "turning to one side: {c:?}");
}

#[test]
fn the_way_round_is_kept_as_noise_flips() {
    let mut nav = navigator();
    for _ in 0..20 {
        let _ = nav.step(&wall_ahead(0.01), 0.01);
    }
    let side = nav.step(&wall_ahead(0.01), 0.01).desired_heading.signum();
    // Readings jitter so the left looks nearer now and then: the way round must not flip.
    for i in 0..100 {
        let skew = if i % 2 == 0 { 0.01 } else { -0.01 };
        let c = nav.step(&wall_ahead(skew), 0.01);
        assert_ne!(c.behavior, Behavior::GoToGoal, "tick {i}");
        assert_eq!(c.desired_heading.signum(), side, "tick {i}: {c:?}");
    }
}

/// The paper robot without the start-up compass calibration, so every tick decides.
fn config() -> guidebot::Config {
    guidebot::Config { compass_calibration_ticks: 0, ..guidebot::Config::paper_robot() }
}

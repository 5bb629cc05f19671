//! Regression: with the obstacle dead ahead on the goal line, `[u_GTG u_AO]` of eq. 15 is
//! singular. Inverting it anyway gives huge σ whose signs are noise, and the follow-wall side
//! flips tick to tick. The navigator must pick the side that sees the obstacle nearer and keep it.

use guidebot::{Behavior, Events, Navigator, Pose2, Route, SensorFrame, Vec2};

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
fn exactly_symmetric_wall_still_gets_a_side() {
    let mut nav = navigator();
    for _ in 0..5 {
        let c = nav.step(&wall_ahead(0.0), 0.01);
        assert!(c.wheels.is_finite());
        if c.transition.is_some() {
            // The tick that left go-to-goal chose a side although [u_GTG u_AO] is singular.
            assert!(c.events.intersects(Events::SLIDING_LEFT | Events::SLIDING_RIGHT), "{c:?}");
            assert!(matches!(c.behavior, Behavior::FollowWallLeft | Behavior::FollowWallRight));
            return;
        }
    }
    panic!("a wall dead ahead must start follow-wall");
}

#[test]
fn nearer_side_is_chosen_and_kept_as_noise_flips() {
    let mut nav = navigator();
    for _ in 0..4 {
        nav.step(&wall_ahead(0.01), 0.01);
    }
    assert_eq!(nav.mode().behavior(), Behavior::FollowWallRight, "the right sees it nearer");
    // Readings jitter so the left looks nearer now and then: the side must not flip.
    for i in 0..50 {
        let skew = if i % 2 == 0 { 0.01 } else { -0.01 };
        let c = nav.step(&wall_ahead(skew), 0.01);
        assert_eq!(c.behavior, Behavior::FollowWallRight, "tick {i}");
    }
}

/// The paper robot without the start-up compass calibration, so every tick decides.
fn config() -> guidebot::Config {
    guidebot::Config { compass_calibration_ticks: 0, ..guidebot::Config::paper_robot() }
}

//! Regression: the reference MATLAB code added the robot's world position to the wall
//! direction in the sliding test (eq. 15), so the same scene gave a different follow-wall side
//! in a different place. Here the same scene, moved and rotated anywhere, gives the same events
//! and behaviors (the obstacle memory keeps world points, so this also holds it to account).

use guidebot::core::behaviors::sliding;
use guidebot::core::geometry::rotate;
use guidebot::{Events, Navigator, Pose2, Route, SensorFrame, Vec2};

/// A wide obstacle ahead of a robot whose goal is 3 m straight ahead, nearer on the right:
/// every front and corner sensor sees it, so no gap opens towards the goal.
fn scene() -> SensorFrame {
    let mut frame = SensorFrame::empty();
    let readings = [(2, 0.75), (3, 0.6), (4, 0.55), (5, 0.5), (6, 0.45), (7, 0.40), (8, 0.42)];
    for (i, r) in readings.into_iter().chain([(9, 0.5)]) {
        frame.ranges[i] = r;
    }
    frame
}

fn events_at(start: Pose2) -> Vec<(Events, guidebot::Behavior)> {
    let goal = start.to_world(Vec2::new(3.0, 0.0));
    let route = Route::from_points(&[goal]).expect("one point");
    let mut nav = Navigator::new(config(), start, route).expect("valid");
    (0..6)
        .map(|_| {
            let c = nav.step(&scene(), 0.01);
            (c.events, c.behavior)
        })
        .collect()
}

#[test]
fn same_scene_same_events_anywhere() {
    let reference = events_at(Pose2::new(0.0, 0.0, 0.0));
    // Something is in the way: the robot does not head on into it.
    assert!(reference.iter().any(|(e, _)| e.contains(Events::AT_OBSTACLE)), "{reference:?}");
    assert_ne!(reference.last().map(|(_, b)| *b), Some(guidebot::Behavior::GoToGoal));
    for start in [
        Pose2::new(1234.5, -987.25, 0.0),
        Pose2::new(-20.0, 15.0, 2.5),
        Pose2::new(3.0, 4.0, -3.1),
        Pose2::new(-500.0, 500.0, 1.0),
    ] {
        assert_eq!(events_at(start), reference, "at {start:?}");
    }
}

#[test]
fn sliding_depends_on_directions_only() {
    let (g, a, f) = (Vec2::new(2.0, 0.3), Vec2::new(-0.8, 0.6), Vec2::new(0.1, 0.45));
    let reference = sliding(g, a, f).expect("not singular");
    for angle in [0.5f32, -2.0, 3.0] {
        for scale in [0.01f32, 1.0, 100.0] {
            let r = |v: Vec2| rotate(v, angle) * scale;
            let (s1, s2) = sliding(r(g), r(a), r(f)).expect("not singular");
            assert!((s1 - reference.0).abs() < 1e-4 && (s2 - reference.1).abs() < 1e-4);
        }
    }
}

/// The paper robot without the start-up compass calibration, so every tick decides.
fn config() -> guidebot::Config {
    guidebot::Config { compass_calibration_ticks: 0, ..guidebot::Config::paper_robot() }
}

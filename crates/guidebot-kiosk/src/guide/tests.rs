//! The guide against a scripted robot: what it says, and that it never says arrived for a
//! robot that is not there.

use std::sync::{Arc, Mutex};

use guidebot_core::{BlockReason, Pose2};

use super::*;

/// A robot that does what the test says: each advance moves it along the route by one point,
/// or does what `script` sets.
#[derive(Default)]
struct Scripted {
    state: Arc<Mutex<ScriptState>>,
}

#[derive(Default)]
struct ScriptState {
    route: Vec<Point>,
    time: f64,
    pose: Pose2,
    drive: Option<Drive>,
    /// Where it ends up when it believes it finished (None: at the route's last point).
    lands_at: Option<Point>,
    blocked: bool,
    frozen: bool,
    /// Advancing panics.
    panics: bool,
    /// The next this many reports say this drive, and the robot waits (a link slow to pass a
    /// new route on).
    stale: Option<(Drive, u32)>,
}

impl Robot for Scripted {
    fn drive(&mut self, route: &[Point]) -> Result<(), RobotError> {
        let mut s = self.state.lock().expect("unpoisoned");
        s.route = route.to_vec();
        s.drive = Some(Drive::Driving { target: 0 });
        Ok(())
    }

    fn stop(&mut self) {
        self.state.lock().expect("unpoisoned").drive = Some(Drive::Idle);
    }

    fn advance(&mut self, dt: f64) {
        let mut s = self.state.lock().expect("unpoisoned");
        if s.panics {
            drop(s);
            panic!("the wheel encoder is gone");
        }
        s.time += dt;
        if s.frozen || s.stale.is_some() {
            return;
        }
        if let Some(Drive::Driving { target }) = s.drive {
            if s.blocked {
                s.drive = Some(Drive::Blocked(BlockReason::Unreachable));
            } else if target + 1 < s.route.len() {
                let p = s.route[target];
                s.pose = Pose2::new(p[0], p[1], 0.0);
                s.drive = Some(Drive::Driving { target: target + 1 });
            } else {
                let p = s.lands_at.unwrap_or(s.route[target]);
                s.pose = Pose2::new(p[0], p[1], 0.0);
                s.drive = Some(Drive::Finished);
            }
        }
    }

    fn report(&self) -> Report {
        let mut s = self.state.lock().expect("unpoisoned");
        let mut drive = s.drive.unwrap_or(Drive::Idle);
        if let Some((old, n)) = s.stale {
            drive = old;
            s.stale = n.checked_sub(1).filter(|n| *n > 0).map(|n| (old, n));
        }
        Report {
            time: s.time,
            pose: s.pose,
            speed: 0.3,
            behavior: None,
            drive,
            people: Vec::new(),
            contacts: 0,
        }
    }
}

fn guide() -> (Guide, Arc<Mutex<ScriptState>>) {
    let venue = Arc::new(Venue::builtin("museum").expect("museum"));
    let robot = Scripted::default();
    let state = robot.state.clone();
    {
        let mut s = state.lock().expect("unpoisoned");
        s.pose = venue.home.pose;
    }
    (Guide::new(venue, Box::new(robot), 1.0), state)
}

fn run(guide: &mut Guide, steps: usize) {
    for _ in 0..steps {
        guide.advance(0.1);
    }
}

#[test]
fn a_trip_arrives_where_the_robot_really_is() {
    let (mut guide, state) = guide();
    assert_eq!(guide.status().phase, Phase::Ready);
    guide.go_to("harbour").expect("starts");
    let going = guide.status();
    assert_eq!(going.phase, Phase::Going);
    assert!(going.message.starts_with("Going to Harbour at Dusk — "), "{}", going.message);
    assert_eq!(state.lock().expect("unpoisoned").route, [[7.0, 3.0], [9.0, 3.0], [11.0, 1.4]]);
    run(&mut guide, 5);
    let s = guide.status();
    assert_eq!((s.phase, s.at.as_deref()), (Phase::Ended(Outcome::Arrived), Some("harbour")));
    assert_eq!(s.message, "Arrived at Harbour at Dusk");
    assert_eq!(s.progress, Some(1.0));
    // From there to the Map Room: no need to go back through Gallery 2's door.
    guide.go_to("map").expect("starts");
    assert_eq!(state.lock().expect("unpoisoned").route, [[11.0, 5.0], [11.0, 7.0], [11.0, 10.6]]);
}

#[test]
fn believing_is_not_arriving() {
    let (mut guide, state) = guide();
    state.lock().expect("unpoisoned").lands_at = Some([10.0, 2.5]);
    guide.go_to("harbour").expect("starts");
    run(&mut guide, 5);
    let s = guide.status();
    assert!(matches!(s.phase, Phase::Ended(Outcome::StoppedShort { .. })), "{:?}", s.phase);
    assert!(s.failed && s.at.is_none());
    assert!(
        s.message.starts_with("The robot stopped 1.5 m short of Harbour at Dusk"),
        "{}",
        s.message
    );
}

#[test]
fn one_trip_at_a_time() {
    let (mut guide, _) = guide();
    guide.go_to("runner").expect("starts");
    let e = guide.go_to("cafe").expect_err("busy");
    assert_eq!(
        e.to_string(),
        "the robot is on its way to The Bronze Runner; one trip at a time: press Stop first"
    );
    assert!(matches!(guide.go_home(), Err(GuideError::Busy { .. })));
    guide.stop();
    assert_eq!(guide.status().phase, Phase::Ended(Outcome::Stopped));
    guide.go_to("cafe").expect("after a stop");
    assert!(matches!(guide.go_to("nowhere"), Err(GuideError::UnknownDestination { .. })));
}

#[test]
fn blocked_and_timed_out_trips_say_so() {
    let (mut guide, state) = guide();
    state.lock().expect("unpoisoned").blocked = true;
    guide.go_to("cafe").expect("starts");
    run(&mut guide, 2);
    let s = guide.status();
    assert_eq!(s.phase.name(), "blocked");
    assert!(s.failed && s.message.starts_with("Cannot get to The Café"), "{}", s.message);
    // Home from wherever it gave up: back along the trail it is on.
    guide.go_home().expect("home");
    state.lock().expect("unpoisoned").frozen = true;
    let limit = guide.trip.as_ref().expect("a trip").limit;
    assert!(limit >= LIMIT_BASE);
    for _ in 0..=(limit as usize + 1) {
        guide.advance(1.0);
    }
    let s = guide.status();
    assert_eq!(s.phase.name(), "timed-out");
    assert!(s.message.contains("taking too long"), "{}", s.message);
    assert_eq!(state.lock().expect("unpoisoned").drive, Some(Drive::Idle), "the robot is stopped");
}

#[test]
fn going_back_home_retraces_the_trail() {
    let (mut guide, state) = guide();
    guide.go_to("cafe").expect("starts");
    run(&mut guide, 10);
    assert_eq!(guide.status().at.as_deref(), Some("cafe"));
    guide.go_to("runner").expect("starts");
    let route = state.lock().expect("unpoisoned").route.clone();
    assert_eq!(
        route,
        [
            [15.0, 9.0],
            [13.0, 9.0],
            [11.0, 7.0],
            [11.0, 5.0],
            [9.0, 3.0],
            [13.0, 3.0],
            [15.0, 3.0],
            [16.4, 3.0]
        ]
    );
}

#[test]
fn waits_are_told_in_round_numbers() {
    assert_eq!(about(42.0), "40 s");
    assert_eq!(about(1.2), "5 s");
    assert_eq!(about(57.4), "55 s");
    assert_eq!(about(57.5), "a minute");
    assert_eq!(about(59.9), "a minute");
    assert_eq!(about(61.0), "a minute");
    assert_eq!(about(150.0), "2.5 minutes");
}

#[test]
fn nearly_there_is_told_by_the_way_left_not_the_time() {
    let venue = Arc::new(Venue::builtin("museum").expect("museum"));
    let robot = Scripted::default();
    let state = robot.state.clone();
    state.lock().expect("unpoisoned").pose = venue.home.pose;
    // At 20 times real time the whole trip takes a few real seconds: not nearly there yet.
    let mut guide = Guide::new(venue, Box::new(robot), 20.0);
    guide.go_to("harbour").expect("starts");
    let s = guide.status();
    assert!(s.eta.is_some_and(|eta| eta < 10.0), "{:?}", s.eta);
    assert_eq!(s.message, "Going to Harbour at Dusk — about 5 s");
    assert_eq!(s.eta_text.as_deref(), Some("About 5 s to go."));
    assert_eq!(s.route, [[7.0, 3.0], [9.0, 3.0], [11.0, 1.4]]);
    // Past the first point the route ahead starts at the second.
    run(&mut guide, 1);
    assert_eq!(guide.status().route, [[9.0, 3.0], [11.0, 1.4]]);
    run(&mut guide, 1);
    let s = guide.status();
    assert!(s.progress.is_some_and(|p| p < 0.85), "{:?}", s.progress);
    assert!(s.message.ends_with("— about 5 s"), "{}", s.message);
    // Under 1.5 m left: nearly there.
    {
        let mut st = state.lock().expect("unpoisoned");
        st.frozen = true;
        st.pose = Pose2::new(10.5, 1.8, 0.0);
    }
    run(&mut guide, 1);
    let s = guide.status();
    assert_eq!(s.message, "Going to Harbour at Dusk — nearly there");
    assert_eq!(s.eta_text.as_deref(), Some("Nearly there."));
    assert_eq!(s.route, [[11.0, 1.4]]);
    guide.stop();
    let s = guide.status();
    assert_eq!((s.eta, s.eta_text), (None, None));
}

#[test]
fn the_speed_is_kept_between_a_tenth_and_a_hundred() {
    let venue = Arc::new(Venue::builtin("museum").expect("museum"));
    for (asked, kept) in [
        (20.0, 20.0),
        (0.0, MIN_SPEED),
        (-3.0, MIN_SPEED),
        (1e-9, MIN_SPEED),
        (f64::INFINITY, MAX_SPEED),
        (f64::NEG_INFINITY, MIN_SPEED),
        (1e6, MAX_SPEED),
        (f64::NAN, 1.0),
    ] {
        let guide = Guide::new(venue.clone(), Box::new(Scripted::default()), asked);
        assert_eq!(guide.speed(), kept, "asked {asked}");
    }
    assert_eq!((MIN_SPEED, MAX_SPEED), (0.1, 100.0));
}

#[test]
fn a_report_from_before_the_route_is_not_taken_for_its_end() {
    for stale in [Drive::Finished, Drive::Idle] {
        let (mut guide, state) = guide();
        guide.go_to("harbour").expect("starts");
        run(&mut guide, 5);
        assert_eq!(guide.status().phase, Phase::Ended(Outcome::Arrived));
        // The link still says the last route's end, or idle, for three reports.
        guide.go_to("runner").expect("starts");
        state.lock().expect("unpoisoned").stale = Some((stale, 3));
        run(&mut guide, 2);
        let s = guide.status();
        assert_eq!(s.phase, Phase::Going, "{stale:?} from before the route: {}", s.message);
        run(&mut guide, 10);
        let s = guide.status();
        assert_eq!((s.phase, s.at.as_deref()), (Phase::Ended(Outcome::Arrived), Some("runner")));
    }
}

#[test]
fn a_robot_that_never_says_it_drives_times_out() {
    let (mut guide, state) = guide();
    guide.go_to("harbour").expect("starts");
    state.lock().expect("unpoisoned").stale = Some((Drive::Idle, u32::MAX));
    let limit = guide.trip.as_ref().expect("a trip").limit;
    for _ in 0..=(limit as usize + 1) {
        guide.advance(1.0);
    }
    assert_eq!(guide.status().phase, Phase::Ended(Outcome::TimedOut));
}

#[test]
fn a_robot_that_panics_ends_the_trip_as_a_fault() {
    let (mut guide, state) = guide();
    guide.go_to("cafe").expect("starts");
    run(&mut guide, 2);
    state.lock().expect("unpoisoned").panics = true;
    run(&mut guide, 3);
    let s = guide.status();
    assert_eq!((s.phase, s.phase.name(), s.failed), (Phase::Ended(Outcome::Fault), "fault", true));
    assert_eq!(
        s.message,
        "Cannot get to The Café: the robot is out of order (the wheel encoder is gone)"
    );
    assert_eq!(guide.fault(), Some("the wheel encoder is gone"));
    assert_eq!(state.lock().expect("unpoisoned").drive, Some(Drive::Idle), "told to stop");
    // Out of order: no more trips, and a stop changes nothing.
    let e = guide.go_home().expect_err("out of order");
    assert_eq!(
        e.to_string(),
        "the robot cannot start: it is out of order (the wheel encoder is gone)"
    );
    guide.stop();
    assert_eq!(guide.status().phase, Phase::Ended(Outcome::Fault));
}

#[test]
fn a_robot_that_panics_between_trips_is_out_of_order() {
    let (mut guide, state) = guide();
    state.lock().expect("unpoisoned").panics = true;
    run(&mut guide, 1);
    let s = guide.status();
    assert_eq!(s.phase, Phase::Ended(Outcome::Fault));
    assert_eq!(
        s.message,
        "The robot is out of order (the wheel encoder is gone): please ask a member of staff"
    );
    assert!(matches!(guide.go_to("cafe"), Err(GuideError::Robot(_))));
}

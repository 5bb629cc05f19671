//! The built-in museum works as `guidebot serve` runs it with no arguments: the simulated robot
//! gets to every place in turn, from the one before, and back home, each judged on its true
//! position. The guide is stepped directly, as fast as the simulator goes.

use std::sync::Arc;

use guidebot_kiosk::{Guide, Outcome, Phase, SimRobot, Venue};

/// The longest a trip may take, s of robot time, before the test gives up on it (the guide's own
/// time limit ends a trip well before).
const LONGEST_TRIP: f64 = 600.0;

/// The robot's top speed, m/s (the paper robot's motors): no trip is quicker than its straight
/// line at it.
const TOP_SPEED: f32 = 0.45;

/// Follows a trip to its end; checks it took at least as long as the straight line at top speed.
fn travel(guide: &mut Guide, place: &str) {
    let before = guide.status();
    while guide.status().phase == Phase::Going {
        guide.advance(0.5);
        assert!(guide.status().time - before.time < LONGEST_TRIP, "no end to the trip to {place}");
    }
    let after = guide.status();
    let straight = (after.x - before.x).hypot(after.y - before.y);
    let took = after.time - before.time;
    println!("{place}: {took:.1} s for {straight:.1} m as the crow flies");
    assert!(took >= f64::from(straight / TOP_SPEED), "{place}: {straight} m in {took} s");
}

#[test]
fn the_robot_tours_the_whole_museum_and_comes_home() {
    let venue = Arc::new(Venue::builtin("museum").expect("the museum"));
    let robot = SimRobot::new(&venue).expect("simulates");
    let mut guide = Guide::new(venue.clone(), Box::new(robot), 1.0);
    for d in &venue.destinations {
        guide.go_to(&d.id).expect("a trip starts");
        travel(&mut guide, &d.name);
        let s = guide.status();
        assert_eq!(s.phase, Phase::Ended(Outcome::Arrived), "{}: {}", d.id, s.message);
        let off = (s.x - d.position[0]).hypot(s.y - d.position[1]);
        assert!(off <= venue.arrival_tolerance, "{}: {off} m off", d.id);
    }
    guide.go_home().expect("a trip home starts");
    travel(&mut guide, "home");
    let s = guide.status();
    assert_eq!(
        (s.phase, s.at.as_deref()),
        (Phase::Ended(Outcome::Arrived), Some("home")),
        "{}",
        s.message
    );
    assert_eq!(s.contacts, 0, "the robot touched something on its tour");
}

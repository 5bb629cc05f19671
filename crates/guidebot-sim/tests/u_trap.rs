//! A U-shaped trap in front of the goal: go-to-goal with avoid-obstacles alone stays in it
//! (the classic failure); follow-wall takes the robot out round an arm to the goal.

use guidebot_core::Behavior;
use guidebot_sim::{Override, Scenario, Simulation};

fn trap() -> Scenario {
    Scenario::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/u-trap.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn follow_wall_escapes_the_trap() {
    let m = Simulation::new(&trap()).expect("valid").run().metrics;
    let following = m.time_in(Behavior::FollowWallLeft) + m.time_in(Behavior::FollowWallRight);
    println!(
        "u-trap: reached {} in {:.1} s, {:.1} s following walls, {} collisions",
        m.reached, m.time, following, m.collisions
    );
    assert!(m.reached && m.final_error <= 0.10, "{m:?}");
    assert_eq!(m.collisions, 0);
    assert!(following > 5.0, "the way out is along the walls");
}

#[test]
fn without_follow_wall_the_robot_stays_trapped() {
    // A goal that never counts as blocked is never followed round: only go-to-goal, blended
    // and the unsafe behaviors are left.
    let overrides =
        [Override::new("config.clear_distance", 0.001), Override::new("duration", 90.0)];
    let s = trap().with_overrides(overrides).expect("valid");
    let m = Simulation::new(&s).expect("valid").run().metrics;
    println!(
        "u-trap without follow-wall: reached {}, {:.2} m from the goal after {:.0} s",
        m.reached, m.final_error, m.time
    );
    assert!(!m.reached);
    assert!(m.final_error > 3.0, "still inside the U: {m:?}");
}

//! The navigator on worlds nobody tuned it for: a few generated worlds of each family (the
//! families of `docs/worlds.md`, each built for one failure seen before: a long wall between
//! start and goal, a doorway, a U trap's concave corner, clutter, a crowd), judged on the true
//! position as `guidebot suite` judges them.
//!
//! The floors below are the success rates measured over seeds 0..20 of each family (see
//! `BENCHMARKS.md`), less a margin for the few seeds run here; no contact is allowed anywhere.
//! The full suites (`guidebot suite FAMILY:N barn`) are separate commands: they take minutes.

use guidebot_sim::generate::{Family, Params, generate};
use guidebot_sim::{Metrics, Simulation};

/// Seeds run per family: a short, bounded sample (each world is a minute or two of robot time).
const SEEDS: std::ops::Range<u64> = 0..4;

/// Longest the robot may stand still (s) unless the run ends blocked: the watchdog acts after
/// `stall_time` (5 s) without progress; turning in place is not standing still.
const LONGEST_STOP: f64 = 6.0;

/// Runs the family's worlds for [`SEEDS`] and checks each run's honesty rules; returns how many
/// reached their goal.
fn run_family(family: Family) -> usize {
    let mut reached = 0;
    for seed in SEEDS {
        let world = generate(family, seed, &Params::default()).unwrap_or_else(|e| panic!("{e}"));
        let scenario = world.scenario().unwrap_or_else(|e| panic!("{e}"));
        let m: Metrics = Simulation::new(&scenario).expect("valid").run().metrics;
        println!(
            "{:16} success {:5} time {:6.1} s  error {:.2} m  blocked {:?}  longest stop {:.1} s",
            world.name, m.success, m.time, m.final_error, m.blocked, m.longest_stop
        );
        assert_eq!(m.collisions, 0, "{}: touched an obstacle", world.name);
        let tolerance = scenario.success.goal_tolerance;
        assert!(!m.success || m.final_error <= tolerance, "{}: judged on the truth", world.name);
        assert!(
            m.blocked.is_some() || m.longest_stop <= LONGEST_STOP,
            "{}: stood still for {:.1} s without saying it is blocked",
            world.name,
            m.longest_stop
        );
        if m.success {
            assert!(m.time <= f64::from(scenario.duration), "{}: {} s", world.name, m.time);
            reached += 1;
        }
    }
    reached
}

#[test]
fn a_long_wall_is_left_where_the_goal_is_nearer() {
    assert_eq!(run_family(Family::LongWall), SEEDS.count());
}

#[test]
fn the_door_out_of_a_room_is_taken() {
    assert_eq!(run_family(Family::Doorway), SEEDS.count());
}

#[test]
fn a_u_trap_is_left_round_an_arm() {
    // 19 of 20 measured.
    assert!(run_family(Family::UTrap) >= SEEDS.count() - 1);
}

#[test]
fn clutter_is_threaded_without_stalling() {
    // About 60% measured: at least 1 of 4 here, with no contact and no silent stall.
    assert!(run_family(Family::Clutter) >= 1);
}

#[test]
fn a_crowd_is_waited_for_or_gone_round() {
    // About 90% measured.
    assert!(run_family(Family::Crowd) >= SEEDS.count() - 1);
}

//! The IR-SIM peer worlds (`benches/peer/worlds/`) load as scenarios with what they declare,
//! and guidebot runs them as IR-SIM does: every robot shuttling on its lane without a collision.
#![cfg(feature = "irsim")]

use std::path::PathBuf;

use guidebot_sim::{Scenario, Simulation};

fn world(name: &str) -> Scenario {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "benches", "peer", "worlds", name]
        .iter()
        .collect();
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn worlds_declare_their_robots_beams_and_obstacles() {
    for (name, robots, beams) in
        [("b1.yaml", 1, 1), ("b16.yaml", 1, 16), ("b64.yaml", 1, 64), ("r10.yaml", 10, 16)]
    {
        let s = world(name);
        assert_eq!(s.all_robots().len(), robots, "{name}");
        assert_eq!(s.lidar.map(|l| l.beams), Some(beams), "{name}");
        // 4 walls, 15 circles and 15 rectangles.
        assert_eq!(s.all_obstacles().len(), 34, "{name}");
        assert!(s.dash.is_some(), "{name}: driven by IR-SIM's dash");
    }
}

#[test]
fn robots_shuttle_without_collisions() {
    for name in ["b16.yaml", "r10.yaml"] {
        let mut s = world(name);
        s.duration = 40.0;
        let start = s.all_robots()[0].0;
        let mut sim = Simulation::new(&s).expect("valid").without_trace();
        let mut farthest = 0.0f32;
        while sim.step().is_some() {
            let p = sim.true_pose();
            farthest = farthest.max((p.x - start.x).hypot(p.y - start.y));
        }
        assert_eq!(sim.collisions(), 0, "{name}");
        // The far end (18, 13) is 21.4 m from (1, 1): the robot gets there and turns back.
        assert!(farthest > 20.0, "{name}: got only {farthest:.1} m from the start");
        let end = sim.true_pose();
        assert!((end.x - start.x).hypot(end.y - start.y) < farthest - 1.0, "{name}: turned back");
    }
}

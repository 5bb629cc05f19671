//! A sample of IR-SIM's own example worlds (`tests/irsim-worlds/`, MIT) loads and runs, one for
//! each feature read; a map's cells stop a robot driving into them; random placement follows
//! the seed, bit for bit.
#![cfg(feature = "irsim")]

use std::path::PathBuf;

use guidebot_sim::{Override, Scenario, Simulation};

fn path(name: &str) -> PathBuf {
    [env!("CARGO_MANIFEST_DIR"), "tests", "irsim-worlds", name].iter().collect()
}

fn world(name: &str) -> Scenario {
    let path = path(name);
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs a scenario for `seconds` and gives the first robot's distance from its start.
fn run(s: &Scenario, seconds: f32) -> (f32, u32) {
    let s = s.with_overrides([Override::new("duration", f64::from(seconds))]).expect("valid");
    let start = s.start;
    let outcome = Simulation::new(&s).expect("valid").run();
    let end = outcome.trace.true_pose.last().copied().unwrap_or(start);
    ((end.x - start.x).hypot(end.y - start.y), outcome.metrics.collisions)
}

#[test]
fn irsim_s_worlds_load_and_run() {
    for (name, seconds, moves) in [
        ("02robot_world/car_world.yaml", 2.0, true),
        ("02robot_world/robot_omni_world.yaml", 2.0, true),
        ("02robot_world/robot_omni_angular_world.yaml", 2.0, true),
        ("02robot_world/robot_world.yaml", 2.0, true),
        ("03obstacle_world/obstacle_world.yaml", 2.0, true),
        ("05lidar_world/lidar_world.yaml", 2.0, true),
        ("06multi_objects_world/multi_objects_world.yaml", 2.0, true),
        ("08random_obstacle/random_obstacle.yaml", 2.0, true),
        ("10grid_map/grid_map.yaml", 1.0, true),
        ("10grid_map/grid_map_hm3d.yaml", 1.0, true),
        ("12dynamic_obstacle/dynamic_obstacle.yaml", 2.0, true),
        // Its robot has no behaviour: it stands still, as in IR-SIM.
        ("21cbf_world/cbf_world_dynamic.yaml", 2.0, false),
    ] {
        let s = world(name);
        let (moved, _) = run(&s, seconds);
        assert_eq!(moved > 0.1, moves, "{name}: moved {moved:.2} m in {seconds} s");
    }
    let s = world("21cbf_world/cbf_world_dynamic.yaml");
    assert_eq!(s.people.len(), 17, "its 17 obstacles dash for their goals");
}

#[test]
fn rvo_robots_pass_each_other_without_touching() {
    // Ten robots on a circle of 4 m, each heading for the point opposite, as in IR-SIM.
    let s = world("11collision_avoidance/collision_avoidance.yaml");
    assert_eq!(s.all_robots().len(), 10);
    let s = s.with_overrides([Override::new("duration", 10.0)]).expect("valid");
    let outcome = Simulation::new(&s).expect("valid").run();
    let end = outcome.trace.true_pose.last().copied().expect("ticks");
    // IR-SIM 2.12's first robot comes within 0.14 m of its goal (1, 5) at 11.7 s, untouched,
    // after a wider detour than guidebot's: within 0.5 m after 10 s is the same outcome.
    let off = (end.x - 1.0).hypot(end.y - 5.0);
    assert!(off < 0.5, "{off:.2} m from the goal after 10 s");
    assert_eq!(outcome.metrics.collisions, 0);
    // An obstacle steered by `rvo` is refused, with the field named.
    let yaml = "robot: {behavior: {name: rvo}}\n\
                obstacle: {kinematics: {name: omni}, behavior: {name: rvo}}\n";
    let e = Scenario::from_irsim(yaml, "w.yaml").expect_err("an rvo obstacle");
    assert!(e.to_string().contains("obstacle[0].behavior.name: an obstacle steered by `rvo`"));
}

#[test]
fn the_keyboard_world_warns_once_and_its_map_is_merged() {
    let s = world("10grid_map/grid_map_hm3d.yaml");
    let keyboard: Vec<_> =
        s.warnings().iter().filter(|w| w.field == "world.control_mode").collect();
    assert_eq!(keyboard.len(), 1);
    // 385 × 385 cells after IR-SIM's downsampling; far fewer rectangles.
    let boxes = s.obstacles.len();
    assert!((100..5_000).contains(&boxes), "{boxes} rectangles");
}

/// A 10 m square world whose map image has a wall down the middle, a robot of `kinematics`
/// dashing from (2, 5) to (8, 5) through it.
fn walled(dir: &std::path::Path, kinematics: &str) -> Scenario {
    // A black column down the middle of a white 10 × 10 image: a wall at x 5 to 6 m.
    let mut pixels = vec![255u8; 100];
    for row in 0..10 {
        pixels[row * 10 + 5] = 0;
    }
    let file = std::fs::File::create(dir.join("wall.png")).expect("a file");
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), 10, 10);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header().and_then(|mut w| w.write_image_data(&pixels)).expect("written");
    let yaml = format!(
        "world: {{width: 10, height: 10, step_time: 0.1, obstacle_map: 'wall.png'}}\n\
         robot: {{kinematics: {{name: {kinematics}}}, shape: {{name: circle, radius: 0.2}}, \
         state: [2, 5, 0], goal: [8, 5, 0], behavior: {{name: dash}}}}\n"
    );
    let at = dir.join("walled.yaml");
    std::fs::write(&at, yaml).expect("written");
    Scenario::from_file(&at).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_map_s_cells_stop_a_robot() {
    let dir = std::env::temp_dir().join(format!("guidebot-irsim-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    for kinematics in ["omni", "diff"] {
        let s = walled(&dir, kinematics);
        // The ten black cells are one rectangle.
        assert_eq!(s.obstacles.len(), 1, "{kinematics}");
        let (moved, collisions) = run(&s, 8.0);
        assert!(collisions >= 1, "{kinematics}: hit the wall");
        // From x = 2 its edge meets the wall at x = 5 after 2.8 m; it stops within the step
        // (0.1 m) that touches it, as IR-SIM's robot does.
        assert!(moved < 2.95, "{kinematics}: moved {moved:.2} m, through the wall");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn random_placement_follows_the_seed_bit_for_bit() {
    let s = world("06multi_objects_world/multi_objects_world.yaml");
    let again = world("06multi_objects_world/multi_objects_world.yaml");
    let starts = |s: &Scenario| s.all_robots().iter().map(|(p, _)| (p.x, p.y)).collect::<Vec<_>>();
    assert_eq!(starts(&s), starts(&again));
    let other = s.with_overrides([Override::new("seed", 5i64)]).expect("valid");
    assert_ne!(starts(&s), starts(&other), "another seed, another placement");
    let short = |s: &Scenario| s.with_overrides([Override::new("duration", 1.0)]).expect("valid");
    let a = Simulation::new(&short(&s)).expect("valid").run().trace;
    let b = Simulation::new(&short(&again)).expect("valid").run().trace;
    let bits = |t: &guidebot_sim::Trace| {
        t.true_pose
            .iter()
            .map(|p| [p.x.to_bits(), p.y.to_bits(), p.heading.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
}

//! The IR-SIM reader's unit tests: translation, refusals and the parser's limits.

use super::*;
use crate::scenario::Scenario;

const WORLD: &str = "
world: {height: 10, width: 10, step_time: 0.02}
robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [8, 8, 0]
    vel_max: [1, 3]
    behavior: {name: 'dash', loop: true, angle_tolerance: 0.05}
    sensors:
      - {name: 'lidar2d', range_max: 2.0, angle_range: 3.14, number: 8}
  - shape: {name: 'circle', radius: 0.2}
    state: [1, 3, 0]
    goal: [8, 6, 0]
    vel_max: [1, 3]
    behavior: {name: 'dash', loop: true}
obstacle:
  - number: 2
    distribution: {name: 'manual'}
    state: [[5, 5, 0], [3, 7, 0.5]]
    shape:
      - {name: 'circle', radius: 0.3}
      - {name: 'rectangle', length: 1.0, width: 0.4}
";

#[test]
fn a_world_becomes_a_scenario() {
    let (text, warnings) = to_toml(WORLD, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.is_empty(), "{warnings:?}");
    let s = Scenario::from_toml(&text, "w.yaml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(s.control_period, 0.02);
    assert_eq!((s.start.x, s.start.y, s.goal), (1.0, 1.0, [8.0, 8.0]));
    assert_eq!(s.robots.len(), 1);
    assert_eq!(s.obstacles.len(), 2);
    assert!(s.config.sensors.is_empty());
    let lidar = s.lidar.expect("a lidar");
    assert_eq!((lidar.beams, lidar.range_max), (8, 2.0));
    let dash = s.dash.expect("dash");
    assert!(dash.shuttle && (dash.angle_tolerance - 0.05).abs() < 1e-6);
    assert!((s.body.wheel_radius * s.body.motor_max_speed - 1.0).abs() < 1e-5, "1 m/s");
}

#[test]
fn one_robot_may_be_a_mapping_as_in_irsim() {
    let one = "robot:\n  shape: {name: 'circle', radius: 0.2}\n  state: [1, 1, 0]\n  goal: [4, 1, 0]\n  behavior: {name: 'dash'}\n";
    let (text, _) = to_toml(one, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    let s = Scenario::from_toml(&text, "w.yaml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!((s.start.x, s.goal), (1.0, [4.0, 1.0]));
}

#[test]
fn deep_nesting_is_refused_before_parsing() {
    assert_eq!(nesting_within(WORLD, 8), Ok(()));
    let deep = format!("world: {}{}", "[".repeat(100_000), "]".repeat(100_000));
    let e = to_toml(&deep, "w.yaml", 0).expect_err("too deep");
    assert_eq!(e.to_string(), "w.yaml:1:1: invalid IR-SIM world: nested more than 64 levels deep");
    let block: String = (0..70).map(|i| format!("{}a:\n", " ".repeat(i))).collect();
    assert_eq!(nesting_within(&block, MAX_NESTING), Err(65));
    let quoted = format!("world: {{name: '{}'}} # {}", "[".repeat(100), "{".repeat(100));
    assert_eq!(nesting_within(&quoted, MAX_NESTING), Ok(()), "text is not nesting");
}

#[test]
fn counts_are_checked_before_anything_is_built() {
    let many = WORLD.replace("  - number: 2\n", "  - number: 100000000000\n");
    let e = to_toml(&many, "w.yaml", 0).expect_err("too many");
    assert_eq!(
        e.to_string(),
        "w.yaml: obstacle[0].number: a world holds at most 10000 obstacles, not 100000000000"
    );
    let robots = WORLD.replace("  - kinematics:", "  - number: 1000000\n    kinematics:");
    let e = to_toml(&robots, "w.yaml", 0).expect_err("too many");
    assert!(e.to_string().contains("robot[0].number: a world holds at most 100 robots"), "{e}");
}

#[test]
fn odd_numbers_and_file_names_are_named_not_mistranslated() {
    let nan = WORLD.replace("step_time: 0.02", "step_time: .nan");
    let e = to_toml(&nan, "w.yaml", 0).expect_err("NaN");
    assert_eq!(
        e.to_string(),
        "w.yaml: world.step_time: must be a finite number of at most 1e18 in size, not NaN"
    );
    let huge = WORLD.replace("radius: 0.3", "radius: 1e30");
    let e = to_toml(&huge, "w.yaml", 0).expect_err("huge");
    assert!(e.to_string().contains("obstacle[0].shape[0].radius: must be a finite"), "{e}");
    for name in ["odd\u{7f}name.yaml", "new\nline.yaml", "quote\"s.yaml"] {
        let (text, _) = to_toml(WORLD, name, 0).unwrap_or_else(|e| panic!("{e}"));
        let s = Scenario::from_toml(&text, name).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_eq!(s.name, name.trim_end_matches(".yaml"));
    }
}

#[test]
fn unsupported_parts_are_named() {
    let bad = WORLD.replace("name: 'dash'", "name: 'sfm'");
    let e = to_toml(&bad, "w.yaml", 0).expect_err("sfm");
    assert!(
        e.to_string().contains("robot[0].behavior.name: behaviour `sfm` is not supported"),
        "{e}"
    );
    // `rvo` is read, but not a parameter it does not have.
    let rvo = WORLD.replace("name: 'dash'", "name: 'rvo', vxmax: 2, speedy: 1");
    let e = to_toml(&rvo, "w.yaml", 0).expect_err("an unknown rvo parameter");
    assert!(e.to_string().contains("robot[0].behavior.speedy: is not supported"), "{e}");
    let rvo = WORLD.replace("name: 'dash'", "name: 'rvo', vxmax: 2, mode: 'vo'");
    let (text, _) = to_toml(&rvo, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    assert!(text.contains("mode = \"vo\"") && text.contains("model = \"diff\""), "{text}");
    for (change, field, why) in [
        (
            (
                "distribution: {name: 'manual'}",
                "distribution: {name: 'manual'}\n    kinematics: {name: 'omni'}\n    behavior: {name: 'dash'}",
            ),
            "obstacle[0].behavior",
            "stops at its first contact",
        ),
        (
            ("world: {", "world: {obstacle_map: 'map.png', "),
            "world.obstacle_map",
            "no image `map.png`",
        ),
        (
            ("world: {", "world: {obstacle_map: {name: perlin, seed: 4}, "),
            "world.obstacle_map",
            "Perlin-noise grids are not supported",
        ),
        // A robot without a behaviour stands still, as in IR-SIM.
        (("    behavior: {name: 'dash', loop: true}\n", ""), "", ""),
        (("    behavior: {name: 'dash', loop: true}\n", "    behavior: null\n"), "", ""),
        (
            (
                "  - shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
                "  - name: 'a'\n    shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
            ),
            "",
            "",
        ),
        (
            ("step_time: 0.02}", "step_time: 0.02, collision_mode: 'unobstructed'}"),
            "world.collision_mode",
            "`unobstructed` (nothing collides) is not supported",
        ),
        (("step_time: 0.02}", "step_time: 0.02, control_mode: 'keyboard'}"), "", ""),
        (
            ("goal: [8, 6, 0]", "goal: [8, 6, 0]\n    wings: 2"),
            "robot[1].wings",
            "guidebot does not read it",
        ),
        (("number: 8}", "number: 8, offset: [0.1, 0, 0]}"), "", ""),
        (("number: 8}", "number: 8, offset: [0, 0, 0], noise: false, angle_std: 0.2}"), "", ""),
        (("number: 8}", "number: 8, noise: true, angle_std: 0.2}"), "", ""),
        (("{name: 'lidar2d', range_max", "{type: 'lidar2d', range_max"), "", ""),
        (
            ("{name: 'lidar2d', range_max", "{type: 'fmcw_lidar2d', range_max"),
            "robot[0].sensors[0]",
            "sensor `fmcw_lidar2d` is not supported",
        ),
        (
            (
                "goal: [8, 6, 0]\n    vel_max: [1, 3]\n    behavior: {name: 'dash', loop: true}",
                "goal: [[[8, 6, 0], [2, 2, 0]]]\n    behavior: {name: 'dash'}",
            ),
            "",
            "",
        ),
        (
            ("goal: [8, 6, 0]", "goal: [[[8, 6, 0], [2, 2, 0]]]"),
            "robot[1].behavior.loop",
            "looping over several goals",
        ),
        // IR-SIM cuts a list of one goal per robot short: the robot heads for the first.
        (("goal: [8, 6, 0]", "goal: [[8, 6, 0], [2, 2, 0]]"), "", ""),
        (
            ("goal: [8, 6, 0]", "goal: [8, 6, 0]\n    arrive_mode: 'state'"),
            "robot[1].arrive_mode",
            "only `position`",
        ),
        (
            ("goal: [8, 6, 0]", "goal: [8, 6, 0]\n    arrive_mode: 'position'\n    state_dim: 3"),
            "",
            "",
        ),
        (("goal: [8, 6, 0]", "goal: [8, 6, 0]\n    acce: [1, 1]"), "robot[1].acce", "`diff` robot"),
        (("kinematics: {name: 'diff'}", "kinematics: {name: 'acker'}"), "", ""),
        (
            ("kinematics: {name: 'diff'}", "kinematics: {name: 'diff', noise: true}"),
            "robot[0].kinematics.noise",
            "motion noise",
        ),
        (("distribution: {name: 'manual'}", "distribution: {name: 'random'}"), "", ""),
        (
            ("distribution: {name: 'manual'}", "distribution: {name: 'grid'}"),
            "obstacle[0].distribution.name",
            "distribution `grid` is not supported",
        ),
        (
            (
                "  - shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
                "  - shape: {name: 'circle', radius: 0.3}\n    state: [1, 3, 0]",
            ),
            "robot[1].shape",
            "robots of different shapes",
        ),
    ] {
        let world = WORLD.replacen(change.0, change.1, 1);
        assert_ne!(world, WORLD, "{change:?}");
        match to_toml(&world, "w.yaml", 0) {
            Err(e) => {
                let e = e.to_string();
                assert!(e.starts_with(&format!("w.yaml: {field}: ")) && e.contains(why), "{e}");
            }
            Ok(_) => assert!(field.is_empty(), "{field} was not refused"),
        }
    }
    let twice = WORLD
        .replace("  - kinematics: {name: 'diff'}", "  - name: 'a'\n    kinematics: {name: 'diff'}")
        .replace(
            "  - shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
            "  - name: 'a'\n    shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
        );
    let e = to_toml(&twice, "w.yaml", 0).expect_err("two named a");
    assert_eq!(e.to_string(), "w.yaml: robot[1].name: `a` names two objects");
    // What only changes IR-SIM's drawing is read past, each key with a warning.
    let drawn = WORLD
        .replace(
            "world: {",
            "gui: {keyboard: {backend: 'pynput'}}\nworld: {plot: {show_title: true}, ",
        )
        .replace(
            "goal: [8, 6, 0]",
            "goal: [8, 6, 0]\n    color: 'royalblue'\n    plot: {show_trajectory: true}",
        );
    let (_, warnings) = to_toml(&drawn, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
    let drawing = ["gui", "world.plot"];
    assert_eq!(fields, [&drawing[..], &["robot[1].color", "robot[1].plot"]].concat());
    assert!(warnings.iter().all(|w| w.message == DISPLAY_ONLY));
    let e = to_toml("robot: [", "w.yaml", 0).expect_err("bad yaml");
    assert!(e.to_string().starts_with("w.yaml:2:1: invalid IR-SIM world"), "{e}");
}

/// The scenario of a world, or the test fails with the error.
fn scenario(yaml: &str) -> Scenario {
    let (text, _) = to_toml(yaml, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    Scenario::from_toml(&text, "w.yaml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn every_object_of_a_group_takes_its_own_value() {
    let world = "
world: {width: 20, height: 20}
robot:
  - number: 3
    distribution: {name: circle, radius: 5, center: [10, 10]}
    shape: {name: circle, radius: 0.2}
    behavior: [{name: dash}, null]
    vel_max: [2, 1]
  - shape: {name: circle, radius: 0.2}
    state: [1, 1, 0]
    goal: [[[3, 1, 0], [3, 4, 0], [6, 4, 0]]]
    kinematics: {name: omni}
    behavior: {name: dash}
";
    let s = scenario(world);
    assert_eq!(s.robots.len(), 3);
    assert!((s.start.x - 15.0).abs() < 1e-5 && (s.goal[0] - 5.0).abs() < 1e-5, "{:?}", s.start);
    assert_eq!(s.dash.map(|d| d.speed), Some(2.0), "the first has a dash");
    // The second and third get the list's last entry, `null`: they stand still.
    assert_eq!(s.robots[0].dash.map(|d| (d.speed, d.turn_rate)), Some((0.0, 0.0)));
    assert_eq!(s.robots[1].dash.map(|d| d.speed), Some(0.0));
    let omni = &s.robots[2];
    assert_eq!(omni.waypoints, vec![[3.0, 1.0], [3.0, 4.0]], "several goals are waypoints");
    assert_eq!(omni.goal, [6.0, 4.0]);
    assert_eq!(omni.kinematic.map(|k| k.model), Some(crate::kinematic::Model::Omni));
}

#[test]
fn lines_unobstructed_and_moving_obstacles_become_walls_nothing_and_walkers() {
    let world = "
world: {collision_mode: unobstructed_obstacles, step_time: 0.1}
robot: {shape: {name: circle, radius: 0.2}, state: [1, 1, 0], goal: [9, 9, 0], behavior: {name: dash}}
obstacle:
  - shape: {name: linestring, vertices: [[5, 5], [4, 0], [1, 6]]}
  - shape: {name: circle, radius: 1.0}
    state: [5, 5, 0]
    unobstructed: true
  - kinematics: {name: omni}
    behavior: {name: dash}
    shape: {name: circle, radius: 0.5}
    state: [8, 2, 0]
    goal: [2, 2, 0]
    vel_max: [0.3, 0.3]
    goal_threshold: 0.15
";
    let s = scenario(world);
    let kinds: Vec<&str> = s.obstacles.iter().map(|o| o.kind()).collect();
    assert_eq!(kinds, ["wall", "wall"], "two segments; the unobstructed circle is left out");
    assert_eq!(s.people.len(), 1);
    let p = &s.people[0];
    assert_eq!((p.radius, p.speed, p.yields), (0.5, 0.3, false));
    // It stops the first 0.03 m step within 0.15 m of (2, 2): 5.85 m on, at 2.15.
    assert!((p.path[1][0] - 2.15).abs() < 1e-4 && p.path[1][1] == 2.0, "{:?}", p.path);
}

#[test]
fn keyboard_control_runs_as_auto_with_a_warning() {
    let world = "
world: {control_mode: keyboard}
robot: {shape: {name: circle, radius: 0.2}, state: [1, 1, 0], goal: [9, 9, 0], behavior: {name: dash}}
";
    let (_, warnings) = to_toml(world, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(warnings.len(), 1);
    assert_eq!(warnings[0].field, "world.control_mode");
    assert!(warnings[0].message.contains("read as `auto`"), "{}", warnings[0].message);
    // A fog map only records what the lidars saw.
    let fog = world.replace("control_mode: keyboard", "fog_map: true");
    let (_, warnings) = to_toml(&fog, "w.yaml", 0).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (warnings[0].field.as_str(), warnings[0].message.as_str()),
        ("world.fog_map", DISPLAY_ONLY)
    );
}

#[test]
fn random_shapes_and_placements_follow_the_seed() {
    let world = "
world: {width: 50, height: 50}
robot: {shape: {name: circle, radius: 0.2}, state: [1, 1, 0], goal: [2, 49, 0], behavior: {name: dash}}
obstacle:
  - number: 3
    shape: [{name: polygon, random_shape: true, center_range: [5, 10, 40, 30], avg_radius_range: [0.5, 2]}]
  - number: 4
    distribution: {name: random, range_low: [10, 10, -3.14], range_high: [40, 40, 3.14]}
    shape: {name: circle, radius: 0.4}
";
    let a = to_toml(world, "w.yaml", 1).map(|t| t.0).unwrap_or_else(|e| panic!("{e}"));
    let b = to_toml(world, "w.yaml", 1).map(|t| t.0).unwrap_or_else(|e| panic!("{e}"));
    let c = to_toml(world, "w.yaml", 2).map(|t| t.0).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(a, b, "the same seed, the same world");
    assert_ne!(a, c, "another seed, another draw");
    let s = Scenario::from_toml(&a, "w.yaml").unwrap_or_else(|e| panic!("{e}\n{a}"));
    let circles = s.obstacles.iter().filter(|o| o.kind() == "circle").count();
    assert_eq!(circles, 4);
    // Each random polygon is a fan of triangles about its centre.
    assert!(s.obstacles.iter().filter(|o| o.kind() == "polygon").count() >= 3 * 3);
}

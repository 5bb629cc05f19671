//! Bad scenario files give errors that name the file, the line, the field and the problem,
//! and never panic.

use guidebot_sim::{Override, Scenario};

const GOOD: &str = r#"name = "ok"
duration = 30.0

[start]
x = 0.0
y = 0.0
heading = 0.0

[route]
waypoints = [[1.0, 1.0]]
goal = [3.0, 0.0]

[world.hall]
min = [-2.0, -2.0]
max = [5.0, 5.0]

[[obstacles]]
kind = "circle"
centre = [2.0, 2.0]
radius = 0.3
"#;

/// Replaces `from` (which must be in GOOD) with `to`, and reads the result.
fn error_for(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "test bug: {from:?} not in the good file");
    let text = GOOD.replacen(from, to, 1);
    match Scenario::from_toml(&text, "bad.toml") {
        Ok(_) => panic!("accepted a bad file:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts the message names the file, a line, the field and says `what`.
fn expect(message: &str, line: usize, field: &str, what: &str) {
    let at = format!("bad.toml:{line}:");
    assert!(message.contains(&at), "no {at} in: {message}");
    let named = if field.is_empty() { String::new() } else { format!(": {field}: ") };
    assert!(message.contains(&named), "no field {field:?} (exactly) in: {message}");
    assert!(message.contains(what), "no {what:?} in: {message}");
}

#[test]
fn the_good_file_is_good() {
    Scenario::from_toml(GOOD, "good.toml").unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn toml_syntax_error() {
    let e = error_for("radius = 0.3", "radius = = 0.3");
    expect(&e, 20, "", "invalid TOML");
}

#[test]
fn negative_radius() {
    let e = error_for("radius = 0.3", "radius = -0.5");
    expect(&e, 20, "obstacles[0].radius", "must be a positive number");
}

#[test]
fn unknown_field() {
    let e = error_for("radius = 0.3", "radius = 0.3\nradiuss = 1.0");
    expect(&e, 21, "obstacles[0].radiuss", "unknown field");
}

#[test]
fn unknown_field_in_a_table() {
    let e = error_for("goal = [3.0, 0.0]", "goal = [3.0, 0.0]\nspeed = 1.0");
    expect(&e, 12, "route.speed", "unknown field");
}

#[test]
fn unknown_top_level_field() {
    let e = error_for("duration = 30.0", "duration = 30.0\nspeed = 2.0");
    expect(&e, 3, "speed", "unknown field");
}

#[test]
fn wrong_type() {
    let e = error_for("duration = 30.0", "duration = \"long\"");
    expect(&e, 2, "duration", "invalid type");
}

#[test]
fn missing_goal() {
    let e = error_for("goal = [3.0, 0.0]", "");
    expect(&e, 9, "route", "missing field `goal`");
}

#[test]
fn goal_inside_an_obstacle() {
    let e = error_for("goal = [3.0, 0.0]", "goal = [2.0, 2.1]");
    expect(&e, 11, "route.goal", "obstacles[0] (circle)");
}

#[test]
fn start_pose_in_collision() {
    let e = error_for("centre = [2.0, 2.0]", "centre = [0.3, 0.0]");
    expect(&e, 4, "start", "overlaps obstacles[0]");
}

#[test]
fn goal_outside_the_hall() {
    let e = error_for("goal = [3.0, 0.0]", "goal = [30.0, 0.0]");
    expect(&e, 11, "route.goal", "outside the hall");
}

#[test]
fn unknown_obstacle_kind() {
    let e = error_for("kind = \"circle\"", "kind = \"pyramid\"");
    expect(&e, 18, "obstacles[0].kind", "unknown variant `pyramid`");
}

#[test]
fn not_a_convex_polygon() {
    let e = error_for(
        "kind = \"circle\"\ncentre = [2.0, 2.0]\nradius = 0.3",
        "kind = \"polygon\"\npoints = [[2.0, 2.0], [3.0, 2.0], [2.5, 2.2], [3.0, 3.0], [2.0, 3.0]]",
    );
    expect(&e, 19, "obstacles[0].points", "convex");
}

#[test]
fn unknown_config_field() {
    let e = error_for("duration = 30.0", "duration = 30.0\n[config]\nalpah = 0.5");
    expect(&e, 4, "config.alpah", "unknown field `alpah`");
}

#[test]
fn config_value_out_of_range() {
    let e = error_for("duration = 30.0", "duration = 30.0\n[config]\nalpha = 2.0");
    expect(&e, 4, "config.alpha", "between 0 and 1");
}

#[test]
fn nested_config_type_error() {
    let e = error_for("duration = 30.0", "duration = 30.0\n[config.heading_pid]\nkp = \"fast\"");
    expect(&e, 4, "config.heading_pid.kp", "invalid type");
}

#[test]
fn unknown_preset() {
    let e = error_for("duration = 30.0", "duration = 30.0\n[robot]\npreset = \"roomba\"");
    expect(&e, 4, "robot.preset", "unknown preset `roomba`");
}

#[test]
fn person_with_one_point() {
    let e = error_for(
        "duration = 30.0",
        "duration = 30.0\n[[people]]\nspeed = 1.0\npath = [[4.0, 4.0]]",
    );
    expect(&e, 5, "people[0].path", "at least two points");
}

#[test]
fn identified_motor_needs_its_sample_time() {
    let e = error_for(
        "duration = 30.0",
        "duration = 30.0\ncontrol_period = 0.02\n[robot]\nmotor_model = \"identified\"",
    );
    expect(&e, 5, "robot.motor_model", "10 ms");
}

#[test]
fn too_many_waypoints() {
    let many = (0..70).map(|i| format!("[{}.0, 1.0]", i % 4)).collect::<Vec<_>>().join(", ");
    let e = error_for("waypoints = [[1.0, 1.0]]", &format!("waypoints = [{many}]"));
    expect(&e, 10, "route.waypoints", "at most 63 waypoints");
}

#[test]
fn a_bad_fault_is_named() {
    let e = error_for("duration = 30.0", "duration = 30.0\n[faults.compass]\nhard_iron = nan");
    expect(&e, 4, "faults.compass.hard_iron", "finite");
}

#[test]
fn every_problem_is_reported() {
    let text = GOOD.replacen("radius = 0.3", "radius = -0.3", 1).replacen(
        "duration = 30.0",
        "duration = -1.0",
        1,
    );
    let e = Scenario::from_toml(&text, "bad.toml").expect_err("two problems");
    assert_eq!(e.problems.len(), 2, "{e}");
    assert_eq!(e.problems[0].field, "duration", "in file order: {e}");
    assert_eq!(e.problems[1].field, "obstacles[0].radius");
}

#[test]
fn another_robots_goal_and_start_are_checked_too() {
    let robots = "[[robots]]\nstart = { x = 7.0, y = 3.0 }\ngoal = [2.0, 2.1]\n";
    let text = format!("{GOOD}\n{robots}");
    let e = Scenario::from_toml(&text, "bad.toml").expect_err("two problems").to_string();
    expect(&e, 24, "robots[0].goal", "is inside or within");
    expect(&e, 23, "robots[0].start", "lies outside the hall");
}

#[test]
fn too_many_sensors() {
    let sensor = r#"{ pose = { x = 0.2, y = 0.0, heading = 0.0 }, min_range = 0.1, max_range = 1.0, group = "front", weight = 1.0, kind = "laser", cone = 0.0 }"#;
    let sensors = vec![sensor; 30].join(", ");
    let text = format!("{GOOD}\n[config]\nsensors = [{sensors}]\n");
    let e = Scenario::from_toml(&text, "bad.toml").expect_err("too many").to_string();
    expect(&e, 23, "config.sensors", "invalid length 30, expected a list of at most 24 sensors");
    let text = format!("{GOOD}\n[config]\nsensors = [{}]\n", vec![sensor; 24].join(", "));
    Scenario::from_toml(&text, "good.toml").unwrap_or_else(|e| panic!("24 fit: {e}"));
}

#[test]
fn a_bad_sensor_is_named_by_its_index_at_its_line() {
    let sensor = |max_range: f32| {
        format!(
            "[[config.sensors]]\npose = {{ x = 0.2, y = 0.0, heading = 0.0 }}\nmin_range = 0.1\n\
             max_range = {max_range:?}\ngroup = \"front\"\nweight = 1.0\nkind = \"laser\"\n\
             cone = 0.0\n"
        )
    };
    let mut text = format!("{GOOD}\n");
    for i in 0..20 {
        text.push_str(&sensor(if i == 17 { -1.0 } else { 1.0 }));
    }
    let line = 1 + text.lines().position(|l| l == "max_range = -1.0").expect("the bad line");
    let e = Scenario::from_toml(&text, "bad.toml").expect_err("a bad range").to_string();
    expect(&e, line, "config.sensors[17].max_range", "must be a positive number");
    assert_eq!(e.matches("sensors[").count(), 2, "sensor 17 alone, twice (>0, > min): {e}");
}

#[test]
fn an_infinite_pid_limit_is_named_and_must_be_finite() {
    let e =
        error_for("duration = 30.0", "duration = 30.0\n[config.heading_pid]\noutput_limit = inf");
    expect(&e, 4, "config.heading_pid.output_limit", "must be finite");
    let e = error_for("duration = 30.0", "duration = 30.0\n[config.crooked_pid]\nki = -0.5");
    expect(&e, 4, "config.crooked_pid.ki", "must be zero or more");
}

#[test]
fn every_config_problem_is_reported() {
    let text = format!("{GOOD}\n[config]\nalpha = 3.0\ncruise_speed = -1.0\n");
    let e = Scenario::from_toml(&text, "bad.toml").expect_err("two problems");
    let fields: Vec<&str> = e.problems.iter().map(|p| p.field.as_str()).collect();
    assert_eq!(fields, ["config.alpha", "config.cruise_speed"], "{e}");
}

#[test]
fn a_bad_override_names_itself() {
    let good = Scenario::from_toml(GOOD, "good.toml").expect("valid");
    let e = good
        .with_overrides(["config.alpha=7".parse::<Override>().expect("parses")])
        .expect_err("out of range");
    let message = e.to_string();
    assert!(message.contains("config.alpha (set by `config.alpha=7`)"), "{message}");
    let e = good
        .with_overrides(["config.alpha=1e308".parse::<Override>().expect("parses")])
        .expect_err("out of range");
    let message = e.to_string();
    assert!(message.contains("(set by `config.alpha=1e308`)"), "as written: {message}");
    let e = good
        .with_overrides(["route.goal.x=1".parse::<Override>().expect("parses")])
        .expect_err("not a table");
    assert!(e.to_string().contains("route.goal.x"), "{e}");
}

#[test]
fn missing_file_and_unknown_builtin() {
    let e = Scenario::from_file("/no/such/scenario.toml").expect_err("missing");
    let message = e.to_string();
    assert!(message.starts_with("/no/such/scenario.toml: no such file (nor a built-in"), "{e}");
    assert!(message.contains("table2-test5"), "lists the built-ins: {e}");
    let e = Scenario::load("no/such/place").expect_err("a path");
    assert!(e.to_string().starts_with("no/such/place: no such file"), "{e}");
    let e = Scenario::builtin("table9").expect_err("unknown");
    assert!(e.to_string().contains("table2-test5"), "lists the built-ins: {e}");
}

#[test]
fn a_bad_link_value_is_named() {
    for (line, field, what) in [
        ("baud = 0", "link.baud", "between 300 and 10000000 bit/s"),
        ("baud = -9600", "link.baud", "invalid value"),
        ("byte_error_rate = 1.5", "link.byte_error_rate", "between 0 and 1"),
        ("dropped_byte_rate = nan", "link.dropped_byte_rate", "between 0 and 1"),
        ("latency = -0.01", "link.latency", "between 0 and 1"),
        ("cut_time = -2.0", "link.cut_time", "must be zero or more"),
        ("watchdog_timeout = 0.001", "link.watchdog_timeout", "at least the control period"),
        ("bauds = 9600", "link.bauds", "unknown field `bauds`"),
    ] {
        let e = error_for("duration = 30.0", &format!("duration = 30.0\n[link]\n{line}"));
        expect(&e, 4, field, what);
    }
}

#[test]
fn a_bad_fix_source_is_named() {
    for (table, line, field, what) in [
        ("[[fixes.markers]]", "at = [1.0, nan]", "fixes.markers[0].at", "must be finite"),
        ("[[fixes.markers]]", "at = [1.0, 2.0]\nrange = 0.0", "fixes.markers[0].range", "positive"),
        (
            "[[fixes.markers]]",
            "at = [1.0, 2.0]\nnoise = -0.01",
            "fixes.markers[0].noise",
            "positive",
        ),
        (
            "[[fixes.markers]]",
            "at = [1.0, 2.0]\nrate = 0.0",
            "fixes.markers[0].rate",
            "at most one a control tick (100 Hz)",
        ),
        ("[[fixes.markers]]", "range = 0.5", "fixes.markers[0]", "missing field `at`"),
        ("[fixes.positioning]", "noise = inf", "fixes.positioning.noise", "positive"),
        ("[fixes.positioning]", "rate = 101.0", "fixes.positioning.rate", "control tick"),
        ("[fixes.positioning]", "hz = 2.0", "fixes.positioning.hz", "unknown field `hz`"),
    ] {
        let e = error_for("duration = 30.0", &format!("duration = 30.0\n{table}\n{line}"));
        assert!(e.contains("bad.toml:") && e.contains(field) && e.contains(what), "{e}");
    }
}

#[test]
fn bad_excitation_values_name_their_fields() {
    let with = |table: &str| error_for("[world.hall]", &format!("{table}\n\n[world.hall]"));
    let e = with("[excitation]\nkind = \"prbs\"\nbit_period = 0.001");
    assert!(
        e.contains("excitation.bit_period") && e.contains("at least the control period"),
        "{e}"
    );
    let e = with("[excitation]\nkind = \"steps\"");
    assert!(e.contains("excitation.levels") && e.contains("at least one level"), "{e}");
    let e = with("[excitation]\nkind = \"prbs\"\namplitude = -1.0");
    assert!(e.contains("excitation.amplitude"), "{e}");
    let e = with("[excitation]\nkind = \"sine\"");
    assert!(e.contains("excitation.kind") || e.contains("sine"), "{e}");
    let e = with(
        "[robot]\nmotor_model = { transfer-function = { numerator = [0.1], denominator = [1.0, -1.0], sample_time = 0.01 } }",
    );
    assert!(e.contains("robot.motor_model") && e.contains("not stable"), "{e}");
    let e = with(
        "[robot]\nmotor_model = { transfer-function = { numerator = [0.1], denominator = [1.0, -0.5], sample_time = 0.02 } }",
    );
    assert!(e.contains("sample_time") && e.contains("control_period"), "{e}");
    let e = with(
        "[robot]\nmotor_model = { transfer-function = { numerator = [0.1, 0.2, 0.3], denominator = [1.0, -0.5], sample_time = 0.01 } }",
    );
    assert!(e.contains("robot.motor_model") && e.contains("more coefficients"), "{e}");
}

//! The `guidebot` binary end to end: every subcommand, its exit codes, the MCAP log read back
//! with the mcap crate, and runs interrupted or killed half-way leaving no partial file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use foxglove::Decode;
use foxglove::messages::{FrameTransform, LaserScan, SceneUpdate};
use guidebot_cli::atomic_file::AtomicFile;
use guidebot_cli::exit_codes;
use mcap::{MessageStream, Summary};
use serde_json::Value;

/// A short run with everything in it: walls, a box, a person, all 16 sensors.
const SHORT: [&str; 3] = ["table2-test5", "--set", "duration=3"];

fn guidebot(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_guidebot"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

fn code(output: &Output) -> u8 {
    output.status.code().expect("exited normally") as u8
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

#[test]
fn list_shows_every_builtin() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = guidebot(&["list"], dir.path());
    assert_eq!(code(&out), exit_codes::OK);
    let text = stdout(&out);
    for name in guidebot_sim::Scenario::names() {
        assert!(text.contains(name), "{name} missing from {text}");
    }
    assert!(text.contains("table2-test5") && text.contains("(the default)"));
}

#[test]
fn run_prints_a_summary_and_json() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = guidebot(&[&["run"], &SHORT[..]].concat(), dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let text = stdout(&out);
    for line in [
        "reached the goal   NO",
        "path length",
        "final error",
        "min clearance",
        "collisions",
        "behavior switches",
        "time per behavior",
        "go-to-goal",
    ] {
        assert!(text.contains(line), "`{line}` missing from\n{text}");
    }
    let out = guidebot(&[&["run", "--json"], &SHORT[..]].concat(), dir.path());
    let v: Value = serde_json::from_str(&stdout(&out)).expect("one JSON object");
    assert_eq!(v["scenario"], "table2-test5");
    assert_eq!(v["reached"], false);
    assert_eq!(v["ticks"], 300);
    assert_eq!(v["overrides"], serde_json::json!(["duration=3"]));
    assert!(entries(dir.path()).is_empty(), "no output was asked for");
}

#[test]
fn seeds_change_the_run_and_repeat_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |seed: &str| {
        let noisy = ["--set", "faults.compass.noise=0.05"];
        let out = guidebot(
            &[&["run", "--json", "--seed", seed], &SHORT[..], &noisy].concat(),
            dir.path(),
        );
        let v: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
        assert_eq!(v["seed"], seed.parse::<u64>().expect("number"));
        (v["path_length"].as_f64(), v["final_error"].as_f64())
    };
    assert_eq!(run("5"), run("5"));
    assert_ne!(run("5"), run("6"), "sensor noise differs between seeds");
}

/// `--require-success` judges the truth: a navigator that stops where it wrongly believes the
/// goal is, and a run that reaches the goal after a person walked into the robot, both fail.
#[test]
fn require_success_judges_the_true_position_and_contacts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let floor = "duration = 60.0\n[route]\ngoal = [3.0, 0.0]\n[robot]\nwheel_radius = 0.05\n";
    std::fs::write(dir.path().join("floor.toml"), floor).expect("written");
    // The navigator believes its wheels are 4 cm: it stops 0.69 m past the goal.
    let short = ["run", "floor.toml", "--set", "config.drive.wheel_radius=0.04"];
    let out = guidebot(&[&short[..], &["--require-success"]].concat(), dir.path());
    assert_eq!(code(&out), exit_codes::GOAL_NOT_REACHED, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(text.contains("reached the goal   NO (true position)"), "{text}");
    assert!(text.contains("navigator believed yes"), "{text}");
    let out = guidebot(&[&short[..], &["--json"]].concat(), dir.path());
    let v: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    assert_eq!(
        (v["reached"].as_bool(), v["believed_reached"].as_bool()),
        (Some(false), Some(true))
    );
    assert!(v["final_error"].as_f64().is_some_and(|e| e > 0.5), "{v}");

    let grazed = format!(
        "{floor}[[people]]\nspeed = 0.6\nradius = 0.15\npath = [[5.0, 0.35], [-2.0, 0.35]]\n\
         mode = \"once\"\nyields = false\n"
    );
    std::fs::write(dir.path().join("grazed.toml"), grazed).expect("written");
    let out = guidebot(&["run", "grazed.toml", "--json", "--require-success"], dir.path());
    assert_eq!(code(&out), exit_codes::GOAL_NOT_REACHED, "{}", stdout(&out));
    let v: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    assert_eq!((v["reached"].as_bool(), v["success"].as_bool()), (Some(true), Some(false)), "{v}");
    assert!(v["collisions"].as_u64().is_some_and(|n| n > 0), "{v}");
    assert_eq!(v["failure"], "contact");
}

#[test]
fn exit_codes_for_goals_and_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missed = guidebot(&[&["run", "--require-success"], &SHORT[..]].concat(), dir.path());
    assert_eq!(code(&missed), exit_codes::GOAL_NOT_REACHED);
    let reached = guidebot(&["run", "paper-sim", "--require-success"], dir.path());
    assert_eq!(code(&reached), exit_codes::OK, "{}", stdout(&reached));

    let unknown = guidebot(&["run", "table2-test9"], dir.path());
    assert_eq!(code(&unknown), exit_codes::BAD_INPUT);
    for name in guidebot_sim::Scenario::names() {
        assert!(stderr(&unknown).contains(name), "{}", stderr(&unknown));
    }
    // Clap's errors: usage for a wrong flag or a missing argument, the reason for a bad value.
    for args in [&["run", "--frobnicate"][..], &["sweep", "paper-sim"], &["validate"]] {
        let out = guidebot(args, dir.path());
        assert_eq!(code(&out), exit_codes::BAD_INPUT, "{args:?}");
        assert!(stderr(&out).contains("Usage: guidebot"), "{args:?}: {}", stderr(&out));
    }
    for args in [
        &["run", "--set", "alpha"][..],
        &["run", "--plot", "x.pdf"],
        &["sweep", "paper-sim", "--runs", "2", "--vary", "a=2..1"],
    ] {
        let out = guidebot(args, dir.path());
        assert_eq!(code(&out), exit_codes::BAD_INPUT, "{args:?}");
        let text = stderr(&out);
        assert!(text.contains("invalid value") && text.contains("--help"), "{args:?}: {text}");
    }
    let bad_value = guidebot(&["run", "--set", "config.alpha=-1"], dir.path());
    assert_eq!(code(&bad_value), exit_codes::BAD_INPUT);
    assert!(
        stderr(&bad_value).contains("config.alpha (set by `config.alpha=-1`)"),
        "{}",
        stderr(&bad_value)
    );

    let missing = guidebot(&["run", "no/such/file.toml"], dir.path());
    assert_eq!(code(&missing), exit_codes::BAD_INPUT);
    assert!(stderr(&missing).contains("no/such/file.toml"), "{}", stderr(&missing));

    let unwritable = guidebot(&["run", "--out", "no/such/dir/run.mcap"], dir.path());
    assert_eq!(code(&unwritable), exit_codes::OUTPUT_FAILED);
    assert!(stderr(&unwritable).contains("no/such/dir/run.mcap"), "{}", stderr(&unwritable));
    assert!(entries(dir.path()).is_empty());

    let help = guidebot(&["--help"], dir.path());
    assert_eq!(code(&help), exit_codes::OK);
    assert!(stdout(&help).contains("Exit codes:"));
}

#[test]
fn validate_reports_every_problem_with_file_line_and_field() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut good: Vec<String> = std::fs::read_dir(scenarios_dir())
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.display().to_string())
        .collect();
    good.sort();
    assert!(good.len() >= 9);
    let args: Vec<&str> = ["validate"].into_iter().chain(good.iter().map(String::as_str)).collect();
    let out = guidebot(&args, dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stdout(&out));
    assert!(stdout(&out).contains(&format!("\n{} files are valid\n", good.len())));
    let out = guidebot(&["validate", &good[0]], dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stdout(&out));
    assert!(stdout(&out).ends_with("\n1 file is valid\n"), "{}", stdout(&out));

    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"bad\"\n\n[route]\ngoal = [4.0, 0.0]\n\n[[obstacles]]\nkind = \"circle\"\ncentre = [2.0, 0.0]\nradius = -0.5\n\n[config]\nalpha = 7.0\n",
    )
    .expect("written");
    let out = guidebot(&["validate", &good[0], "bad.toml"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    let text = stdout(&out);
    assert!(text.contains("bad.toml:9:1: obstacles[0].radius: "), "{text}");
    assert!(text.contains("bad.toml:12:1: config.alpha: "), "{text}");
    assert!(text.contains("2 problems in 1 of 2 files"), "{text}");
}

/// Every message of a log, by topic: (log time, bytes).
fn messages(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let mut by_topic: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    let mut last = 0;
    for m in MessageStream::new(bytes).expect("an MCAP file") {
        let m = m.expect("readable");
        assert!(m.log_time >= last, "messages in time order");
        assert_eq!(m.publish_time, m.log_time);
        last = m.log_time;
        by_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.into_owned()));
    }
    by_topic
}

#[test]
fn the_log_has_every_channel_a_message_per_tick_and_an_index() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = guidebot(&[&["run", "--json", "--out", "run.mcap"], &SHORT[..]].concat(), dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["run.mcap"]);
    let summary_json: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    assert_eq!(summary_json["log"], "run.mcap");
    let ticks = summary_json["ticks"].as_u64().expect("ticks") as usize;
    let bytes = std::fs::read(dir.path().join("run.mcap")).expect("the log");

    let summary = Summary::read(&bytes).expect("readable").expect("a summary section");
    let schemas: BTreeMap<String, (String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().expect("every channel has a schema");
            (c.topic.clone(), (s.name.clone(), c.message_encoding.clone()))
        })
        .collect();
    let expected = [
        ("/log", "foxglove.Log", "protobuf"),
        ("/nav/state", "guidebot.NavState", "json"),
        ("/pose/estimate", "foxglove.PoseInFrame", "protobuf"),
        ("/pose/true", "foxglove.PoseInFrame", "protobuf"),
        ("/ranges", "foxglove.SceneUpdate", "protobuf"),
        ("/scene", "foxglove.SceneUpdate", "protobuf"),
        ("/scene/people", "foxglove.SceneUpdate", "protobuf"),
        ("/tf", "foxglove.FrameTransform", "protobuf"),
    ];
    let expected: BTreeMap<String, (String, String)> =
        expected.iter().map(|(t, s, e)| (t.to_string(), (s.to_string(), e.to_string()))).collect();
    assert_eq!(schemas, expected);
    let nav = summary.channels.values().find(|c| c.topic == "/nav/state").expect("nav state");
    assert_eq!(nav.schema.as_ref().map(|s| s.encoding.as_str()), Some("jsonschema"));
    let sensor_names: Vec<String> =
        serde_json::from_str(&nav.metadata["sensor_names"]).expect("a JSON array");
    assert_eq!(sensor_names.len(), 16);
    assert_eq!(nav.metadata["scenario"], "table2-test5");

    let stats = summary.stats.as_ref().expect("statistics");
    assert!(!summary.chunk_indexes.is_empty());
    for chunk in &summary.chunk_indexes {
        assert_eq!(chunk.compression, "zstd");
        let indexes = summary.read_message_indexes(&bytes, chunk).expect("message indexes");
        assert!(!indexes.is_empty());
    }
    assert_eq!(summary.metadata_indexes.iter().filter(|m| m.name == "guidebot").count(), 1);

    let by_topic = messages(&bytes);
    let count = |topic: &str| by_topic.get(topic).map_or(0, Vec::len);
    assert_eq!(stats.message_count as usize, by_topic.values().map(Vec::len).sum::<usize>());
    for topic in ["/nav/state", "/pose/true", "/pose/estimate", "/ranges", "/scene/people"] {
        assert_eq!(count(topic), ticks, "{topic}");
        let times: Vec<u64> = by_topic[topic].iter().map(|(t, _)| *t).collect();
        assert!(times.windows(2).all(|w| w[0] < w[1]), "{topic}: times increase");
        assert_eq!(times[1] - times[0], 10_000_000, "{topic}: one tick apart");
    }
    assert_eq!(
        count("/tf"),
        ticks + sensor_names.len(),
        "a robot pose per tick and each sensor once"
    );
    assert_eq!(count("/scene"), 1);
    assert!(count("/log") >= 2, "the start and the end");

    // Each message's own timestamp is its log time.
    for (time, data) in by_topic["/tf"].iter().step_by(37) {
        let tf = FrameTransform::decode(&data[..]).expect("a FrameTransform");
        assert_eq!(tf.timestamp.expect("stamped").total_nanos(), *time);
    }
    let (time, data) = &by_topic["/nav/state"][100];
    let state: Value = serde_json::from_slice(data).expect("JSON");
    assert_eq!(state["tick"], 100);
    assert_eq!((state["time"].as_f64().expect("time") * 1e9).round() as u64, *time);
    assert_eq!(state["ranges"].as_array().map(Vec::len), Some(sensor_names.len()));
    assert_eq!(state["people"].as_array().map(Vec::len), Some(1));
    let scene = SceneUpdate::decode(&by_topic["/scene"][0].1[..]).expect("a SceneUpdate");
    let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
    assert!(
        ids.contains(&"goal") && ids.contains(&"robot") && ids.contains(&"obstacle-0"),
        "{ids:?}"
    );
}

/// Runs one of the IR-SIM peer worlds for `seconds` with a log: its JSON summary and the log.
fn run_peer_world(world: &str, seconds: f32) -> (Value, Vec<u8>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benches/peer/worlds").join(world);
    let duration = format!("duration={seconds}");
    let world = path.to_str().expect("a UTF-8 path");
    let args = ["run", world, "--json", "--out", "run.mcap", "--set", &duration];
    let out = guidebot(&args, dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let summary: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    (summary, std::fs::read(dir.path().join("run.mcap")).expect("the log"))
}

#[test]
fn a_lidar_worlds_log_has_a_scan_per_tick() {
    let (summary_json, bytes) = run_peer_world("b16.yaml", 3.0);
    let ticks = summary_json["ticks"].as_u64().expect("ticks") as usize;
    let summary = Summary::read(&bytes).expect("readable").expect("a summary section");
    let lidar = summary.channels.values().find(|c| c.topic == "/lidar").expect("a lidar topic");
    assert_eq!(lidar.schema.as_ref().map(|s| s.name.as_str()), Some("foxglove.LaserScan"));

    let by_topic = messages(&bytes);
    assert_eq!(by_topic["/lidar"].len(), ticks);
    for (time, data) in &by_topic["/lidar"] {
        let scan = LaserScan::decode(&data[..]).expect("a LaserScan");
        assert_eq!(scan.timestamp.expect("stamped").total_nanos(), *time);
        assert_eq!(scan.frame_id, "base_link");
        assert_eq!(scan.ranges.len(), 16);
        // A ray that hits nothing is +inf, not the lidar's 1.5 m reach (Foxglove would draw
        // that as a point).
        assert!(
            scan.ranges.iter().all(|&r| (0.0..1.5).contains(&r) || r == f64::INFINITY),
            "{:?}",
            scan.ranges
        );
        assert!(scan.start_angle < 0.0 && (scan.start_angle + scan.end_angle).abs() < 1e-6);
    }
    // The robot starts 1 m from two walls with a 1.5 m lidar: some rays see them.
    let first = LaserScan::decode(&by_topic["/lidar"][0].1[..]).expect("a LaserScan");
    assert!(first.ranges.iter().any(|&r| r < 1.49), "{:?}", first.ranges);
    let misses = by_topic["/lidar"]
        .iter()
        .flat_map(|(_, data)| LaserScan::decode(&data[..]).expect("a LaserScan").ranges)
        .filter(|r| r.is_infinite())
        .count();
    assert!(misses > 0, "some rays of 16 over the run see nothing within 1.5 m");
}

#[test]
fn a_world_of_robots_logs_the_others_where_they_are() {
    let (summary_json, bytes) = run_peer_world("r10.yaml", 2.0);
    assert_eq!(summary_json["robots"], 10);
    let ticks = summary_json["ticks"].as_u64().expect("ticks") as usize;
    let by_topic = messages(&bytes);
    assert_eq!(by_topic["/scene/robots"].len(), ticks);
    let at = |i: usize| {
        let update = SceneUpdate::decode(&by_topic["/scene/robots"][i].1[..]).expect("decodes");
        let ids: Vec<String> = update.entities.iter().map(|e| e.id.clone()).collect();
        let expected: Vec<String> = (1..10).map(|i| format!("robot-{i}")).collect();
        assert_eq!(ids, expected);
        update
            .entities
            .iter()
            .map(|e| {
                assert_eq!(e.frame_id, "world");
                let disc = e.cylinders.first().expect("a disc robot");
                let p = disc.pose.and_then(|p| p.position).expect("placed");
                (p.x, p.y)
            })
            .collect::<Vec<_>>()
    };
    let (first, last) = (at(0), at(ticks - 1));
    for (robot, (a, b)) in first.iter().zip(&last).enumerate() {
        let moved = (b.0 - a.0).hypot(b.1 - a.1);
        assert!(moved > 0.5, "robot {} moved only {moved} m in 2 s", robot + 1);
    }
    let distinct = first.windows(2).all(|w| (w[0].0 - w[1].0).hypot(w[0].1 - w[1].1) > 0.3);
    assert!(distinct, "each robot on its own lane: {first:?}");
}

#[test]
fn the_same_run_writes_the_same_bytes() {
    let dir = tempfile::tempdir().expect("temp dir");
    for name in ["a.mcap", "b.mcap"] {
        let out = guidebot(&[&["run", "--out", name], &SHORT[..]].concat(), dir.path());
        assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    }
    let a = std::fs::read(dir.path().join("a.mcap")).expect("a");
    let b = std::fs::read(dir.path().join("b.mcap")).expect("b");
    assert!(a == b, "logs of the same scenario and seed are byte-identical");
}

#[test]
fn plots_from_a_run_and_from_its_log() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = guidebot(
        &[&["run", "--out", "run.mcap", "--plot", "live.svg"], &SHORT[..]].concat(),
        dir.path(),
    );
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    for figure in ["fig.svg", "fig.png"] {
        let out = guidebot(&["plot", "run.mcap", "-o", figure], dir.path());
        assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
        assert!(stdout(&out).contains("table2-test5, seed 1"), "{}", stdout(&out));
    }
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).expect("svg");
    assert!(
        svg.starts_with("<svg")
            && svg.contains("table2-test5, seed 1: navigator did not reach the goal")
    );
    assert!(svg.contains("go-to-goal") && svg.contains("heading [rad]"));
    let live = std::fs::read_to_string(dir.path().join("live.svg")).expect("svg");
    assert_eq!(live, svg, "the log holds everything the figure shows");
    let png = std::fs::read(dir.path().join("fig.png")).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    std::fs::write(dir.path().join("not.mcap"), b"hello").expect("written");
    let out = guidebot(&["plot", "not.mcap", "-o", "x.svg"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(stderr(&out).contains("not.mcap"), "{}", stderr(&out));
    let out = guidebot(&["plot", "missing.mcap", "-o", "x.svg"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(!dir.path().join("x.svg").exists());
}

#[test]
fn sweep_prints_statistics_and_a_csv_row_per_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let args = [
        "sweep",
        "table2-test5",
        "--set",
        "duration=1",
        "--runs",
        "4",
        "--jobs",
        "2",
        "--seed",
        "10",
        "--vary",
        "config.alpha=0.2..0.6",
        "--csv",
        "runs.csv",
    ];
    let out = guidebot(&args, dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let text = stdout(&out);
    for line in [
        "table2-test5: 4 runs, seeds 10..=13",
        "varying config.alpha=0.2..0.6",
        "success rate",
        "collision rate",
        "time to goal",
        "final error",
        "min clearance",
    ] {
        assert!(text.contains(line), "`{line}` missing from\n{text}");
    }
    let csv = std::fs::read_to_string(dir.path().join("runs.csv")).expect("csv");
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 5);
    assert_eq!(&rows[0][..4], ["run", "seed", "config.alpha", "reached"]);
    for (i, row) in rows[1..].iter().enumerate() {
        assert_eq!(row[0], i.to_string());
        assert_eq!(row[1], (10 + i).to_string());
        let alpha: f64 = row[2].parse().expect("a number");
        assert!((0.2..0.6).contains(&alpha));
    }

    // A run of the sweep repeats alone from its row, as `sweep --help` says.
    let header = &rows[0];
    let column = |name: &str| header.iter().position(|h| *h == name).expect("a column");
    let alone = guidebot(
        &[
            "run",
            "table2-test5",
            "--set",
            "duration=1",
            "--json",
            "--seed",
            rows[3][1],
            "--set",
            &format!("config.alpha={}", rows[3][2]),
        ],
        dir.path(),
    );
    let v: Value = serde_json::from_str(&stdout(&alone)).expect("JSON");
    for metric in ["final_error", "path_length", "estimate_error"] {
        let from_csv: f64 = rows[3][column(metric)].parse().expect("a number");
        assert_eq!(v[metric].as_f64().map(|x| x as f32), Some(from_csv as f32), "{metric}");
    }

    // The same sweep gives the same rows, however many jobs run it.
    let out = guidebot(
        &[
            &args[..4],
            &[
                "--runs",
                "4",
                "--jobs",
                "1",
                "--seed",
                "10",
                "--vary",
                "config.alpha=0.2..0.6",
                "--csv",
                "again.csv",
            ],
        ]
        .concat(),
        dir.path(),
    );
    assert_eq!(code(&out), exit_codes::OK);
    assert_eq!(std::fs::read_to_string(dir.path().join("again.csv")).expect("csv"), csv);

    let out = guidebot(
        &[
            "sweep",
            "table2-test5",
            "--set",
            "duration=1",
            "--runs",
            "2",
            "--json",
            "--require-success",
        ],
        dir.path(),
    );
    assert_eq!(code(&out), exit_codes::GOAL_NOT_REACHED);
    let v: Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    assert_eq!((v["runs"].as_u64(), v["reached"].as_u64()), (Some(2), Some(0)));
    assert_eq!(v["believed_reached"].as_u64(), Some(0));
    assert_eq!(v["time"]["median"], Value::Null, "no run reached the goal");
}

/// A run long enough to catch half-way: the robot crawls, so it writes every tick of 300 s.
fn start_long_run(dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_guidebot"))
        .args(["run", "table2-test5", "--set", "config.cruise_speed=0.02", "--out", "long.mcap"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("started")
}

/// Waits until the child is half-way through writing its log: its open file in `dir` holds
/// more than the header and metadata it starts with (chunks of messages are going out).
fn wait_until_writing(child: &mut Child, dir: &Path) {
    let fds = PathBuf::from(format!("/proc/{}/fd", child.id()));
    let deadline = Instant::now() + Duration::from_secs(300);
    let dir = dir.canonicalize().expect("dir");
    loop {
        assert!(
            child.try_wait().expect("waitable").is_none(),
            "the run ended before it was caught"
        );
        assert!(Instant::now() < deadline, "the run never started writing");
        let writing = std::fs::read_dir(&fds).into_iter().flatten().flatten().any(|fd| {
            let into_dir =
                std::fs::read_link(fd.path()).is_ok_and(|target| target.starts_with(&dir));
            into_dir && std::fs::metadata(fd.path()).is_ok_and(|m| m.len() > 100_000)
        });
        if writing {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Whether output files in `dir` are anonymous until complete (the strongest guarantee).
fn anonymous_files(dir: &Path) -> bool {
    AtomicFile::create(dir.join("probe")).expect("writable").is_anonymous()
}

#[cfg(target_os = "linux")]
#[test]
fn a_killed_run_leaves_no_partial_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut child = start_long_run(dir.path());
    wait_until_writing(&mut child, dir.path());
    child.kill().expect("SIGKILL");
    child.wait().expect("reaped");
    let left = entries(dir.path());
    if anonymous_files(dir.path()) {
        assert!(left.is_empty(), "{left:?}");
    } else {
        // Without anonymous files a SIGKILL can leave the hidden temporary, never the log.
        assert!(
            left.iter().all(|name| name.starts_with(".long.mcap.") && name.ends_with(".tmp")),
            "{left:?}"
        );
    }
}

#[cfg(target_os = "linux")]
#[test]
fn ctrl_c_stops_the_run_and_leaves_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut child = start_long_run(dir.path());
    wait_until_writing(&mut child, dir.path());
    let sent =
        Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill runs");
    assert!(sent.success());
    let output = child.wait_with_output().expect("exits");
    assert_eq!(output.status.code(), Some(i32::from(exit_codes::INTERRUPTED)));
    assert!(stderr(&output).contains("interrupted"), "{}", stderr(&output));
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn generate_writes_worlds_that_repeat_and_replaces_them_only_with_force() {
    let dir = tempfile::tempdir().expect("temp dir");
    let args = ["generate", "u-trap", "--count", "3", "--seed", "5", "--out", "worlds"];
    let out = guidebot(&args, dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let names = ["u-trap-5.toml", "u-trap-6.toml", "u-trap-7.toml"];
    assert_eq!(entries(&dir.path().join("worlds")), names);
    let text = stdout(&out);
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(text.starts_with("u-trap-5  reference ") && text.contains(" m  time limit "), "{text}");
    let read =
        |name: &str| std::fs::read_to_string(dir.path().join("worlds").join(name)).expect("a file");
    let first = read(names[1]);
    assert!(first.contains("name = \"u-trap-6\"") && first.contains("reference_length = "));

    // Any world alone, from its seed: the same bytes.
    let alone = guidebot(
        &["generate", "u-trap", "--count", "1", "--seed", "6", "--out", "alone"],
        dir.path(),
    );
    assert_eq!(code(&alone), exit_codes::OK, "{}", stderr(&alone));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("alone/u-trap-6.toml")).expect("a file"),
        first
    );
    let valid = guidebot(&["validate", "worlds/u-trap-5.toml", "alone/u-trap-6.toml"], dir.path());
    assert_eq!(code(&valid), exit_codes::OK, "{}", stdout(&valid));

    // The files are there: refused, and left alone, without --force.
    std::fs::write(dir.path().join("worlds/u-trap-7.toml"), "mine").expect("written");
    let again = guidebot(&args, dir.path());
    assert_eq!(code(&again), exit_codes::BAD_INPUT);
    assert!(stderr(&again).contains("worlds/u-trap-5.toml exists already"), "{}", stderr(&again));
    assert_eq!(read("u-trap-7.toml"), "mine");
    let forced = guidebot(&[&args[..], &["--force"]].concat(), dir.path());
    assert_eq!(code(&forced), exit_codes::OK, "{}", stderr(&forced));
    assert!(read("u-trap-7.toml").contains("name = \"u-trap-7\""));
    assert_eq!(entries(&dir.path().join("worlds")), names, "no temporary file is left");

    let unknown = guidebot(&["generate", "u_trap", "--out", "x"], dir.path());
    assert_eq!(code(&unknown), exit_codes::BAD_INPUT);
    for family in guidebot_sim::generate::Family::ALL {
        assert!(stderr(&unknown).contains(family.name()), "{}", stderr(&unknown));
    }
    assert!(!dir.path().join("x").exists());
    for list in [&["generate", "--list"][..], &["list", "--families"]] {
        let out = guidebot(list, dir.path());
        assert_eq!(code(&out), exit_codes::OK);
        assert_eq!(stdout(&out).lines().count(), 1 + guidebot_sim::generate::Family::ALL.len());
        assert!(stdout(&out).contains("office-tour"), "{}", stdout(&out));
    }
}

#[test]
fn suite_runs_generated_and_barn_worlds_into_a_table_and_rows() {
    let dir = tempfile::tempdir().expect("temp dir");
    let args = [
        "suite",
        "u-trap:2:0",
        "barn:7",
        "--jobs",
        "2",
        "--csv",
        "runs.csv",
        "--json",
        "runs.json",
    ];
    let out = guidebot(&args, dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("suite: 3 runs from u-trap:2:0 barn:7\n"), "{text}");
    let header = text.lines().find(|l| l.starts_with("family")).expect("a header");
    for column in ["worlds", "success", "contact", "blocked", "timeout", "time mean", "median"] {
        assert!(header.contains(column), "{header}");
    }
    assert!(header.contains("path/ref") && header.ends_with("BARN score  robot score"), "{header}");
    let family = |name: &str| {
        let line = text.lines().find(|l| l.starts_with(&format!("{name} "))).expect("a row");
        line.split_whitespace().map(str::to_owned).collect::<Vec<_>>()
    };
    assert_eq!(family("u-trap")[1], "2");
    assert_eq!(family("u-trap").last().map(String::as_str), Some("-"), "no BARN score");
    assert_eq!(family("barn")[1], "1");
    assert!(family("barn").last().expect("a score").parse::<f64>().is_ok(), "{text}");
    assert!(
        text.contains("no failures") || text.contains("(run one again with `guidebot run NAME`):")
    );

    let csv = std::fs::read_to_string(dir.path().join("runs.csv")).expect("csv");
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let columns = &rows[0];
    for column in [
        "name",
        "family",
        "success",
        "collisions",
        "blocked",
        "time",
        "path_length",
        "reference_length",
        "final_error",
        "longest_stop",
        "behavior_switches",
        "time_in_go-to-goal",
        "barn_score",
        "barn_score_robot",
    ] {
        assert!(columns.contains(&column), "{column} missing from {columns:?}");
    }
    let at = |row: &[&str], column: &str| {
        row[columns.iter().position(|c| *c == column).expect("a column")].to_owned()
    };
    let names: Vec<String> = rows[1..].iter().map(|r| at(r, "name")).collect();
    assert_eq!(names, ["u-trap-0", "u-trap-1", "barn-007"], "in the sources' order");
    assert!(rows[1..].iter().all(|r| r.len() == columns.len()));
    assert_eq!(
        at(&rows[3], "reference_length").parse::<f32>().ok(),
        Some(guidebot_sim::barn::Barn::embedded().expect("barn").worlds()[7].reference_length)
    );
    assert_eq!(
        (at(&rows[1], "barn_score"), at(&rows[1], "family")),
        (String::new(), "u-trap".to_owned())
    );

    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("runs.json")).expect("json"))
            .expect("JSON");
    let json = json.as_array().expect("an array");
    assert_eq!(json.len(), 3);
    assert_eq!(json[2]["name"], "barn-007");
    assert_eq!(json[2]["success"].as_bool(), Some(at(&rows[3], "success") == "true"));
    assert!(json[0]["time_in"]["go-to-goal"].is_number());

    // A run of the suite is the run `guidebot run NAME` makes.
    let alone = guidebot(&["run", "barn-007", "--json"], dir.path());
    assert_eq!(code(&alone), exit_codes::OK, "{}", stderr(&alone));
    let alone: Value = serde_json::from_str(&stdout(&alone)).expect("JSON");
    assert_eq!(alone["final_error"].as_f64(), json[2]["final_error"].as_f64());
    assert_eq!(alone["success"], json[2]["success"]);
}

#[test]
fn suite_exit_codes_and_what_it_leaves() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Every run times out: no family reaches a success rate of 0.5.
    let short = ["suite", "doorway:2", "--set", "duration=1", "--quiet"];
    let out = guidebot(
        &[&short[..], &["--min-success", "0.5", "--csv", "runs.csv"]].concat(),
        dir.path(),
    );
    assert_eq!(code(&out), exit_codes::GOAL_NOT_REACHED, "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("with --set duration=1"), "{text}");
    assert!(
        text.contains("2 failures (run one again with `guidebot run NAME --set duration=1`):"),
        "{text}"
    );
    assert!(text.contains("\n  doorway-0  timeout\n  doorway-1  timeout\n"), "{text}");
    assert!(dir.path().join("runs.csv").exists());
    let out = guidebot(&[&short[..], &["--min-success", "0"]].concat(), dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));

    for (source, says) in [
        ("dorway:2", "no world family `dorway`; the families are: u-trap"),
        ("nothing-here", "not a scenario file, a folder"),
        ("barn:400", "not a BARN world id"),
    ] {
        let out = guidebot(&["suite", source, "--csv", "x.csv"], dir.path());
        assert_eq!(code(&out), exit_codes::BAD_INPUT, "{source}");
        assert!(stderr(&out).contains(says), "{source}: {}", stderr(&out));
    }
    let out =
        guidebot(&["suite", "u-trap:1", "--set", "config.alpha=-1", "--csv", "x.csv"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(stderr(&out).contains("config.alpha (set by `config.alpha=-1`)"), "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["runs.csv"], "a refused suite writes nothing");
}

#[cfg(target_os = "linux")]
#[test]
fn ctrl_c_stops_a_suite_within_a_second_and_leaves_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Tours of many minutes each: far from done when the signal comes.
    let mut child = Command::new(env!("CARGO_BIN_EXE_guidebot"))
        .args(["suite", "office-tour:8", "--jobs", "2", "--csv", "runs.csv", "--json", "runs.json"])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("started");
    std::thread::sleep(Duration::from_millis(1500));
    assert!(child.try_wait().expect("waitable").is_none(), "the suite ended before the signal");
    let sent =
        Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill runs");
    assert!(sent.success());
    let signalled = Instant::now();
    let output = child.wait_with_output().expect("exits");
    assert!(signalled.elapsed() < Duration::from_secs(1), "{:?}", signalled.elapsed());
    assert_eq!(output.status.code(), Some(i32::from(exit_codes::INTERRUPTED)));
    assert!(stderr(&output).contains("interrupted"), "{}", stderr(&output));
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn an_output_that_is_not_a_regular_file_is_written_to_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().expect("temp dir");
    // A pipe, or a device: the suite's CSV streams into it, and it stays what it is (renaming
    // over it, as root, made /dev/null a regular file).
    let out = guidebot(&["suite", "u-trap:1", "-q", "--csv", "/dev/stdout"], dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    assert!(stdout(&out).contains("u-trap-0,u-trap,"), "{}", stdout(&out));
    let out = guidebot(&["suite", "u-trap:1", "-q", "--json", "/dev/null"], dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let kind = std::fs::metadata("/dev/null").expect("there").file_type();
    assert!(kind.is_char_device());
    // An MCAP log cannot stream (it seeks back to fill in its index): refused before anything
    // is written, naming the path, and the device or pipe left as it was.
    let out = guidebot(&["run", "--out", "/dev/null"], dir.path());
    assert_eq!(code(&out), exit_codes::OUTPUT_FAILED);
    assert!(stderr(&out).contains("/dev/null") && stderr(&out).contains("regular file"));
    assert!(std::fs::metadata("/dev/null").expect("there").file_type().is_char_device());
    let fifo = dir.path().join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).expect("read"))
    };
    let out = guidebot(&["run", "--out", "pipe"], dir.path());
    assert_eq!(code(&out), exit_codes::OUTPUT_FAILED);
    assert!(stderr(&out).contains("pipe") && stderr(&out).contains("regular file"));
    assert!(reader.join().expect("reader").is_empty());
    assert!(std::fs::metadata(&fifo).expect("there").file_type().is_fifo());
    assert_eq!(entries(dir.path()), ["pipe"]);
}

#[test]
fn an_output_that_is_an_input_or_another_output_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let made = guidebot(&["generate", "u-trap", "--count", "1", "--out", "."], dir.path());
    assert_eq!(code(&made), exit_codes::OK, "{}", stderr(&made));
    let before = std::fs::read(dir.path().join("u-trap-0.toml")).expect("written");
    for args in [
        // The log over its own scenario (the same file by another name, too).
        &["run", "u-trap-0.toml", "--out", "./u-trap-0.toml"][..],
        // Two outputs at one path: one would be lost.
        &["run", "u-trap-0.toml", "--out", "x.svg", "--plot", "x.svg"][..],
        &["suite", "u-trap:1", "-q", "--csv", "r.csv", "--json", "./r.csv"][..],
        &["sweep", "u-trap-0.toml", "--runs", "1", "--csv", "u-trap-0.toml"][..],
    ] {
        let out = guidebot(args, dir.path());
        assert_eq!(code(&out), exit_codes::BAD_INPUT, "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("that is also"), "{}", stderr(&out));
    }
    assert_eq!(std::fs::read(dir.path().join("u-trap-0.toml")).expect("there"), before);
    assert_eq!(entries(dir.path()), ["u-trap-0.toml"], "nothing written");
}

#[test]
fn endless_inputs_stop_at_the_input_limit() {
    let dir = tempfile::tempdir().expect("temp dir");
    for args in [
        &["run", "/dev/zero"][..],
        &["validate", "/dev/zero"],
        &["plot", "/dev/zero", "-o", "x.svg"],
    ] {
        let out = guidebot(args, dir.path());
        assert_eq!(code(&out), exit_codes::BAD_INPUT, "{args:?}: {}", stderr(&out));
        let text = stderr(&out) + &stdout(&out);
        assert!(text.contains("/dev/zero") && text.contains("input limit of 64 MiB"), "{text}");
    }
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn the_input_limit_is_set_by_the_environment() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = scenarios_dir().join("table2-test5.toml");
    let file = file.to_str().expect("a UTF-8 path");
    let with = |limit: &str| {
        Command::new(env!("CARGO_BIN_EXE_guidebot"))
            .args(["validate", file])
            .env("GUIDEBOT_MAX_INPUT_BYTES", limit)
            .current_dir(dir.path())
            .output()
            .expect("the binary runs")
    };
    let out = with("100");
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(stdout(&out).contains("input limit of 100 bytes"), "{}", stdout(&out));
    assert_eq!(code(&with("1MiB")), exit_codes::OK);
    let out = with("lots");
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(stdout(&out).contains("GUIDEBOT_MAX_INPUT_BYTES=lots: not a size"), "{}", stdout(&out));
    let help = stdout(&guidebot(&["--help"], dir.path()));
    assert!(help.contains("GUIDEBOT_MAX_INPUT_BYTES"), "{help}");
}

#[test]
fn huge_counts_in_an_irsim_world_are_refused_before_allocating() {
    let dir = tempfile::tempdir().expect("temp dir");
    let world = "world: {height: 10, width: 10, step_time: 0.02}
robot:
  - shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [8, 8, 0]
    behavior: {name: 'dash'}
obstacle:
  - number: 100000000000
    shape: {name: 'circle', radius: 0.3}
    state: [5, 5, 0]
";
    std::fs::write(dir.path().join("many.yaml"), world).expect("write");
    let out = guidebot(&["validate", "many.yaml"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT, "{}", stderr(&out));
    assert!(
        stdout(&out).contains("obstacle[0].number: a world holds at most 10000 obstacles"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn what_only_changes_irsims_drawing_is_warned_about_once() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plain = "world: {step_time: 0.02}
robot:
  - shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [3, 1, 0]
    behavior: {name: 'dash'}
";
    let drawn = format!(
        "gui: {{keyboard: {{backend: 'pynput'}}}}\n{}    color: 'royalblue'\n",
        plain.replace("world: {", "world: {plot: {show_title: true}, ")
    );
    std::fs::write(dir.path().join("plain.yaml"), plain).expect("write");
    std::fs::write(dir.path().join("drawn.yaml"), drawn).expect("write");
    let said = "warning: drawn.yaml: gui, world.plot, robot[0].color: ignored (display only";
    for command in [&["run", "drawn.yaml", "-q"][..], &["sweep", "drawn.yaml", "--runs", "3"]] {
        let out = guidebot(command, dir.path());
        assert_eq!(code(&out), exit_codes::OK, "{command:?}: {}", stderr(&out));
        let err = stderr(&out);
        let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
        assert_eq!(warnings.len(), 1, "{command:?}: {warnings:?}");
        assert!(warnings[0].starts_with(said), "{command:?}: {warnings:?}");
    }
    let out = guidebot(&["validate", "drawn.yaml", "plain.yaml"], dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let report = stdout(&out);
    assert!(
        report.contains("drawn.yaml: ok (drawn)\n  warning: gui, world.plot, robot[0].color: ")
    );
    assert!(report.contains("plain.yaml: ok (plain)\n2 files are valid"), "{report}");
    let out = guidebot(&["run", "plain.yaml", "-q"], dir.path());
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}

#[test]
fn errors_point_to_the_right_place() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = guidebot(&["run", "/no/such/path"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    let text = stderr(&out);
    assert!(
        text.contains("/no/such/path: no such file (nor a built-in scenario: those are paper-sim,"),
        "{text}"
    );

    let out = guidebot(&["run", "--set", "obstacles[-1].radius=0.4"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(
        stderr(&out).contains("negative and appending indexes are not supported"),
        "{}",
        stderr(&out)
    );

    let out = guidebot(&["run", "--set", "config.alpha=1e308"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(
        stderr(&out).contains("config.alpha (set by `config.alpha=1e308`)"),
        "{}",
        stderr(&out)
    );
    assert!(stderr(&out).contains("1e308 is out of range for f32"), "{}", stderr(&out));

    let out = guidebot(&[&["run"], &SHORT[..], &["--out", "run.mcap"]].concat(), dir.path());
    assert_eq!(code(&out), exit_codes::OK, "{}", stderr(&out));
    let log = std::fs::read(dir.path().join("run.mcap")).expect("the log");
    std::fs::write(dir.path().join("cut.mcap"), &log[..log.len() / 2]).expect("write");
    let out = guidebot(&["plot", "cut.mcap", "-o", "cut.svg"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(stderr(&out).contains("cut.mcap: the MCAP file is truncated"), "{}", stderr(&out));

    std::fs::write(dir.path().join("y_nan.yaml"), "world: {step_time: .nan}\nrobot:\n  - {shape: {name: circle, radius: 0.2}, state: [1, 1, 0], goal: [8, 8, 0]}\n").expect("write");
    let out = guidebot(&["validate", "y_nan.yaml"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(
        stdout(&out).starts_with("y_nan.yaml: world.step_time: must be a finite number"),
        "{}",
        stdout(&out)
    );

    let name = "esc\u{1b}[31mred.toml";
    std::fs::write(dir.path().join(name), "x").expect("write");
    let out = guidebot(&["validate", name], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(
        stdout(&out).starts_with("esc\\u{1b}[31mred.toml:1:2: invalid TOML"),
        "{}",
        stdout(&out)
    );
    assert!(!stdout(&out).contains('\u{1b}'));
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_says_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::os::unix::fs::symlink("/dev/full", dir.path().join("full.svg")).expect("symlink");
    let out = guidebot(&[&["run"], &SHORT[..], &["--plot", "full.svg"]].concat(), dir.path());
    assert_eq!(code(&out), exit_codes::OUTPUT_FAILED);
    assert!(stderr(&out).contains("No space left on device"), "{}", stderr(&out));
}

#[test]
fn serve_refuses_a_bad_venue_with_its_line_and_field() {
    let dir = tempfile::tempdir().expect("temp dir");
    let venue = "name = \"Hall\"\n\n[home]\nx = 0.0\ny = 0.0\n\n[[destinations]]\nid = \"end\"\n\
                 name = \"The end\"\nposition = [9.0, 0.0]\n\n[world.hall]\nmin = [-1.0, -1.0]\n\
                 max = [5.0, 1.0]\n";
    std::fs::write(dir.path().join("hall.toml"), venue).expect("written");
    let out = guidebot(&["serve", "hall.toml", "--port", "0"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT, "{}", stderr(&out));
    assert!(
        stderr(&out).starts_with("error: hall.toml:10:1: destinations[0].position: "),
        "{}",
        stderr(&out)
    );
    let out = guidebot(&["serve", "castle"], dir.path());
    assert_eq!(code(&out), exit_codes::BAD_INPUT);
    assert!(
        stderr(&out).contains("no built-in venue `castle`; the built-ins are: museum"),
        "{}",
        stderr(&out)
    );
}

/// A `guidebot serve` killed when the test ends however it ends, so a failed test leaves no
/// server listening.
struct Served(Child);

impl Drop for Served {
    fn drop(&mut self) {
        if matches!(self.0.try_wait(), Ok(None)) {
            let _ = self.0.kill();
        }
        let _ = self.0.wait();
    }
}

impl Served {
    /// Its exit status, waited for at most `patience` of real time (a hang guard).
    fn wait_at_most(&mut self, patience: Duration) -> std::process::ExitStatus {
        let start = Instant::now();
        loop {
            if let Some(status) = self.0.try_wait().expect("waitable") {
                return status;
            }
            assert!(start.elapsed() < patience, "guidebot serve still running after {patience:?}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

#[cfg(target_os = "linux")]
#[test]
fn serve_serves_the_museum_until_ctrl_c() {
    use std::io::{BufRead, Read, Write};
    let mut child = Served(
        Command::new(env!("CARGO_BIN_EXE_guidebot"))
            .args(["serve", "--port", "0"])
            .stdout(Stdio::piped())
            .spawn()
            .expect("the binary runs"),
    );
    // Its first line, read on a thread of its own so a server that never prints cannot hang
    // the test.
    let stdout = child.0.stdout.take().expect("piped");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let read = std::io::BufReader::new(stdout).read_line(&mut line).map(|_| line);
        let _ = tx.send(read);
    });
    let line = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("guidebot serve prints its address within 60 s")
        .expect("a line");
    assert!(line.starts_with("The Little Museum: the kiosk is at http://127.0.0.1:"), "{line}");
    let url = line.split("http://").nth(1).and_then(|rest| rest.split('/').next()).expect("a URL");
    let mut stream = std::net::TcpStream::connect(url).expect("it listens");
    stream.set_read_timeout(Some(Duration::from_secs(30))).expect("a read timeout");
    stream
        .write_all(b"GET /api/status HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        .expect("sends");
    let mut answer = String::new();
    stream.read_to_string(&mut answer).expect("reads");
    assert!(
        answer.starts_with("HTTP/1.1 200") && answer.contains(r#""phase":"ready""#),
        "{answer}"
    );
    let sent =
        Command::new("kill").args(["-INT", &child.0.id().to_string()]).status().expect("kill runs");
    assert!(sent.success());
    let status = child.wait_at_most(Duration::from_secs(60));
    assert_eq!(status.code(), Some(i32::from(exit_codes::OK)));
}

#[test]
fn sysid_identifies_a_log_writes_a_motor_model_and_rejects_bad_records() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = guidebot(
        &["run", "sysid-prbs", "--set", "duration=5", "--out", "run.mcap", "-q"],
        dir.path(),
    );
    assert_eq!(code(&run), exit_codes::OK, "{}", stderr(&run));
    let sysid = guidebot(
        &["sysid", "run.mcap", "--write-motor-model", "motor.toml", "--plot", "fit.svg"],
        dir.path(),
    );
    assert_eq!(code(&sysid), exit_codes::OK, "{}", stderr(&sysid));
    assert!(
        stdout(&sysid).contains("fit valid. %") && stdout(&sysid).contains("a1"),
        "{}",
        stdout(&sysid)
    );
    assert!(dir.path().join("fit.svg").is_file());
    let again = guidebot(
        &["run", "sysid-prbs", "--set", "duration=2", "--motor-model", "motor.toml", "-q"],
        dir.path(),
    );
    assert_eq!(code(&again), exit_codes::OK, "{}", stderr(&again));
    std::fs::write(dir.path().join("robot.csv"), "t,u,ticks\n0,1,0\n0.01,1,5\n").expect("written");
    let missing = guidebot(&["sysid", "robot.csv", "--output", "speed"], dir.path());
    assert_eq!(code(&missing), exit_codes::BAD_INPUT);
    assert!(
        stderr(&missing).contains("robot.csv") && stderr(&missing).contains("`speed`"),
        "{}",
        stderr(&missing)
    );
    let short = guidebot(
        &["sysid", "robot.csv", "--output", "ticks", "--ticks-per-rev", "8400"],
        dir.path(),
    );
    assert_eq!(code(&short), exit_codes::BAD_INPUT);
    assert!(stderr(&short).contains("too little data"), "{}", stderr(&short));
    let unreadable = guidebot(&["sysid", "nothing.csv"], dir.path());
    assert_eq!(code(&unreadable), exit_codes::BAD_INPUT);
}

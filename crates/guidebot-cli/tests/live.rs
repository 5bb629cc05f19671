//! `guidebot run --live` end to end, with a WebSocket client of our own speaking the Foxglove
//! WebSocket protocol: it is told of the channels, subscribes to the true pose and decodes
//! the poses it is sent, which are the log's own messages, at the pace asked for.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

use foxglove::Decode;
use foxglove::messages::PoseInFrame;
use guidebot_cli::exit_codes;
use serde_json::{Value, json};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

/// The subprotocol the Foxglove SDK's server speaks: the Foxglove WebSocket protocol's v1
/// under its current name (the server refuses the older name, `foxglove.websocket.v1`).
const SUBPROTOCOL: &str = "foxglove.sdk.v1";

/// The longest any step may take before the test fails rather than hangs.
const PATIENCE: Duration = Duration::from_secs(60);

/// A `guidebot run --live`, killed when the test ends however it ends, and its standard
/// error's lines as they come.
struct Live {
    child: Child,
    stderr: Receiver<String>,
}

impl Live {
    fn start(args: &[&str], dir: &Path) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_guidebot"))
            .args(["run", "table2-test5", "--live", "--port", "0", "-q"])
            .args(args)
            .current_dir(dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        // Read on a thread of its own, so a run that never prints cannot hang the test.
        let stderr = child.stderr.take().expect("piped");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Self { child, stderr: rx }
    }

    /// The address printed on standard error.
    fn url(&self) -> String {
        loop {
            let line = self.stderr.recv_timeout(PATIENCE).expect("the address within 60 s");
            if let Some(rest) = line.strip_prefix("live view at ") {
                let url = rest.split_whitespace().next().expect("an address");
                assert!(url.starts_with("ws://127.0.0.1:"), "{line}");
                return url.to_owned();
            }
        }
    }

    /// Its exit code, waited for at most [`PATIENCE`], and the rest of its standard error.
    fn exit(&mut self) -> (i32, String) {
        let start = Instant::now();
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("waitable") {
                break status;
            }
            assert!(start.elapsed() < PATIENCE, "guidebot run --live still running");
            std::thread::sleep(Duration::from_millis(20));
        };
        let rest: Vec<String> = self.stderr.try_iter().collect();
        (status.code().expect("exited normally"), rest.join("\n"))
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

/// A Foxglove WebSocket client connected to `url`, having checked the subprotocol it got.
fn connect(url: &str) -> WebSocket<MaybeTlsStream<TcpStream>> {
    let mut request = url.into_client_request().expect("a request");
    request.headers_mut().insert("Sec-WebSocket-Protocol", HeaderValue::from_static(SUBPROTOCOL));
    let (socket, response) = tungstenite::connect(request).expect("connects");
    assert_eq!(
        response.headers().get("Sec-WebSocket-Protocol").and_then(|v| v.to_str().ok()),
        Some(SUBPROTOCOL)
    );
    if let MaybeTlsStream::Plain(stream) = socket.get_ref() {
        stream.set_read_timeout(Some(PATIENCE)).expect("a read timeout");
    }
    socket
}

/// The channels advertised, by topic: each channel's advertisement as sent.
fn advertised(socket: &mut WebSocket<MaybeTlsStream<TcpStream>>) -> BTreeMap<String, Value> {
    let mut channels = BTreeMap::new();
    // The server sends its info, then its channels in one advertisement or a few.
    while !channels.contains_key("/nav/state") || !channels.contains_key("/pose/true") {
        let message = socket.read().expect("a message");
        let Message::Text(text) = message else { continue };
        let value: Value = serde_json::from_str(&text).expect("JSON");
        if value["op"] == "advertise" {
            for channel in value["channels"].as_array().expect("channels") {
                let topic = channel["topic"].as_str().expect("a topic").to_owned();
                channels.insert(topic, channel.clone());
            }
        }
    }
    channels
}

/// The messages of each topic of an MCAP log: log time and data.
fn logged(path: &Path) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let bytes = std::fs::read(path).expect("the log is there");
    let mut topics: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let message = message.expect("a message");
        let data = message.data.into_owned();
        topics.entry(message.channel.topic.clone()).or_default().push((message.log_time, data));
    }
    topics
}

#[test]
fn a_live_run_sends_a_subscriber_the_logs_poses_in_real_time() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 2 s of simulation at 4x real time: half a second, held back until the client subscribes.
    let mut live = Live::start(
        &["--set", "duration=2", "--speed", "4", "--wait", "--out", "run.mcap"],
        dir.path(),
    );
    let mut socket = connect(&live.url());
    let channels = advertised(&mut socket);
    let pose = &channels["/pose/true"];
    assert_eq!(pose["encoding"], "protobuf");
    assert_eq!(pose["schemaName"], "foxglove.PoseInFrame");
    assert_eq!(pose["schemaEncoding"], "protobuf");
    let subscribe = json!({
        "op": "subscribe",
        "subscriptions": [{"id": 7, "channelId": pose["id"]}],
    });
    socket.send(Message::text(subscribe.to_string())).expect("subscribes");

    // Message data frames until the server closes the connection at the end of the run.
    let mut poses: Vec<(u64, Vec<u8>, Instant)> = Vec::new();
    loop {
        match socket.read() {
            Ok(Message::Binary(frame)) => {
                // Opcode 0x01 (message data), subscription id (u32), log time (u64), payload.
                assert_eq!(frame[0], 0x01, "opcode");
                let id = u32::from_le_bytes(frame[1..5].try_into().expect("4 bytes"));
                assert_eq!(id, 7);
                let ns = u64::from_le_bytes(frame[5..13].try_into().expect("8 bytes"));
                poses.push((ns, frame[13..].to_vec(), Instant::now()));
            }
            Ok(Message::Close(_)) | Err(tungstenite::Error::ConnectionClosed) => break,
            Ok(_) => {}
            Err(e) => panic!("the connection failed before its close frame: {e}"),
        }
    }
    let (code, rest) = live.exit();
    assert_eq!(code, i32::from(exit_codes::OK), "{rest}");

    // Every pose decodes, in the world frame, with its simulation time.
    assert!(poses.len() > 10, "{} poses", poses.len());
    for (ns, data, _) in &poses {
        let message = PoseInFrame::decode(&data[..]).expect("a foxglove.PoseInFrame");
        assert_eq!(message.frame_id, "world");
        let stamp = message.timestamp.expect("a timestamp");
        assert_eq!(u64::from(stamp.sec()) * 1_000_000_000 + u64::from(stamp.nsec()), *ns);
        let position = message.pose.and_then(|p| p.position).expect("a position");
        assert!(position.x.is_finite() && position.y.is_finite());
    }
    // They are the log's, all of them: one code path for both.
    let log = logged(&dir.path().join("run.mcap"));
    let sent: Vec<(u64, Vec<u8>)> = poses.iter().map(|(ns, data, _)| (*ns, data.clone())).collect();
    assert_eq!(sent, log["/pose/true"]);
    let topics: Vec<&String> = log.keys().collect();
    let advertised: Vec<&String> = channels.keys().collect();
    assert!(topics.iter().all(|t| advertised.contains(t)), "{topics:?} vs {advertised:?}");
    // At 4x real time: the 2 s of simulation arrive over about half a second, not at once.
    let (first, last) = (&poses[0], &poses[poses.len() - 1]);
    let simulated = Duration::from_nanos(last.0 - first.0);
    let took = last.2 - first.2;
    assert!(took >= simulated / 4 * 8 / 10, "{took:?} for {simulated:?} simulated");
}

#[test]
fn a_viewer_that_joins_late_is_sent_the_world() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The run starts at once; the client subscribes while it goes.
    let live = Live::start(&["--set", "duration=3", "--speed", "2"], dir.path());
    let mut socket = connect(&live.url());
    let channels = advertised(&mut socket);
    // Well after the first tick, which has the world, has gone out (the run takes 1.5 s).
    std::thread::sleep(Duration::from_millis(400));
    let subscribe = json!({
        "op": "subscribe",
        "subscriptions": [{"id": 1, "channelId": channels["/scene"]["id"]}],
    });
    socket.send(Message::text(subscribe.to_string())).expect("subscribes");
    let frame = loop {
        match socket.read().expect("the world before the run ends") {
            Message::Binary(frame) => break frame,
            _ => continue,
        }
    };
    let ns = u64::from_le_bytes(frame[5..13].try_into().expect("8 bytes"));
    assert!(ns > 0, "the world again, later than the first tick");
    let update = foxglove::messages::SceneUpdate::decode(&frame[13..]).expect("a SceneUpdate");
    assert!(update.entities.iter().any(|e| !e.cubes.is_empty()), "{update:?}");
}

#[cfg(target_os = "linux")]
#[test]
fn ctrl_c_stops_a_live_run_and_closes_the_connection() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut live = Live::start(&["--wait", "--out", "run.mcap"], dir.path());
    let mut socket = connect(&live.url());
    advertised(&mut socket);
    let sent = Command::new("kill")
        .args(["-INT", &live.child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let (code, rest) = live.exit();
    assert_eq!(code, i32::from(exit_codes::INTERRUPTED), "{rest}");
    assert!(rest.contains("interrupted"), "{rest}");
    assert!(!dir.path().join("run.mcap").exists());
    // The server said goodbye before the process ended.
    let closed = loop {
        match socket.read() {
            Ok(Message::Close(_)) | Err(tungstenite::Error::ConnectionClosed) => break true,
            Ok(_) => continue,
            Err(_) => break false,
        }
    };
    assert!(closed, "no close frame");
}

#[test]
fn a_port_in_use_and_live_flags_without_live_are_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port");
    let port = taken.local_addr().expect("bound").port().to_string();
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_guidebot"))
            .args(["run", "table2-test5", "-q"])
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("the binary runs")
    };
    let in_use = run(&["--live", "--port", &port, "--out", "run.mcap"]);
    let stderr = String::from_utf8_lossy(&in_use.stderr);
    assert_eq!(in_use.status.code(), Some(i32::from(exit_codes::BAD_INPUT)), "{stderr}");
    assert!(stderr.contains(&format!("127.0.0.1:{port}")) && stderr.contains("in use"), "{stderr}");
    assert!(!dir.path().join("run.mcap").exists());
    for args in [
        &["--live", "--port", "65536"][..],
        &["--live", "--host", "localhost:1"],
        &["--live", "--speed", "0"],
        &["--speed", "2"],
        &["--port", "9000"],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(i32::from(exit_codes::BAD_INPUT)), "{args:?}");
    }
}

//! The kiosk's API against a running server on an ephemeral port, the robot simulated at
//! 20 times real time: trips, stops, the one-trip rule, bad requests and the state stream.

mod common;

use std::time::Duration;

use common::{SPEED, distance_to, get, museum, number, post, request, request_as, status_until};
use futures_util::StreamExt;
use serde_json::Value;

/// Long enough for any test trip at 20x on a slow machine; the tests' own checks use the
/// robot's clock.
const PATIENCE: Duration = Duration::from_secs(90);

fn destination<'a>(venue: &'a Value, id: &str) -> &'a Value {
    venue["destinations"]
        .as_array()
        .expect("destinations")
        .iter()
        .find(|d| d["id"] == id)
        .unwrap_or_else(|| panic!("no {id} in {venue}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_trip_moves_and_arrives_at_the_right_place_in_time() {
    let server = museum().await;
    let addr = server.local_addr();
    let venue = get(addr, "/api/venue").await;
    assert_eq!(venue["speed"], SPEED);
    let harbour = destination(&venue, "harbour");
    let home = get(addr, "/api/status").await;
    assert_eq!((home["phase"].as_str(), home["at"].as_str()), (Some("ready"), Some("home")));

    let started = post(addr, "/api/goto", r#"{"id": "harbour"}"#).await;
    assert_eq!(started.status, 200, "{started:?}");
    let started = started.json();
    assert_eq!(
        (started["phase"].as_str(), started["destination"].as_str()),
        (Some("going"), Some("harbour"))
    );
    let t0 = number(&started, "time");
    let route = started["route"].as_array().expect("a route").clone();
    assert_eq!(route.last(), Some(&harbour["position"]));

    let mut moved = false;
    // Progress may dip a little (the robot swerves round someone) but never far below the best
    // it showed.
    let mut best: f64 = 0.0;
    let end = status_until(addr, PATIENCE, |s| {
        if s["phase"] == "going" {
            moved |= distance_to(s, &Value::from(vec![1.5, 3.0])) > 0.5;
            let p = number(s, "progress");
            assert!(p >= best - 0.05, "progress went back: {p} after {best}: {s}");
            best = best.max(p);
            assert!(
                s["message"].as_str().is_some_and(
                    |m| m.starts_with("Going to Harbour at Dusk") || m.starts_with("Someone")
                ),
                "{s}"
            );
        }
        s["phase"] != "going"
    })
    .await;
    assert!(moved, "the status never showed the robot moving");
    assert_eq!(end["phase"], "arrived", "{end}");
    assert_eq!(end["at"], "harbour");
    assert_eq!(end["message"], "Arrived at Harbour at Dusk");
    let off = distance_to(&end, &harbour["position"]);
    assert!(off <= number(&venue, "arrival_tolerance"), "{off} m from the harbour");
    // The expected time: the route at the navigator's cruise speed (0.35 m/s), twice over,
    // plus the compass calibration and the approach.
    let mut length = 0.0;
    let mut last = [1.5, 3.0];
    for p in &route {
        let p = [p[0].as_f64().expect("x"), p[1].as_f64().expect("y")];
        length += (p[0] - last[0]).hypot(p[1] - last[1]);
        last = p;
    }
    let took = number(&end, "time") - t0;
    assert!(took < 2.0 * length / 0.35 + 10.0, "{took:.1} s of robot time for {length:.1} m");
    assert_eq!(end["contacts"], 0);
    server.shutdown().await.expect("shuts down");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stop_halts_the_robot_within_a_second() {
    let server = museum().await;
    let addr = server.local_addr();
    // The café: the longest trip from home (about 18 m, seconds of real time at 20x), so the
    // stop lands while it is under way.
    assert_eq!(post(addr, "/api/goto", r#"{"id": "cafe"}"#).await.status, 200);
    status_until(addr, PATIENCE, |s| number(s, "speed") > 0.15).await;
    let stopped = post(addr, "/api/stop", "").await;
    assert_eq!(stopped.status, 200);
    let stopped = stopped.json();
    assert_eq!(
        (stopped["phase"].as_str(), stopped["message"].as_str()),
        (Some("stopped"), Some("Stopped — choose where to go"))
    );
    let t = number(&stopped, "time");
    let a = status_until(addr, PATIENCE, |s| number(s, "time") >= t + 1.0).await;
    assert!(number(&a, "speed").abs() < 0.01, "still moving a second after the stop: {a}");
    let b = status_until(addr, PATIENCE, |s| number(s, "time") >= t + 3.0).await;
    let drift = (number(&a, "x") - number(&b, "x")).hypot(number(&a, "y") - number(&b, "y"));
    assert!(drift < 0.01, "moved {drift} m after halting");
    assert_eq!(b["phase"], "stopped");
    server.shutdown().await.expect("shuts down");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_requests_get_json_errors_and_the_server_goes_on() {
    let server = museum().await;
    let addr = server.local_addr();
    let cases: [(&str, &str, &[u8], u16, &str); 10] = [
        (
            "POST",
            "/api/goto",
            br#"{"id": "atlantis"}"#,
            404,
            "no destination `atlantis`; the destinations are: ammonite, orrery",
        ),
        ("POST", "/api/goto", b"{\"id\": ", 400, "the body must be JSON"),
        ("POST", "/api/goto", b"{}", 400, "missing field `id`"),
        ("POST", "/api/goto", br#"{"id": 7}"#, 400, "invalid type"),
        ("POST", "/api/goto", br#"{"id": "map", "speed": 9}"#, 400, "unknown field `speed`"),
        ("GET", "/api/goto", b"", 405, "another method"),
        ("GET", "/api/teleport", b"", 404, "no such page"),
        ("GET", "/api/images/atlantis", b"", 404, "no destination with that id"),
        // Not UTF-8 once decoded.
        ("GET", "/api/images/%FF", b"", 400, "Invalid URL"),
        // Not a WebSocket handshake.
        ("GET", "/api/stream", b"", 400, "upgrade"),
    ];
    for (method, path, body, status, message) in cases {
        let response = request(addr, method, path, body).await;
        assert_eq!(response.status, status, "{method} {path}: {response:?}");
        let error = response.error();
        assert!(error.contains(message), "{method} {path}: {error}");
    }
    // A POST that is not JSON by its Content-Type (as another site's page could send without
    // asking) is refused, and the robot stays where it is.
    for (path, content_type, body) in [
        ("/api/goto", Some("text/plain"), &br#"{"id": "cafe"}"#[..]),
        ("/api/goto", None, br#"{"id": "cafe"}"#),
        ("/api/home", Some("application/x-www-form-urlencoded"), b""),
        ("/api/home", None, b""),
        ("/api/stop", Some("text/plain;charset=UTF-8"), b""),
    ] {
        let response = request_as(addr, "POST", path, content_type, body).await;
        assert_eq!(response.status, 415, "{path} as {content_type:?}: {response:?}");
        assert!(response.error().contains("Content-Type: application/json"), "{response:?}");
    }
    assert_eq!(get(addr, "/api/status").await["phase"], "ready");
    let with_charset =
        request_as(addr, "POST", "/api/stop", Some("Application/JSON; charset=utf-8"), b"").await;
    assert_eq!(with_charset.status, 200, "{with_charset:?}");
    let huge = format!(r#"{{"id": "{}"}}"#, "x".repeat(10_000));
    let response = post(addr, "/api/goto", &huge).await;
    assert_eq!(response.status, 413, "{response:?}");
    assert!(!response.error().is_empty());
    let image = request(addr, "GET", "/api/images/harbour", b"").await;
    assert_eq!((image.status, image.content_type.as_str()), (200, "image/svg+xml"));
    let page = request(addr, "GET", "/", b"").await;
    assert!(page.status == 200 && String::from_utf8_lossy(&page.body).contains("id=\"stop\""));

    // Two gotos at once: one trip starts, the other is refused with a clear message.
    let (a, b) = tokio::join!(
        post(addr, "/api/goto", r#"{"id": "cafe"}"#),
        post(addr, "/api/goto", r#"{"id": "orrery"}"#)
    );
    let mut codes = [a.status, b.status];
    codes.sort_unstable();
    assert_eq!(codes, [200, 409], "{a:?} {b:?}");
    let refused = if a.status == 409 { &a } else { &b };
    assert!(refused.error().contains("one trip at a time: press Stop first"), "{refused:?}");
    let home = post(addr, "/api/home", "").await;
    assert_eq!(home.status, 409, "{home:?}");
    assert!(home.error().starts_with("the robot is on its way to "));
    // After a stop, home is accepted.
    assert_eq!(post(addr, "/api/stop", "").await.status, 200);
    let home = post(addr, "/api/home", "").await;
    assert_eq!(home.status, 200, "{home:?}");
    assert_eq!(home.json()["destination"], "home");
    server.shutdown().await.expect("shuts down");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_stream_sends_the_robots_state() {
    let server = museum().await;
    let addr = server.local_addr();
    assert_eq!(post(addr, "/api/goto", r#"{"id": "ammonite"}"#).await.status, 200);
    let (mut socket, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/api/stream"))
        .await
        .expect("connects");
    let mut times = Vec::new();
    while times.len() < 10 {
        let message = tokio::time::timeout(Duration::from_secs(10), socket.next())
            .await
            .expect("a message within 10 s")
            .expect("the stream goes on")
            .expect("a good message");
        let text = message.into_text().expect("text");
        let state: Value = serde_json::from_str(&text).expect("JSON");
        for key in ["phase", "message", "x", "y", "heading", "people", "route", "path"] {
            assert!(!state[key].is_null(), "no {key} in {state}");
        }
        assert_eq!(state["people"].as_array().map(Vec::len), Some(3));
        if state["phase"] == "going" {
            assert!(state["progress"].is_number() && state["eta"].is_number(), "{state}");
            let eta = state["eta_text"].as_str().unwrap_or_default();
            assert!(eta == "Nearly there." || eta.starts_with("About "), "{state}");
            if number(&state, "speed") > 0.05 {
                assert!(!state["behavior"].is_null(), "{state}");
            }
        }
        times.push(number(&state, "time"));
    }
    assert!(times.windows(2).all(|w| w[1] >= w[0]), "{times:?}");
    assert!(times[9] > times[0], "{times:?}");
    // The stream ends with a close when the server stops.
    server.shutdown().await.expect("shuts down");
    // A stream that drops without a close frame is not closed properly.
    let end = tokio::time::timeout(Duration::from_secs(5), async {
        while let Some(Ok(message)) = socket.next().await {
            if message.is_close() {
                return true;
            }
        }
        false
    })
    .await;
    assert_eq!(end, Ok(true), "a close frame within 5 s of the shutdown");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_place_that_cannot_be_reached_is_never_arrived_at() {
    let server = common::vault_at(std::net::SocketAddr::from(([127, 0, 0, 1], 0))).await;
    let addr = server.local_addr();
    let venue = get(addr, "/api/venue").await;
    let vault = destination(&venue, "vault");
    assert_eq!(post(addr, "/api/goto", r#"{"id": "vault"}"#).await.status, 200);
    let end = status_until(addr, PATIENCE, |s| s["phase"] != "going").await;
    assert!(end["phase"] == "blocked" || end["phase"] == "timed-out", "{end}");
    assert_eq!((end["failed"].as_bool(), end["at"].as_str()), (Some(true), None));
    assert!(
        end["message"].as_str().is_some_and(|m| m.starts_with("Cannot get to The Locked Vault")),
        "{end}"
    );
    assert!(distance_to(&end, &vault["position"]) > number(&venue, "arrival_tolerance"));
    // Home is offered, and taken.
    let home = post(addr, "/api/home", "").await;
    assert_eq!(home.status, 200, "{home:?}");
    let back = status_until(addr, PATIENCE, |s| s["phase"] != "going").await;
    assert_eq!(
        (back["phase"].as_str(), back["at"].as_str()),
        (Some("arrived"), Some("home")),
        "{back}"
    );
    assert_eq!(back["message"], "Back at the door");
    server.shutdown().await.expect("shuts down");
}

/// A robot that tells when it is dropped, and panics on its first advance after a route when
/// asked to; the rest is the simulated robot's.
struct Watched {
    inner: guidebot_kiosk::SimRobot,
    dropped: std::sync::mpsc::Sender<()>,
    panics: bool,
    driving: bool,
}

impl Drop for Watched {
    fn drop(&mut self) {
        let _ = self.dropped.send(());
    }
}

impl guidebot_kiosk::Robot for Watched {
    fn drive(&mut self, route: &[[f32; 2]]) -> Result<(), guidebot_kiosk::RobotError> {
        self.driving = true;
        self.inner.drive(route)
    }

    fn stop(&mut self) {
        self.inner.stop();
    }

    fn advance(&mut self, dt: f64) {
        assert!(!(self.panics && self.driving), "the motor controller stopped answering");
        self.inner.advance(dt);
    }

    fn report(&self) -> guidebot_kiosk::Report {
        self.inner.report()
    }
}

/// The museum with a watched robot, on an ephemeral port; the receiver hears of its drop.
async fn watched_museum(panics: bool) -> (guidebot_kiosk::Server, std::sync::mpsc::Receiver<()>) {
    use std::sync::Arc;
    let venue = Arc::new(guidebot_kiosk::Venue::builtin("museum").expect("the museum"));
    let (dropped, heard) = std::sync::mpsc::channel();
    let inner = guidebot_kiosk::SimRobot::new(&venue).expect("simulates");
    let robot = Watched { inner, dropped, panics, driving: false };
    let guide = guidebot_kiosk::Guide::new(venue, Box::new(robot), SPEED);
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], 0));
    (guidebot_kiosk::Server::bind(addr, guide).await.expect("binds"), heard)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_that_panics_ends_the_trip_and_the_page_is_told() {
    let (server, _) = watched_museum(true).await;
    let addr = server.local_addr();
    let (mut socket, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/api/stream"))
        .await
        .expect("connects");
    assert_eq!(post(addr, "/api/goto", r#"{"id": "cafe"}"#).await.status, 200);
    // The stream says so (the robot's thread lives on and publishes it).
    let told = tokio::time::timeout(PATIENCE, async {
        while let Some(Ok(message)) = socket.next().await {
            let Ok(text) = message.into_text() else { continue };
            let state: Value = serde_json::from_str(&text).expect("JSON");
            if state["phase"] == "fault" {
                return state;
            }
            assert!(state["phase"] == "going" || state["phase"] == "ready", "{state}");
        }
        panic!("the stream ended before the fault");
    })
    .await
    .expect("the fault within the patience");
    assert_eq!(told["failed"], true);
    assert_eq!(
        told["message"],
        "Cannot get to The Café: the robot is out of order (the motor controller stopped answering)"
    );
    let status = get(addr, "/api/status").await;
    assert_eq!(status["phase"], "fault", "{status}");
    let again = post(addr, "/api/home", "").await;
    assert_eq!(again.status, 503, "{again:?}");
    assert!(again.error().contains("out of order"), "{again:?}");
    server.shutdown().await.expect("shuts down");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dropped_server_stops_its_robot_and_lets_go_of_it() {
    let (server, heard) = watched_museum(false).await;
    let addr = server.local_addr();
    assert_eq!(post(addr, "/api/goto", r#"{"id": "cafe"}"#).await.status, 200);
    drop(server);
    // The robot's thread ends, the server closes, and the guide with its robot is dropped.
    let dropped =
        tokio::task::spawn_blocking(move || heard.recv_timeout(PATIENCE)).await.expect("joins");
    assert_eq!(dropped, Ok(()), "the robot was never dropped");
    assert!(tokio::net::TcpStream::connect(addr).await.is_err(), "still listening");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_never_finishes_its_request_does_not_hold_up_the_shutdown() {
    use tokio::io::AsyncWriteExt;
    let server = museum().await;
    let addr = server.local_addr();
    let mut slow = tokio::net::TcpStream::connect(addr).await.expect("connects");
    slow.write_all(b"POST /api/goto HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n\r\n{")
        .await
        .expect("half a request");
    tokio::time::sleep(Duration::from_millis(200)).await;
    // A hang guard only: the shutdown cuts the connection off after a few seconds.
    tokio::time::timeout(PATIENCE, server.shutdown())
        .await
        .expect("the shutdown ends")
        .expect("shuts down");
    drop(slow);
}

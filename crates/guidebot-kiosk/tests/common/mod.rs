//! What the server tests share: a kiosk on an ephemeral port, and a small HTTP client.

#![allow(dead_code, unreachable_pub)]

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use guidebot_kiosk::{Guide, Server, SimRobot, Venue};
use serde_json::Value;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// How much faster than real time the tests run the robot.
pub const SPEED: f64 = 20.0;

/// The built-in museum, served on `addr` (port 0: any free one).
pub async fn museum_at(addr: SocketAddr) -> Server {
    let venue = Arc::new(Venue::builtin("museum").expect("the museum reads"));
    let robot = SimRobot::new(&venue).expect("the museum simulates");
    Server::bind(addr, Guide::new(venue, Box::new(robot), SPEED)).await.expect("binds")
}

/// The built-in museum on an ephemeral port of the loopback interface.
pub async fn museum() -> Server {
    museum_at(SocketAddr::from(([127, 0, 0, 1], 0))).await
}

/// A response: its status code, media type and body.
#[derive(Debug)]
pub struct Response {
    pub status: u16,
    pub content_type: String,
    pub body: Vec<u8>,
}

impl Response {
    /// The body as JSON; panics with the body if it is not.
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }

    /// The `error` of a JSON error body.
    pub fn error(&self) -> String {
        assert_eq!(self.content_type, "application/json", "{self:?}");
        self.json()["error"].as_str().expect("an error message").to_owned()
    }
}

/// One HTTP/1.1 request with `Connection: close`, the body sent as it is, as JSON.
pub async fn request(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> Response {
    request_as(addr, method, path, Some("application/json"), body).await
}

/// One HTTP/1.1 request with `Connection: close` and this `Content-Type` (or none), the body
/// sent as it is.
pub async fn request_as(
    addr: SocketAddr,
    method: &str,
    path: &str,
    content_type: Option<&str>,
    body: &[u8],
) -> Response {
    let mut stream = TcpStream::connect(addr).await.expect("connects");
    let content_type = content_type.map(|t| format!("Content-Type: {t}\r\n")).unwrap_or_default();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\
         {content_type}Content-Length: {}\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).await.expect("sends");
    stream.write_all(body).await.expect("sends");
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).await.expect("reads");
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a header");
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let status = head.split(' ').nth(1).and_then(|s| s.parse().ok()).expect("a status");
    let content_type = head
        .lines()
        .find_map(|l| {
            let (name, value) = l.split_once(':')?;
            name.eq_ignore_ascii_case("content-type").then(|| value.trim().to_owned())
        })
        .unwrap_or_default();
    Response { status, content_type, body: raw[split + 4..].to_vec() }
}

/// `GET path`, as JSON.
pub async fn get(addr: SocketAddr, path: &str) -> Value {
    let response = request(addr, "GET", path, b"").await;
    assert_eq!(response.status, 200, "{response:?}");
    response.json()
}

/// `POST path` with a body.
pub async fn post(addr: SocketAddr, path: &str, body: &str) -> Response {
    request(addr, "POST", path, body.as_bytes()).await
}

/// Polls the status until `done` says so; panics after `timeout` of real time.
pub async fn status_until(
    addr: SocketAddr,
    timeout: Duration,
    mut done: impl FnMut(&Value) -> bool,
) -> Value {
    let start = Instant::now();
    loop {
        let status = get(addr, "/api/status").await;
        if done(&status) {
            return status;
        }
        assert!(start.elapsed() < timeout, "still not there after {timeout:?}: {status}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A number field of a JSON object.
pub fn number(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no number `{key}` in {v}"))
}

/// The distance from the robot of a status to a point, m.
pub fn distance_to(status: &Value, point: &Value) -> f64 {
    let (x, y) = (point[0].as_f64().expect("x"), point[1].as_f64().expect("y"));
    (number(status, "x") - x).hypot(number(status, "y") - y)
}

/// A hall whose one exhibit is shut in a locked room: no trip can get there.
pub const VAULT: &str = r#"
name = "The Vault"

[home]
name = "the door"
x = 1.0
y = 3.0

[[destinations]]
id = "vault"
name = "The Locked Vault"
description = "Nobody gets in."
position = [7.0, 3.0]

[world.hall]
min = [0.0, 0.0]
max = [10.0, 6.0]

[[obstacles]]
kind = "wall"
from = [6.0, 2.0]
to = [8.0, 2.0]

[[obstacles]]
kind = "wall"
from = [8.0, 2.0]
to = [8.0, 4.0]

[[obstacles]]
kind = "wall"
from = [8.0, 4.0]
to = [6.0, 4.0]

[[obstacles]]
kind = "wall"
from = [6.0, 4.0]
to = [6.0, 2.0]
"#;

/// The vault, served on `addr`.
pub async fn vault_at(addr: SocketAddr) -> Server {
    let venue = Arc::new(Venue::from_toml(VAULT, "vault.toml", None).expect("the vault reads"));
    let robot = SimRobot::new(&venue).expect("the vault simulates");
    Server::bind(addr, Guide::new(venue, Box::new(robot), SPEED)).await.expect("binds")
}

//! The HTTP and WebSocket server: the page, the JSON API and the state stream, with the robot
//! driven at real time (times the speed) on a thread of its own.

use std::io;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, PathRejection};
use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde::Deserialize;
use tokio::net::TcpListener;
use tokio::sync::watch;

use crate::guide::{Guide, GuideError};
use crate::page;
use crate::venue::Venue;

/// The state stream's period: 20 messages a second.
pub const STREAM_PERIOD: Duration = Duration::from_millis(50);
/// The most robot time one period advances, in real seconds: a robot that cannot keep up
/// (a slow machine, a high speed) slows down rather than jump.
const MOST_REAL_STEP: f64 = 0.2;
/// The largest request body, bytes.
const BODY_LIMIT: usize = 4096;
/// How long a shutdown waits for the connections to close, and then for the robot's thread.
const SHUTDOWN_PATIENCE: Duration = Duration::from_secs(3);

/// What the handlers and the driver share.
struct Shared {
    guide: Mutex<Guide>,
    /// The guide's venue, which never changes: read without the guide's lock.
    venue: Arc<Venue>,
    venue_json: String,
    /// The latest status, as JSON.
    status: watch::Sender<Arc<str>>,
    /// Raised to end the driver, the streams and the server.
    stopping: watch::Sender<bool>,
}

impl Shared {
    fn guide(&self) -> MutexGuard<'_, Guide> {
        // A panic while holding the lock leaves the guide as it was between two calls: usable.
        self.guide.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Ends the robot's loop, stops the robot and tells the streams and the server to end.
    fn stop_all(&self) {
        self.stopping.send_replace(true);
        self.guide().stop();
    }

    /// Whether [`stop_all`](Self::stop_all) was called.
    fn stopped(&self) -> bool {
        *self.stopping.borrow()
    }

    /// Sends the guide's status to every stream, and returns it.
    fn publish(&self, guide: &Guide) -> Arc<str> {
        let json: Arc<str> = match serde_json::to_string(&guide.status()) {
            Ok(json) => json.into(),
            Err(e) => error_json(&format!("internal: {e}")).into(),
        };
        self.status.send_replace(json.clone());
        json
    }
}

/// A running kiosk server. [`shutdown`](Server::shutdown) ends it and waits; dropping it ends
/// it too without waiting (the robot stopped, its thread told to end, the streams closed, the
/// server waiting a few seconds at most for its connections).
pub struct Server {
    addr: SocketAddr,
    shared: Arc<Shared>,
    /// `None` once shut down.
    serve: Option<tokio::task::JoinHandle<io::Result<()>>>,
    driver: Option<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Server").field("addr", &self.addr).finish_non_exhaustive()
    }
}

impl Server {
    /// Binds `addr` (port 0: any free port) and serves the guide's kiosk there; call within a
    /// Tokio runtime.
    pub async fn bind(addr: SocketAddr, guide: Guide) -> io::Result<Self> {
        let listener = TcpListener::bind(addr).await?;
        Self::start(listener, guide)
    }

    /// Serves the guide's kiosk on a bound listener; call within a Tokio runtime.
    pub fn start(listener: TcpListener, guide: Guide) -> io::Result<Self> {
        let addr = listener.local_addr()?;
        let venue_json = serde_json::to_string(&page::venue_json(guide.venue(), guide.speed()))
            .map_err(io::Error::other)?;
        let (status, _) = watch::channel(Arc::from(""));
        let (stopping, _) = watch::channel(false);
        let shared = Arc::new(Shared {
            venue: guide.venue().clone(),
            guide: Mutex::new(guide),
            venue_json,
            status,
            stopping,
        });
        shared.publish(&shared.guide());
        let driver = {
            let shared = shared.clone();
            std::thread::Builder::new().name("kiosk-robot".into()).spawn(move || drive(&shared))?
        };
        let app = router(shared.clone());
        let mut stopped = shared.stopping.subscribe();
        let serve = tokio::spawn(async move {
            axum::serve(listener, app)
                .with_graceful_shutdown(async move {
                    let _ = stopped.wait_for(|s| *s).await;
                })
                .await
        });
        Ok(Self { addr, shared, serve: Some(serve), driver: Some(driver) })
    }

    /// Where it listens.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Stops the robot, closes every stream and connection, and waits for the server to end:
    /// a connection still open after a few seconds (a client that never finishes its request)
    /// is waited for no longer (the listener is closed by then; it ends when its client goes
    /// or the runtime does).
    pub async fn shutdown(mut self) -> io::Result<()> {
        self.shared.stop_all();
        let served = match self.serve.take() {
            Some(mut serve) => match tokio::time::timeout(SHUTDOWN_PATIENCE, &mut serve).await {
                Ok(joined) => joined.map_err(io::Error::other)?,
                Err(_) => {
                    serve.abort();
                    let _ = serve.await;
                    Ok(())
                }
            },
            None => Ok(()),
        };
        if let Some(driver) = self.driver.take() {
            let joined = tokio::task::spawn_blocking(move || driver.join());
            tokio::time::timeout(SHUTDOWN_PATIENCE, joined)
                .await
                .map_err(|_| io::Error::other("the robot's thread did not end"))?
                .map_err(io::Error::other)?
                .map_err(|_| io::Error::other("the robot's thread panicked"))?;
        }
        served
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let Some(mut serve) = self.serve.take() else { return };
        self.shared.stop_all();
        // The server closes its connections gracefully, waiting for them a few seconds at most;
        // the robot's thread ends on its own.
        match tokio::runtime::Handle::try_current() {
            Ok(runtime) => {
                runtime.spawn(async move {
                    if tokio::time::timeout(SHUTDOWN_PATIENCE, &mut serve).await.is_err() {
                        serve.abort();
                    }
                });
            }
            Err(_) => serve.abort(),
        }
    }
}

/// The robot's loop: every stream period, the real time that passed times the speed.
fn drive(shared: &Shared) {
    let mut last = Instant::now();
    let mut next = last + STREAM_PERIOD;
    while !shared.stopped() {
        let now = Instant::now();
        if let Some(wait) = next.checked_duration_since(now) {
            std::thread::sleep(wait);
        }
        let now = Instant::now();
        let real = now.duration_since(last).as_secs_f64().min(MOST_REAL_STEP);
        last = now;
        next += STREAM_PERIOD;
        if next < now {
            next = now + STREAM_PERIOD;
        }
        let mut guide = shared.guide();
        let step = real * guide.speed();
        // In slices of at most 0.1 s of robot time, the lock let go between them, so a request
        // is not held up for a whole step at a high speed (the lock is not fair: a request may
        // still wait for more than one slice).
        let slices = (step / 0.1).ceil().max(1.0);
        for _ in 0..slices as u32 {
            guide.advance(step / slices);
            if shared.stopped() {
                break;
            }
            drop(guide);
            guide = shared.guide();
        }
        shared.publish(&guide);
    }
}

fn router(shared: Arc<Shared>) -> Router {
    Router::new()
        .route("/", get(|| async { html(page::INDEX_HTML) }))
        .route("/kiosk.css", get(|| async { asset("text/css; charset=utf-8", page::CSS) }))
        .route("/kiosk.js", get(|| async { asset("text/javascript; charset=utf-8", page::JS) }))
        .route("/api/venue", get(venue))
        .route("/api/status", get(status))
        .route("/api/goto", post(goto))
        .route("/api/stop", post(stop))
        .route("/api/home", post(home))
        .route("/api/images/{id}", get(image))
        .route("/api/stream", get(stream))
        .fallback(|| async { error(StatusCode::NOT_FOUND, "no such page or API call") })
        .method_not_allowed_fallback(|| async {
            error(StatusCode::METHOD_NOT_ALLOWED, "this API call takes another method")
        })
        .layer(DefaultBodyLimit::max(BODY_LIMIT))
        .with_state(shared)
}

fn html(body: &'static str) -> Response {
    asset("text/html; charset=utf-8", body)
}

fn asset(content_type: &'static str, body: &'static str) -> Response {
    ([(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "no-cache")], body)
        .into_response()
}

fn json(status: StatusCode, body: impl Into<String>) -> Response {
    let headers = [(header::CONTENT_TYPE, "application/json"), (header::CACHE_CONTROL, "no-store")];
    (status, headers, body.into()).into_response()
}

fn error_json(message: &str) -> String {
    serde_json::json!({ "error": message }).to_string()
}

/// An error response: `{"error": "..."}` with the status.
fn error(status: StatusCode, message: &str) -> Response {
    json(status, error_json(message))
}

async fn venue(State(shared): State<Arc<Shared>>) -> Response {
    json(StatusCode::OK, shared.venue_json.clone())
}

async fn status(State(shared): State<Arc<Shared>>) -> Response {
    let status = shared.guide().status();
    match serde_json::to_string(&status) {
        Ok(body) => json(StatusCode::OK, body),
        Err(e) => error(StatusCode::INTERNAL_SERVER_ERROR, &format!("internal: {e}")),
    }
}

/// `POST /api/goto`'s body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Goto {
    id: String,
}

/// A POST's body must be JSON, said so by its `Content-Type`: a page of another site can
/// send a plain-text or form POST without asking, but not a JSON one.
fn require_json(headers: &HeaderMap) -> Result<(), Response> {
    let json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|media| media.trim().eq_ignore_ascii_case("application/json"));
    if json {
        Ok(())
    } else {
        Err(error(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "a POST to the API takes JSON: send it with Content-Type: application/json",
        ))
    }
}

async fn goto(
    State(shared): State<Arc<Shared>>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Response {
    if let Err(response) = require_json(&headers) {
        return response;
    }
    let body = match body {
        Ok(body) => body,
        Err(rejection) => return error(rejection.status(), &rejection.body_text()),
    };
    let goto: Goto = match serde_json::from_slice(&body) {
        Ok(goto) => goto,
        Err(e) => {
            let message = format!(r#"the body must be JSON like {{"id": "a-destination"}}: {e}"#);
            return error(StatusCode::BAD_REQUEST, &message);
        }
    };
    trip(&shared, |guide| guide.go_to(&goto.id))
}

async fn home(State(shared): State<Arc<Shared>>, headers: HeaderMap) -> Response {
    if let Err(response) = require_json(&headers) {
        return response;
    }
    trip(&shared, Guide::go_home)
}

fn trip(shared: &Shared, start: impl FnOnce(&mut Guide) -> Result<(), GuideError>) -> Response {
    let mut guide = shared.guide();
    match start(&mut guide) {
        Ok(()) => json(StatusCode::OK, shared.publish(&guide).to_string()),
        Err(e) => {
            let status = match e {
                GuideError::UnknownDestination { .. } => StatusCode::NOT_FOUND,
                GuideError::Busy { .. } => StatusCode::CONFLICT,
                GuideError::Robot(_) => StatusCode::SERVICE_UNAVAILABLE,
            };
            error(status, &e.to_string())
        }
    }
}

async fn stop(State(shared): State<Arc<Shared>>, headers: HeaderMap) -> Response {
    if let Err(response) = require_json(&headers) {
        return response;
    }
    let mut guide = shared.guide();
    guide.stop();
    json(StatusCode::OK, shared.publish(&guide).to_string())
}

async fn image(
    State(shared): State<Arc<Shared>>,
    id: Result<Path<String>, PathRejection>,
) -> Response {
    let Path(id) = match id {
        Ok(id) => id,
        Err(rejection) => return error(rejection.status(), &rejection.body_text()),
    };
    let image = shared.venue.destination(&id).and_then(|(_, d)| d.image.clone());
    match image {
        Some(image) => {
            let headers = [
                (header::CONTENT_TYPE, image.content_type),
                (header::CACHE_CONTROL, "max-age=3600"),
                // An SVG is shown as a picture, never run as a page.
                (header::CONTENT_SECURITY_POLICY, "default-src 'none'; style-src 'unsafe-inline'"),
            ];
            (headers, Bytes::from_owner(image.bytes)).into_response()
        }
        None => error(StatusCode::NOT_FOUND, "no destination with that id has an image"),
    }
}

async fn stream(
    State(shared): State<Arc<Shared>>,
    upgrade: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Response {
    match upgrade {
        Ok(upgrade) => upgrade.on_upgrade(move |socket| send_states(socket, shared)),
        Err(rejection) => error(rejection.status(), &rejection.body_text()),
    }
}

/// Sends each new status until the page goes or the server stops.
async fn send_states(mut socket: WebSocket, shared: Arc<Shared>) {
    let mut states = shared.status.subscribe();
    let mut stopping = shared.stopping.subscribe();
    states.mark_changed();
    loop {
        tokio::select! {
            changed = states.changed() => {
                if changed.is_err() {
                    break;
                }
                let json = states.borrow_and_update().clone();
                if socket.send(Message::Text(json.as_ref().into())).await.is_err() {
                    return;
                }
            }
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Close(_)) | Err(_)) | None => return,
                Some(Ok(_)) => {}
            },
            _ = stopping.changed() => break,
        }
    }
    let _ = socket.send(Message::Close(None)).await;
}

/// Serves the guide's kiosk at `addr` on a runtime of its own until `stop` says so (polled ten
/// times a second); `ready` is told the address once it listens.
pub fn serve_until(
    addr: SocketAddr,
    guide: Guide,
    ready: impl FnOnce(SocketAddr),
    stop: impl Fn() -> bool,
) -> io::Result<()> {
    let runtime =
        tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?;
    runtime.block_on(async {
        let server = Server::bind(addr, guide).await?;
        ready(server.local_addr());
        while !stop() {
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        server.shutdown().await
    })
}

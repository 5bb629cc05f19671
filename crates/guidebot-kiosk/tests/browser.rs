//! The kiosk in a real browser: headless Chromium, driven over WebDriver by chromedriver, opens
//! the page, sends the robot to a destination by touch (a click) and by keyboard, waits for the
//! page to say it arrived, checks the description shown, stops a trip with Escape, sees the
//! page reconnect after the server restarts, and a place that cannot be reached said so, with
//! home offered. Screenshots go to the target folder's `tmp/kiosk`.
//!
//! Where chromedriver or Chromium is missing the test prints a `SKIPPED:` line and passes
//! (`.ci/run` installs Debian's `chromium` and `chromium-driver`).

#![cfg(unix)]

mod common;

use std::net::{SocketAddr, TcpListener};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::{Client, ClientBuilder, Locator};
use guidebot_kiosk::Venue;
use hyper_util::client::legacy::connect::HttpConnector;
use serde_json::json;

/// Real time allowed for the page to get somewhere; the robot runs at 20x.
const PATIENCE: Duration = Duration::from_secs(90);

/// chromedriver and the Chromium it starts, killed when the test ends however it ends:
/// chromedriver runs in a process group of its own, which its browser's processes join, and
/// the whole group is killed.
struct Driver(Child);

impl Drop for Driver {
    fn drop(&mut self) {
        // The group's id is chromedriver's pid (`process_group(0)`).
        let group = format!("-{}", self.0.id());
        let _ = Command::new("kill")
            .args(["-KILL", "--", &group])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The WebDriver session, closed when the test ends however it ends (Chromium's window goes
/// before chromedriver is killed). Dropped on a multi-threaded runtime, within a few seconds.
struct Session(Option<Client>);

impl std::ops::Deref for Session {
    type Target = Client;

    fn deref(&self) -> &Client {
        self.0.as_ref().expect("a session until dropped")
    }
}

impl Session {
    /// Ends the session; a failure to is the test's.
    async fn close(mut self) {
        let client = self.0.take().expect("a session");
        client.close().await.expect("the browser closes");
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        let Some(client) = self.0.take() else { return };
        let Ok(handle) = tokio::runtime::Handle::try_current() else { return };
        if handle.runtime_flavor() != tokio::runtime::RuntimeFlavor::MultiThread {
            return;
        }
        tokio::task::block_in_place(|| {
            handle.block_on(async {
                let _ = tokio::time::timeout(Duration::from_secs(5), client.close()).await;
            });
        });
    }
}

/// The first of these files that exists.
fn find(candidates: &[&str]) -> Option<PathBuf> {
    candidates.iter().map(PathBuf::from).find(|p| p.is_file())
}

fn free_port() -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").expect("a free port");
    listener.local_addr().expect("an address").port()
}

async fn start_browser(driver: &Path, chromium: &Path) -> (Driver, Session) {
    let port = free_port();
    let child = Command::new(driver)
        .arg(format!("--port={port}"))
        .process_group(0)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromedriver starts");
    let driver = Driver(child);
    let capabilities = json!({
        "browserName": "chrome",
        "goog:chromeOptions": {
            "binary": chromium,
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,800", "--hide-scrollbars", "--force-device-scale-factor=1"],
        },
    });
    let capabilities = match capabilities {
        serde_json::Value::Object(map) => map,
        _ => unreachable!("an object"),
    };
    let start = Instant::now();
    loop {
        let mut builder = ClientBuilder::new(HttpConnector::new());
        builder.capabilities(capabilities.clone());
        match builder.connect(&format!("http://127.0.0.1:{port}")).await {
            Ok(client) => return (driver, Session(Some(client))),
            Err(e) if start.elapsed() < Duration::from_secs(20) => {
                let _ = e;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(e) => panic!("no WebDriver session: {e}"),
        }
    }
}

/// The text of an element.
async fn text(client: &Client, id: &str) -> String {
    client.find(Locator::Id(id)).await.expect("there").text().await.expect("text")
}

/// Waits until `check` holds of the element's text.
async fn text_until(client: &Client, id: &str, check: impl Fn(&str) -> bool) -> String {
    let start = Instant::now();
    loop {
        let now = text(client, id).await;
        if check(&now) {
            return now;
        }
        assert!(start.elapsed() < PATIENCE, "#{id} still says {now:?}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn displayed(client: &Client, id: &str) -> bool {
    client.find(Locator::Id(id)).await.expect("there").is_displayed().await.expect("shown or not")
}

async fn displayed_until(client: &Client, id: &str, wanted: bool) {
    let start = Instant::now();
    while displayed(client, id).await != wanted {
        assert!(
            start.elapsed() < PATIENCE,
            "#{id} never became {}",
            if wanted { "shown" } else { "hidden" }
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// How many of the page's trip buttons (one per destination, and home) there are and how
/// many are enabled.
async fn trip_buttons(client: &Client) -> (u64, u64) {
    let counts = client
        .execute(
            "const b = [...document.querySelectorAll('.destination, #choose-home')];\
             return [b.length, b.filter((x) => !x.disabled).length];",
            vec![],
        )
        .await
        .expect("runs");
    let count = |i: usize| counts[i].as_u64().expect("a count");
    (count(0), count(1))
}

async fn screenshot(client: &Client, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("kiosk");
    std::fs::create_dir_all(&dir).expect("a folder for screenshots");
    let path = dir.join(name);
    std::fs::write(&path, client.screenshot().await.expect("a screenshot")).expect("written");
    println!("screenshot: {}", path.display());
    path
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_visitor_is_taken_to_the_harbour_painting() {
    let driver = find(&["/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver"]);
    let chromium =
        find(&["/usr/bin/chromium", "/usr/lib/chromium/chromium", "/usr/bin/chromium-browser"]);
    let (Some(driver), Some(chromium)) = (driver, chromium) else {
        println!(
            "SKIPPED: browser test: chromedriver or chromium not found (apt-get install chromium chromium-driver)"
        );
        return;
    };
    let venue = Venue::builtin("museum").expect("the museum");
    let (_, harbour) = venue.destination("harbour").expect("the harbour");
    let server = common::museum().await;
    let addr = server.local_addr();
    let (_driver, client) = start_browser(&driver, &chromium).await;
    client.goto(&format!("http://{addr}/")).await.expect("the page loads");

    // Touch: the harbour's button, then the page follows the trip to its end.
    let button = client
        .wait()
        .at_most(PATIENCE)
        .for_element(Locator::Css(".destination[data-id='harbour']"))
        .await
        .expect("the harbour's button");
    assert_eq!(text(&client, "venue-name").await, "The Little Museum");
    text_until(&client, "status", |s| s.starts_with("Ready at the entrance")).await;
    button.click().await.expect("clicks");
    let on_the_way =
        |s: &str| s.starts_with("Going to Harbour at Dusk") || s.starts_with("Someone");
    text_until(&client, "status", on_the_way).await;
    assert!(displayed(&client, "going").await && displayed(&client, "stop").await);
    assert_eq!(text(&client, "going-name").await, harbour.name);
    let eta = text(&client, "going-eta").await;
    assert!(
        eta.is_empty()
            || eta.starts_with("About ")
            || eta == "Nearly there."
            || eta.starts_with("Someone"),
        "{eta:?}"
    );
    screenshot(&client, "going.png").await;
    let arrived =
        text_until(&client, "status", |s| !s.starts_with("Going") && !s.starts_with("Someone"))
            .await;
    assert_eq!(arrived, "Arrived at Harbour at Dusk");
    assert!(displayed(&client, "arrival").await);
    assert_eq!(text(&client, "arrival-name").await, harbour.name);
    assert_eq!(text(&client, "arrival-description").await, harbour.description);
    // The picture loaded, and the robot really is there (the page shows only what the server says).
    let loaded = client
        .execute("const i = document.getElementById('arrival-image'); return i.complete && i.naturalWidth > 0;", vec![])
        .await
        .expect("runs");
    assert_eq!(loaded, json!(true));
    let status = common::get(addr, "/api/status").await;
    assert!(
        common::distance_to(&status, &json!(harbour.position))
            <= f64::from(venue.arrival_tolerance)
    );
    screenshot(&client, "arrived.png").await;

    // Keyboard: Enter on "Next" takes the robot on to the runner (a short trip, which may end
    // before the page is looked at again).
    let next = client.find(Locator::Id("next")).await.expect("a next button");
    assert_eq!(next.text().await.expect("text"), "Next: The Bronze Runner");
    next.send_keys("\u{E007}").await.expect("Enter");
    let arrived = text_until(&client, "status", |s| {
        !s.starts_with("Going") && !s.starts_with("Someone") && s != "Arrived at Harbour at Dusk"
    })
    .await;
    assert_eq!(arrived, "Arrived at The Bronze Runner");
    // Then "Another place" and Enter on the café's button: the longest trip from the runner,
    // seconds of real time, which Escape stops before anything else is asked of the browser.
    let another = client.find(Locator::Id("another")).await.expect("another place");
    another.send_keys("\u{E007}").await.expect("Enter");
    displayed_until(&client, "choose", true).await;
    let cafe =
        client.find(Locator::Css(".destination[data-id='cafe']")).await.expect("the café's button");
    cafe.send_keys("\u{E007}").await.expect("Enter");
    text_until(&client, "status", |s| {
        s.starts_with("Going to The Café") || s.starts_with("Someone")
    })
    .await;
    client.active_element().await.expect("focus").send_keys("\u{E00C}").await.expect("Escape");
    text_until(&client, "status", |s| s.starts_with("Stopped")).await;
    assert!(displayed(&client, "choose").await && displayed(&client, "choose-home").await);
    screenshot(&client, "stopped.png").await;

    // The server restarts: the page says the connection is lost, with the trip buttons off,
    // then picks the new one up.
    server.shutdown().await.expect("shuts down");
    displayed_until(&client, "connection", true).await;
    text_until(&client, "status", |s| s == "Connection to the robot lost — reconnecting…").await;
    assert_eq!(trip_buttons(&client).await, (8, 0), "every trip button is off");
    let server = common::museum_at(SocketAddr::from(([127, 0, 0, 1], addr.port()))).await;
    displayed_until(&client, "connection", false).await;
    text_until(&client, "status", |s| s.starts_with("Ready at the entrance")).await;
    assert_eq!(trip_buttons(&client).await, (8, 8), "every trip button is on again");

    // Another venue behind the same address, whose one place cannot be reached: the page takes
    // up the new venue, says the robot could not get there and offers home.
    server.shutdown().await.expect("shuts down");
    displayed_until(&client, "connection", true).await;
    let server = common::vault_at(SocketAddr::from(([127, 0, 0, 1], addr.port()))).await;
    text_until(&client, "venue-name", |s| s == "The Vault").await;
    let vault = client
        .wait()
        .at_most(PATIENCE)
        .for_element(Locator::Css(".destination[data-id='vault']"))
        .await
        .expect("the vault's button");
    vault.click().await.expect("clicks");
    let failed = text_until(&client, "status", |s| s.starts_with("Cannot get to")).await;
    assert!(failed.starts_with("Cannot get to The Locked Vault"), "{failed}");
    assert!(displayed(&client, "failure").await && !displayed(&client, "arrival").await);
    assert_eq!(text(&client, "failure-message").await, failed);
    assert!(displayed(&client, "failure-home").await);
    screenshot(&client, "failed.png").await;
    client.find(Locator::Id("failure-home")).await.expect("home").click().await.expect("clicks");
    // The trip home may be over before the page is looked at again: going or back.
    text_until(&client, "status", |s| {
        s.starts_with("Going back to the door") || s == "Back at the door"
    })
    .await;
    client.close().await;
    server.shutdown().await.expect("shuts down");
}

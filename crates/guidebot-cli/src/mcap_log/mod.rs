//! A run's Foxglove topics, built through Foxglove's SDK with its well-known schemas, and sent
//! to the SDK's sinks: the MCAP log (`--out`), the live view's WebSocket server (`--live`,
//! [`crate::live`]), or both. Every message is encoded once and goes to every sink through the
//! same channels, so the live view shows what the log holds. The layout is specified in the
//! crate's `LOG_FORMAT.md`.
//!
//! Every time is simulation time (`log_time`, `publish_time` and each message's own
//! `timestamp`), so the same scenario and seed give a byte-identical file.

mod convert;
mod nav_state;
mod proto;
mod rays;
mod scene;

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::messages::log::Level;
use foxglove::messages::{FrameTransform, LaserScan, Log, PoseInFrame, SceneUpdate, Timestamp};
use foxglove::{
    Context, Encode, FoxgloveError, McapCompression, McapWriteOptions, McapWriterHandle,
    PartialMetadata, RawChannel, Schema, SinkId,
};
use guidebot_core::Events;
use guidebot_sim::{Lidar, Metrics, Scenario};

pub(crate) use self::convert::heading_of;
use self::convert::{pose, timestamp, vec3, yaw};
use self::proto::{EncodeError, Wire};
use self::scene::{BASE_LINK, WORLD};
use crate::atomic_file::AtomicFile;
use crate::error::CliError;
use crate::live::{LiveOptions, LiveServer};
use crate::run::{RunListener, Tick};

/// Topic of the robot's frames.
pub const TF: &str = "/tf";
/// Topic of the world and the robot's footprint, sent once.
pub const SCENE: &str = "/scene";
/// Topic of the people, sent every tick of a scenario with people.
pub const SCENE_PEOPLE: &str = "/scene/people";
/// Topic of the robots after the first, sent every tick of a world with several.
pub const SCENE_ROBOTS: &str = "/scene/robots";
/// Topic of the true pose.
pub const POSE_TRUE: &str = "/pose/true";
/// Topic of the navigator's pose estimate.
pub const POSE_ESTIMATE: &str = "/pose/estimate";
/// Topic of the range sensors' rays.
pub const RANGES: &str = "/ranges";
/// Topic of the lidar's scans, in a scenario with a lidar.
pub const LIDAR: &str = "/lidar";
/// Topic of the navigator's state.
pub const NAV_STATE: &str = "/nav/state";
/// Topic of the human-readable lines.
pub const LOG: &str = "/log";
/// Name of the MCAP metadata record describing the run.
pub const METADATA_NAME: &str = "guidebot";

/// Publishes a run's topics to its sinks as a listener of the run: the MCAP log appears when
/// the run finishes, and the live view serves each tick as it comes.
pub struct Publisher {
    /// What errors name: the log's path, else the live view's address.
    path: PathBuf,
    /// Closed and committed in [`finished`](RunListener::finished); dropped unwritten otherwise.
    writer: Option<McapWriterHandle<BufWriter<AtomicFile>>>,
    /// The live view's server, stopped in [`finished`](RunListener::finished) or when dropped.
    live: Option<LiveServer>,
    /// Holds the channels' subscriptions to the sinks: dropping it would silence them.
    _context: Arc<Context>,
    tf: Topic<FrameTransform>,
    scene: Topic<SceneUpdate>,
    people: Topic<SceneUpdate>,
    robots: Topic<SceneUpdate>,
    pose_true: Topic<PoseInFrame>,
    pose_estimate: Topic<PoseInFrame>,
    nav_state: Arc<RawChannel>,
    log: Topic<Log>,
    ranges: Topic<SceneUpdate>,
    /// The lidar's topic, its scan (refilled every tick) and its `range_max`, m, in a scenario
    /// with a lidar.
    lidar: Option<(Topic<LaserScan>, LaserScan, f32)>,
    /// `base_link` -> each sensor's frame, sent once.
    sensor_frames: Vec<FrameTransform>,
    world: scene::Scene,
    rays: rays::Rays,
    // The messages sent every tick, built once and refilled: a tick allocates nothing.
    robot_transform: FrameTransform,
    true_pose: PoseInFrame,
    estimated_pose: PoseInFrame,
    last_ns: u64,
    previous_events: Events,
    /// Each message is encoded here, then copied into the chunk being compressed.
    encoded: Vec<u8>,
    start_line: String,
}

impl Publisher {
    /// Starts publishing a run of `scenario` to an MCAP log at `log` (nothing appears there
    /// until the run has finished), to a live view served as `live` says, or to both.
    pub fn create(
        scenario: &Scenario,
        log: Option<&Path>,
        live: Option<&LiveOptions>,
    ) -> Result<Self, CliError> {
        // A context of our own: the global default would mix runs (tests run several at once).
        let context = Context::new();
        let writer = log.map(|path| mcap_writer(&context, path, scenario)).transpose()?;
        let path = match (log, live) {
            (Some(path), _) => path.to_path_buf(),
            (None, Some(live)) => PathBuf::from(format!("the live view at {}", live.addr)),
            (None, None) => PathBuf::from("nowhere"),
        };
        let mut publisher = Self::on(context, &path, scenario)?;
        publisher.writer = writer;
        // Started once every channel is built: a viewer connecting at once is told of them all.
        if let Some(live) = live {
            let name = format!("guidebot: {}", scenario.name);
            publisher.live = Some(LiveServer::start(&publisher._context, live, &name)?);
        }
        Ok(publisher)
    }

    /// Starts an MCAP log of a run of `scenario` at `path`, with no live view.
    pub fn log(path: &Path, scenario: &Scenario) -> Result<Self, CliError> {
        Self::create(scenario, Some(path), None)
    }

    /// The live view's server, if the run has one.
    pub fn live(&self) -> Option<&LiveServer> {
        self.live.as_ref()
    }

    /// The run's channels on `context`, before any sink but the log's is there; `path` is
    /// what errors name.
    fn on(context: Arc<Context>, path: &Path, scenario: &Scenario) -> Result<Self, CliError> {
        let sensor_names = scenario.sensor_names();
        let sensor_frames = scenario
            .config
            .sensors
            .sensors()
            .iter()
            .zip(&sensor_names)
            .map(|(spec, name)| FrameTransform {
                timestamp: Some(timestamp(0)),
                parent_frame_id: BASE_LINK.into(),
                child_frame_id: name.clone(),
                translation: Some(vec3(
                    f64::from(spec.pose.x),
                    f64::from(spec.pose.y),
                    rays::SENSOR_HEIGHT,
                )),
                rotation: Some(yaw(spec.pose.heading)),
            })
            .collect();
        let names_json =
            serde_json::to_string(&sensor_names).map_err(|e| CliError::output(path, e))?;
        let schema =
            serde_json::to_vec(&nav_state::schema()).map_err(|e| CliError::output(path, e))?;
        let nav_state = context
            .channel_builder(NAV_STATE)
            .message_encoding("json")
            .schema(Schema::new(nav_state::SCHEMA_NAME, "jsonschema", schema))
            .add_metadata("sensor_names", &names_json)
            .add_metadata("scenario", &scenario.name)
            .build_raw()
            .map_err(|e| CliError::output(path, e))?;
        let rays = rays::Rays::new(scenario);
        let output = |e: FoxgloveError| CliError::output(path, e);
        let lidar = match scenario.lidar {
            Some(lidar) => {
                Some((Topic::new(&context, LIDAR).map_err(output)?, scan(&lidar), lidar.range_max))
            }
            None => None,
        };
        Ok(Self {
            path: path.to_path_buf(),
            writer: None,
            live: None,
            tf: Topic::new(&context, TF).map_err(output)?,
            scene: Topic::new(&context, SCENE).map_err(output)?,
            people: Topic::new(&context, SCENE_PEOPLE).map_err(output)?,
            robots: Topic::new(&context, SCENE_ROBOTS).map_err(output)?,
            pose_true: Topic::new(&context, POSE_TRUE).map_err(output)?,
            pose_estimate: Topic::new(&context, POSE_ESTIMATE).map_err(output)?,
            nav_state,
            log: Topic::new(&context, LOG).map_err(output)?,
            ranges: Topic::new(&context, RANGES).map_err(output)?,
            lidar,
            _context: context,
            sensor_frames,
            world: scene::Scene::new(scenario, rays.reach()),
            rays,
            robot_transform: FrameTransform {
                parent_frame_id: WORLD.into(),
                child_frame_id: BASE_LINK.into(),
                ..FrameTransform::default()
            },
            true_pose: PoseInFrame { frame_id: WORLD.into(), ..PoseInFrame::default() },
            estimated_pose: PoseInFrame { frame_id: WORLD.into(), ..PoseInFrame::default() },
            last_ns: 0,
            previous_events: Events::empty(),
            encoded: Vec::with_capacity(4096),
            start_line: format!(
                "{} (seed {}): from ({:.2}, {:.2}) to the goal at ({:.2}, {:.2}) m",
                scenario.name,
                scenario.seed,
                scenario.start.x,
                scenario.start.y,
                scenario.goal[0],
                scenario.goal[1]
            ),
        })
    }

    fn line(
        &mut self,
        level: Level,
        message: String,
        at: Timestamp,
        ns: u64,
    ) -> Result<(), CliError> {
        let line = Log {
            timestamp: Some(at),
            level: level as i32,
            message,
            name: "guidebot".into(),
            ..Log::default()
        };
        self.log.log(&mut self.encoded, &line, ns).map_err(|e| CliError::output(&self.path, e))
    }

    /// Sends the messages only the first tick has (the world, the sensors' frames) again, to
    /// each live viewer that subscribed to them since that tick: a viewer that connects
    /// during the run would otherwise draw no walls. The log is no such sink: it has them.
    fn send_first_tick_again(&mut self, tick: &Tick<'_>) -> Result<(), EncodeError> {
        let Some(live) = &self.live else { return Ok(()) };
        // Those subscribed before the first tick is sent are sent it with everyone.
        let subscriptions = live.new_subscriptions();
        if tick.index == 0 {
            return Ok(());
        }
        let ns = tick.nanos;
        let at = timestamp(ns);
        let buffer = &mut self.encoded;
        for (sink, topic) in subscriptions {
            if topic == SCENE {
                self.scene.log_to(buffer, self.world.world(at), ns, Some(sink))?;
            } else if topic == TF {
                for frame in &mut self.sensor_frames {
                    frame.timestamp = Some(at);
                    self.tf.log_to(buffer, frame, ns, Some(sink))?;
                }
            }
        }
        Ok(())
    }

    /// Sends a tick's messages: those of every tick, and those of its first.
    fn send_tick(&mut self, tick: &Tick<'_>) -> Result<(), EncodeError> {
        self.send_first_tick_again(tick)?;
        let ns = tick.nanos;
        let at = timestamp(ns);
        let buffer = &mut self.encoded;
        let p = tick.true_pose;
        self.robot_transform.timestamp = Some(at);
        self.robot_transform.translation = Some(vec3(f64::from(p.x), f64::from(p.y), 0.0));
        self.robot_transform.rotation = Some(yaw(p.heading));
        self.tf.log(buffer, &self.robot_transform, ns)?;
        if tick.index == 0 {
            for frame in &mut self.sensor_frames {
                frame.timestamp = Some(at);
                self.tf.log(buffer, frame, ns)?;
            }
            self.scene.log(buffer, self.world.world(at), ns)?;
        }
        if self.world.has_people() {
            self.people.log(buffer, self.world.people(at, tick.people), ns)?;
        }
        if self.world.has_other_robots() {
            self.robots.log(buffer, self.world.other_robots(at, tick.others), ns)?;
        }
        for (message, q) in
            [(&mut self.true_pose, tick.true_pose), (&mut self.estimated_pose, tick.estimated_pose)]
        {
            message.timestamp = Some(at);
            message.pose = Some(pose(q.x, q.y, 0.0, q.heading));
        }
        self.pose_true.log(buffer, &self.true_pose, ns)?;
        self.pose_estimate.log(buffer, &self.estimated_pose, ns)?;
        if let Some((topic, scan, range_max)) = &mut self.lidar {
            scan.timestamp = Some(at);
            scan.ranges.clear();
            scan.ranges.extend(tick.lidar.iter().map(|&r| no_return_as_infinity(r, *range_max)));
            topic.log(buffer, scan, ns)?;
        }
        self.ranges.log(buffer, self.rays.update(at, tick.ranges), ns)
    }
}

/// The MCAP log's writer at `path`, a sink of `context`, with the run's metadata written.
fn mcap_writer(
    context: &Arc<Context>,
    path: &Path,
    scenario: &Scenario,
) -> Result<McapWriterHandle<BufWriter<AtomicFile>>, CliError> {
    let file = AtomicFile::create(path).map_err(|e| CliError::output(path, e))?;
    // MCAP seeks back to fill in its offsets: a pipe or terminal cannot take that, and a
    // device such as /dev/null answers every seek with 0.
    if file.is_direct() {
        let why = "an MCAP log needs a regular file (it seeks back to fill in its index), \
                   not a device, pipe or terminal";
        return Err(CliError::output(path, why));
    }
    // zstd's fastest level, on the log's thread (see `crate::background`): for this
    // repetitive data it compresses as well as the default level, for less time. zstd's
    // worker threads saved nothing (each 1 MiB chunk is one zstd job, waited for when the
    // chunk closes), and neither did other chunk sizes.
    let options = McapWriteOptions::new()
        .compression(Some(McapCompression::Zstd))
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(Some(McapWriteOptions::DEFAULT_CHUNK_SIZE));
    let writer = context
        .mcap_writer_with_options(options)
        .create(BufWriter::with_capacity(1 << 16, file))
        .map_err(|e| CliError::output(path, e))?;
    writer
        .write_metadata(METADATA_NAME, run_metadata(scenario))
        .map_err(|e| CliError::output(path, e))?;
    Ok(writer)
}

/// A lidar reading for the log: a ray that hit nothing reads `range_max` in the simulator (as
/// in IR-SIM), and `+inf` in the log (`foxglove.LaserScan` has no `range_max`, so Foxglove
/// would draw it as a point there: a ring of phantom obstacles at the lidar's reach).
fn no_return_as_infinity(range: f32, range_max: f32) -> f64 {
    if range >= range_max { f64::INFINITY } else { f64::from(range) }
}

/// An empty scan of `lidar`: its rays from where it sits on the robot (its `offset`), evenly
/// spread from the first angle to the last, as `foxglove.LaserScan` spreads them.
fn scan(lidar: &Lidar) -> LaserScan {
    let mut angles = lidar.angles();
    let start = angles.next().unwrap_or(0.0);
    let end = angles.last().unwrap_or(start);
    LaserScan {
        frame_id: BASE_LINK.into(),
        pose: Some(pose(lidar.offset[0], lidar.offset[1], rays::SENSOR_HEIGHT, lidar.offset[2])),
        start_angle: f64::from(start),
        end_angle: f64::from(end),
        ranges: Vec::with_capacity(lidar.beams as usize),
        ..LaserScan::default()
    }
}

/// A topic of one of Foxglove's protobuf messages. Each message is encoded in one pass
/// ([`proto`]) into a buffer kept from one to the next: the SDK's `Channel::log` encodes with
/// prost through a growable stack buffer, at about three times the cost.
struct Topic<T> {
    channel: Arc<RawChannel>,
    message: PhantomData<fn(&T)>,
}

impl<T: Encode + Wire> Topic<T> {
    /// The topic, with the schema and encoding `foxglove::Channel<T>` would have.
    fn new(context: &Arc<Context>, topic: &str) -> Result<Self, FoxgloveError> {
        let channel = context
            .channel_builder(topic)
            .message_encoding(T::get_message_encoding())
            .schema(T::get_schema())
            .build_raw()?;
        Ok(Self { channel, message: PhantomData })
    }

    /// Sends `message` at `ns` to every sink, encoded in `buffer`.
    fn log(&self, buffer: &mut Vec<u8>, message: &T, ns: u64) -> Result<(), EncodeError> {
        self.log_to(buffer, message, ns, None)
    }

    /// Sends `message` at `ns` to `sink` only (`None`: every sink), encoded in `buffer`.
    fn log_to(
        &self,
        buffer: &mut Vec<u8>,
        message: &T,
        ns: u64,
        sink: Option<SinkId>,
    ) -> Result<(), EncodeError> {
        buffer.clear();
        message.fields(buffer)?;
        self.channel.log_with_meta_to_sink(buffer, PartialMetadata::with_log_time(ns), sink);
        Ok(())
    }
}

impl RunListener for Publisher {
    fn wants_ticks(&self) -> bool {
        true
    }

    fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
        let ns = tick.nanos;
        let at = timestamp(ns);
        self.last_ns = ns;
        self.send_tick(tick).map_err(|e| CliError::output(&self.path, e))?;
        nav_state::write(&mut self.encoded, tick).map_err(|e| CliError::output(&self.path, e))?;
        self.nav_state.log_with_meta(&self.encoded, PartialMetadata::with_log_time(ns));

        if tick.index == 0 {
            self.line(Level::Info, self.start_line.clone(), at, ns)?;
        }
        if let Some(t) = tick.transition {
            self.line(Level::Info, format!("{} -> {}", t.from.name(), t.to.name()), at, ns)?;
        }
        if let Some(change) = event_change(self.previous_events, tick.events) {
            self.line(Level::Info, change, at, ns)?;
        }
        self.previous_events = tick.events;
        if tick.collisions > 0 {
            let message = match tick.collisions {
                1 => "collision".to_owned(),
                n => format!("collision ({n} contacts)"),
            };
            self.line(Level::Warning, message, at, ns)?;
        }
        Ok(())
    }

    fn finished(&mut self, metrics: &Metrics) -> Result<(), CliError> {
        let at = timestamp(self.last_ns);
        let (level, message) = match (metrics.reached, metrics.believed_reached) {
            (true, _) => (Level::Info, format!("reached the goal after {:.2} s", metrics.time)),
            (false, believed) => {
                let belief = if believed { " (the navigator believes it did)" } else { "" };
                let message = format!("did not reach the goal in {:.2} s{belief}", metrics.time);
                (Level::Warning, message)
            }
        };
        self.line(
            level,
            format!(
                "{message}: {:.3} m from it, {} collisions",
                metrics.final_error, metrics.collisions
            ),
            at,
            self.last_ns,
        )?;
        if let Some(writer) = self.writer.take() {
            let output = |e: &dyn std::fmt::Display| CliError::output(&self.path, e);
            let buffered = writer.close().map_err(|e| output(&e))?;
            let file = buffered.into_inner().map_err(|e| output(e.error()))?;
            file.commit().map_err(|e| output(&e))?;
        }
        if let Some(live) = self.live.as_mut() {
            live.stop();
        }
        Ok(())
    }
}

/// The events that began and ended this tick, as a line, if any did.
fn event_change(before: Events, now: Events) -> Option<String> {
    let began: Vec<&str> = (now - before).names().collect();
    let ended: Vec<&str> = (before - now).names().collect();
    match (began.is_empty(), ended.is_empty()) {
        (true, true) => None,
        (false, true) => Some(format!("began: {}", began.join(", "))),
        (true, false) => Some(format!("ended: {}", ended.join(", "))),
        (false, false) => Some(format!("began: {}; ended: {}", began.join(", "), ended.join(", "))),
    }
}

/// The world of a scenario as `/scene` carries it.
pub(crate) fn world_entities(scenario: &Scenario) -> Vec<foxglove::messages::SceneEntity> {
    let reach = rays::Rays::new(scenario).reach();
    scene::Scene::new(scenario, reach).world(timestamp(0)).entities.clone()
}

/// What run a log is of: enough to repeat it (`source` and `overrides` re-create the scenario).
fn run_metadata(scenario: &Scenario) -> BTreeMap<String, String> {
    let overrides: Vec<String> = scenario.overrides().iter().map(|o| o.to_string()).collect();
    BTreeMap::from([
        ("scenario".to_owned(), scenario.name.clone()),
        ("description".to_owned(), scenario.description.clone()),
        ("origin".to_owned(), scenario.origin().to_owned()),
        ("seed".to_owned(), scenario.seed.to_string()),
        ("overrides".to_owned(), serde_json::Value::from(overrides).to_string()),
        ("source".to_owned(), scenario.source_text().to_owned()),
        ("guidebot_version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn event_lines_name_what_began_and_ended() {
        let before = Events::AT_OBSTACLE | Events::CLEAR_SHOT;
        assert_eq!(event_change(before, before), None);
        assert_eq!(
            event_change(before, Events::AT_OBSTACLE | Events::BLOCKED).as_deref(),
            Some("began: blocked; ended: clear-shot")
        );
        assert_eq!(
            event_change(Events::empty(), Events::WAYPOINT).as_deref(),
            Some("began: waypoint")
        );
    }
}

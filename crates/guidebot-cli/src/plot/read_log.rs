//! A figure read back from a run's MCAP log: the world from the first `/scene`, the ticks
//! from `/nav/state`, the title from the `guidebot` metadata record.

use std::path::Path;

use foxglove::Decode;
use foxglove::messages::SceneUpdate;
use guidebot_core::Behavior;
use mcap::{MessageStream, Summary};
use serde::Deserialize;

use super::{Figure, Planar, Sample, Series, World};
use crate::error::CliError;
use crate::mcap_log::{METADATA_NAME, NAV_STATE, SCENE};

/// A pose as logged. The log's numbers are the simulator's `f32`s printed exactly: read back
/// as `f32`, they are the same numbers a figure drawn during the run had.
#[derive(Deserialize)]
struct PoseRow {
    x: Option<f32>,
    y: Option<f32>,
    heading: Option<f32>,
}

impl PoseRow {
    fn planar(&self) -> Planar {
        [self.x, self.y, self.heading].map(|v| v.map_or(f64::NAN, f64::from))
    }
}

/// The fields of a `/nav/state` message the figure uses.
#[derive(Deserialize)]
struct NavRow {
    behavior: String,
    true_pose: PoseRow,
    estimated_pose: PoseRow,
    #[serde(default)]
    people: Vec<[f32; 2]>,
}

/// Reads the figure of the run logged at `path`.
pub fn read_log(path: &Path) -> Result<Figure, CliError> {
    let bytes = guidebot_sim::input::read(path)
        .map_err(|source| CliError::Input { path: path.to_path_buf(), source })?;
    let bad = |message: String| CliError::BadLog { path: path.to_path_buf(), message };
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(bad("not an MCAP file (it does not start with MCAP's magic bytes)".into()));
    }
    if !bytes.ends_with(mcap::MAGIC) {
        return Err(bad(
            "the MCAP file is truncated (it does not end with MCAP's magic bytes): was it \
             written completely?"
                .into(),
        ));
    }
    let summary = Summary::read(&bytes)
        .map_err(|e| bad(format!("not a readable MCAP file ({e})")))?
        .ok_or_else(|| {
            bad("the MCAP file has no summary section: was it written completely?".into())
        })?;
    let title = title(&bytes, &summary).unwrap_or_else(|| {
        path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned())
    });

    let mut world = None;
    let mut series = Series::new(0);
    let stream =
        MessageStream::new(&bytes).map_err(|e| bad(format!("not a readable MCAP file ({e})")))?;
    for message in stream {
        let message = message.map_err(|e| bad(format!("damaged MCAP file ({e})")))?;
        match message.channel.topic.as_str() {
            SCENE if world.is_none() => {
                let update = SceneUpdate::decode(&message.data[..])
                    .map_err(|e| bad(format!("a {SCENE} message is not a SceneUpdate ({e})")))?;
                world = Some(World::from_entities(&update.entities));
            }
            NAV_STATE => {
                let row: NavRow = serde_json::from_slice(&message.data).map_err(|e| {
                    bad(format!("a {NAV_STATE} message is not a navigator state ({e})"))
                })?;
                let behavior = Behavior::from_name(&row.behavior).ok_or_else(|| {
                    bad(format!("unknown behavior `{}` in {NAV_STATE}", row.behavior))
                })?;
                let sample = Sample {
                    time: message.log_time as f64 / 1e9,
                    true_pose: row.true_pose.planar(),
                    estimated_pose: row.estimated_pose.planar(),
                    behavior,
                };
                series.push(sample, row.people.iter().map(|p| p.map(f64::from)));
            }
            _ => {}
        }
    }
    if series.is_empty() {
        return Err(bad(format!("not a guidebot log: no {NAV_STATE} messages")));
    }
    let (samples, people) = series.into_parts();
    Ok(Figure { title, world: world.unwrap_or_default(), samples, people })
}

/// `scenario, seed N` from the log's metadata record, if it has one.
fn title(bytes: &[u8], summary: &Summary) -> Option<String> {
    let index = summary.metadata_indexes.iter().find(|m| m.name == METADATA_NAME)?;
    let record = mcap::read::metadata(bytes, index).ok()?;
    let scenario = record.metadata.get("scenario")?;
    let seed = record.metadata.get("seed")?;
    Some(format!("{scenario}, seed {seed}"))
}

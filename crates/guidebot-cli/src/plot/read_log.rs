//! A figure read back from a run's MCAP log: the world from the first `/scene`, the ticks
//! from `/nav/state`, the title from the `guidebot` metadata record.

use std::path::Path;

use foxglove::Decode;
use foxglove::messages::SceneUpdate;
use guidebot_core::Behavior;
use mcap::records::Record;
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
    figure_of_log(&bytes, path)
}

/// The figure of the run logged in `bytes`, an MCAP file read from `path` (which errors
/// name, and whose stem is the title when the log gives none).
pub fn figure_of_log(bytes: &[u8], path: &Path) -> Result<Figure, CliError> {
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
    check_records(bytes).map_err(bad)?;
    let summary = Summary::read(bytes)
        .map_err(|e| bad(format!("not a readable MCAP file ({e})")))?
        .ok_or_else(|| {
            bad("the MCAP file has no summary section: was it written completely?".into())
        })?;
    let title = title(bytes, &summary).unwrap_or_else(|| {
        path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned())
    });

    let mut world = None;
    let mut series = Series::new(0);
    let stream =
        MessageStream::new(bytes).map_err(|e| bad(format!("not a readable MCAP file ({e})")))?;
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
    // mcap's `metadata` adds the index's offset and length unchecked and slices with them: a
    // damaged index overflowed and panicked.
    let end = index.offset.checked_add(index.length)?;
    if end > bytes.len() as u64 {
        return None;
    }
    let record = mcap::read::metadata(bytes, index).ok()?;
    let scenario = record.metadata.get("scenario")?;
    let seed = record.metadata.get("seed")?;
    Some(format!("{scenario}, seed {seed}"))
}

/// Walks the file's top-level records by their framing (an opcode byte, a little-endian u64
/// length, the body) before mcap parses any: mcap slices an attachment's body by the lengths
/// it states without checking them (a short one panicked), and reserves a header's strings at
/// the lengths they state (a damaged one asked for gigabytes). guidebot's logs hold no
/// attachments, so one is refused; a header's strings must fit in it.
fn check_framing(bytes: &[u8]) -> Result<(), String> {
    const HEADER: u8 = 0x01;
    const FOOTER: u8 = 0x02;
    const ATTACHMENT: u8 = 0x09;
    let u32_at = |b: &[u8], at: usize| {
        let word = b.get(at..at.checked_add(4)?)?;
        <[u8; 4]>::try_from(word).ok().map(u32::from_le_bytes)
    };
    let mut rest = bytes.get(mcap::MAGIC.len()..).unwrap_or_default();
    while rest.len() > mcap::MAGIC.len() {
        let (op, len) = match (rest.first(), rest.get(1..9)) {
            (Some(&op), Some(len)) => (op, len),
            _ => return Err("a record's header is cut short".into()),
        };
        let len = <[u8; 8]>::try_from(len).map(u64::from_le_bytes).unwrap_or(u64::MAX);
        let body = usize::try_from(len)
            .ok()
            .and_then(|len| rest.get(9..9usize.checked_add(len)?))
            .ok_or_else(|| format!("a record claims {len} bytes, more than the file holds"))?;
        match op {
            ATTACHMENT => return Err("an attachment: guidebot's logs hold none".into()),
            HEADER => {
                let profile = u32_at(body, 0).map_or(usize::MAX, |n| n as usize);
                let library_at = 4usize.saturating_add(profile);
                let library = u32_at(body, library_at).map_or(usize::MAX, |n| n as usize);
                if library_at.saturating_add(4).saturating_add(library) > body.len() {
                    return Err("the header's strings do not fit in it".into());
                }
            }
            FOOTER => return Ok(()),
            _ => {}
        }
        rest = &rest[9 + body.len()..];
    }
    Ok(())
}

/// Reads the file's records once, as they lie, and the records inside each chunk, refusing a
/// damaged one before the mcap crate's message reader sees it: that reader reserves the
/// length a record inside a chunk states before checking it against the chunk, so one flipped
/// byte made it ask for exabytes and abort the process.
fn check_records(bytes: &[u8]) -> Result<(), String> {
    let limit = guidebot_sim::input::max_input_bytes()
        .unwrap_or(guidebot_sim::input::DEFAULT_MAX_INPUT_BYTES);
    let damaged = |what: String| format!("damaged MCAP file ({what})");
    check_framing(bytes).map_err(damaged)?;
    let records = mcap::read::LinearReader::new(bytes).map_err(|e| damaged(e.to_string()))?;
    for record in records {
        let Record::Chunk { header, data } = record.map_err(|e| damaged(e.to_string()))? else {
            continue;
        };
        if header.uncompressed_size > limit {
            return Err(damaged(format!(
                "a chunk claims {} bytes uncompressed, more than the input limit of {limit}",
                header.uncompressed_size
            )));
        }
        let size = usize::try_from(header.uncompressed_size).map_err(|e| damaged(e.to_string()))?;
        let inner = match header.compression.as_str() {
            "" => data.into_owned(),
            "zstd" => zstd::bulk::decompress(&data, size).map_err(|e| damaged(e.to_string()))?,
            other => return Err(damaged(format!("a chunk compressed with {other:?}"))),
        };
        let mut rest = &inner[..];
        // Each record: an opcode byte, a little-endian u64 length, then that many bytes.
        while !rest.is_empty() {
            let len = rest
                .get(1..9)
                .and_then(|b| <[u8; 8]>::try_from(b).ok())
                .map(u64::from_le_bytes)
                .ok_or_else(|| damaged("a chunk ends inside a record's header".into()))?;
            let body = &rest[9..];
            let len = usize::try_from(len)
                .ok()
                .filter(|&len| len <= body.len())
                .ok_or_else(|| damaged(format!("a record in a chunk claims {len} bytes")))?;
            rest = &body[len..];
        }
    }
    Ok(())
}

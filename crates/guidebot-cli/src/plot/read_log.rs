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
    people: Vec<PersonRow>,
}

/// A person's position as logged: `{"x": .., "y": ..}` (a coordinate left out is not a
/// number), or `[x, y]` (with `null` for one that is not) as earlier logs have it.
#[derive(Deserialize)]
#[serde(untagged)]
enum PersonRow {
    Object { x: Option<f32>, y: Option<f32> },
    Pair([Option<f32>; 2]),
}

impl PersonRow {
    fn position(&self) -> [f64; 2] {
        let (x, y) = match *self {
            PersonRow::Object { x, y } => (x, y),
            PersonRow::Pair([x, y]) => (x, y),
        };
        [x, y].map(|v| v.map_or(f64::NAN, f64::from))
    }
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
                // The figure keeps a series per person: a damaged row naming a million would
                // fill memory.
                let most = guidebot_sim::scenario::limits::MAX_PEOPLE;
                if row.people.len() > most {
                    return Err(bad(format!(
                        "a {NAV_STATE} message lists {} people, more than a scenario holds ({most})",
                        row.people.len()
                    )));
                }
                series.push(sample, row.people.iter().map(PersonRow::position));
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
/// length, the body) before mcap parses any, and checks each body's own length prefixes
/// ([`check_body`]): mcap slices and reserves by the lengths a record states without checking
/// them first (a short attachment panicked; a string claiming gigabytes was reserved).
fn check_framing(bytes: &[u8]) -> Result<(), String> {
    let mut rest = bytes.get(mcap::MAGIC.len()..).unwrap_or_default();
    while rest.len() > mcap::MAGIC.len() {
        let (op, body, after) = next_record(rest)?;
        check_body(op, body)?;
        if op == op::FOOTER {
            return Ok(());
        }
        rest = after;
    }
    Ok(())
}

/// The opcodes of the MCAP records (the specification's numbering).
mod op {
    pub(super) const HEADER: u8 = 0x01;
    pub(super) const FOOTER: u8 = 0x02;
    pub(super) const SCHEMA: u8 = 0x03;
    pub(super) const CHANNEL: u8 = 0x04;
    pub(super) const MESSAGE: u8 = 0x05;
    pub(super) const CHUNK: u8 = 0x06;
    pub(super) const MESSAGE_INDEX: u8 = 0x07;
    pub(super) const CHUNK_INDEX: u8 = 0x08;
    pub(super) const ATTACHMENT: u8 = 0x09;
    pub(super) const ATTACHMENT_INDEX: u8 = 0x0A;
    pub(super) const STATISTICS: u8 = 0x0B;
    pub(super) const METADATA: u8 = 0x0C;
    pub(super) const METADATA_INDEX: u8 = 0x0D;
}

/// The first record of `bytes`: its opcode, its body and what follows it.
fn next_record(bytes: &[u8]) -> Result<(u8, &[u8], &[u8]), String> {
    let (op, len) = match (bytes.first(), bytes.get(1..9)) {
        (Some(&op), Some(len)) => (op, len),
        _ => return Err("a record's header is cut short".into()),
    };
    let len = <[u8; 8]>::try_from(len).map(u64::from_le_bytes).unwrap_or(u64::MAX);
    let end = usize::try_from(len).ok().and_then(|len| 9usize.checked_add(len));
    match end.and_then(|end| Some((bytes.get(9..end)?, bytes.get(end..)?))) {
        Some((body, after)) => Ok((op, body, after)),
        None => Err(format!("a record claims {len} bytes, more than there are")),
    }
}

/// Checks that every length-prefixed string, map and byte run in a record's body fits in it,
/// for the records that hold them. guidebot's logs hold no attachments: one is refused.
fn check_body(op: u8, body: &[u8]) -> Result<(), String> {
    let mut c = Fields(body);
    let fits = match op {
        op::HEADER => c.string() && c.string(),
        op::SCHEMA => c.skip(2) && c.string() && c.string() && c.run32(),
        op::CHANNEL => c.skip(4) && c.string() && c.string() && c.string_map(),
        op::CHUNK => c.skip(28) && c.string(),
        op::MESSAGE_INDEX => c.skip(2) && c.run32(),
        op::CHUNK_INDEX => c.skip(32) && c.run32() && c.skip(8) && c.string(),
        op::STATISTICS => c.skip(42) && c.run32(),
        op::ATTACHMENT | op::ATTACHMENT_INDEX => {
            return Err("an attachment: guidebot's logs hold none".into());
        }
        op::METADATA => c.string() && c.string_map(),
        op::METADATA_INDEX => c.skip(16) && c.string(),
        _ => true,
    };
    if fits { Ok(()) } else { Err(format!("a record (opcode {op:#04x}) overruns itself")) }
}

/// A cursor over a record's body that steps over fields, failing when one does not fit.
struct Fields<'a>(&'a [u8]);

impl Fields<'_> {
    fn skip(&mut self, n: usize) -> bool {
        match self.0.get(n..) {
            Some(rest) => {
                self.0 = rest;
                true
            }
            None => false,
        }
    }

    /// A run of bytes after its u32 length: a string, or a map's or array's entries.
    fn run32(&mut self) -> bool {
        let Some(len) = self.0.get(..4).and_then(|w| <[u8; 4]>::try_from(w).ok()) else {
            return false;
        };
        self.skip(4) && self.skip(u32::from_le_bytes(len) as usize)
    }

    fn string(&mut self) -> bool {
        self.run32()
    }

    /// A map of strings to strings: its byte length, then each key and value.
    fn string_map(&mut self) -> bool {
        let before = self.0;
        if !self.run32() {
            return false;
        }
        let mut entries = Fields(&before[4..before.len() - self.0.len()]);
        while !entries.0.is_empty() {
            if !(entries.string() && entries.string()) {
                return false;
            }
        }
        true
    }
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
        while !rest.is_empty() {
            let (op, body, after) = next_record(rest).map_err(damaged)?;
            // A chunk holds schemas, channels and messages only (the MCAP specification).
            if ![op::SCHEMA, op::CHANNEL, op::MESSAGE].contains(&op) {
                return Err(damaged(format!("a record of opcode {op:#04x} inside a chunk")));
            }
            check_body(op, body).map_err(damaged)?;
            rest = after;
        }
    }
    Ok(())
}

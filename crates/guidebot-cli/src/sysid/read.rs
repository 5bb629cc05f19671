//! The records `guidebot sysid` reads: a run's MCAP log or a real robot's CSV file.

use std::path::Path;

use guidebot_sysid::Record;
use guidebot_sysid::record::speed_from_ticks;
use mcap::MessageStream;
use serde::Deserialize;

use crate::args::SysidArgs;
use crate::error::CliError;
use crate::mcap_log::NAV_STATE;

#[derive(Deserialize)]
struct Wheels {
    left: Option<f64>,
    right: Option<f64>,
}

/// The fields of a `/nav/state` message identification uses.
#[derive(Deserialize)]
struct NavRow {
    setpoints: Wheels,
    wheel_speeds: Wheels,
}

/// The record `args` names, with its sample time.
pub(super) fn record(args: &SysidArgs) -> Result<Record, CliError> {
    let path = &args.input;
    let bytes = guidebot_sim::input::read(path)
        .map_err(|source| CliError::Input { path: path.to_path_buf(), source })?;
    let bad = |message: String| CliError::Sysid { path: path.to_path_buf(), message };
    let (times, u, y) = if bytes.starts_with(mcap::MAGIC) {
        from_log(&bytes, path, &args.wheel)?
    } else {
        from_csv(&bytes, args).map_err(bad)?
    };
    let ts = match args.ts {
        Some(ts) => ts,
        None => mean_step(&times)
            .ok_or_else(|| bad("too few samples to tell the sample time; give --ts".into()))?,
    };
    let y = match args.ticks_per_rev {
        Some(n) if n.is_finite() && n > 0.0 => speed_from_ticks(&y, ts, n),
        Some(n) => return Err(bad(format!("--ticks-per-rev must be a positive number, not {n}"))),
        None => y,
    };
    Record::new(u, y, ts).map_err(|e| bad(e.to_string()))
}

fn mean_step(times: &[f64]) -> Option<f64> {
    let (first, last) = (times.first()?, times.last()?);
    let step = (last - first) / (times.len().checked_sub(1)? as f64);
    (step.is_finite() && step > 0.0).then_some(step)
}

type Columns = (Vec<f64>, Vec<f64>, Vec<f64>);

fn from_log(bytes: &[u8], path: &Path, wheel: &str) -> Result<Columns, CliError> {
    let bad = |message: String| CliError::BadLog { path: path.to_path_buf(), message };
    let stream =
        MessageStream::new(bytes).map_err(|e| bad(format!("not a readable MCAP file ({e})")))?;
    let (mut times, mut u, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for message in stream {
        let message = message.map_err(|e| bad(format!("damaged MCAP file ({e})")))?;
        if message.channel.topic != NAV_STATE {
            continue;
        }
        let row: NavRow = serde_json::from_slice(&message.data)
            .map_err(|e| bad(format!("a {NAV_STATE} message has no wheel set-points ({e})")))?;
        let pick = |w: &Wheels| if wheel == "right" { w.right } else { w.left };
        times.push(message.log_time as f64 / 1e9);
        u.push(pick(&row.setpoints).unwrap_or(f64::NAN));
        y.push(pick(&row.wheel_speeds).unwrap_or(f64::NAN));
    }
    if times.is_empty() {
        return Err(bad(format!("no {NAV_STATE} messages: not a guidebot run's log")));
    }
    Ok((times, u, y))
}

fn from_csv(bytes: &[u8], args: &SysidArgs) -> Result<Columns, String> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(bytes);
    let headers = reader.headers().map_err(|e| format!("not a CSV file ({e})"))?.clone();
    let column = |name: &str, flag: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            let have: Vec<&str> = headers.iter().collect();
            format!("no column `{name}` ({flag}); the columns are: {}", have.join(", "))
        })
    };
    let ts_given = args.ts.is_some();
    let time = if ts_given {
        column(&args.time, "--time").ok()
    } else {
        Some(column(&args.time, "--time")?)
    };
    let input = column(&args.input_column, "--input-column")?;
    let output = column(&args.output_column, "--output")?;
    let (mut times, mut u, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for (i, row) in reader.records().enumerate() {
        let row = row.map_err(|e| format!("row {}: {e}", i + 2))?;
        let value = |c: usize, name: &str| -> Result<f64, String> {
            let text = row.get(c).unwrap_or("");
            text.parse()
                .map_err(|_| format!("row {}, column `{name}`: `{text}` is not a number", i + 2))
        };
        if let Some(c) = time {
            times.push(value(c, &args.time)?);
        }
        u.push(value(input, &args.input_column)?);
        y.push(value(output, &args.output_column)?);
    }
    Ok((times, u, y))
}

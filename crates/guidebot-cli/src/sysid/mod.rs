//! `guidebot sysid`: identify a wheel motor from a record, print a table like the paper's
//! Table 1, and optionally plot the fit and write the model as the simulator's motor.

mod figure;
mod read;

use std::io::Write;
use std::path::Path;

use guidebot_sim::Override;
use guidebot_sysid::hammerstein::{self, HammersteinWiener};
use guidebot_sysid::{Estimate, Model, Orders, Record, SysidError, arx, fit_percent, oe};

use crate::args::SysidArgs;
use crate::atomic_file::AtomicFile;
use crate::error::CliError;
use crate::exit_codes;

/// One row of the table.
struct Row {
    name: String,
    orders: Orders,
    estimation: f64,
    validation: f64,
}

/// Carries out `guidebot sysid`.
pub(crate) fn run(args: &SysidArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    let record = read::record(args)?;
    let bad = |e: SysidError| CliError::Sysid { path: args.input.clone(), message: e.to_string() };
    if !(0.0..=0.9).contains(&args.validation_split) {
        return Err(CliError::Argument(format!(
            "--validation-split must be between 0 and 0.9, not {}",
            args.validation_split
        )));
    }
    let mut all_orders = vec![Orders { poles: args.poles, zeros: args.zeros, delay: args.delay }];
    for text in &args.more_orders {
        all_orders.push(parse_orders(text)?);
    }
    let (estimation, validation) = record.split(args.validation_split);
    let mut rows = Vec::new();
    let mut chosen: Option<Estimate> = None;
    let mut hw_model: Option<HammersteinWiener> = None;
    for (i, orders) in all_orders.iter().enumerate() {
        let orders = orders.check().map_err(|e| CliError::Argument(e.to_string()))?;
        let fitted = arx::fit(&estimation, orders)
            .and_then(|arx| Ok((oe::refine(&estimation, &arx.model)?, arx)));
        let (oe, arx) = match fitted {
            Ok(fitted) => fitted,
            // A comparison row the data cannot tell apart (too many poles for a noise-free
            // record, say) is shown as such; only the first orders must identify.
            Err(SysidError::NotExcited) if i > 0 => {
                for name in ["ARX", "OE"] {
                    let (estimation, validation) = (f64::NAN, f64::NAN);
                    rows.push(Row {
                        name: format!("{name} (singular)"),
                        orders,
                        estimation,
                        validation,
                    });
                }
                continue;
            }
            Err(e) => return Err(bad(e)),
        };
        for (name, model) in [("ARX", &arx.model), ("OE", &oe.model)] {
            let simulate = |r: &Record| model.simulate_from(&r.u, &r.y);
            rows.push(row(name, orders, &estimation, &validation, simulate));
        }
        if i == 0 {
            let hw = hammerstein::fit(&estimation, orders).map_err(bad)?;
            let simulate = |r: &Record| hw.simulate_from(&r.u, &r.y);
            rows.push(row("Hammerstein-Wiener", orders, &estimation, &validation, simulate));
            hw_model = Some(hw);
            chosen = Some(oe);
        }
    }
    let Some(chosen) = chosen else { return Ok(exit_codes::OK) };
    let mut text = table(&rows, &record, estimation.len(), validation.len());
    text.push_str(&describe(&chosen));
    if let Some(hw) = &hw_model {
        let f = hw.input;
        text.push_str(&format!(
            "Hammerstein-Wiener input: dead zone {:.4} ({:?}), saturation {:.4}\n",
            f.dead_zone, f.shape, f.saturation
        ));
    }
    if let Some(path) = &args.write_motor_model {
        write_motor_model(path, &chosen.model)?;
        text.push_str(&format!("motor model written to {}\n", path.display()));
    }
    if let Some(figure) = &args.plot {
        let simulated = chosen.model.simulate_from(&record.u, &record.y);
        figure::write(figure, &record, &simulated, estimation.len())?;
        text.push_str(&format!("plot written to {figure}\n"));
    }
    out.write_all(text.as_bytes()).map_err(|e| CliError::output("stdout", e))?;
    Ok(exit_codes::OK)
}

fn parse_orders(text: &str) -> Result<Orders, CliError> {
    let parts: Vec<Option<usize>> = text.split(',').map(|p| p.trim().parse().ok()).collect();
    match parts[..] {
        [Some(poles), Some(zeros), Some(delay)] => Ok(Orders { poles, zeros, delay }),
        _ => Err(CliError::Argument(format!(
            "--orders {text}: give POLES,ZEROS,DELAY as three whole numbers, e.g. 2,1,2"
        ))),
    }
}

fn row(
    name: &str,
    orders: Orders,
    estimation: &Record,
    validation: &Record,
    simulate: impl Fn(&Record) -> Vec<f64>,
) -> Row {
    let fit = |r: &Record| if r.is_empty() { f64::NAN } else { fit_percent(&r.y, &simulate(r)) };
    Row { name: name.to_owned(), orders, estimation: fit(estimation), validation: fit(validation) }
}

fn table(rows: &[Row], record: &Record, estimation: usize, validation: usize) -> String {
    let mut text = format!(
        "{} samples at {} s: {estimation} to estimate, {validation} to validate\n\n",
        record.len(),
        record.ts
    );
    text.push_str(&format!(
        "{:<20} {:>5} {:>5} {:>5} {:>14} {:>14}\n",
        "model", "poles", "zeros", "delay", "fit estim. %", "fit valid. %"
    ));
    for r in rows {
        text.push_str(&format!(
            "{:<20} {:>5} {:>5} {:>5} {:>14.2} {:>14.2}\n",
            r.name, r.orders.poles, r.orders.zeros, r.orders.delay, r.estimation, r.validation
        ));
    }
    text
}

/// Samples of the step response the summary reads its times from.
const STEP_SAMPLES: usize = 5000;

fn describe(e: &Estimate) -> String {
    let m = &e.model;
    let mut text = String::from("\nOE model of the first orders, y = q^-nk B(q) / F(q) u:\n");
    let names =
        (1..=m.a.len()).map(|i| format!("a{i}")).chain((0..m.b.len()).map(|j| format!("b{j}")));
    for ((name, value), sd) in names.zip(m.parameters()).zip(&e.std_dev) {
        text.push_str(&format!("  {name:<4} {value:>12.6} ± {sd:.6}\n"));
    }
    let show = |roots: Vec<guidebot_sysid::model::Complex<f64>>| -> String {
        if roots.is_empty() {
            return "none".into();
        }
        roots.iter().map(|z| format!("{:.5}{:+.5}i", z.re, z.im)).collect::<Vec<_>>().join(", ")
    };
    text.push_str(&format!("  poles: {}\n  zeros: {}\n", show(m.poles()), show(m.zeros())));
    // The unit step response: when it first reaches 63% and 95% of its final value.
    let gain = m.dc_gain();
    let step = m.step_response(STEP_SAMPLES);
    let reach = |share: f64| {
        step.iter().position(|y| (y / gain).is_finite() && y / gain >= share).map_or_else(
            || "not within the response".to_owned(),
            |k| format!("{:.3} s", k as f64 * m.ts),
        )
    };
    text.push_str(&format!(
        "  steady-state gain {gain:.5}; step response at 63% after {}, at 95% after {}\n",
        reach(0.63),
        reach(0.95)
    ));
    text
}

/// Writes `model` less the one sample a measured speed lags by, as a `[robot]` table.
fn write_motor_model(path: &Path, model: &Model) -> Result<(), CliError> {
    let motor = model.advanced(1).ok_or_else(|| {
        CliError::Argument(
            "--write-motor-model needs a delay of at least 1 (the measured speed lags its \
             set-point by a sample)"
                .into(),
        )
    })?;
    let (numerator, denominator) = motor.transfer_function();
    let list = |c: &[f64]| c.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", ");
    let text = format!(
        "# A motor model identified by `guidebot sysid`: set-point to wheel speed, run once a\n\
         # tick. Use it with `guidebot run SCENARIO --motor-model {}`.\n\
         [robot]\n\
         motor_model = {{ transfer-function = {{ numerator = [{}], denominator = [{}], sample_time = {:?} }} }}\n",
        path.display(),
        list(&numerator),
        list(&denominator),
        model.ts as f32
    );
    let mut file = AtomicFile::create(path).map_err(|e| CliError::output(path, e))?;
    file.write_all(text.as_bytes())
        .and_then(|()| file.commit())
        .map_err(|e| CliError::output(path, e))
}

/// The override `--motor-model FILE` stands for: the file's `robot.motor_model`.
pub(crate) fn motor_model_override(path: &Path) -> Result<Override, CliError> {
    let text = guidebot_sim::input::read_to_string(path)
        .map_err(|source| CliError::Input { path: path.to_path_buf(), source })?;
    let bad = |message: String| CliError::Sysid { path: path.to_path_buf(), message };
    let table: toml::Table =
        text.parse().map_err(|e: toml::de::Error| bad(format!("invalid TOML: {}", e.message())))?;
    let value = table
        .get("robot")
        .and_then(|r| r.get("motor_model"))
        .cloned()
        .ok_or_else(|| bad("no robot.motor_model in the file".into()))?;
    Ok(Override::new("robot.motor_model", value))
}

//! The figure of an identification: measured and simulated output against time.

use std::io::Write;

use guidebot_sysid::Record;
use plotters::prelude::*;

use crate::atomic_file::AtomicFile;
use crate::error::CliError;
use crate::plot::{FigurePath, ImageFormat};

const SIZE: (u32, u32) = (1400, 600);
const FONT: &str = "sans-serif";

/// Draws `record`'s output and `simulated` over time to `figure`, the estimation part (the
/// first `estimation` samples) marked off.
pub(super) fn write(
    figure: &FigurePath,
    record: &Record,
    simulated: &[f64],
    estimation: usize,
) -> Result<(), CliError> {
    crate::plot::register_font();
    let fail = |e: String| CliError::output(&figure.path, e);
    let bytes = match figure.format {
        ImageFormat::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
                draw(&root, record, simulated, estimation).map_err(|e| fail(e.to_string()))?;
                root.present().map_err(|e| fail(e.to_string()))?;
            }
            svg.into_bytes()
        }
        ImageFormat::Png => {
            let mut pixels = vec![0u8; SIZE.0 as usize * SIZE.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
                draw(&root, record, simulated, estimation).map_err(|e| fail(e.to_string()))?;
                root.present().map_err(|e| fail(e.to_string()))?;
            }
            crate::plot::encode_png(&pixels, SIZE).map_err(|e| fail(e.to_string()))?
        }
    };
    let mut file =
        AtomicFile::create(&figure.path).map_err(|e| CliError::output(&figure.path, e))?;
    file.write_all(&bytes)
        .and_then(|()| file.commit())
        .map_err(|e| CliError::output(&figure.path, e))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    record: &Record,
    simulated: &[f64],
    estimation: usize,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let t = |k: usize| k as f64 * record.ts;
    let end = t(record.len().max(2) - 1);
    let (lo, hi) =
        record.y.iter().chain(simulated).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            if y.is_finite() { (lo.min(*y), hi.max(*y)) } else { (lo, hi) }
        });
    let (lo, hi) = if lo < hi { (lo, hi) } else { (-1.0, 1.0) };
    let pad = 0.05 * (hi - lo);
    let mut chart = ChartBuilder::on(root)
        .caption("measured and simulated output (estimation | validation)", (FONT, 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..end, (lo - pad)..(hi + pad))?;
    chart.configure_mesh().x_desc("time [s]").y_desc("output").label_style((FONT, 14)).draw()?;
    let blue = RGBColor(31, 119, 180);
    let orange = RGBColor(255, 127, 14);
    chart
        .draw_series(LineSeries::new(record.y.iter().enumerate().map(|(k, y)| (t(k), *y)), blue))?
        .label("measured")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], blue));
    chart
        .draw_series(LineSeries::new(
            simulated.iter().enumerate().map(|(k, y)| (t(k), *y)),
            orange,
        ))?
        .label("simulated")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], orange));
    let split = t(estimation);
    chart.draw_series(LineSeries::new([(split, lo - pad), (split, hi + pad)], BLACK))?;
    chart
        .configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()?;
    Ok(())
}

//! Drawing a [`Figure`] with plotters: the path over the world on the left, x, y and heading
//! against time on the right.

use std::error::Error;
use std::sync::Once;

use guidebot_core::Behavior;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::{Figure, ImageFormat, Point, circle};

/// Width and height of the figure, px.
const SIZE: (u32, u32) = (1600, 900);
/// The family the embedded font is registered as.
const FONT: &str = "sans-serif";
/// DejaVu Sans: text is measured (SVG) and drawn (PNG) with it, so no system font is needed.
const FONT_DATA: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

const WALL: RGBColor = RGBColor(140, 145, 155);
const OBSTACLE: RGBColor = RGBColor(205, 128, 64);
const PERSON: RGBColor = RGBColor(153, 89, 204);
const ESTIMATE: RGBColor = RGBColor(110, 110, 110);
const GOAL: RGBColor = RGBColor(51, 170, 77);
const WAYPOINT: RGBColor = RGBColor(230, 160, 40);

/// The colour of the path while a behavior drives it.
pub(super) fn behavior_colour(behavior: Behavior) -> RGBColor {
    match behavior {
        Behavior::GoToGoal => RGBColor(31, 119, 180),
        Behavior::Blended => RGBColor(23, 190, 207),
        Behavior::AvoidObstacles => RGBColor(255, 127, 14),
        Behavior::FollowWallLeft => RGBColor(44, 160, 44),
        Behavior::FollowWallRight => RGBColor(148, 103, 189),
        Behavior::Unsafe => RGBColor(214, 39, 40),
        Behavior::DoubleUnsafe => RGBColor(120, 20, 20),
        Behavior::Escape => RGBColor(227, 119, 194),
        Behavior::AtGoal => RGBColor(40, 40, 40),
        Behavior::Blocked => RGBColor(200, 0, 0),
    }
}

type DrawResult = Result<(), Box<dyn Error>>;

/// The figure as an image file's bytes.
pub fn render(figure: &Figure, format: ImageFormat) -> Result<Vec<u8>, String> {
    register_embedded_font();
    match format {
        ImageFormat::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
                draw(&root, figure).map_err(|e| e.to_string())?;
                root.present().map_err(|e| e.to_string())?;
            }
            Ok(svg.into_bytes())
        }
        ImageFormat::Png => {
            let (width, height) = SIZE;
            let mut pixels = vec![0u8; width as usize * height as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
                draw(&root, figure).map_err(|e| e.to_string())?;
                root.present().map_err(|e| e.to_string())?;
            }
            encode_png(&pixels, SIZE).map_err(|e| e.to_string())
        }
    }
}

/// Registers the embedded font as `sans-serif` (once), for every figure's text.
pub fn register_embedded_font() {
    static FONT_REGISTERED: Once = Once::new();
    FONT_REGISTERED.call_once(|| {
        // The font is compiled in and valid; were it not, drawing text reports the error.
        let _ = register_font(FONT, FontStyle::Normal, FONT_DATA);
    });
}

/// PNG bytes of an RGB bitmap.
pub fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &Figure) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let title = format!("{}: {}", figure.title, figure.outcome());
    let root = root.titled(&title, (FONT, 26))?;
    let (left, right) = root.split_horizontally(SIZE.0 * 11 / 20);
    draw_path(&left, figure)?;
    let panels = right.split_evenly((3, 1));
    let labels = ["x [m]", "y [m]", "heading [rad]"];
    for (component, (panel, label)) in panels.iter().zip(labels).enumerate() {
        draw_against_time(panel, figure, component, label)?;
    }
    Ok(())
}

/// The path over the world, coloured by behavior, with the estimate dashed.
fn draw_path<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &Figure) -> DrawResult
where
    DB::ErrorType: 'static,
{
    const MARGIN: u32 = 15;
    const X_LABELS: u32 = 45;
    const Y_LABELS: u32 = 60;
    const CAPTION: u32 = 30;
    let (width, height) = area.dim_in_pixel();
    let plot_px = (
        f64::from(width.saturating_sub(2 * MARGIN + Y_LABELS).max(1)),
        f64::from(height.saturating_sub(2 * MARGIN + X_LABELS + CAPTION).max(1)),
    );
    let view = view_box(figure, plot_px);
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .caption("path (true: coloured by behavior; estimate: dashed)", (FONT, 18))
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(view[0]..view[1], view[2]..view[3])?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .label_style((FONT, 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;

    draw_world(&mut chart, figure, view)?;
    draw_robot(&mut chart, figure)
}

/// The path panel's chart: x and y in metres.
type PathChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The world under the path: walls, obstacles (clipped to the `view`), people's paths, the
/// route's points.
fn draw_world<'a, DB: DrawingBackend + 'a>(
    chart: &mut PathChart<'a, DB>,
    figure: &Figure,
    view: [f64; 4],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for (outlines, colour) in [(&figure.world.walls, WALL), (&figure.world.obstacles, OBSTACLE)] {
        for outline in outlines {
            let clipped = clip(outline, view);
            if clipped.len() >= 3 {
                let points: Vec<(f64, f64)> = clipped.iter().map(|p| (p[0], p[1])).collect();
                chart.draw_series(std::iter::once(Polygon::new(points, colour.filled())))?;
            }
        }
    }
    for path in &figure.people {
        let points = path.iter().map(|p| (p[0], p[1]));
        chart.draw_series(LineSeries::new(points, PERSON.mix(0.35).stroke_width(2)))?;
    }
    for (i, point) in figure.world.route.iter().enumerate() {
        let colour = if i + 1 == figure.world.route.len() { GOAL } else { WAYPOINT };
        // In data units: plotters sizes its own circles in pixels.
        let disc: Vec<(f64, f64)> =
            circle(point.at, point.radius.max(0.02)).into_iter().map(|p| (p[0], p[1])).collect();
        chart.draw_series(std::iter::once(Polygon::new(disc, colour.mix(0.4).filled())))?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((point.at[0], point.at[1]))
                + Circle::new((0, 0), 5, colour.filled())
                + Text::new(point.label.clone(), (8, -18), (FONT, 16)),
        ))?;
    }
    Ok(())
}

/// The robot's paths: the estimate dashed, the true path coloured by behavior with its
/// legend, the start.
fn draw_robot<'a, DB: DrawingBackend + 'a>(
    chart: &mut PathChart<'a, DB>,
    figure: &Figure,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let estimate: Vec<(f64, f64)> = figure
        .samples
        .iter()
        .map(|s| (s.estimated_pose[0], s.estimated_pose[1]))
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    chart.draw_series(DashedLineSeries::new(estimate, 6, 5, ESTIMATE.stroke_width(1)))?;
    let mut labelled = [false; Behavior::ALL.len()];
    for (behavior, stretch) in stretches(figure) {
        let colour = behavior_colour(behavior);
        let series = chart.draw_series(LineSeries::new(stretch, colour.stroke_width(3)))?;
        if !std::mem::replace(&mut labelled[behavior.index()], true) {
            series.label(behavior.name()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3))
            });
        }
    }
    if let Some(start) = figure.samples.first() {
        chart.draw_series(std::iter::once(
            EmptyElement::at((start.true_pose[0], start.true_pose[1]))
                + TriangleMarker::new((0, 0), 7, BLACK.filled())
                + Text::new("start", (8, 4), (FONT, 16)),
        ))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The true path split where the behavior changes, each stretch sharing its first point with
/// the previous one's last so the line is unbroken.
fn stretches(figure: &Figure) -> Vec<(Behavior, Vec<(f64, f64)>)> {
    let mut out: Vec<(Behavior, Vec<(f64, f64)>)> = Vec::new();
    for s in &figure.samples {
        let p = (s.true_pose[0], s.true_pose[1]);
        match out.last_mut() {
            Some((behavior, points)) if *behavior == s.behavior => points.push(p),
            last => {
                let joint = last.and_then(|(_, points)| points.last().copied());
                out.push((s.behavior, joint.into_iter().chain([p]).collect()));
            }
        }
    }
    out
}

/// One of x, y, heading against time, true and estimated.
fn draw_against_time<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: &Figure,
    component: usize,
    label: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let series = |estimated: bool| -> Vec<(f64, f64)> {
        let values = figure.samples.iter().map(|s| {
            let pose = if estimated { s.estimated_pose } else { s.true_pose };
            (s.time, pose[component])
        });
        let values: Vec<(f64, f64)> = values.filter(|(_, v)| v.is_finite()).collect();
        // Headings are drawn unwrapped, as the robot turned, rather than jumping at ±π.
        if component == 2 { unwrap(&values) } else { values }
    };
    let (truth, estimate) = (series(false), series(true));
    let t_end = figure.samples.last().map_or(1.0, |s| s.time).max(1e-3);
    let (lo, hi) = truth
        .iter()
        .chain(&estimate)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| (lo.min(*v), hi.max(*v)));
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-1.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(0.05);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(label)
        .label_style((FONT, 13))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    chart
        .draw_series(LineSeries::new(truth, behavior_colour(Behavior::GoToGoal).stroke_width(2)))?
        .label("true")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 22, y)],
                behavior_colour(Behavior::GoToGoal).stroke_width(2),
            )
        });
    chart
        .draw_series(DashedLineSeries::new(estimate, 6, 5, ESTIMATE.stroke_width(1)))?
        .label("estimate")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], ESTIMATE.stroke_width(1)));
    if component == 0 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// Angles made continuous: each step is the wrapped difference from the previous one.
fn unwrap(values: &[(f64, f64)]) -> Vec<(f64, f64)> {
    use std::f64::consts::{PI, TAU};
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(values.len());
    let mut previous: Option<(f64, f64)> = None;
    for &(t, raw) in values {
        let value = match previous {
            None => raw,
            Some((previous_raw, previous_value)) => {
                let step = (raw - previous_raw + PI).rem_euclid(TAU) - PI;
                previous_value + step
            }
        };
        previous = Some((raw, value));
        out.push((t, value));
    }
    out
}

/// The region shown: the path, the people, the route and the obstacles other than walls, with
/// a margin, widened so a metre is as long across as up.
fn view_box(figure: &Figure, plot_px: (f64, f64)) -> [f64; 4] {
    let points = figure
        .samples
        .iter()
        .flat_map(|s| {
            [[s.true_pose[0], s.true_pose[1]], [s.estimated_pose[0], s.estimated_pose[1]]]
        })
        .chain(figure.people.iter().flatten().copied())
        .chain(figure.world.route.iter().map(|r| r.at))
        .chain(figure.world.obstacles.iter().flatten().copied())
        .filter(|p| p[0].is_finite() && p[1].is_finite());
    let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for p in points {
        b = [b[0].min(p[0]), b[1].max(p[0]), b[2].min(p[1]), b[3].max(p[1])];
    }
    if !b[0].is_finite() {
        b = [-1.0, 1.0, -1.0, 1.0];
    }
    const MARGIN: f64 = 1.0;
    let (mut x0, mut x1, mut y0, mut y1) =
        (b[0] - MARGIN, b[1] + MARGIN, b[2] - MARGIN, b[3] + MARGIN);
    let scale = ((x1 - x0) / plot_px.0).max((y1 - y0) / plot_px.1);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (x0, x1) = (cx - scale * plot_px.0 / 2.0, cx + scale * plot_px.0 / 2.0);
    (y0, y1) = (cy - scale * plot_px.1 / 2.0, cy + scale * plot_px.1 / 2.0);
    [x0, x1, y0, y1]
}

/// A polygon clipped to a box (Sutherland-Hodgman): plotters draws shapes past the axes.
fn clip(polygon: &[Point], view: [f64; 4]) -> Vec<Point> {
    let [x0, x1, y0, y1] = view;
    // Each edge keeps the points with `inside(p) >= 0`.
    let edges: [&dyn Fn(Point) -> f64; 4] =
        [&|p| p[0] - x0, &|p| x1 - p[0], &|p| p[1] - y0, &|p| y1 - p[1]];
    let mut points = polygon.to_vec();
    for inside in edges {
        let input = std::mem::take(&mut points);
        for (i, &current) in input.iter().enumerate() {
            let previous = input[(i + input.len() - 1) % input.len()];
            let (dc, dp) = (inside(current), inside(previous));
            if (dc >= 0.0) != (dp >= 0.0) {
                let t = dp / (dp - dc);
                points.push([
                    previous[0] + t * (current[0] - previous[0]),
                    previous[1] + t * (current[1] - previous[1]),
                ]);
            }
            if dc >= 0.0 {
                points.push(current);
            }
        }
        if points.is_empty() {
            break;
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::super::{RoutePoint, Sample, World};
    use super::*;

    fn figure() -> Figure {
        let samples = (0..200)
            .map(|i| {
                let t = f64::from(i) * 0.05;
                let behavior = match i {
                    0..80 => Behavior::GoToGoal,
                    80..150 => Behavior::FollowWallLeft,
                    _ => Behavior::AtGoal,
                };
                let pose = [t * 0.3, (t * 0.5).sin(), 3.0 * t - 3.0];
                Sample { time: t, true_pose: pose, estimated_pose: pose, behavior }
            })
            .collect();
        Figure {
            title: "test, seed 1".into(),
            world: World {
                walls: vec![vec![[-50.0, -2.0], [50.0, -2.0], [50.0, -1.8], [-50.0, -1.8]]],
                obstacles: vec![vec![[1.0, 0.5], [1.5, 0.5], [1.5, 1.0]]],
                route: vec![RoutePoint { label: "goal".into(), at: [3.0, 0.0], radius: 0.05 }],
            },
            samples,
            people: vec![vec![[2.0, -1.0], [2.0, 1.0]]],
        }
    }

    #[test]
    fn svg_has_the_title_labels_and_legend() {
        let svg =
            String::from_utf8(render(&figure(), ImageFormat::Svg).expect("drawn")).expect("utf-8");
        assert!(svg.starts_with("<svg"), "{}", &svg[..100.min(svg.len())]);
        for text in [
            "test, seed 1: navigator at the goal after 7.5 s, truly 0.97 m from it",
            "go-to-goal",
            "follow-wall-left",
            "heading [rad]",
            "goal",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
    }

    #[test]
    fn png_is_a_png_with_something_drawn() {
        let png = render(&figure(), ImageFormat::Png).expect("drawn");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let decoder = png::Decoder::new(std::io::Cursor::new(&png));
        let mut reader = decoder.read_info().expect("valid PNG");
        let mut pixels = vec![0; reader.output_buffer_size()];
        reader.next_frame(&mut pixels).expect("pixels");
        assert_eq!((reader.info().width, reader.info().height), SIZE);
        // The go-to-goal blue is somewhere in the picture (the path was drawn).
        let blue = behavior_colour(Behavior::GoToGoal);
        assert!(pixels.chunks(3).any(|p| p == [blue.0, blue.1, blue.2]));
        // So is text: the font worked (dark pixels that are not the black axes alone).
        let dark = pixels.chunks(3).filter(|p| p.iter().all(|c| *c < 80)).count();
        assert!(dark > 2000, "{dark} dark pixels");
    }

    #[test]
    fn clipping_keeps_the_part_inside() {
        let square = [[-1.0, -1.0], [3.0, -1.0], [3.0, 3.0], [-1.0, 3.0]];
        let clipped = clip(&square, [0.0, 2.0, 0.0, 2.0]);
        assert_eq!(clipped.len(), 4);
        assert!(clipped.iter().all(|p| (0.0..=2.0).contains(&p[0]) && (0.0..=2.0).contains(&p[1])));
        assert!(clip(&[[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]], [0.0, 2.0, 0.0, 2.0]).is_empty());
    }

    #[test]
    fn headings_unwrap_across_pi() {
        let values = [(0.0, 3.0), (1.0, -3.0), (2.0, -2.5)];
        let unwrapped = unwrap(&values);
        assert!((unwrapped[1].1 - (3.0 + (std::f64::consts::TAU - 6.0))).abs() < 1e-9);
        assert!((unwrapped[2].1 - unwrapped[1].1 - 0.5).abs() < 1e-9);
    }

    #[test]
    fn stretches_join_up() {
        let s = stretches(&figure());
        let behaviors: Vec<Behavior> = s.iter().map(|(b, _)| *b).collect();
        assert_eq!(behaviors, [Behavior::GoToGoal, Behavior::FollowWallLeft, Behavior::AtGoal]);
        assert_eq!(s[0].1.last(), s[1].1.first());
        assert_eq!(s.iter().map(|(_, p)| p.len()).sum::<usize>(), 200 + 2);
    }
}

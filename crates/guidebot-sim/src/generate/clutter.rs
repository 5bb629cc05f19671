//! `clutter`: a hall strewn with boxes, pillars and convex polygons of every heading until
//! a given share of the floor is covered; start and goal near opposite ends. A piece that
//! would close the last way from the start to the goal (through one or two random points on
//! the way, so that the way left open winds) is left out: even a dense hall keeps a way
//! through.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use rapier2d::prelude::Vector;

use super::MARGIN;
use super::draw::Draw;
use super::grid::Grid;
use super::layout::Layout;
use crate::body::Body;
use crate::world::{Hall, Obstacle, Point, separation};

/// Least gap between the start or goal and an obstacle, m.
const CLEAR: f32 = 0.6;
/// Placements tried before the world is drawn again.
const TRIES: usize = 20_000;

pub(super) fn draw(d: &mut Draw, density: f32) -> Option<Layout> {
    let (length, width) = (d.uniform(6.0, 12.0), d.uniform(5.0, 10.0));
    let start = [d.uniform(0.6, 1.2), d.uniform(CLEAR, width - CLEAR)];
    let goal = [length - d.uniform(0.6, 1.2), d.uniform(CLEAR, width - CLEAR)];
    let target = density * length * width;
    let hall = Hall { min: [0.0, 0.0], max: [length, width], wall_thickness: 0.2 };
    let mut grid = Grid::covering(
        [-0.5, -0.5],
        [length + 0.5, width + 0.5],
        Body::paper_robot().swept_radius() + MARGIN,
    );
    for wall in hall.walls() {
        grid.add(&wall);
    }
    let mut via: Vec<Point> = (0..d.int(1, 2))
        .map(|_| [d.uniform(CLEAR, length - CLEAR), d.uniform(CLEAR, width - CLEAR)])
        .collect();
    via.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let stops: Vec<Point> = std::iter::once(start).chain(via).chain([goal]).collect();
    let mut way = Way::through(&grid, &stops)?;
    let mut placed: Vec<(Obstacle, Point, f32)> = Vec::new();
    let mut covered = 0.0;
    for _ in 0..TRIES {
        if covered >= target {
            break;
        }
        let centre = [d.uniform(0.0, length), d.uniform(0.0, width)];
        let Some((obstacle, reach, area)) = piece(d, centre) else { continue };
        let Some((pose, shape)) = obstacle.shape() else { continue };
        let aabb = shape.compute_aabb(&pose);
        let inside =
            aabb.mins.x > 0.0 && aabb.mins.y > 0.0 && aabb.maxs.x < length && aabb.maxs.y < width;
        let clear =
            |p: Point| shape.distance_to_point(&pose, Vector::new(p[0], p[1]), true) >= CLEAR;
        let apart = placed.iter().all(|(other, c, r)| {
            let far = (c[0] - centre[0]).hypot(c[1] - centre[1]) > r + reach + 0.01;
            far || other.shape().is_some_and(|o| separation((&pose, &shape), (&o.0, &o.1)) > 0.01)
        });
        if !(inside && clear(start) && clear(goal) && apart) {
            continue;
        }
        let cells = grid.add(&obstacle);
        if way.crosses(&cells) {
            let Some(around) = Way::through(&grid, &stops) else {
                grid.remove(&cells);
                continue;
            };
            way = around;
        }
        covered += area;
        placed.push((obstacle, centre, reach));
    }
    if covered < 0.95 * target {
        return None;
    }
    let mut layout = Layout::new(
        format!(
            "A hall {length:.1} m by {width:.1} m, {} obstacles covering {:.1}% of the floor.",
            placed.len(),
            100.0 * covered / (length * width)
        ),
        start,
        (goal[1] - start[1]).atan2(goal[0] - start[0]) + d.uniform(-FRAC_PI_2, FRAC_PI_2),
        goal,
    );
    layout.obstacles = placed.into_iter().map(|(o, _, _)| o).collect();
    layout.hall = Some(hall);
    Some(layout)
}

/// The cells of the current way from the start through the points on the way to the goal.
struct Way(Vec<bool>);

impl Way {
    fn through(grid: &Grid, stops: &[Point]) -> Option<Self> {
        let mut on = vec![false; grid.len()];
        for leg in stops.windows(2) {
            for c in grid.path_cells(leg[0], leg[1])? {
                on[c] = true;
            }
        }
        Some(Self(on))
    }

    fn crosses(&self, cells: &[usize]) -> bool {
        cells.iter().any(|&c| self.0[c])
    }
}

/// A box, a pillar or a polygon centred at `centre`, with its reach from there and its area.
fn piece(d: &mut Draw, centre: Point) -> Option<(Obstacle, f32, f32)> {
    Some(match d.int(0, 2) {
        0 => {
            let size = [d.uniform(0.15, 0.6), d.uniform(0.15, 0.6)];
            let reach = size[0].hypot(size[1]) / 2.0;
            (Obstacle::Box { centre, size, heading: d.angle() }, reach, size[0] * size[1])
        }
        1 => {
            let radius = d.uniform(0.075, 0.3);
            (Obstacle::Circle { centre, radius }, radius, PI * radius * radius)
        }
        _ => {
            let points = polygon(d, centre)?;
            let reach = points
                .iter()
                .map(|p| (p[0] - centre[0]).hypot(p[1] - centre[1]))
                .fold(0.0, f32::max);
            let area = shoelace(&points);
            (Obstacle::Polygon { points }, reach, area)
        }
    })
}

/// A convex polygon of 3 to 6 vertices, 0.2 to 0.6 m across: points on an ellipse at sorted
/// angles, none too close to the next and none leaving more than half the turn empty.
fn polygon(d: &mut Draw, centre: Point) -> Option<Vec<Point>> {
    let n = d.int(3, 6);
    let radius = d.uniform(0.2, 0.6) / 2.0;
    let squash = d.uniform(0.6, 1.0);
    let heading = d.angle();
    let mut angles: Vec<f32> = (0..n).map(|_| d.uniform(0.0, TAU)).collect();
    angles.sort_by(f32::total_cmp);
    let gaps = (0..n).map(|i| {
        let next = if i + 1 < n { angles[i + 1] } else { angles[0] + TAU };
        next - angles[i]
    });
    if !gaps.into_iter().all(|g| (0.35..PI - 0.05).contains(&g)) {
        return None;
    }
    let (sin, cos) = heading.sin_cos();
    Some(
        angles
            .iter()
            .map(|a| {
                let (x, y) = (radius * a.cos(), radius * squash * a.sin());
                [centre[0] + cos * x - sin * y, centre[1] + sin * x + cos * y]
            })
            .collect(),
    )
}

/// A polygon's area, m².
fn shoelace(points: &[Point]) -> f32 {
    let n = points.len();
    let twice: f32 = (0..n)
        .map(|i| points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1])
        .sum();
    twice.abs() / 2.0
}

//! What "solvable" means for a world: an occupancy grid of its fixed obstacles, inflated by
//! the robot's half-width and a margin, and the shortest 8-connected path through it (A*),
//! pulled straight where the grid allows so its length is close to the true shortest path.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rapier2d::parry::bounding_volume::BoundingVolume;
use rapier2d::prelude::Vector;

use crate::world::{Obstacle, Point, vector};

/// Side of a grid cell, m.
pub(crate) const CELL: f32 = 0.05;

/// Free space around the obstacles' bounds, m, so a path may go round the outermost one.
const BORDER: f32 = 1.0;

/// Fixed obstacles rasterised: a cell is blocked while its centre is within the inflation
/// radius of some obstacle (each cell counts the obstacles that block it, so one can be
/// taken away again).
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    origin: Point,
    cols: usize,
    rows: usize,
    inflation: f32,
    blocked: Vec<u16>,
}

impl Grid {
    /// The grid of `obstacles`, each grown by `inflation` m, over their bounds and the
    /// `points` (start, waypoints, goal) with a border of free space.
    pub(crate) fn new(obstacles: &[Obstacle], points: &[Point], inflation: f32) -> Self {
        let (mut lo, mut hi) = (Vector::splat(f32::INFINITY), Vector::splat(f32::NEG_INFINITY));
        for (pose, shape) in obstacles.iter().filter_map(Obstacle::shape) {
            let aabb = shape.compute_aabb(&pose);
            lo = lo.min(aabb.mins);
            hi = hi.max(aabb.maxs);
        }
        for p in points {
            lo = lo.min(vector(*p));
            hi = hi.max(vector(*p));
        }
        if !(lo.x.is_finite() && hi.x.is_finite()) {
            (lo, hi) = (Vector::ZERO, Vector::ZERO);
        }
        let (lo, hi) = (lo - Vector::splat(BORDER), hi + Vector::splat(BORDER));
        let mut grid = Self::covering([lo.x, lo.y], [hi.x, hi.y], inflation);
        for obstacle in obstacles {
            grid.add(obstacle);
        }
        grid
    }

    /// An empty grid over the rectangle from `min` to `max`, for obstacles grown by
    /// `inflation` m.
    pub(crate) fn covering(min: Point, max: Point, inflation: f32) -> Self {
        let cols = ((max[0] - min[0]) / CELL).ceil().max(0.0) as usize + 1;
        let rows = ((max[1] - min[1]) / CELL).ceil().max(0.0) as usize + 1;
        Self { origin: min, cols, rows, inflation, blocked: vec![0; cols * rows] }
    }

    /// Blocks the cells an obstacle covers, grown by the inflation; returns them (for
    /// [`remove`](Self::remove)).
    pub(crate) fn add(&mut self, obstacle: &Obstacle) -> Vec<usize> {
        let Some((pose, shape)) = obstacle.shape() else { return Vec::new() };
        let aabb = shape.compute_aabb(&pose).loosened(self.inflation);
        let (c0, r0) = self.clamped_cell([aabb.mins.x, aabb.mins.y]);
        let (c1, r1) = self.clamped_cell([aabb.maxs.x, aabb.maxs.y]);
        let mut cells = Vec::new();
        for row in r0..=r1 {
            for col in c0..=c1 {
                let index = row * self.cols + col;
                let centre = vector(self.centre(index));
                if shape.distance_to_point(&pose, centre, true) <= self.inflation {
                    self.blocked[index] = self.blocked[index].saturating_add(1);
                    cells.push(index);
                }
            }
        }
        cells
    }

    /// Frees the cells an obstacle [`add`](Self::add)ed blocked, unless another blocks them.
    pub(crate) fn remove(&mut self, cells: &[usize]) {
        for &index in cells {
            self.blocked[index] = self.blocked[index].saturating_sub(1);
        }
    }

    /// The length of the shortest path from the first point through the others in order, m,
    /// or `None` if some leg cannot be driven.
    pub(crate) fn route_length(&self, points: &[Point]) -> Option<f32> {
        points.windows(2).map(|leg| self.shortest_path(leg[0], leg[1]).map(|p| length(&p))).sum()
    }

    /// The shortest path from `from` to `to` as a polyline from one to the other, or `None`
    /// if either end is blocked or no path joins them.
    pub(crate) fn shortest_path(&self, from: Point, to: Point) -> Option<Vec<Point>> {
        let cells = self.path_cells(from, to)?;
        let mut points: Vec<Point> = cells.iter().map(|&i| self.centre(i)).collect();
        points[0] = from;
        let last = points.len() - 1;
        points[last] = to;
        Some(self.pulled_straight(&points))
    }

    /// The cells of the shortest path from `from` to `to`, before it is pulled straight.
    pub(crate) fn path_cells(&self, from: Point, to: Point) -> Option<Vec<usize>> {
        let (start, goal) = (self.index_of(from)?, self.index_of(to)?);
        if self.is_blocked(start) || self.is_blocked(goal) {
            return None;
        }
        self.a_star(start, goal)
    }

    /// Number of cells.
    pub(crate) fn len(&self) -> usize {
        self.blocked.len()
    }

    /// Whether some obstacle blocks the cell.
    pub(crate) fn is_blocked(&self, index: usize) -> bool {
        self.blocked[index] > 0
    }

    /// A* over the free cells, 8-connected; a diagonal step needs both cells beside it free,
    /// so a path never squeezes between two blocked corners.
    fn a_star(&self, start: usize, goal: usize) -> Option<Vec<usize>> {
        let (gc, gr) = (goal % self.cols, goal / self.cols);
        let heuristic = |i: usize| {
            let (dc, dr) =
                ((i % self.cols).abs_diff(gc) as f32, (i / self.cols).abs_diff(gr) as f32);
            dc.max(dr) + (std::f32::consts::SQRT_2 - 1.0) * dc.min(dr)
        };
        let mut cost = vec![f32::INFINITY; self.blocked.len()];
        let mut came_from = vec![usize::MAX; self.blocked.len()];
        let mut open = BinaryHeap::new();
        cost[start] = 0.0;
        open.push(Node { estimate: heuristic(start), cost: 0.0, index: start });
        while let Some(Node { cost: so_far, index, .. }) = open.pop() {
            if index == goal {
                let mut path = vec![goal];
                while let Some(&last) = path.last() {
                    if last == start {
                        break;
                    }
                    path.push(came_from[last]);
                }
                path.reverse();
                return Some(path);
            }
            if so_far > cost[index] {
                continue;
            }
            let (col, row) = ((index % self.cols) as isize, (index / self.cols) as isize);
            for (dc, dr) in NEIGHBOURS {
                let Some(next) = self.free(col + dc, row + dr) else { continue };
                let diagonal = dc != 0 && dr != 0;
                if diagonal
                    && (self.free(col + dc, row).is_none() || self.free(col, row + dr).is_none())
                {
                    continue;
                }
                let step = if diagonal { std::f32::consts::SQRT_2 } else { 1.0 };
                let through = so_far + step;
                if through < cost[next] {
                    cost[next] = through;
                    came_from[next] = index;
                    open.push(Node {
                        estimate: through + heuristic(next),
                        cost: through,
                        index: next,
                    });
                }
            }
        }
        None
    }

    /// The path with the corners removed that a straight line of free cells can skip: from
    /// each corner kept, on to the farthest point in sight (found by doubling the step, then
    /// halving it, as sight along a path seldom comes back once lost).
    fn pulled_straight(&self, points: &[Point]) -> Vec<Point> {
        let last = points.len() - 1;
        let mut pulled = vec![points[0]];
        let mut from = 0;
        while from < last {
            let in_sight = |to: usize| self.line_is_free(points[from], points[to]);
            let (mut seen, mut step) = (from + 1, 1);
            while seen < last && in_sight((seen + step).min(last)) {
                seen = (seen + step).min(last);
                step *= 2;
            }
            // Out of sight (unless the end was reached, where it is `seen` itself).
            let mut hidden = (seen + step).min(last);
            while hidden > seen + 1 {
                let middle = (seen + hidden) / 2;
                if in_sight(middle) { seen = middle } else { hidden = middle }
            }
            pulled.push(points[seen]);
            from = seen;
        }
        pulled
    }

    /// Whether every cell a straight line crosses is free (sampled every half cell).
    fn line_is_free(&self, a: Point, b: Point) -> bool {
        let steps = ((distance(a, b) / (CELL / 2.0)).ceil() as usize).max(1);
        (0..=steps).all(|k| {
            let t = k as f32 / steps as f32;
            let p = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
            self.index_of(p).is_some_and(|i| !self.is_blocked(i))
        })
    }

    /// The cell at (col, row) if it is on the grid and free.
    fn free(&self, col: isize, row: isize) -> Option<usize> {
        let on_grid =
            (0..self.cols as isize).contains(&col) && (0..self.rows as isize).contains(&row);
        let index = on_grid.then(|| row as usize * self.cols + col as usize)?;
        (!self.is_blocked(index)).then_some(index)
    }

    /// The cell holding a point, if it is on the grid.
    fn index_of(&self, p: Point) -> Option<usize> {
        let col = ((p[0] - self.origin[0]) / CELL).round();
        let row = ((p[1] - self.origin[1]) / CELL).round();
        let on_grid =
            col >= 0.0 && row >= 0.0 && (col as usize) < self.cols && (row as usize) < self.rows;
        on_grid.then(|| row as usize * self.cols + col as usize)
    }

    /// The cell nearest a point, kept on the grid.
    fn clamped_cell(&self, p: Point) -> (usize, usize) {
        let col = ((p[0] - self.origin[0]) / CELL).round().max(0.0) as usize;
        let row = ((p[1] - self.origin[1]) / CELL).round().max(0.0) as usize;
        (col.min(self.cols - 1), row.min(self.rows - 1))
    }

    fn centre(&self, index: usize) -> Point {
        let (col, row) = (index % self.cols, index / self.cols);
        [self.origin[0] + col as f32 * CELL, self.origin[1] + row as f32 * CELL]
    }
}

const NEIGHBOURS: [(isize, isize); 8] =
    [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];

/// An open cell of the search, cheapest estimate first (ties: the lower index, for a
/// deterministic search).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    estimate: f32,
    cost: f32,
    index: usize,
}

impl Eq for Node {}

impl Ord for Node {
    fn cmp(&self, other: &Self) -> Ordering {
        other.estimate.total_cmp(&self.estimate).then_with(|| other.index.cmp(&self.index))
    }
}

impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

fn distance(a: Point, b: Point) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Length of a polyline in cells' units of metres.
fn length(points: &[Point]) -> f32 {
    points.windows(2).map(|w| distance(w[0], w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Hall;

    /// The robot's half-width and the margin the generator uses.
    const INFLATION: f32 = 0.25;

    /// A 6 m x 4 m hall split across the middle (x = 3) by a wall with a gap of `gap` m (none
    /// for 0) centred at y = 2.
    fn split_hall(gap: f32) -> Vec<Obstacle> {
        let hall = Hall { min: [0.0, 0.0], max: [6.0, 4.0], wall_thickness: 0.2 };
        let mut obstacles = hall.walls().to_vec();
        let wall = |from, to| Obstacle::Wall { from, to, thickness: 0.1 };
        if gap > 0.0 {
            obstacles.push(wall([3.0, -0.1], [3.0, 2.0 - gap / 2.0]));
            obstacles.push(wall([3.0, 2.0 + gap / 2.0], [3.0, 4.1]));
        } else {
            obstacles.push(wall([3.0, -0.1], [3.0, 4.1]));
        }
        obstacles
    }

    fn route_through(gap: f32) -> Option<f32> {
        let points = [[1.0, 0.8], [5.0, 0.8]];
        Grid::new(&split_hall(gap), &points, INFLATION).route_length(&points)
    }

    #[test]
    fn an_open_floor_is_crossed_in_a_straight_line() {
        let points = [[0.0, 0.0], [4.0, 3.0], [4.0, -1.0]];
        let length = Grid::new(&[], &points, INFLATION).route_length(&points).expect("open");
        assert!((length - 9.0).abs() < 0.05, "{length}");
    }

    #[test]
    fn a_wall_with_a_gap_is_passed_through_the_gap() {
        let length = route_through(1.0).expect("through the gap");
        // The wall grown by 0.25 m leaves a window 0.5 m high (y = 1.75 to 2.25) and 0.6 m long
        // (x = 2.7 to 3.3): up to its lower corner, along it, and down again.
        let legs = 2.0 * 1.7f32.hypot(0.95) + 0.6;
        assert!(length >= legs - 0.05 && length < legs + 0.15, "{length} against {legs}");
    }

    #[test]
    fn a_wall_without_a_gap_blocks() {
        assert_eq!(route_through(0.0), None);
    }

    #[test]
    fn inflation_closes_a_door_too_narrow_for_the_robot() {
        // 0.4 m is narrower than the 0.36 m robot plus its margins; 0.8 m is not.
        assert_eq!(route_through(0.4), None);
        assert!(route_through(0.8).is_some());
    }

    #[test]
    fn an_obstacle_taken_away_opens_the_way_again() {
        let points = [[1.0, 0.8], [5.0, 0.8]];
        let mut grid = Grid::new(&split_hall(1.0), &points, INFLATION);
        let plug = grid.add(&Obstacle::Circle { centre: [3.0, 2.0], radius: 0.3 });
        assert!(!plug.is_empty());
        assert_eq!(grid.route_length(&points), None, "the gap is plugged");
        // A second obstacle over part of the plug keeps its cells blocked when the plug goes.
        let pillar = grid.add(&Obstacle::Circle { centre: [3.0, 3.8], radius: 0.1 });
        grid.remove(&plug);
        assert!(grid.route_length(&points).is_some());
        assert!(pillar.iter().all(|&c| grid.is_blocked(c)));
    }

    #[test]
    fn an_end_inside_an_obstacle_has_no_path() {
        let pillar = [Obstacle::Circle { centre: [2.0, 0.0], radius: 0.3 }];
        let grid = Grid::new(&pillar, &[[0.0, 0.0], [4.0, 0.0]], INFLATION);
        assert!(grid.shortest_path([0.0, 0.0], [2.0, 0.4]).is_none(), "within 0.25 m of it");
        let round = grid.shortest_path([0.0, 0.0], [4.0, 0.0]).expect("round the pillar");
        assert!(round.len() >= 3, "bent round it: {round:?}");
        assert!(length(&round) > 4.0 && length(&round) < 4.4, "{}", length(&round));
    }
}

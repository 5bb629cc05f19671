//! Ray casts for the range sensors, against a uniform grid of the static obstacles built once
//! per run plus a short list of moving ones.
//!
//! The sensors cast a few dozen short rays a tick into a world whose obstacles never move.
//! rapier's general-purpose BVH answers each such ray by testing the boxes of most of its nodes
//! (a hall's long walls make every internal box span the ray), about 1,500 instructions a ray;
//! stepping through the grid cells the ray crosses and testing the few shapes listed there,
//! nearest cells first, costs a tenth of that. Shapes are tested exactly (circles, convex
//! polygons), and a ray that starts inside a shape hits it at 0, as a solid cast does.

use rapier2d::prelude::Vector;

use crate::world::{Obstacle, vector};

/// `a.min(b)` without the NaN handling, which costs a branch per call in the hot loop (the
/// inputs here are never NaN).
#[inline(always)]
fn lesser(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
fn greater(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The corners of a box centred at `o` with unit axes `along` and `across` and half-sizes
/// `half` along them: front left, rear left, rear right, front right.
pub(crate) fn box_corners(o: Vector, along: Vector, across: Vector, half: [f32; 2]) -> [Vector; 4] {
    let (hx, hy) = (half[0], half[1]);
    [
        o + along * hx + across * hy,
        o - along * hx + across * hy,
        o - along * hx - across * hy,
        o + along * hx - across * hy,
    ]
}

/// A shape a ray can hit.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Shape {
    /// A disc.
    Circle { centre: Vector, radius: f32 },
    /// A convex polygon as half-planes: each edge's point and outward unit normal.
    Convex { edges: Vec<(Vector, Vector)> },
}

impl Shape {
    /// The obstacle's shape, or `None` if it is degenerate.
    pub(crate) fn of(obstacle: &Obstacle) -> Option<Shape> {
        match obstacle {
            Obstacle::Circle { centre, radius } => {
                (*radius > 0.0).then(|| Shape::Circle { centre: vector(*centre), radius: *radius })
            }
            Obstacle::Box { centre, size, heading } => {
                let (c, s) = (heading.cos(), heading.sin());
                let (along, across) = (Vector::new(c, s), Vector::new(-s, c));
                let half = [size[0] / 2.0, size[1] / 2.0];
                Shape::convex(&box_corners(vector(*centre), along, across, half))
            }
            Obstacle::Wall { from, to, thickness } => {
                let (a, b) = (vector(*from), vector(*to));
                let along = (b - a).normalize_or_zero();
                let across = along.perp() * (thickness / 2.0);
                Shape::convex(&[a - across, b - across, b + across, a + across])
            }
            Obstacle::Polygon { points } => {
                let corners: Vec<Vector> = points.iter().map(|p| vector(*p)).collect();
                Shape::convex(&corners)
            }
        }
    }

    /// A convex polygon from its corners in either winding, or `None` if degenerate.
    fn convex(corners: &[Vector]) -> Option<Shape> {
        let n = corners.len();
        if n < 3 {
            return None;
        }
        let area: f32 = (0..n).map(|i| corners[i].perp_dot(corners[(i + 1) % n])).sum();
        if area.is_nan() || area.abs() <= 1e-9 {
            return None;
        }
        // Counter-clockwise, the outward normal of edge a->b is (b - a) rotated by -90°.
        let winding = area.signum();
        let edges = (0..n)
            .map(|i| {
                let (a, b) = (corners[i], corners[(i + 1) % n]);
                let edge = (b - a) * winding;
                (a, Vector::new(edge.y, -edge.x).normalize_or_zero())
            })
            .collect();
        Some(Shape::Convex { edges })
    }

    /// The distance along the unit `dir` from `origin` to the shape, if it is within `max`.
    pub(crate) fn cast(&self, origin: Vector, dir: Vector, max: f32) -> Option<f32> {
        match self {
            Shape::Circle { centre, radius } => {
                let oc = origin - *centre;
                let c = oc.length_squared() - radius * radius;
                if c <= 0.0 {
                    return Some(0.0);
                }
                let b = oc.dot(dir);
                let disc = b * b - c;
                if b > 0.0 || disc < 0.0 {
                    return None;
                }
                let t = -b - disc.sqrt();
                (t <= max).then_some(t)
            }
            Shape::Convex { edges } => {
                // Cyrus-Beck: clip [0, max] by every edge's half-plane.
                let (mut enter, mut exit) = (0.0f32, max);
                for (point, normal) in edges {
                    let gap = normal.dot(*point - origin);
                    let closing = normal.dot(dir);
                    if closing == 0.0 {
                        if gap < 0.0 {
                            return None;
                        }
                    } else if closing > 0.0 {
                        exit = lesser(exit, gap / closing);
                    } else {
                        enter = greater(enter, gap / closing);
                    }
                    if enter > exit {
                        return None;
                    }
                }
                Some(enter)
            }
        }
    }

    /// Its axis-aligned bounds (min, max).
    fn bounds(&self) -> (Vector, Vector) {
        match self {
            Shape::Circle { centre, radius } => {
                (*centre - Vector::splat(*radius), *centre + Vector::splat(*radius))
            }
            Shape::Convex { edges } => edges.iter().fold(
                (Vector::splat(f32::INFINITY), Vector::splat(f32::NEG_INFINITY)),
                |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)),
            ),
        }
    }
}

/// The static obstacles in a uniform grid of cells, each listing the shapes that overlap it.
#[derive(Debug, Clone)]
pub(crate) struct RayIndex {
    shapes: Vec<Shape>,
    min: Vector,
    cell: f32,
    columns: usize,
    rows: usize,
    /// `first[c]..first[c + 1]` indexes `items` with the shapes of cell `c` (row-major).
    first: Vec<u32>,
    items: Vec<u32>,
}

/// The static shapes within reach of a spot, gathered now and then so that the dozens of rays a
/// robot's sensors cast each tick test a few shapes instead of each walking the grid.
///
/// The set is gathered for the sensors' reach plus a slack and kept while the robot stays
/// within the slack of where it was gathered: no shape outside it can be hit until then. Where
/// too many shapes are near for testing them all to pay, rays walk the grid as before. Either
/// way a ray's answer is the nearest exact hit, so the choice never changes a reading.
#[derive(Debug, Clone, Default)]
pub(crate) struct Neighbourhood {
    /// Where the set was gathered; `None` before the first time.
    centre: Option<Vector>,
    shapes: Vec<u32>,
    /// False while too many shapes are near: walk the grid instead.
    usable: bool,
    /// Scratch for the moving shapes within reach this tick.
    moving: Vec<u32>,
}

/// How far the robot may move before its neighbourhood is gathered again, m.
const SLACK: f32 = 0.3;
/// More shapes near than this and each ray walks the grid instead of testing them all.
const MAX_NEAR: usize = 8;

/// Grid cells are about this size, m: a sensor ray crosses a handful.
const CELL: f32 = 1.0;
/// No more cells than this along a side, whatever the world's size.
const MAX_CELLS_PER_SIDE: usize = 1024;

impl RayIndex {
    /// An index of these shapes.
    pub(crate) fn new(shapes: Vec<Shape>) -> Self {
        let (min, max) = shapes.iter().map(Shape::bounds).fold(
            (Vector::splat(f32::INFINITY), Vector::splat(f32::NEG_INFINITY)),
            |(lo, hi), (a, b)| (lo.min(a), hi.max(b)),
        );
        if shapes.is_empty() || !min.is_finite() || !max.is_finite() {
            return Self {
                shapes: Vec::new(),
                min: Vector::ZERO,
                cell: CELL,
                columns: 0,
                rows: 0,
                first: vec![0],
                items: Vec::new(),
            };
        }
        let extent = (max - min).max(Vector::splat(1e-3));
        let cell = CELL.max(extent.max_element() / MAX_CELLS_PER_SIDE as f32);
        let columns = ((extent.x / cell).ceil() as usize).max(1);
        let rows = ((extent.y / cell).ceil() as usize).max(1);
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); columns * rows];
        for (i, shape) in shapes.iter().enumerate() {
            let (lo, hi) = shape.bounds();
            let (c0, r0) = Self::cell_of(min, cell, columns, rows, lo);
            let (c1, r1) = Self::cell_of(min, cell, columns, rows, hi);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    if shape.overlaps_cell(min + Vector::new(c as f32, r as f32) * cell, cell) {
                        lists[r * columns + c].push(i as u32);
                    }
                }
            }
        }
        let mut first = Vec::with_capacity(lists.len() + 1);
        let mut items = Vec::new();
        for list in lists {
            first.push(items.len() as u32);
            items.extend(list);
        }
        first.push(items.len() as u32);
        Self { shapes, min, cell, columns, rows, first, items }
    }

    /// Makes `near` cover every ray cast from within `origin_radius` of `centre` no farther than
    /// `reach`, against the static shapes and the `moving` ones but `own`.
    pub(crate) fn prepare(
        &self,
        near: &mut Neighbourhood,
        moving: &[Shape],
        own: Option<usize>,
        centre: Vector,
        reach: f32,
    ) {
        let current = near.centre.is_some_and(|c| (centre - c).length() <= SLACK);
        if !current {
            self.gather(near, centre, reach + SLACK);
            near.centre = Some(centre);
        }
        near.moving.clear();
        // Room for all at once, so the buffer is allocated on the first tick only.
        near.moving.reserve(moving.len());
        near.moving.extend(
            moving
                .iter()
                .enumerate()
                .filter(|&(i, s)| Some(i) != own && s.within(centre, reach))
                .map(|(i, _)| i as u32),
        );
    }

    fn gather(&self, near: &mut Neighbourhood, centre: Vector, radius: f32) {
        near.shapes.clear();
        near.shapes.reserve(MAX_NEAR);
        near.usable = false;
        if self.columns == 0 {
            near.usable = true;
            return;
        }
        let span = Vector::splat(radius);
        let (c0, r0) = Self::cell_of(self.min, self.cell, self.columns, self.rows, centre - span);
        let (c1, r1) = Self::cell_of(self.min, self.cell, self.columns, self.rows, centre + span);
        for r in r0..=r1 {
            for c in c0..=c1 {
                let cell = r * self.columns + c;
                let (a, b) = (self.first[cell] as usize, self.first[cell + 1] as usize);
                for &i in &self.items[a..b] {
                    if !near.shapes.contains(&i) && self.shapes[i as usize].within(centre, radius) {
                        if near.shapes.len() == MAX_NEAR {
                            near.shapes.clear();
                            return;
                        }
                        near.shapes.push(i);
                    }
                }
            }
        }
        near.usable = true;
    }

    /// The distance from `origin` along the unit `dir` to the nearest shape within `max`,
    /// static or among `moving`, if any; `near` must have been prepared for this ray.
    pub(crate) fn cast_near(
        &self,
        near: &Neighbourhood,
        moving: &[Shape],
        origin: Vector,
        dir: Vector,
        max: f32,
    ) -> Option<f32> {
        let fixed = if near.usable {
            nearest(near.shapes.iter().map(|&i| &self.shapes[i as usize]), origin, dir, max)
        } else {
            self.cast(origin, dir, max)
        };
        let limit = fixed.unwrap_or(max);
        let others = nearest(near.moving.iter().map(|&i| &moving[i as usize]), origin, dir, limit);
        match (fixed, others) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    fn cell_of(min: Vector, cell: f32, columns: usize, rows: usize, p: Vector) -> (usize, usize) {
        let q = (p - min) / cell;
        // `as usize` saturates negative and NaN values at 0.
        let clamp = |v: f32, n: usize| (v as usize).min(n - 1);
        (clamp(q.x, columns), clamp(q.y, rows))
    }

    /// The distance from `origin` along the unit `dir` to the nearest static shape within
    /// `max`, if any.
    pub(crate) fn cast(&self, origin: Vector, dir: Vector, max: f32) -> Option<f32> {
        if self.columns == 0 {
            return None;
        }
        let size = Vector::new(self.columns as f32, self.rows as f32) * self.cell;
        // Clip the ray to the grid: nothing static lies outside it.
        let (mut t0, mut t1) = (0.0f32, max);
        for axis in 0..2 {
            let (o, d, lo, hi) =
                (origin[axis], dir[axis], self.min[axis], self.min[axis] + size[axis]);
            if d == 0.0 {
                if o < lo || o > hi {
                    return None;
                }
            } else {
                let (a, b) = ((lo - o) / d, (hi - o) / d);
                t0 = greater(t0, lesser(a, b));
                t1 = lesser(t1, greater(a, b));
            }
        }
        if t0 > t1 {
            return None;
        }
        // Amanatides & Woo: walk the cells the ray crosses, nearest first.
        let start = origin + dir * t0;
        let (mut c, mut r) = Self::cell_of(self.min, self.cell, self.columns, self.rows, start);
        let step = |d: f32| if d > 0.0 { 1isize } else { -1 };
        let (sx, sy) = (step(dir.x), step(dir.y));
        let boundary = |i: usize, s: isize, lo: f32| {
            lo + (i as f32 + if s > 0 { 1.0 } else { 0.0 }) * self.cell
        };
        let next = |o: f32, d: f32, b: f32| if d == 0.0 { f32::INFINITY } else { (b - o) / d };
        let mut tx = next(origin.x, dir.x, boundary(c, sx, self.min.x));
        let mut ty = next(origin.y, dir.y, boundary(r, sy, self.min.y));
        let dtx = if dir.x == 0.0 { f32::INFINITY } else { self.cell / dir.x.abs() };
        let dty = if dir.y == 0.0 { f32::INFINITY } else { self.cell / dir.y.abs() };
        let mut best: Option<f32> = None;
        loop {
            let cell = r * self.columns + c;
            let (a, b) = (self.first[cell] as usize, self.first[cell + 1] as usize);
            for &i in &self.items[a..b] {
                let limit = best.unwrap_or(max);
                if let Some(t) = self.shapes[i as usize].cast(origin, dir, limit)
                    && best.is_none_or(|b| t < b)
                {
                    best = Some(t);
                }
            }
            let leave = lesser(tx, ty);
            // A hit inside this cell is nearer than anything in the cells beyond.
            if best.is_some_and(|t| t <= leave) || leave > t1 {
                return best;
            }
            if tx < ty {
                tx += dtx;
                let n = c as isize + sx;
                if n < 0 || n as usize >= self.columns {
                    return best;
                }
                c = n as usize;
            } else {
                ty += dty;
                let n = r as isize + sy;
                if n < 0 || n as usize >= self.rows {
                    return best;
                }
                r = n as usize;
            }
        }
    }
}

/// The nearest hit among `shapes` within `max`.
fn nearest<'a>(
    shapes: impl Iterator<Item = &'a Shape>,
    origin: Vector,
    dir: Vector,
    max: f32,
) -> Option<f32> {
    let mut best: Option<f32> = None;
    for shape in shapes {
        if let Some(t) = shape.cast(origin, dir, best.unwrap_or(max)) {
            best = Some(best.map_or(t, |b| lesser(b, t)));
        }
    }
    best
}

impl Shape {
    /// Whether any of the shape's bounds comes within `radius` of `centre`.
    fn within(&self, centre: Vector, radius: f32) -> bool {
        let (lo, hi) = self.bounds();
        (centre.clamp(lo, hi) - centre).length_squared() <= radius * radius
    }

    /// Whether the shape overlaps the square cell with lower-left corner `lo` and side `side`
    /// (conservative: its bounds are tested against the cell, a polygon's edges against the
    /// cell's corners).
    fn overlaps_cell(&self, lo: Vector, side: f32) -> bool {
        let hi = lo + Vector::splat(side);
        match self {
            Shape::Circle { centre, radius } => {
                let nearest = centre.clamp(lo, hi);
                (nearest - *centre).length_squared() <= radius * radius
            }
            Shape::Convex { edges } => {
                // Separating axes: the cell's two axes (the bounds) and each edge normal.
                let (a, b) = self.bounds();
                if a.x > hi.x || b.x < lo.x || a.y > hi.y || b.y < lo.y {
                    return false;
                }
                let corners = [lo, Vector::new(hi.x, lo.y), hi, Vector::new(lo.x, hi.y)];
                edges.iter().all(|(p, n)| corners.iter().any(|q| n.dot(*q - *p) <= 0.0))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rapier2d::prelude::{ColliderBuilder, PhysicsWorld, QueryFilter, Ray};

    /// A cluttered little world: circles, rotated boxes, walls and a polygon.
    fn clutter() -> Vec<Obstacle> {
        vec![
            Obstacle::Circle { centre: [1.0, 1.0], radius: 0.4 },
            Obstacle::Circle { centre: [-2.0, 0.5], radius: 0.15 },
            Obstacle::Box { centre: [2.5, -1.0], size: [0.6, 0.3], heading: 0.7 },
            Obstacle::Box { centre: [-1.0, -2.0], size: [1.2, 0.5], heading: -2.1 },
            Obstacle::Wall { from: [-3.0, 3.0], to: [3.0, 2.5], thickness: 0.1 },
            Obstacle::Wall { from: [3.5, -3.0], to: [3.5, 3.0], thickness: 0.2 },
            Obstacle::Polygon { points: vec![[0.0, -3.0], [1.0, -2.6], [0.6, -1.8], [-0.3, -2.2]] },
        ]
    }

    proptest! {
        /// The grid answers every ray as rapier's own solid ray cast does.
        #[test]
        fn agrees_with_rapier(x in -4.0f32..4.0, y in -4.0f32..4.0, angle in -3.2f32..3.2, max in 0.1f32..6.0) {
            let obstacles = clutter();
            let idx = index(&obstacles);
            let mut world = PhysicsWorld::new();
            for o in &obstacles {
                let (pose, shape) = o.shape().expect("valid");
                world.insert_collider(ColliderBuilder::new(shape).position(pose), None);
            }
            world.step();
            let (origin, dir) = (Vector::new(x, y), Vector::new(angle.cos(), angle.sin()));
            let ours = idx.cast(origin, dir, max);
            let theirs = world.cast_ray(&Ray::new(origin, dir), max, true, QueryFilter::default()).map(|(_, t)| t);
            match (ours, theirs) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-3, "ours {a}, rapier {b}"),
                (None, None) => {}
                // A ray that grazes a corner or ends right at a surface may go either way.
                (a, b) => {
                    let t = a.or(b).unwrap_or(0.0);
                    prop_assert!((t - max).abs() < 1e-3 || t < 1e-3, "ours {a:?}, rapier {b:?}");
                }
            }
        }
    }

    proptest! {
        /// Rays through a gathered neighbourhood, kept while the robot moves within the slack,
        /// answer exactly as rays walking the grid do, with few shapes near or many.
        #[test]
        fn neighbourhood_agrees_with_the_grid(
            x in -4.0f32..4.0, y in -4.0f32..4.0,
            moves in proptest::collection::vec((-0.2f32..0.2, -0.2f32..0.2), 1..6),
            rays in proptest::collection::vec((-3.2f32..3.2, 0.0f32..0.3, -3.2f32..3.2, 0.1f32..2.0), 1..12),
            dense in any::<bool>(),
        ) {
            let mut obstacles = clutter();
            if dense {
                for i in 0..40 {
                    let a = i as f32 * 0.7;
                    obstacles.push(Obstacle::Circle { centre: [x + 1.5 * a.cos(), y + 1.5 * a.sin()], radius: 0.05 });
                }
            }
            let idx = index(&obstacles);
            let moving = [Shape::Circle { centre: Vector::new(x + 0.8, y), radius: 0.2 }];
            let mut near = Neighbourhood::default();
            let mut centre = Vector::new(x, y);
            for (dx, dy) in moves {
                centre += Vector::new(dx, dy);
                let reach = 2.3;
                idx.prepare(&mut near, &moving, None, centre, reach);
                for &(bearing, offset, angle, max) in &rays {
                    let origin = centre + Vector::new(bearing.cos(), bearing.sin()) * offset;
                    let dir = Vector::new(angle.cos(), angle.sin());
                    let fixed = idx.cast(origin, dir, max);
                    let free = moving[0].cast(origin, dir, max);
                    let expected = match (fixed, free) { (Some(a), Some(b)) => Some(a.min(b)), (a, b) => a.or(b) };
                    prop_assert_eq!(idx.cast_near(&near, &moving, origin, dir, max), expected);
                }
            }
        }
    }

    #[test]
    fn neighbourhood_covers_moves_within_the_slack() {
        // A pillar just beyond the sensors' reach from where the set is gathered.
        let idx = index(&[Obstacle::Circle { centre: [2.45, 0.0], radius: 0.1 }]);
        let mut near = Neighbourhood::default();
        idx.prepare(&mut near, &[], None, Vector::ZERO, 2.3);
        assert_eq!(idx.cast_near(&near, &[], Vector::ZERO, Vector::X, 2.3), None);
        // Moved 0.25 m towards it (within the slack, so not gathered again): now in reach.
        let centre = Vector::new(0.25, 0.0);
        idx.prepare(&mut near, &[], None, centre, 2.3);
        let hit = idx.cast_near(&near, &[], centre, Vector::X, 2.3).expect("pillar in reach");
        assert!((hit - 2.1).abs() < 1e-5, "{hit}");
    }

    fn index(obstacles: &[Obstacle]) -> RayIndex {
        RayIndex::new(obstacles.iter().filter_map(Shape::of).collect())
    }

    #[test]
    fn circle_from_outside_inside_and_behind() {
        let c = Shape::Circle { centre: Vector::new(2.0, 0.0), radius: 0.5 };
        assert!((c.cast(Vector::ZERO, Vector::X, 5.0).expect("hit") - 1.5).abs() < 1e-6);
        assert_eq!(c.cast(Vector::new(2.0, 0.1), Vector::X, 5.0), Some(0.0), "inside: solid");
        assert_eq!(c.cast(Vector::ZERO, -Vector::X, 5.0), None, "behind");
        assert_eq!(c.cast(Vector::ZERO, Vector::X, 1.0), None, "out of reach");
    }

    #[test]
    fn box_faces_and_corners() {
        let b = Shape::of(&Obstacle::Box { centre: [2.0, 0.0], size: [1.0, 1.0], heading: 0.0 })
            .expect("box");
        assert!((b.cast(Vector::ZERO, Vector::X, 5.0).expect("hit") - 1.5).abs() < 1e-6);
        let diagonal = Vector::new(1.0, 1.0).normalize();
        assert!(b.cast(Vector::new(0.0, -1.0), diagonal, 5.0).is_some());
        assert_eq!(b.cast(Vector::new(0.0, 1.0), Vector::X, 5.0), None, "passes above");
        assert_eq!(b.cast(Vector::new(2.0, 0.0), Vector::Y, 5.0), Some(0.0), "inside");
    }

    #[test]
    fn grid_finds_the_nearest_across_cells() {
        let idx = index(&[
            Obstacle::Circle { centre: [5.0, 0.0], radius: 0.3 },
            Obstacle::Circle { centre: [2.0, 0.0], radius: 0.3 },
            Obstacle::Wall { from: [-1.0, -3.0], to: [-1.0, 3.0], thickness: 0.2 },
        ]);
        assert!((idx.cast(Vector::ZERO, Vector::X, 10.0).expect("hit") - 1.7).abs() < 1e-5);
        assert!((idx.cast(Vector::ZERO, -Vector::X, 10.0).expect("hit") - 0.9).abs() < 1e-5);
        assert_eq!(idx.cast(Vector::ZERO, Vector::Y, 10.0), None);
        assert_eq!(idx.cast(Vector::new(0.0, 10.0), Vector::X, 10.0), None, "outside the grid");
    }
}

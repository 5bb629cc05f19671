//! `office-tour`: a corridor with offices off both sides, each through a door and furnished;
//! the route tours several offices (in front of the door, through it, inside, back out) and
//! ends back where it started.

use rapier2d::prelude::Vector;

use super::draw::Draw;
use super::layout::Layout;
use crate::world::{Hall, Obstacle, Point};

/// Narrowest office along the corridor, m: a door and its jambs fit.
const MIN_ROOM: f32 = 2.2;
/// Least gap between a point the robot must reach inside an office and a wall or furniture, m.
const CLEAR: f32 = 0.6;
/// Fewest and most route points, the goal included.
const ROUTE_POINTS: (usize, usize) = (10, 60);

/// An office: which side of the corridor, its extent along it and its door.
struct Office {
    side: f32,
    x0: f32,
    x1: f32,
    door: f32,
    door_width: f32,
    depth: f32,
}

/// The corridor's cross-section: its half-width and the thickness of its walls, m.
#[derive(Clone, Copy)]
struct Corridor {
    half: f32,
    wall: f32,
}

impl Corridor {
    /// Where the wall on `side` of the corridor runs (its centre line), m.
    fn wall_line(self, side: f32) -> f32 {
        side * (self.half + self.wall / 2.0)
    }

    /// The outer face of the corridor's walls, m from its centre line.
    fn face(self) -> f32 {
        self.half + self.wall
    }
}

pub(super) fn draw(d: &mut Draw) -> Option<Layout> {
    let width = d.uniform(1.6, 2.5);
    let length = d.uniform(12.0, 30.0);
    let corridor = Corridor { half: width / 2.0, wall: d.uniform(0.1, 0.15) };
    let fits = (length / MIN_ROOM).floor() as usize;
    let count = d.int(4, 10).min(2 * fits);
    let left = d.int(count.saturating_sub(fits).max(1), (count - 1).min(fits));
    let depths = [d.uniform(3.0, 5.0), d.uniform(3.0, 5.0)];
    let mut offices = Vec::new();
    let mut obstacles = Vec::new();
    for (side, rooms, depth) in [(1.0, left, depths[0]), (-1.0, count - left, depths[1])] {
        offices_on(d, corridor, length, (side, rooms, depth), &mut offices, &mut obstacles);
    }

    let half = corridor.half;
    let start = [d.uniform(0.8, 2.0), d.uniform(-(half - CLEAR), half - CLEAR)];
    let (waypoints, visits, furniture) = tour(d, corridor, &offices)?;
    let goal =
        [(start[0] + d.uniform(-0.8, 0.8)).max(0.7), d.uniform(-(half - CLEAR), half - CLEAR)];
    let mut layout = Layout::new(
        format!(
            "A corridor {width:.2} m wide and {length:.1} m long with {} offices ({left} on its left); a tour of {visits} of them, {} route points.",
            offices.len(),
            waypoints.len() + 1
        ),
        start,
        d.uniform(-0.3, 0.3),
        goal,
    );
    obstacles.extend(furniture);
    layout.obstacles = obstacles;
    layout.waypoints = waypoints;
    layout.hall = Some(Hall {
        min: [0.0, -(corridor.face() + depths[1])],
        max: [length, corridor.face() + depths[0]],
        wall_thickness: 0.2,
    });
    Some(layout)
}

/// The `rooms` offices on one `side` of the corridor (`depth` m deep), side by side along its
/// `length`, each with a door: pushed onto `offices`, with the corridor wall's stretches
/// between the doors and the walls between the offices pushed onto `obstacles`.
fn offices_on(
    d: &mut Draw,
    corridor: Corridor,
    length: f32,
    (side, rooms, depth): (f32, usize, f32),
    offices: &mut Vec<Office>,
    obstacles: &mut Vec<Obstacle>,
) {
    let wall = corridor.wall;
    let line = corridor.wall_line(side);
    let shares: Vec<f32> = (0..rooms).map(|_| d.uniform(1.0, 2.0)).collect();
    let total: f32 = shares.iter().sum();
    let spare = length - MIN_ROOM * rooms as f32;
    let mut x = 0.0;
    let mut corridor_wall_from = -0.1;
    for (i, share) in shares.iter().enumerate() {
        let width = MIN_ROOM + spare * share / total;
        let (x0, x1) = (
            x + if i == 0 { 0.0 } else { wall / 2.0 },
            x + width - if i + 1 == rooms { 0.0 } else { wall / 2.0 },
        );
        let door_width = d.uniform(0.9, 1.2);
        let door = d.uniform(x0 + 0.3 + door_width / 2.0, x1 - 0.3 - door_width / 2.0);
        obstacles.push(Obstacle::Wall {
            from: [corridor_wall_from, line],
            to: [door - door_width / 2.0, line],
            thickness: wall,
        });
        corridor_wall_from = door + door_width / 2.0;
        if i + 1 < rooms {
            let at = x + width;
            obstacles.push(Obstacle::Wall {
                from: [at, line],
                to: [at, side * (corridor.face() + depth + 0.1)],
                thickness: wall,
            });
        }
        offices.push(Office { side, x0, x1, door, door_width, depth });
        x += width;
    }
    obstacles.push(Obstacle::Wall {
        from: [corridor_wall_from, line],
        to: [length + 0.1, line],
        thickness: wall,
    });
}

/// The tour: several offices, each entered and left through its door — mostly in the order of
/// their doors along the corridor, sometimes in any order — as its route points (the goal
/// left out), how many offices it visits, and every office's furniture. `None` if the route
/// has too few or too many points.
fn tour(
    d: &mut Draw,
    corridor: Corridor,
    offices: &[Office],
) -> Option<(Vec<Point>, usize, Vec<Obstacle>)> {
    let mut order: Vec<usize> = (0..offices.len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, d.int(0, i));
    }
    let visits = d.int(2, offices.len());
    if d.chance(0.7) {
        order[..visits].sort_by(|&a, &b| offices[a].door.total_cmp(&offices[b].door));
    }
    let mut waypoints = Vec::new();
    let mut furniture = Vec::new();
    for (k, office) in offices.iter().enumerate() {
        let visited = order[..visits].contains(&k);
        let insides = if visited { d.int(1, 2) } else { 0 };
        let points: Vec<Point> = (0..insides).map(|_| inside(d, office, corridor.face())).collect();
        furnish(d, office, corridor.face(), &points, &mut furniture);
        if visited {
            let p = order.iter().position(|&o| o == k).unwrap_or(0);
            let (door, s) = (office.door, office.side);
            let mut stops = vec![[door, s * (corridor.half - 0.5)], [door, corridor.wall_line(s)]];
            stops.extend(points);
            stops.push([door, corridor.wall_line(s)]);
            waypoints.push((p, stops));
        }
    }
    waypoints.sort_by_key(|(p, _)| *p);
    let waypoints: Vec<Point> = waypoints.into_iter().flat_map(|(_, stops)| stops).collect();
    (ROUTE_POINTS.0..=ROUTE_POINTS.1)
        .contains(&(waypoints.len() + 1))
        .then_some((waypoints, visits, furniture))
}

/// A point inside an office, clear of its walls; `face` is the corridor wall's outer face.
fn inside(d: &mut Draw, office: &Office, face: f32) -> Point {
    let x = d.uniform(office.x0 + CLEAR, office.x1 - CLEAR);
    let y = d.uniform(face + 1.0, face + office.depth - CLEAR);
    [x, office.side * y]
}

/// One to three pieces of furniture inside an office, clear of the way in from its door and
/// of the points the robot must reach.
fn furnish(
    d: &mut Draw,
    office: &Office,
    face: f32,
    keep_clear: &[Point],
    into: &mut Vec<Obstacle>,
) {
    let first = into.len();
    for _ in 0..d.int(1, 3) {
        for _ in 0..30 {
            let size = [d.uniform(0.4, 1.2), d.uniform(0.4, 0.8)];
            let heading = if d.chance(0.5) { 0.0 } else { std::f32::consts::FRAC_PI_2 }
                + d.uniform(-0.2, 0.2);
            let centre = [
                d.uniform(office.x0, office.x1),
                office.side * d.uniform(face, face + office.depth),
            ];
            let piece = Obstacle::Box { centre, size, heading };
            let Some((pose, shape)) = piece.shape() else { continue };
            let aabb = shape.compute_aabb(&pose);
            let (y0, y1) = (aabb.mins.y * office.side, aabb.maxs.y * office.side);
            let (near, far) = (y0.min(y1), y0.max(y1));
            let inside = aabb.mins.x > office.x0 + 0.05
                && aabb.maxs.x < office.x1 - 0.05
                && near > face + 0.05
                && far < face + office.depth - 0.05;
            // The doorway and 1.2 m in from it stay free.
            let door_way = aabb.maxs.x < office.door - office.door_width / 2.0 - 0.2
                || aabb.mins.x > office.door + office.door_width / 2.0 + 0.2
                || near > face + 1.2;
            let clear = keep_clear
                .iter()
                .all(|p| shape.distance_to_point(&pose, Vector::new(p[0], p[1]), true) >= CLEAR);
            let apart = into[first..].iter().all(|o| {
                o.shape().is_some_and(|(p, s)| {
                    crate::world::separation((&pose, &shape), (&p, &s)) > 0.05
                })
            });
            if inside && door_way && clear && apart {
                into.push(piece);
                break;
            }
        }
    }
}

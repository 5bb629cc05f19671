//! `crowd`: a corridor with people walking along it and across it (they give way, as people
//! do), benches and bins along the walls; the start at one end, the goal at the other.

use super::draw::Draw;
use super::layout::Layout;
use crate::world::{Hall, Obstacle, PathMode, Person, Point};

/// Least gap between the start or goal and the wall or a fixed obstacle, m.
const CLEAR: f32 = 0.6;
/// Tries to place one person before going on without them.
const TRIES: usize = 30;

pub(super) fn draw(d: &mut Draw) -> Option<Layout> {
    let width = d.uniform(2.5, 4.0);
    let length = d.uniform(10.0, 20.0);
    let half = width / 2.0;
    let start = [d.uniform(0.6, 1.0), d.uniform(-(half - CLEAR), half - CLEAR)];
    let goal = [length - d.uniform(0.6, 1.0), d.uniform(-(half - CLEAR), half - CLEAR)];

    // Benches and bins against the walls, away from both ends; each keeps its stretch of wall.
    let mut fixed = Vec::new();
    let mut stretches: Vec<(f32, f32)> = Vec::new();
    for _ in 0..d.int(1, 4) {
        let side = d.sign();
        let x = d.uniform(2.0, length - 2.0);
        let (obstacle, reach) = if d.chance(0.5) {
            let (long, deep) = (d.uniform(1.0, 1.8), d.uniform(0.4, 0.5));
            let y = side * (half - deep / 2.0 - d.uniform(0.0, 0.1));
            (Obstacle::Box { centre: [x, y], size: [long, deep], heading: 0.0 }, long / 2.0)
        } else {
            let radius = d.uniform(0.15, 0.25);
            let y = side * (half - radius - d.uniform(0.0, 0.1));
            (Obstacle::Circle { centre: [x, y], radius }, radius)
        };
        if stretches.iter().all(|(a, b)| x + reach + 0.3 < *a || x - reach - 0.3 > *b) {
            stretches.push((x - reach, x + reach));
            fixed.push(obstacle);
        }
    }

    let mut people: Vec<Person> = Vec::new();
    let wanted = d.int(3, 10);
    for _ in 0..wanted {
        for _ in 0..TRIES {
            let Some(person) = walker(d, length, half, &stretches) else { continue };
            let first = person.path[0];
            let last = person.path[person.path.len() - 1];
            let clear_of = |p: Point, q: Point, gap: f32| (p[0] - q[0]).hypot(p[1] - q[1]) >= gap;
            let r = person.radius;
            // Nobody starts on the robot or on someone else; nobody ends up standing at the goal.
            let ok = clear_of(first, start, r + 0.6)
                && people.iter().all(|o| clear_of(first, o.path[0], r + o.radius + 0.1))
                && (person.mode != PathMode::Once
                    || (clear_of(last, goal, r + 1.0) && clear_of(last, start, r + 1.0)));
            if ok {
                people.push(person);
                break;
            }
        }
    }
    if people.len() < 3 {
        return None;
    }
    let crossing = people.iter().filter(|p| (p.path[0][0] - p.path[1][0]).abs() < 1e-6).count();
    let mut layout = Layout::new(
        format!(
            "A corridor {width:.2} m wide and {length:.1} m long, {} people walking ({crossing} across), {} benches or bins.",
            people.len(),
            fixed.len()
        ),
        start,
        d.uniform(-0.3, 0.3),
        goal,
    );
    layout.hall = Some(Hall { min: [0.0, -half], max: [length, half], wall_thickness: 0.2 });
    layout.obstacles = fixed;
    layout.people = people;
    Some(layout)
}

/// Someone walking along the corridor (either way, back and forth or once) or across it
/// (back and forth; `None` where a bench is in the way), after a while of standing.
fn walker(d: &mut Draw, length: f32, half: f32, stretches: &[(f32, f32)]) -> Option<Person> {
    let radius = d.uniform(0.2, 0.3);
    let speed = d.uniform(0.5, 1.3);
    let start_delay = d.uniform(0.0, 8.0);
    let (path, mode) = if d.chance(0.5) {
        // Along a lane clear of the benches (at most 0.5 m deep, 0.1 m off the wall).
        let lane = d.uniform(-(half - 0.65 - radius), half - 0.65 - radius);
        let (a, b) =
            (d.uniform(radius + 0.3, 0.4 * length), d.uniform(0.6 * length, length - radius - 0.3));
        let (a, b) = if d.chance(0.5) { (a, b) } else { (b, a) };
        let mode = if d.chance(0.6) { PathMode::BackAndForth } else { PathMode::Once };
        (vec![[a, lane], [b, lane]], mode)
    } else {
        let x = d.uniform(2.0, length - 2.0);
        if stretches.iter().any(|(a, b)| x + radius + 0.2 >= *a && x - radius - 0.2 <= *b) {
            return None;
        }
        let y = half - radius - 0.05;
        let (from, to) = if d.chance(0.5) { (-y, y) } else { (y, -y) };
        (vec![[x, from], [x, to]], PathMode::BackAndForth)
    };
    Some(Person { radius, speed, path, mode, start_delay, yields: true })
}

//! `long-wall`: a straight wall between the start and the goal, crossed by the line between
//! them anywhere from a tenth to nine tenths along it, so either end may be the short way.

use std::f32::consts::FRAC_PI_2;

use super::draw::Draw;
use super::layout::Layout;
use crate::world::{Hall, Obstacle};

pub(super) fn draw(d: &mut Draw) -> Option<Layout> {
    let length = d.uniform(6.0, 20.0);
    let thickness = d.uniform(0.1, 0.2);
    let crossing = d.uniform(0.1, 0.9);
    let (before, after) = (d.uniform(1.0, 4.0), d.uniform(1.0, 4.0));
    // The line from start to goal crosses the wall (x = 0) at y = crossing · length.
    let at = crossing * length;
    let lateral = d.uniform(-2.0, 2.0);
    let start = [-before, at + lateral];
    let goal = [after, at - lateral * after / before];
    // Both ends beside the wall, not beyond its ends.
    let beside = |y: f32| (0.3..length - 0.3).contains(&y);
    if !(beside(start[1]) && beside(goal[1])) {
        return None;
    }
    let mut layout = Layout::new(
        format!(
            "A wall {length:.1} m long ({thickness:.2} m) between the start, {before:.1} m before it, and the goal, {after:.1} m behind it; their line crosses it {:.0}% along.",
            100.0 * crossing
        ),
        start,
        (goal[1] - start[1]).atan2(goal[0] - start[0]) + d.uniform(-FRAC_PI_2, FRAC_PI_2),
        goal,
    );
    layout.obstacles = vec![Obstacle::Wall { from: [0.0, 0.0], to: [0.0, length], thickness }];
    layout.hall = Some(Hall {
        min: [-before - d.uniform(0.8, 3.0), -d.uniform(1.5, 4.0)],
        max: [after + d.uniform(0.8, 3.0), length + d.uniform(1.5, 4.0)],
        wall_thickness: 0.2,
    });
    Some(layout)
}

//! `u-trap`: a U of three walls opening towards the start, the goal behind its base, in a
//! hall with room all round: go-to-goal alone drives into the U and stays there.

use std::f32::consts::FRAC_PI_3;

use super::draw::Draw;
use super::layout::Layout;
use crate::world::{Hall, Obstacle};

pub(super) fn draw(d: &mut Draw) -> Option<Layout> {
    let thickness = d.uniform(0.1, 0.2);
    let width = d.uniform(1.4, 3.5);
    let depth = d.uniform(1.0, 3.0);
    let before = d.uniform(1.5, 4.0);
    let behind = d.uniform(1.5, 4.0);
    // The U's axis passes beside the start, never so far that the start is not in front of it.
    let axis = d.uniform(-0.3, 0.3) * width;
    let (open, base) = (before, before + depth);
    let (right, left) = (axis - width / 2.0, axis + width / 2.0);
    let t = thickness;
    let wall = |from, to| Obstacle::Wall { from, to, thickness: t };
    let goal = [base + t + behind, axis + d.uniform(-width / 2.0, width / 2.0)];
    let mut layout = Layout::new(
        format!(
            "A U trap {width:.2} m wide and {depth:.2} m deep ({:.2} m walls) opening {before:.2} m ahead of the start; the goal {behind:.2} m behind its base.",
            thickness
        ),
        [0.0, 0.0],
        goal[1].atan2(goal[0]) + d.uniform(-FRAC_PI_3, FRAC_PI_3),
        goal,
    );
    layout.obstacles = vec![
        wall([open, left + t / 2.0], [base + t, left + t / 2.0]),
        wall([open, right - t / 2.0], [base + t, right - t / 2.0]),
        wall([base + t / 2.0, right - t], [base + t / 2.0, left + t]),
    ];
    let far = (base + t + 2.0).max(goal[0] + 0.6);
    layout.hall = Some(Hall {
        min: [-d.uniform(1.0, 3.0), right - t - d.uniform(2.0, 4.0)],
        max: [far + d.uniform(0.0, 2.0), left + t + d.uniform(2.0, 4.0)],
        wall_thickness: 0.2,
    });
    Some(layout)
}

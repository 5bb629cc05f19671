//! `doorway`: two or three rooms in a row, each dividing wall with one door somewhere along
//! it; the start in the first room, the goal in the last, rarely in line with a door.

use super::draw::Draw;
use super::layout::Layout;
use crate::world::{Hall, Obstacle};

/// Least gap from a wall, m, for the start and goal.
const CLEAR: f32 = 0.6;
/// Least distance from a door's edge to the room's corner, m.
const CORNER: f32 = 0.4;

pub(super) fn draw(d: &mut Draw) -> Option<Layout> {
    let rooms = d.int(2, 3);
    let width = d.uniform(3.0, 6.0);
    let lengths: Vec<f32> = (0..rooms).map(|_| d.uniform(3.0, 6.0)).collect();
    let mut obstacles = Vec::new();
    let mut doors = Vec::new();
    // Each room's inner extent along x.
    let mut extents = Vec::new();
    let mut x = 0.0;
    for (i, length) in lengths.iter().enumerate() {
        extents.push((x, x + length));
        x += length;
        if i + 1 < rooms {
            let thickness = d.uniform(0.1, 0.2);
            let door = d.uniform(0.8, 1.2);
            let centre = d.uniform(CORNER + door / 2.0, width - CORNER - door / 2.0);
            let at = x + thickness / 2.0;
            // Into the hall's walls at both ends, so no crack is left at the corners.
            let wall = |from, to| Obstacle::Wall { from, to, thickness };
            obstacles.push(wall([at, -0.1], [at, centre - door / 2.0]));
            obstacles.push(wall([at, centre + door / 2.0], [at, width + 0.1]));
            doors.push(format!("{door:.2} m"));
            x += thickness;
        }
    }
    let in_room = |d: &mut Draw, (x0, x1): (f32, f32)| {
        [d.uniform(x0 + CLEAR, x1 - CLEAR), d.uniform(CLEAR, width - CLEAR)]
    };
    let start = in_room(d, extents[0]);
    let goal = in_room(d, extents[rooms - 1]);
    let sizes: Vec<String> = lengths.iter().map(|l| format!("{l:.1}")).collect();
    let mut layout = Layout::new(
        format!(
            "{rooms} rooms in a row, {} m long and {width:.1} m wide, doors of {}; from the first room to the last.",
            sizes.join(" + "),
            doors.join(" and ")
        ),
        start,
        d.angle(),
        goal,
    );
    layout.obstacles = obstacles;
    layout.hall = Some(Hall { min: [0.0, 0.0], max: [x, width], wall_thickness: 0.2 });
    Some(layout)
}

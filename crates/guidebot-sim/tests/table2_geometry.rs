//! The built-in Table 2 scenarios follow the rules in scenarios/README.md: a 0.6 m box at 55%
//! of the last segment, a person's 3 m line across the middle of it, a wall 0.6 m to the left
//! of each segment along its middle 60%, all in the hall x -2..25 m, y -7..15 m.

use guidebot_sim::{Obstacle, Scenario};

/// A row of Table 2: goal, waypoint (cm), fixed obstacle, movable obstacle, wall.
type Row = ((f32, f32), Option<(f32, f32)>, bool, bool, bool);

/// Table 2 as the paper prints it.
const TABLE2: [Row; 8] = [
    ((404.0, 655.0), None, false, false, false),
    ((404.0, 655.0), None, true, false, false),
    ((404.0, 655.0), None, false, true, false),
    ((354.0, 956.0), Some((404.0, 655.0)), false, false, true),
    ((1360.0, 830.0), None, true, true, true),
    ((1280.0, 1298.0), Some((1360.0, 830.0)), true, false, true),
    ((845.0, -450.0), None, false, true, false),
    ((2230.0, -300.0), Some((845.0, -450.0)), true, true, true),
];

fn close(a: [f32; 2], b: [f32; 2]) -> bool {
    (a[0] - b[0]).hypot(a[1] - b[1]) < 2e-3
}

#[test]
fn table2_scenarios_follow_the_rules() {
    for (i, (goal, waypoint, fixed, movable, wall)) in TABLE2.into_iter().enumerate() {
        let name = format!("table2-test{}", i + 1);
        let s = Scenario::builtin(&name).expect("built-in");
        let cm = |p: (f32, f32)| [p.0 / 100.0, p.1 / 100.0];
        assert_eq!((s.start.x, s.start.y, s.start.heading), (0.0, 0.0, 0.0), "{name}");
        assert!(close(s.goal, cm(goal)), "{name} goal");
        assert_eq!(s.waypoints.len(), usize::from(waypoint.is_some()), "{name}");
        if let Some(w) = waypoint {
            assert!(close(s.waypoints[0], cm(w)), "{name} waypoint");
        }
        let hall = s.hall.expect("a hall");
        assert_eq!((hall.min, hall.max), ([-2.0, -7.0], [25.0, 15.0]), "{name}");

        let mut points = vec![[0.0, 0.0]];
        points.extend(s.waypoints.iter().copied());
        points.push(s.goal);
        let (a, b) = (points[points.len() - 2], points[points.len() - 1]);
        let along = |t: f32| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let boxes: Vec<_> =
            s.obstacles.iter().filter(|o| matches!(o, Obstacle::Box { .. })).collect();
        assert_eq!(boxes.len(), usize::from(fixed), "{name} fixed obstacle");
        if let Some(Obstacle::Box { centre, size, .. }) = boxes.first() {
            assert!(close(*centre, along(0.55)), "{name} box at 55%");
            assert_eq!(*size, [0.6, 0.6]);
        }
        assert_eq!(s.people.len(), usize::from(movable), "{name} person");
        if let Some(p) = s.people.first() {
            assert_eq!((p.radius, p.speed, p.path.len()), (0.25, 0.8, 2), "{name}");
            let (p0, p1) = (p.path[0], p.path[1]);
            assert!((p.path_length() - 3.0).abs() < 1e-3, "{name}: 3 m line");
            let seg = [b[0] - a[0], b[1] - a[1]];
            let line = [p1[0] - p0[0], p1[1] - p0[1]];
            assert!((seg[0] * line[0] + seg[1] * line[1]).abs() < 1e-3, "{name}: at right angles");
            // The line passes through the segment's middle.
            let mid = along(0.5);
            let cross = (mid[0] - p0[0]) * line[1] - (mid[1] - p0[1]) * line[0];
            assert!(cross.abs() / 3.0 < 2e-3, "{name}: through the middle");
        }
        let walls: Vec<_> =
            s.obstacles.iter().filter(|o| matches!(o, Obstacle::Wall { .. })).collect();
        assert_eq!(walls.len(), if wall { points.len() - 1 } else { 0 }, "{name} walls");
        for (segment, w) in points.windows(2).zip(walls) {
            let (p, q) = (segment[0], segment[1]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let length = dx.hypot(dy);
            let left = [-dy / length * 0.6, dx / length * 0.6];
            let at = |t: f32| [p[0] + t * dx + left[0], p[1] + t * dy + left[1]];
            if let Obstacle::Wall { from, to, .. } = w {
                assert!(
                    close(*from, at(0.2)) && close(*to, at(0.8)),
                    "{name}: wall {from:?}..{to:?}"
                );
            }
        }
    }
}

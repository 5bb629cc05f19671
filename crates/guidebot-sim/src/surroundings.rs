//! What an IR-SIM `rvo` robot avoids, as IR-SIM shows it to the behaviour: each obstacle and
//! each other robot as a disc round its centre (its radius and a 0.1 m buffer, with its
//! velocity), and walls as line segments.

use guidebot_core::Pose2;

use crate::rvo::Disc;
use crate::world::Obstacle;

/// What an `rvo` robot avoids: the other robots and the obstacles as discs, and walls as
/// segments `[x1, y1, x2, y2]`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Surroundings {
    /// The discs: obstacles, people and the other robots.
    pub discs: Vec<Disc>,
    /// The walls, each `[x1, y1, x2, y2]`, m.
    pub lines: Vec<[f64; 4]>,
}

/// IR-SIM widens every disc by this, m (`radius_extend`).
const BUFFER: f64 = 0.1;

/// A disc at `centre` of `radius` (before the buffer) going at `velocity`.
pub(crate) fn disc(centre: [f32; 2], radius: f32, velocity: [f32; 2]) -> Disc {
    Disc {
        x: f64::from(centre[0]),
        y: f64::from(centre[1]),
        vx: f64::from(velocity[0]),
        vy: f64::from(velocity[1]),
        r: f64::from(radius) + BUFFER,
    }
}

/// The fixed obstacles as `rvo` sees them: circles as they are, rectangles and polygons as the
/// disc round their centre that covers them, walls as their centre lines.
pub(crate) fn fixed<'a>(obstacles: impl Iterator<Item = &'a Obstacle>) -> Surroundings {
    let mut out = Surroundings::default();
    for o in obstacles {
        match o {
            Obstacle::Circle { centre, radius } => out.discs.push(disc(*centre, *radius, [0.0; 2])),
            Obstacle::Box { centre, size, .. } => {
                out.discs.push(disc(*centre, size[0].hypot(size[1]) / 2.0, [0.0; 2]));
            }
            Obstacle::Polygon { points } if !points.is_empty() => {
                let n = points.len() as f32;
                let c = points.iter().fold([0.0; 2], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
                let r = points.iter().map(|p| (p[0] - c[0]).hypot(p[1] - c[1])).fold(0.0, f32::max);
                out.discs.push(disc(c, r, [0.0; 2]));
            }
            Obstacle::Polygon { .. } => {}
            Obstacle::Wall { from, to, .. } => {
                out.lines.push([from[0], from[1], to[0], to[1]].map(f64::from))
            }
        }
    }
    out
}

/// Fills `around` for the robot `own`: the fixed obstacles, the moving ones and every other
/// robot.
pub(crate) fn fill(
    around: &mut Surroundings,
    fixed: &Surroundings,
    moving: &[Disc],
    robots: &[Disc],
    own: usize,
) {
    around.discs.clear();
    around.discs.extend_from_slice(&fixed.discs);
    around.discs.extend_from_slice(moving);
    let others = robots.iter().enumerate().filter(|(j, _)| *j != own).map(|(_, d)| *d);
    around.discs.extend(others);
    around.lines.clear();
    around.lines.extend_from_slice(&fixed.lines);
}

/// A robot's disc at `pose`, of footprint `radius`, going at `velocity`.
pub(crate) fn robot(pose: Pose2, radius: f32, velocity: [f32; 2]) -> Disc {
    disc([pose.x, pose.y], radius, velocity)
}

//! IR-SIM's reciprocal velocity obstacles (`rvo`, `hrvo` and `vo`), as its `rvo` behaviour
//! computes them (`irsim/lib/algorithm/rvo.py`, after Guo's RVO_Py_MAS): a cone of velocities
//! towards each neighbour disc and each line, a grid of reachable velocities 0.05 m/s apart, and
//! the one nearest the desired velocity outside every cone, or failing one the least penalised
//! (its distance from the desired velocity plus `factor` over the time to the nearest collision).
//! In `f64` throughout, as IR-SIM's numpy.

use serde::{Deserialize, Serialize};

/// Grid spacing of the candidate velocities, m/s.
const GRID: f64 = 0.05;

/// Which cones: reciprocal (each agent takes half the avoiding), hybrid, or plain velocity
/// obstacles (the neighbour is taken not to avoid).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RvoMode {
    /// Reciprocal velocity obstacles: the cone's apex halfway between the two velocities.
    #[default]
    Rvo,
    /// Hybrid reciprocal velocity obstacles.
    Hrvo,
    /// Velocity obstacles: the apex at the neighbour's velocity.
    Vo,
}

/// IR-SIM's `rvo` behaviour's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rvo {
    /// Largest speed along the world's x axis considered, m/s.
    pub vxmax: f32,
    /// Largest speed along the world's y axis considered, m/s.
    pub vymax: f32,
    /// How far from the current velocity the candidates reach in a step, m/s.
    pub acce: f32,
    /// Weight of the time to collision in the penalty when every candidate is in a cone.
    pub factor: f32,
    /// Which cones.
    pub mode: RvoMode,
    /// Neighbour discs farther than this are left out, m (line obstacles never are).
    pub neighbor_threshold: f32,
}

impl Default for Rvo {
    fn default() -> Self {
        Self {
            vxmax: 1.5,
            vymax: 1.5,
            acce: 1.0,
            factor: 1.0,
            mode: RvoMode::Rvo,
            neighbor_threshold: 3.0,
        }
    }
}

/// An agent or obstacle as a disc: where it is, how fast it goes in the world frame, and its
/// radius with IR-SIM's 0.1 m buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Disc {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub r: f64,
}

/// A cone: its apex and its left and right edges' directions.
type Cone = ([f64; 2], [f64; 2], [f64; 2]);

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - b[0] * a[1]
}

fn unit(angle: f64) -> [f64; 2] {
    [angle.cos(), angle.sin()]
}

/// The edges' angles of the cone from `ego` touching `other`, and its half angle; a neighbour
/// nearer than the two radii gives a half cone of 90 degrees.
fn cone_angles(ego: &Disc, other: &Disc) -> (f64, f64, f64) {
    let towards = (other.y - ego.y).atan2(other.x - ego.x);
    let reach = ego.r + other.r;
    let distance = (other.y - ego.y).hypot(other.x - ego.x).max(reach);
    let half = (reach / distance).clamp(-1.0, 1.0).asin();
    (towards + half, towards - half, half)
}

fn disc_cone(ego: &Disc, other: &Disc, mode: RvoMode) -> Cone {
    let (left, right, half) = cone_angles(ego, other);
    let rvo_apex = [(ego.vx + other.vx) / 2.0, (ego.vy + other.vy) / 2.0];
    let vo_apex = [other.vx, other.vy];
    let apex = match mode {
        RvoMode::Vo => vo_apex,
        RvoMode::Rvo => rvo_apex,
        RvoMode::Hrvo => {
            let towards = [other.x - ego.x, other.y - ego.y];
            let current = [ego.vx - rvo_apex[0], ego.vy - rvo_apex[1]];
            let dis_rv = (rvo_apex[0] - vo_apex[0]).hypot(rvo_apex[1] - vo_apex[1]);
            let radians_rv = (rvo_apex[1] - vo_apex[1]).atan2(rvo_apex[0] - vo_apex[0]);
            let mut apart = std::f64::consts::PI - 2.0 * half;
            if apart == 0.0 {
                apart += 0.01;
            }
            let along = dis_rv * (left - radians_rv).sin() / apart.sin();
            let [c, s] = unit(right);
            if cross(towards, current) <= 0.0 {
                [rvo_apex[0] - along * c, rvo_apex[1] - along * s]
            } else {
                [vo_apex[0] + along * c, vo_apex[1] + along * s]
            }
        }
    };
    (apex, unit(left), unit(right))
}

/// The cone of a line segment `[x1, y1, x2, y2]`: its span seen from `ego`, widened by the
/// angle `ego`'s radius makes at each end; the apex at rest.
fn segment_cone(ego: &Disc, [x1, y1, x2, y2]: [f64; 4]) -> Option<Cone> {
    if (x2 - x1).powi(2) + (y2 - y1).powi(2) < 1e-12 {
        return None;
    }
    let (a1, a2) = ((y1 - ego.y).atan2(x1 - ego.x), (y2 - ego.y).atan2(x2 - ego.x));
    let widen = |d: f64| {
        if d > 1e-6 { (ego.r / d.max(ego.r)).min(1.0).asin() } else { std::f64::consts::FRAC_PI_2 }
    };
    let (e1, e2) = (widen((x1 - ego.x).hypot(y1 - ego.y)), widen((x2 - ego.x).hypot(y2 - ego.y)));
    let apart = (a2 - a1).sin().atan2((a2 - a1).cos());
    let (left, right) = if apart >= 0.0 { (a2 + e2, a1 - e1) } else { (a1 + e1, a2 - e2) };
    Some(([0.0, 0.0], unit(left), unit(right)))
}

/// The candidates along one axis: within `acce` of `current` and `vmax` of rest, `GRID`
/// apart (numpy's `arange`), or the nearest admissible one if that window is empty.
fn axis(current: f64, acce: f64, vmax: f64) -> Vec<f64> {
    let (low, high) = ((current - acce).max(-vmax), (current + acce).min(vmax));
    if high <= low {
        return vec![current.max(-vmax).min(vmax)];
    }
    let n = ((high - low) / GRID).ceil() as usize;
    (0..n).map(|k| low + k as f64 * GRID).collect()
}

/// Time to collision with a segment at velocity `v`, or 1e6 if `v` does not meet it.
fn segment_time(ego: &Disc, v: [f64; 2], [x1, y1, x2, y2]: [f64; 4]) -> f64 {
    let (dx, dy) = (x2 - x1, y2 - y1);
    let length = dx.hypot(dy);
    if length < 1e-12 {
        return 1e6;
    }
    let (mut nx, mut ny) = (-dy / length, dx / length);
    if nx * (ego.x - x1) + ny * (ego.y - y1) < 0.0 {
        (nx, ny) = (-nx, -ny);
    }
    let gap = nx * (ego.x - x1) + ny * (ego.y - y1);
    let toward = -(nx * v[0] + ny * v[1]);
    if toward <= 1e-7 {
        return 1e6;
    }
    let t = ((gap - ego.r) / toward).max(0.0);
    let (cx, cy) = (ego.x + v[0] * t, ego.y + v[1] * t);
    let along = ((cx - x1) * dx + (cy - y1) * dy) / (length * length);
    let margin = ego.r / length;
    if (-margin..=1.0 + margin).contains(&along) { t } else { 1e6 }
}

/// The collision part of IR-SIM's penalty of a candidate `v` inside some cone: one over the
/// time to the soonest collision with a disc or segment (0 without any).
fn penalty_time(ego: &Disc, v: [f64; 2], near: &[Disc], lines: &[[f64; 4]]) -> f64 {
    let discs = near.iter().map(|m| {
        let distance = (m.x - ego.x).hypot(m.y - ego.y);
        let gap = (distance.powi(2) - (ego.r + m.r).powi(2)).max(0.0).sqrt();
        let closing = (2.0 * v[0] - ego.vx - m.vx).hypot(2.0 * v[1] - ego.vy - m.vy);
        gap / (closing + 1e-7)
    });
    let soonest = discs.chain(lines.iter().map(|s| segment_time(ego, v, *s))).reduce(f64::min);
    match soonest {
        None => 0.0,
        Some(0.0) => 1.0 / 0.0001,
        Some(t) => 1.0 / t,
    }
}

/// The velocity IR-SIM's `rvo` picks for `ego` heading at `desired` (world frame, m/s) among
/// `neighbours` and the line segments `lines`; also whether any neighbour was near enough to
/// count (a `diff` robot turns in place towards its goal when none was and it would stand).
pub(crate) fn velocity(
    ego: &Disc,
    desired: [f64; 2],
    neighbours: &[Disc],
    lines: &[[f64; 4]],
    p: &Rvo,
) -> ([f64; 2], bool) {
    let threshold = f64::from(p.neighbor_threshold);
    let near: Vec<Disc> = neighbours
        .iter()
        .filter(|m| (ego.x - m.x).powi(2) + (ego.y - m.y).powi(2) < threshold * threshold)
        .copied()
        .collect();
    let cones: Vec<Cone> = near
        .iter()
        .map(|m| disc_cone(ego, m, p.mode))
        .chain(lines.iter().filter_map(|s| segment_cone(ego, *s)))
        .collect();
    let acce = f64::from(p.acce);
    let xs = axis(ego.vx, acce, f64::from(p.vxmax));
    let ys = axis(ego.vy, acce, f64::from(p.vymax));
    let inside = |v: [f64; 2]| {
        cones.iter().any(|(apex, left, right)| {
            let rel = [v[0] - apex[0], v[1] - apex[1]];
            cross(*left, rel) <= 0.0 && cross(*right, rel) >= 0.0
        })
    };
    let mut best_free: Option<([f64; 2], f64)> = None;
    let mut best_penalised: Option<([f64; 2], f64)> = None;
    for &vx in &xs {
        for &vy in &ys {
            let v = [vx, vy];
            if inside(v) {
                let cost = f64::from(p.factor) * penalty_time(ego, v, &near, lines)
                    + (v[0] - desired[0]).hypot(v[1] - desired[1]);
                if best_penalised.is_none_or(|(_, c)| cost < c) {
                    best_penalised = Some((v, cost));
                }
            } else {
                let d = (v[0] - desired[0]).hypot(v[1] - desired[1]);
                if best_free.is_none_or(|(_, c)| d < c) {
                    best_free = Some((v, d));
                }
            }
        }
    }
    let chosen = best_free.or(best_penalised).map_or([0.0, 0.0], |(v, _)| v);
    (chosen, !near.is_empty() || !lines.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, vx: f64, vy: f64) -> Disc {
        Disc { x, y, vx, vy, r: 0.3 }
    }

    #[test]
    fn alone_it_takes_the_candidate_nearest_the_desired_velocity() {
        let p = Rvo { vxmax: 1.0, vymax: 1.0, acce: 1.0, ..Rvo::default() };
        let (v, crowded) = velocity(&at(0.0, 0.0, 0.5, 0.0), [1.0, 0.0], &[], &[], &p);
        assert!(!crowded);
        // The grid from -0.5 to 1.0 (exclusive) 0.05 apart: 0.95 is nearest 1.
        assert!((v[0] - 0.95).abs() < 1e-9 && v[1].abs() < 0.05 / 2.0, "{v:?}");
    }

    #[test]
    fn head_on_it_steps_aside_and_a_far_neighbour_is_left_out() {
        let p = Rvo { vxmax: 1.0, vymax: 1.0, acce: 1.0, ..Rvo::default() };
        let ego = at(0.0, 0.0, 1.0, 0.0);
        let (v, crowded) = velocity(&ego, [1.0, 0.0], &[at(2.0, 0.0, -1.0, 0.0)], &[], &p);
        assert!(crowded);
        // Straight on is inside the cone; the choice turns off the line towards the other.
        assert!(v[1].abs() > 0.2, "{v:?}");
        let (far, crowded) = velocity(&ego, [1.0, 0.0], &[at(9.0, 0.0, -1.0, 0.0)], &[], &p);
        assert!(!crowded && far[1].abs() < 0.05, "beyond the 3 m threshold: {far:?}");
        // A wall across the way is avoided the same way.
        let (w, _) = velocity(&ego, [1.0, 0.0], &[], &[[1.0, -2.0, 1.0, 2.0]], &p);
        assert!(w[0] < 0.9, "{w:?}");
    }
}

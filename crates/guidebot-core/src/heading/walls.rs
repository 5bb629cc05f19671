//! Walls of known direction, learnt while the heading is sure, by which later sightings set
//! the heading right again.

use super::*;

/// How many wall directions [`KnownWalls`] keeps.
const KNOWN_WALLS: usize = 4;
/// A wall is learnt only while the heading is this sure, rad.
const LEARN_DOUBT: f32 = 0.05;
/// Two walls learnt within this of each other are one, rad.
const RECOGNISE: f32 = 0.05;
/// A wall seen this tick is taken for a known one within this of its direction, rad (one
/// pair of echoes reads a wall's angle to about 0.05 rad), plus twice the heading's doubt...
const SIGHTING: f32 = 0.12;
/// ...but never beyond this: a wall this far off a known one is another wall.
const RECOGNISE_AT_MOST: f32 = 0.3;
/// The two sides' sightings set the heading alike within this, rad (each side's smoothed
/// correction wanders by about a hundredth either way).
const PAIR_AGREE: f32 = 0.03;

/// The difference `to - from` of two line directions (angles modulo π), in `(-π/2, π/2]`.
pub(crate) fn direction_between(from: f32, to: f32) -> f32 {
    wrap_angle(2.0 * angle_between(from, to)) / 2.0
}

/// Directions of straight walls in the world frame, learnt while the heading was sure, by
/// which later sightings of the same walls set the heading right again.
///
/// A building's walls do not turn: a corridor's walls seen at the start, when the heading is
/// known, still run the same way at its far end, where odometry on a crooked drive and a
/// compass near steel may both be wrong. A held wall whose direction (as the heading estimate
/// puts it) is near a known one is taken to be parallel to it, and the difference is the
/// heading's error. Directions are lines, modulo π.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct KnownWalls {
    /// Direction (rad, modulo π) and the heading's doubt when it was learnt (rad).
    walls: [(f32, f32); KNOWN_WALLS],
    len: u8,
    /// Each side's sighting under way (left, right).
    sightings: [Option<Sighting>; 2],
    /// Each side's distance to drive before its next sighting, m.
    cooldown: [f32; 2],
}

impl KnownWalls {
    #[cfg(test)]
    /// The directions known, rad modulo π, with the doubt each was learnt with.
    pub(crate) fn directions(&self) -> &[(f32, f32)] {
        &self.walls[..usize::from(self.len)]
    }

    /// Learns a wall's direction (rad, any of its two senses), taken while the heading's doubt
    /// was `doubt` (rad); returns whether it was kept. A direction already known is not
    /// learnt twice (the surer of the two is kept); with the table full, the least sure
    /// direction gives way to a surer one. Not while the heading is unsure.
    pub(crate) fn learn(&mut self, direction: f32, doubt: f32) -> bool {
        if !(direction.is_finite() && doubt.is_finite() && (0.0..LEARN_DOUBT).contains(&doubt)) {
            return false;
        }
        let direction = direction_between(0.0, direction);
        let len = usize::from(self.len);
        let same = self.walls[..len]
            .iter()
            .position(|&(known, _)| direction_between(known, direction).abs() < RECOGNISE);
        let slot = match same {
            Some(i) if self.walls[i].1 <= doubt => return false,
            Some(i) => i,
            None if len < KNOWN_WALLS => {
                self.len += 1;
                len
            }
            None => {
                let worst = (0..KNOWN_WALLS)
                    .max_by(|&a, &b| self.walls[a].1.total_cmp(&self.walls[b].1))
                    .unwrap_or(0);
                if self.walls[worst].1 <= doubt {
                    return false;
                }
                worst
            }
        };
        self.walls[slot] = (direction, doubt);
        true
    }

    /// The heading the walls seen this tick say the robot has (`angles`: each side's wall's
    /// angle in the robot frame, rad), given the estimate `heading` and its doubt (rad),
    /// with the doubt of the known walls they were taken for; `None` if none was taken for a
    /// known wall long enough. `turned` (rad) and `driven` (m) are this tick's raw odometry.
    ///
    /// A side's sighting counts once it has been taken for the same known wall, reading
    /// steadily, for [`SIGHTING_TICKS`] ticks in a row: a door's jamb or a corner seen while
    /// passing reads a direction that changes as the robot moves, a wall does not. While it
    /// counts, the wall must turn in the robot frame as odometry says the robot turns, but for
    /// a slow drift: a column seen from a robot circling it reads a steady angle however far
    /// the robot turns, and taken for a wall it would hold the heading estimate still while
    /// the robot circles on. A side whose surface failed that test makes no sighting for a
    /// cool-down distance.
    pub(crate) fn heading_from(
        &mut self,
        heading: f32,
        angles: [Option<f32>; 2],
        doubt: f32,
        turned: f32,
        driven: f32,
    ) -> Option<(f32, f32)> {
        let doubt = if doubt.is_finite() { doubt.max(0.0) } else { f32::INFINITY };
        let turned = if turned.is_finite() { turned } else { 0.0 };
        let driven = if driven.is_finite() { driven.abs() } else { 0.0 };
        let within = (SIGHTING + 2.0 * doubt).min(RECOGNISE_AT_MOST);
        let (mut sum, mut count, mut learnt) = (0.0, 0.0, 0.0_f32);
        for ((angle, sighting), cooldown) in
            angles.into_iter().zip(&mut self.sightings).zip(&mut self.cooldown)
        {
            *cooldown = (*cooldown - driven).max(0.0);
            let seen = angle.filter(|a| a.is_finite() && *cooldown == 0.0);
            let nearest = seen.and_then(|angle| {
                (0..usize::from(self.len))
                    .map(|i| (i, direction_between(heading + angle, self.walls[i].0)))
                    .filter(|(_, c)| c.abs() < within)
                    .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                    .map(|(i, c)| (i, c, angle))
            });
            let Some((wall, correction, angle)) = nearest else {
                *sighting = None;
                continue;
            };
            let steady = sighting.filter(|s| {
                usize::from(s.wall) == wall && (correction - s.correction).abs() < SIGHTING_STEADY
            });
            let next = match steady {
                Some(s) => s.next(correction, angle, turned, driven),
                None => Sighting::new(wall, correction, angle),
            };
            if !next.turns_with_odometry() {
                *sighting = None;
                *cooldown = super::COOLDOWN;
                continue;
            }
            *sighting = Some(next);
            if next.ticks >= SIGHTING_TICKS {
                sum += correction;
                count += 1.0;
                learnt = learnt.max(self.walls[wall].1);
            }
        }
        (count > 0.0).then(|| (wrap_angle(heading + sum / count), learnt))
    }

    /// Which sides' walls (left, right) were taken for a known wall long enough this tick.
    pub(crate) fn sighted(&self) -> [bool; 2] {
        self.sightings.map(|s| s.is_some_and(|s| s.ticks >= SIGHTING_TICKS))
    }

    /// The heading correction both sides' walls agree on (rad, their smoothed sightings'
    /// mean), if both were taken for known walls long enough and agree within
    /// [`PAIR_AGREE`]: a corridor's two walls, which a door's jamb or a cupboard on one side
    /// does not mimic.
    pub(crate) fn paired(&self) -> Option<f32> {
        match self.sightings {
            [Some(left), Some(right)]
                if left.ticks >= SIGHTING_TICKS
                    && right.ticks >= SIGHTING_TICKS
                    && (left.correction - right.correction).abs() < PAIR_AGREE =>
            {
                Some((left.correction + right.correction) / 2.0)
            }
            _ => None,
        }
    }

    #[cfg(test)]
    /// Forgets the sightings under way (the heading estimate was set anew).
    pub(crate) fn lose_sight(&mut self) {
        self.sightings = [None; 2];
    }
}

/// A side's run of ticks on which its wall was taken for the same known one.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sighting {
    /// Index of the known wall.
    wall: u8,
    /// The heading correction it implies, smoothed, rad.
    correction: f32,
    ticks: u16,
    /// Odometry's turn since the sighting began, rad, and the distance driven, m.
    turned: f32,
    driven: f32,
    /// The wall's angle in the robot frame when the sighting began, as the readings say it
    /// was (each reading plus odometry's turn since): their mean over the first
    /// [`SIGHTING_TICKS`], and smoothed over all, rad. A wall's stays put.
    first: f32,
    then: f32,
}

impl Sighting {
    fn new(wall: usize, correction: f32, angle: f32) -> Self {
        let wall = u8::try_from(wall).unwrap_or(u8::MAX);
        Sighting { wall, correction, ticks: 1, turned: 0.0, driven: 0.0, first: angle, then: angle }
    }

    /// The sighting with one more tick's reading.
    fn next(self, correction: f32, angle: f32, turned: f32, driven: f32) -> Self {
        let ticks = self.ticks.saturating_add(1);
        let turned = self.turned + turned;
        let then = angle + turned;
        let first = if ticks <= SIGHTING_TICKS {
            self.first + (then - self.first) / f32::from(ticks)
        } else {
            self.first
        };
        Sighting {
            wall: self.wall,
            correction: self.correction + SIGHTING_SMOOTHING * (correction - self.correction),
            ticks,
            turned,
            driven: self.driven + driven,
            first,
            then: self.then + SIGHTING_SMOOTHING * (then - self.then),
        }
    }

    /// Whether the surface has turned in the robot frame as odometry says the robot did, but
    /// for noise and a slow drift.
    fn turns_with_odometry(&self) -> bool {
        // As much drift as odometry may show before the wheels' scale is learnt: the walls
        // that matter most are those seen on a crooked drive.
        let allowed = super::DRIFT_BASE + DRIFT_UNLEARNT * self.driven;
        self.ticks <= SIGHTING_TICKS || (self.then - self.first).abs() <= allowed
    }
}

/// Ticks in a row a side's wall must be taken for the same known wall before it corrects the
/// heading (0.2 s at 100 Hz)...
const SIGHTING_TICKS: u16 = 20;
/// ...each reading within this of the smoothed correction, rad (one echo pair reads an angle
/// to about 0.05 rad)...
const SIGHTING_STEADY: f32 = 0.15;
/// ...which takes this share of each tick's.
const SIGHTING_SMOOTHING: f32 = 0.1;

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

    #[test]
    fn directions_are_lines() {
        assert!((direction_between(0.1, 0.3) - 0.2).abs() < 1e-6);
        // A wall along 3.1 rad is the wall along -0.04 rad.
        assert!((direction_between(0.0, 3.1) - (3.1 - PI)).abs() < 1e-5);
        assert!(direction_between(0.0, PI / 2.0 + 0.1) < 0.0);
        assert!(direction_between(0.0, f32::NAN).is_finite());
    }

    #[test]
    fn walls_are_learnt_once_and_only_while_the_heading_is_sure() {
        let mut walls = KnownWalls::default();
        assert!(walls.learn(0.4, 0.01));
        assert!(!walls.learn(0.4 + PI, 0.02), "the same wall's other sense, less sure");
        assert!(walls.learn(0.42, 0.005), "surer: replaces it");
        assert_eq!(walls.directions().len(), 1);
        assert!(!walls.learn(1.2, 0.2), "heading unsure");
        assert!(!walls.learn(f32::NAN, 0.0));
        assert!(!walls.learn(1.0, f32::INFINITY));
        for (i, d) in [1.0, 1.4, -0.8].into_iter().enumerate() {
            assert!(walls.learn(d, 0.02 + 0.001 * i as f32));
        }
        assert_eq!(walls.directions().len(), KNOWN_WALLS);
        // Full: a surer wall takes the least sure one's place; a less sure one is refused.
        assert!(!walls.learn(0.0, 0.04));
        assert!(walls.learn(0.0, 0.001));
        assert!(!walls.directions().iter().any(|&(d, _)| (d + 0.8).abs() < 1e-6));
    }

    #[test]
    fn a_corridor_s_two_walls_pair_and_one_side_does_not() {
        let mut corridor = KnownWalls::default();
        corridor.learn(0.0, 0.01);
        // Both walls of a corridor along 0 rad, seen from a robot heading 0.05 (the estimate
        // says 0.08): each side sets the heading alike.
        let both = [Some(-0.05), Some(-0.05 + PI)];
        for _ in 0..SIGHTING_TICKS {
            assert_eq!(corridor.paired(), None, "not before both are steady");
            corridor.heading_from(0.08, both, 0.02, 0.0, 0.0);
        }
        let correction = corridor.paired().expect("a pair");
        assert!((correction + 0.03).abs() < 1e-5, "{correction}");
        // One side alone, or two sides that disagree (a cupboard at an angle), is no pair.
        let mut one = KnownWalls::default();
        one.learn(0.0, 0.01);
        let mut askew = one;
        for _ in 0..2 * SIGHTING_TICKS {
            one.heading_from(0.08, [Some(-0.05), None], 0.02, 0.0, 0.0);
            askew.heading_from(0.08, [Some(-0.05), Some(0.05)], 0.02, 0.0, 0.0);
        }
        assert!(one.heading_from(0.08, [Some(-0.05), None], 0.02, 0.0, 0.0).is_some());
        assert_eq!(one.paired(), None);
        assert_eq!(askew.paired(), None);
    }

    #[test]
    fn a_known_wall_seen_steadily_sets_the_heading_right() {
        let mut walls = KnownWalls::default();
        walls.learn(0.5, 0.01);
        // The estimate says 0.58; the wall, known to run along 0.5, is seen at -0.02 rad in the
        // robot frame, so the robot heads 0.52.
        let seen = [Some(-0.02), None];
        for _ in 1..SIGHTING_TICKS {
            assert_eq!(walls.heading_from(0.58, seen, 0.05, 0.0, 0.0), None, "not yet steady");
        }
        let (heading, doubt) = walls.heading_from(0.58, seen, 0.05, 0.0, 0.0).expect("steady");
        assert!((heading - 0.52).abs() < 1e-5, "{heading}");
        assert_eq!(doubt, 0.01);
        // A surface running 0.6 rad off every known wall is not one of them.
        let mut walls2 = walls;
        walls2.lose_sight();
        for _ in 0..2 * SIGHTING_TICKS {
            assert_eq!(
                walls2.heading_from(0.58, [Some(0.6), Some(f32::NAN)], 0.05, 0.0, 0.0),
                None
            );
        }
        // A jamb whose direction jumps about is never steady.
        let mut jamb = walls;
        jamb.lose_sight();
        for i in 0..4 * SIGHTING_TICKS {
            let angle = if i % 2 == 0 { -0.15 } else { 0.1 };
            assert_eq!(jamb.heading_from(0.58, [Some(angle), None], 0.05, 0.0, 0.0), None);
        }
    }

    #[test]
    fn a_column_circled_is_not_taken_for_a_known_wall() {
        let mut walls = KnownWalls::default();
        walls.learn(0.0, 0.01);
        // Circling a column 1.6 m away at 0.35 m/s (0.22 rad/s), the pair reads its surface
        // at a steady angle; the estimate, held by that reading, does not turn, but odometry
        // does.
        let (driven, turned) = (0.0035, 0.0035 / 1.6);
        let measured = (0..200)
            .filter(|_| walls.heading_from(0.0, [Some(0.0), None], 0.0, turned, driven).is_some())
            .count();
        assert!(measured < 40, "taken for a wall on {measured} ticks");
        // A wall beside a robot that really drives straight goes on measuring.
        let mut straight = walls;
        straight.lose_sight();
        let mut straight_ticks = 0;
        for _ in 0..200 {
            straight_ticks += usize::from(
                straight.heading_from(0.0, [Some(0.0), None], 0.0, 0.0, driven).is_some(),
            );
        }
        assert_eq!(straight_ticks, 200 - usize::from(SIGHTING_TICKS) + 1);
    }
}

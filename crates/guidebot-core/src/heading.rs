//! Heading fusion: odometry's smooth but drifting heading corrected by an absolute one
//! (compass, or a wall seen by the side ultrasonic pair) through a complementary filter; the
//! drift's cause (one wheel larger than the other) learnt from the corrections; and a gate
//! that keeps a compass near steel out of the fusion.

use crate::geometry::{angle_between, wrap_angle};

/// A complementary filter on angles with time constant `tau`.
///
/// Each update moves the prediction towards the measurement by `dt / (tau + dt)` of their
/// wrapped difference, so a compass reading of 179° and a prediction of -179° pull 2° apart,
/// not 358°. Over times much shorter than `tau` the prediction (odometry) dominates; over
/// longer times the measurement does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HeadingFusion {
    /// Time constant, s. Zero trusts the measurement completely.
    pub time_constant: f32,
}

impl HeadingFusion {
    /// The fraction of the innovation applied over `dt` seconds, in `[0, 1]`.
    pub(crate) fn gain(&self, dt: f32) -> f32 {
        if !(dt > 0.0 && dt.is_finite()) {
            return 0.0;
        }
        let tau = if self.time_constant.is_finite() { self.time_constant.max(0.0) } else { 0.0 };
        dt / (tau + dt)
    }

    /// The fused heading from a prediction and a measurement, both in rad, over `dt` seconds.
    ///
    /// A non-finite measurement leaves the prediction unchanged.
    pub(crate) fn fuse(&self, predicted: f32, measured: f32, dt: f32) -> f32 {
        if !measured.is_finite() {
            return wrap_angle(predicted);
        }
        wrap_angle(predicted + self.gain(dt) * angle_between(predicted, measured))
    }
}

/// How fast the right wheel's scale is learnt from heading corrections, per (rad · m).
///
/// A right wheel larger than believed turns the robot left of where odometry says, so an
/// absolute heading reads left of the estimate (a positive innovation `e`) while the right
/// wheel drives forward (positive travel `D_r`); the scale grows by `RATE · e · D_r` each
/// tick, which learns a 3% mismatch in about 10 s of driving.
const LEARN_RATE: f32 = 3.0;

/// Learns the right wheel's radius relative to the left's (the configured one) from the
/// corrections an absolute heading makes to the odometry's.
///
/// Odometry on wheels of unequal radii drifts in heading at a rate proportional to the right
/// wheel's travel (eq. 3 with `D_r` scaled); learnt, that scale corrects both the heading and
/// the distance the right wheel covers, so a robot that will not drive straight is not also
/// short of its goal. The left wheel is the reference: its radius is the configured one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct WheelScaleLearner {
    /// The learnt scale's deviation from 1.
    error: f32,
    /// How far the right wheel has travelled under an absolute heading so far, m.
    learnt_over: f32,
}

/// Before any learning, odometry may drift this much in heading per metre against a true
/// compass (a 3% mismatch on a 0.3 m axle is 0.1 rad/m), rad/m...
const DRIFT_UNLEARNT: f32 = 0.15;
/// ...and once the scale is learnt, this much (noise and what is left of the mismatch).
const DRIFT_LEARNT: f32 = 0.04;
/// The allowance shrinks from one to the other over this much learning, m.
const LEARNING_DISTANCE: f32 = 5.0;

impl WheelScaleLearner {
    /// The right wheel's learnt radius over the left's.
    pub(crate) fn scale(&self) -> f32 {
        1.0 + self.error
    }

    /// How much heading drift per metre of travel odometry may still show against a true
    /// compass, rad/m: large before the scale is learnt, small after.
    pub(crate) fn drift_allowance(&self) -> f32 {
        let learnt = (self.learnt_over / LEARNING_DISTANCE).min(1.0);
        DRIFT_UNLEARNT + (DRIFT_LEARNT - DRIFT_UNLEARNT) * learnt
    }

    /// Takes one correction: `innovation` (absolute heading minus estimate, rad) seen while
    /// the right wheel travelled `right_travel` m; returns the new scale (within ±10%).
    pub(crate) fn learn(&mut self, innovation: f32, right_travel: f32) -> f32 {
        let step = LEARN_RATE * innovation * right_travel;
        if step.is_finite() {
            let (lo, hi) = crate::odometry::RIGHT_SCALE_RANGE;
            self.error = (self.error + step).clamp(lo - 1.0, hi - 1.0);
            self.learnt_over += right_travel.abs();
        }
        self.scale()
    }
}

/// A stretch of travel over which the compass's turn is compared with the odometry's.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stretch {
    /// The filtered difference of the compass and odometry's heading when it began, rad.
    difference: f32,
    /// How far odometry has turned since, rad.
    turned: f32,
    /// How far the robot has driven since, m.
    travelled: f32,
}

/// A stretch ends after this much travel, m...
const STRETCH: f32 = 0.25;
/// ...or this much turning, rad.
const STRETCH_TURN: f32 = 0.5;
/// The compass and odometry may disagree by this much over a stretch, rad, plus the
/// odometry's drift allowance per metre of it.
const AGREE: f32 = 0.03;
/// Odometry's turns are less sure than its straights (the wheels slip as they turn in place):
/// a stretch may disagree by this much more per radian turned.
const AGREE_PER_RADIAN: f32 = 0.1;
/// A compass found disturbed is trusted again once it reads within this of the estimate, rad,
/// or...
const RESUME: f32 = 0.04;
/// ...once this many stretches in a row have agreed (the estimate itself may have drifted
/// while the compass was left out).
const RESUME_STRETCHES: u8 = 3;
/// Time constant of the filter on the compass-odometry difference the gate compares, s.
const GATE_FILTER: f32 = 0.15;
/// A stretch counts as steady when the compass and odometry turned alike within this, rad,
/// plus [`STEADY_PER_METRE`] per metre and [`STEADY_PER_RADIAN`] per radian of it: about a
/// third of what passes the gate, what a compass far from steel and a learnt drive show.
const STEADY: f32 = 0.02;
const STEADY_PER_METRE: f32 = 0.04;
const STEADY_PER_RADIAN: f32 = 0.05;
/// Steady stretches in a row (a metre of travel) that make the compass a referee for walls.
const PROVEN_STRETCHES: u8 = 4;
/// Time constant of the filter on the compass's offset from the heading estimate, s.
const OFFSET_FILTER: f32 = 0.5;
/// A proven compass has also read within this of the estimate lately, rad...
const PROVEN_OFFSET: f32 = 0.02;
/// ...and then contradicts a heading farther than this from its reading, rad (twice what a
/// compass's noise and a wall's angle from one pair of echoes differ by).
const CONTRADICTS: f32 = 0.04;

/// Keeps a disturbed compass (steel in a wall, a lift) out of the heading fusion.
///
/// Gating each reading on its distance from the estimate fails against a disturbance that
/// comes on smoothly: the estimate follows the compass as it drifts. A disturbance does,
/// however, turn the compass where the wheels do not turn the robot, so the gate compares
/// increments: over each short stretch of travel (or turning), the compass's turn against
/// the odometry's. A stretch that disagrees marks the compass disturbed; it is trusted again
/// once a stretch agrees and it reads near the estimate, or a few stretches in a row agree
/// (the disturbance has passed, or the estimate drifted while the compass was left out).
///
/// What is filtered (against the compass's noise) is the difference of the compass and a
/// heading integrated from odometry alone, not the compass itself: a filtered compass lags a
/// turning robot, and that lag would read as a disturbance on every turn.
///
/// A compass whose turns have matched the wheels' closely for a metre and that reads where
/// the estimate is also referees the walls ([`contradicts`](Self::contradicts)): a side pair
/// of echoes that takes a door jamb or a cupboard for a known wall reads the heading a few
/// hundredths of a radian off, and such a compass tells it so.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct CompassGate {
    /// The heading odometry alone has turned through since the gate began, rad.
    turned: f32,
    /// The filtered difference of the compass and `turned`, rad.
    filtered: Option<f32>,
    stretch: Option<Stretch>,
    disturbed: bool,
    /// Stretches in a row that agreed.
    agreed: u8,
    /// Stretches in a row that agreed within the steady bound.
    steady: u8,
    /// The filtered difference of the compass and the heading estimate, rad.
    offset: f32,
    /// This tick's reading, rad.
    reading: Option<f32>,
}

impl CompassGate {
    #[cfg(test)]
    /// Whether the compass is held to be disturbed now.
    pub(crate) fn is_disturbed(&self) -> bool {
        self.disturbed
    }

    /// Whether this tick's reading, from a compass proven steady, puts the heading farther
    /// than [`CONTRADICTS`] from `heading` (rad).
    pub(crate) fn contradicts(&self, heading: f32) -> bool {
        let proven =
            !self.disturbed && self.steady >= PROVEN_STRETCHES && self.offset.abs() < PROVEN_OFFSET;
        proven && self.reading.is_some_and(|r| angle_between(r, heading).abs() > CONTRADICTS)
    }

    /// Takes this tick's compass reading (world frame, rad, if any), the heading estimate, how
    /// far odometry turned and drove this tick (`None` without encoders: then there is
    /// nothing to judge the compass by, and it is passed), and how much heading drift per metre
    /// odometry may show ([`WheelScaleLearner::drift_allowance`]); returns the reading if it
    /// may be fused.
    pub(crate) fn check(
        &mut self,
        compass: Option<f32>,
        estimate: f32,
        odometry: Option<(f32, f32)>,
        drift_allowance: f32,
        dt: f32,
    ) -> Option<f32> {
        self.reading = compass.filter(|c| c.is_finite());
        let raw = self.reading?;
        let offset = angle_between(estimate, raw);
        if offset.is_finite() {
            let gain = HeadingFusion { time_constant: OFFSET_FILTER }.gain(dt);
            self.offset += gain * (offset - self.offset);
        }
        let Some((turned, moved)) = odometry.filter(|(t, m)| t.is_finite() && m.is_finite()) else {
            self.stretch = None;
            self.filtered = None;
            return Some(raw);
        };
        self.turned = wrap_angle(self.turned + turned);
        let difference = angle_between(self.turned, raw);
        let gain = HeadingFusion { time_constant: GATE_FILTER }.gain(dt);
        let filtered = match self.filtered {
            Some(f) => wrap_angle(f + gain * angle_between(f, difference)),
            None => difference,
        };
        self.filtered = Some(filtered);
        let stretch = self.stretch.get_or_insert(Stretch {
            difference: filtered,
            turned: 0.0,
            travelled: 0.0,
        });
        stretch.turned += turned;
        stretch.travelled += moved.abs();
        let disagreement = angle_between(stretch.difference, filtered);
        let allowed =
            AGREE + drift_allowance * stretch.travelled + AGREE_PER_RADIAN * stretch.turned.abs();
        let done = stretch.travelled >= STRETCH || stretch.turned.abs() >= STRETCH_TURN;
        if disagreement.abs() > allowed {
            self.disturbed = true;
            self.agreed = 0;
            self.steady = 0;
            self.stretch = None;
        } else if done {
            self.agreed = self.agreed.saturating_add(1);
            let steady = STEADY
                + STEADY_PER_METRE * stretch.travelled
                + STEADY_PER_RADIAN * stretch.turned.abs();
            self.steady =
                if disagreement.abs() <= steady { self.steady.saturating_add(1) } else { 0 };
            let near = angle_between(estimate, raw).abs() < RESUME;
            if near || self.agreed >= RESUME_STRETCHES {
                self.disturbed = false;
            }
            self.stretch = None;
        }
        (!self.disturbed).then_some(raw)
    }
}

/// How many wall directions [`KnownWalls`] keeps.
pub(crate) const KNOWN_WALLS: usize = 4;
/// A wall is learnt only while the heading is this sure, rad.
const LEARN_DOUBT: f32 = 0.05;
/// Two walls learnt within this of each other are one, rad.
const RECOGNISE: f32 = 0.05;
/// A wall seen this tick is taken for a known one within this of its direction, rad (one
/// pair of echoes reads a wall's angle to about 0.05 rad), plus twice the heading's doubt...
const SIGHTING: f32 = 0.12;
/// ...but never beyond this: a wall this far off a known one is another wall.
const RECOGNISE_AT_MOST: f32 = 0.3;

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
                *cooldown = crate::tracker::COOLDOWN;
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
        let allowed = crate::tracker::DRIFT_BASE + DRIFT_UNLEARNT * self.driven;
        self.ticks <= SIGHTING_TICKS || (self.then - self.first).abs() <= allowed
    }
}

/// Ticks in a row a side's wall must be taken for the same known wall before it corrects the
/// heading (0.2 s at 100 Hz)...
pub(crate) const SIGHTING_TICKS: u16 = 20;
/// ...each reading within this of the smoothed correction, rad (one echo pair reads an angle
/// to about 0.05 rad)...
const SIGHTING_STEADY: f32 = 0.15;
/// ...which takes this share of each tick's.
const SIGHTING_SMOOTHING: f32 = 0.1;

/// How sure the heading estimate is, rad: zero at a known pose, grown by odometry's drift
/// allowance for each metre the right wheel travels, and set back when a known wall is
/// recognised.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct HeadingDoubt(f32);

impl HeadingDoubt {
    /// The doubt, rad.
    pub(crate) fn get(self) -> f32 {
        self.0
    }

    /// Grows the doubt by `drift_allowance` (rad/m) for `right_travel` m.
    pub(crate) fn grow(&mut self, drift_allowance: f32, right_travel: f32) {
        let grown = self.0 + drift_allowance * right_travel.abs();
        if grown.is_finite() {
            self.0 = grown;
        }
    }

    /// Sets the doubt (a known pose, a recognised wall), rad.
    pub(crate) fn set(&mut self, doubt: f32) {
        if doubt.is_finite() {
            self.0 = doubt.max(0.0);
        }
    }
}

/// The offset from a compass's zero to the world's +x, found by averaging at rest.
///
/// A single reading would bake its noise into every heading after it; the circular mean of
/// `heading - compass` over the readings of a calibration window does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CompassOffset {
    /// Summing unit vectors of `heading - compass` so far.
    Collecting {
        /// Sum of the sines.
        sin: f32,
        /// Sum of the cosines.
        cos: f32,
        /// Readings summed.
        count: u32,
    },
    /// The offset, rad: world heading = compass + offset.
    Fixed(f32),
}

impl Default for CompassOffset {
    fn default() -> Self {
        Self::Collecting { sin: 0.0, cos: 0.0, count: 0 }
    }
}

impl CompassOffset {
    /// Adds a reading taken while the heading is known to be `heading` (rad).
    pub(crate) fn collect(&mut self, compass: f32, heading: f32) {
        if let Self::Collecting { sin, cos, count } = self
            && compass.is_finite()
            && heading.is_finite()
        {
            let d = angle_between(compass, heading);
            let (s, c) = crate::math::sin_cos(d);
            *sin += s;
            *cos += c;
            *count += 1;
        }
    }

    /// Ends collecting: the mean of what was collected, or, if nothing was, the offset that
    /// maps `compass` to `heading` now.
    pub(crate) fn fix(&mut self, compass: f32, heading: f32) -> f32 {
        let offset = match *self {
            Self::Fixed(offset) => offset,
            Self::Collecting { sin, cos, count } if count > 0 => crate::math::atan2(sin, cos),
            Self::Collecting { .. } => angle_between(compass, heading),
        };
        let offset = wrap_angle(offset);
        *self = Self::Fixed(offset);
        offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

    #[test]
    fn compass_offset_is_the_circular_mean() {
        let mut c = CompassOffset::default();
        // Offsets of 3.1 and -3.1 rad average to π, not 0.
        c.collect(0.0, 3.1);
        c.collect(0.0, -3.1);
        let offset = c.fix(0.0, 0.0);
        assert!((offset.abs() - PI).abs() < 1e-4, "{offset}");
        assert_eq!(c.fix(1.0, 1.0), offset, "fixed stays fixed");
        let mut empty = CompassOffset::default();
        assert!((empty.fix(0.5, 0.2) + 0.3).abs() < 1e-6);
    }

    #[test]
    fn converges_to_measurement() {
        let f = HeadingFusion { time_constant: 0.5 };
        let mut h = 0.0;
        for _ in 0..1000 {
            h = f.fuse(h, 1.0, 0.01);
        }
        assert!((h - 1.0).abs() < 1e-4);
    }

    #[test]
    fn pulls_the_short_way_across_the_wrap() {
        let f = HeadingFusion { time_constant: 0.0 };
        let predicted = PI - 0.01;
        let fused = f.fuse(predicted, -PI + 0.01, 0.01);
        assert!((fused - (-PI + 0.01)).abs() < 1e-5);
        let half = HeadingFusion { time_constant: 0.01 };
        let mid = half.fuse(predicted, -PI + 0.01, 0.01);
        assert!((mid.abs() - PI).abs() < 1e-5, "half way is ±π, got {mid}");
    }

    #[test]
    fn the_scale_grows_when_the_robot_turns_left_of_odometry() {
        let mut learner = WheelScaleLearner::default();
        for _ in 0..1000 {
            learner.learn(0.01, 0.0035);
        }
        assert!(learner.scale() > 1.03, "{}", learner.scale());
        // Backing up, the same wheel turns the robot the other way.
        let mut back = WheelScaleLearner::default();
        back.learn(-0.01, -0.0035);
        assert!(back.scale() > 1.0);
        for _ in 0..1_000_000 {
            learner.learn(1.0, 1.0);
        }
        assert_eq!(learner.scale(), crate::odometry::RIGHT_SCALE_RANGE.1);
        assert_eq!(learner.learn(f32::NAN, 1.0), crate::odometry::RIGHT_SCALE_RANGE.1);
    }

    #[test]
    fn a_compass_that_turns_where_the_wheels_do_not_is_gated() {
        let mut gate = CompassGate::default();
        let allowance = DRIFT_LEARNT;
        let straight = Some((0.0, 0.0035));
        // Straight along 0.5 rad: the compass agrees and is passed.
        for _ in 0..100 {
            assert_eq!(gate.check(Some(0.5), 0.5, straight, allowance, 0.01), Some(0.5));
        }
        // Steel: the compass drifts 0.3 rad per metre while the wheels drive straight.
        let mut reading = 0.5;
        let mut passed = 0;
        for _ in 0..100 {
            reading += 0.3 * 0.0035;
            let fused = gate.check(Some(reading), 0.5, straight, allowance, 0.01);
            passed += usize::from(fused.is_some());
        }
        // Found out within 0.3 m (86 ticks), and nothing fused after.
        assert!(gate.is_disturbed());
        assert!(passed < 86, "{passed} of 100 disturbed readings fused");
        // Past the steel: the compass reads true again and agrees; it is trusted again.
        for _ in 0..300 {
            gate.check(Some(0.5), 0.5, straight, allowance, 0.01);
        }
        assert!(!gate.is_disturbed());
        assert_eq!(gate.check(None, 0.5, straight, allowance, 0.01), None);
        assert_eq!(gate.check(Some(f32::NAN), 0.5, straight, allowance, 0.01), None);
        // Without odometry there is nothing to judge by: the reading is passed.
        assert_eq!(gate.check(Some(2.0), 0.5, None, allowance, 0.01), Some(2.0));
        // An unlearnt wheel mismatch drifts like a mild disturbance: before learning, the
        // allowance lets it through.
        let learner = WheelScaleLearner::default();
        let mut gate = CompassGate::default();
        let mut reading = 0.5;
        for _ in 0..300 {
            reading += 0.1 * 0.0035;
            gate.check(Some(reading), reading, straight, learner.drift_allowance(), 0.01);
        }
        assert!(!gate.is_disturbed());
    }

    #[test]
    fn only_a_compass_proven_steady_referees_the_walls() {
        let mut gate = CompassGate::default();
        let straight = Some((0.0, 0.0035));
        // Not yet proven: 0.7 m of agreement is under the metre it takes.
        for _ in 0..200 {
            gate.check(Some(0.5), 0.5, straight, DRIFT_LEARNT, 0.01);
        }
        assert!(!gate.contradicts(0.6));
        // Past a metre of steady agreement it contradicts a wall 0.06 rad off, not one
        // within its noise.
        for _ in 0..200 {
            gate.check(Some(0.5), 0.5, straight, DRIFT_LEARNT, 0.01);
        }
        assert!(gate.contradicts(0.56) && gate.contradicts(0.44));
        assert!(!gate.contradicts(0.52) && !gate.contradicts(0.48));
        // A compass reading away from the estimate has not shown it is right: no referee.
        let mut offset = gate;
        for _ in 0..100 {
            offset.check(Some(0.55), 0.5, straight, DRIFT_LEARNT, 0.01);
        }
        assert!(!offset.contradicts(0.6) && !offset.contradicts(0.45));
        // Nor is one that drifts 0.2 rad/m where the wheels drive straight (steel that came
        // on gently), though before the drive is learnt the gate still passes it.
        let mut drifting = CompassGate::default();
        let mut reading = 0.5;
        for _ in 0..600 {
            reading += 0.2 * 0.0035;
            let passed = drifting.check(Some(reading), reading, straight, DRIFT_UNLEARNT, 0.01);
            assert!(passed.is_some());
        }
        assert!(!drifting.contradicts(reading + 0.1));
        // Without a reading this tick, nothing is contradicted.
        gate.check(None, 0.5, straight, DRIFT_LEARNT, 0.01);
        assert!(!gate.contradicts(0.6));
    }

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

    #[test]
    fn doubt_grows_with_travel_and_ignores_nonsense() {
        let mut doubt = HeadingDoubt::default();
        doubt.grow(0.1, -2.0);
        assert!((doubt.get() - 0.2).abs() < 1e-6);
        doubt.grow(f32::NAN, 1.0);
        doubt.set(f32::INFINITY);
        assert!((doubt.get() - 0.2).abs() < 1e-6);
        doubt.set(-1.0);
        assert_eq!(doubt.get(), 0.0);
    }

    #[test]
    fn a_compass_that_turns_with_the_robot_is_not_gated() {
        // Turning in place at 1.5 rad/s for two turns: the compass reads the true heading, and
        // odometry agrees but for 3% (wheel slip). A filtered compass would lag the turn by
        // 0.2 rad; the gate filters the difference instead, which does not lag.
        let mut gate = CompassGate::default();
        let mut heading = 0.0_f32;
        for _ in 0..840 {
            heading = wrap_angle(heading + 0.015);
            let odometry = Some((0.015 * 0.97, 0.0));
            let passed = gate.check(Some(heading), heading, odometry, DRIFT_UNLEARNT, 0.01);
            assert_eq!(passed, Some(heading));
        }
        assert!(!gate.is_disturbed());
    }

    #[test]
    fn bad_inputs_change_nothing() {
        let f = HeadingFusion { time_constant: 0.5 };
        assert_eq!(f.fuse(0.3, f32::NAN, 0.01), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, -1.0), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, f32::NAN), 0.3);
    }
}

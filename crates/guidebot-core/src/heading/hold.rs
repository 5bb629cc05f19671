//! The straight-move heading hold: walls seen by a side's ultrasonic pair give the heading
//! while the robot drives straight — a wall held since the move began measures how far the
//! robot has turned since, and the walls surveyed at rest at the start become walls of known
//! direction ([`walls`](super::walls)).

use crate::config::Config;
use crate::geometry::{
    Side, angle_between, cross, direction_defined, length, normalize_with_norm, wrap_angle,
};
use crate::math;
use crate::odometry::WheelTravel;
use crate::sensors::{Scan, SensorGeometry};
use crate::wall_map::WallLine;

/// A wall seen by one side's ultrasonic pair when a straight move began.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WallReference {
    side: Side,
    /// The wall's angle in the robot frame then, rad.
    wall_angle: f32,
    /// The heading estimate then, rad.
    heading: f32,
    /// How far odometry says the robot has turned since, rad.
    odometry_turn: f32,
    /// Distance driven since, m.
    travelled: f32,
    /// The wall's angle in the robot frame now, smoothed over the last ticks (one echo pair
    /// is noisy: 1 cm on a 0.3 m baseline is 0.05 rad), rad.
    seen: f32,
    /// Over the probation, the sums and counts of what the readings say the wall's angle
    /// was when the move began, for its first and second halves: `wall_angle` is their mean,
    /// and a surface whose halves disagree is curved (a column), not a wall.
    halves: [f32; 2],
    counts: [u16; 2],
    /// Whether the wall has been offered to the known walls since its probation ended.
    placed: bool,
}

/// Share of each tick's wall angle in the smoothed one.
const SMOOTHING: f32 = 0.1;
/// One reading this far (rad) from the smoothed angle is not the wall held.
const OUTLIER: f32 = 0.2;
/// The probation's two halves may disagree by this much (rad): a wall's do only by noise.
const HALVES: f32 = 0.05;

impl WallReference {
    /// Takes one tick of the move: the wall's angle read now (if any), and what odometry
    /// drove and turned. `None`: the wall is lost (no reading this tick, an outlier, a curved
    /// surface, a turn of [`WALL_TURN`] or more, or a turn the wall and odometry disagree on);
    /// else `Some` of the heading it measures, `None` while still on probation.
    fn follow(&mut self, angle: Option<f32>, driven: f32, turned: f32) -> Option<Option<f32>> {
        self.odometry_turn += turned;
        self.travelled += driven;
        if let Some(angle) = angle.filter(|a| angle_between(self.seen, *a).abs() < OUTLIER) {
            self.seen = wrap_angle(self.seen + SMOOTHING * angle_between(self.seen, angle));
            let on_probation = self.travelled < PROBATION;
            if on_probation {
                // The wall's angle when the move began, as this reading says it was
                // (angles of a wall held are well inside ±π/2: plain sums will do).
                let then = angle + self.odometry_turn;
                let half = usize::from(2.0 * self.travelled >= PROBATION);
                self.halves[half] += then;
                self.counts[half] = self.counts[half].saturating_add(1);
                let n = self.counts[0] + self.counts[1];
                self.wall_angle = (self.halves[0] + self.halves[1]) / f32::from(n.max(1));
            }
            let [first, second] = [0, 1].map(|h| self.halves[h] / f32::from(self.counts[h].max(1)));
            let curved = !on_probation && self.counts[1] > 0 && (first - second).abs() > HALVES;
            let wall_turn = angle_between(self.seen, self.wall_angle);
            let drift = wall_turn - self.odometry_turn;
            let allowed = DRIFT_BASE + DRIFT_PER_METRE * self.travelled;
            if !curved && wall_turn.abs() < WALL_TURN && drift.abs() <= allowed {
                return Some(
                    (self.travelled >= PROBATION).then(|| wrap_angle(self.heading + wall_turn)),
                );
            }
        }
        None
    }
}

/// The straight-move heading hold: on a straight move beside a wall, the side ultrasonic pair
/// measures how far the robot has turned since the move began.
///
/// With the pair's front and rear echoes at `d_f` and `d_r`, the wall's angle in the robot
/// frame is `atan((d_f - d_r) / baseline)` (mirrored on the right); the wall does not turn, so
/// any change in that angle is the robot turning, which odometry on a crooked drive misses.
///
/// Only a straight wall may be held against. When the hold begins, the other sensors looking
/// out of that side must see points on the pair's line; then, over a probation distance, the
/// turn the wall reports may differ from the turn odometry reports only by a slow drift. A
/// pillar or a passing person turns much faster than any crooked drive drifts, so it is
/// dropped before it is used, and no new wall is taken for a cool-down distance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct HeadingHold {
    reference: Option<WallReference>,
    cooldown: f32,
}

/// Largest wall angle (rad) that counts as "parallel" when a hold begins.
const PARALLEL: f32 = 0.25;
/// A straight move does not turn this far (rad); a wall that says it did has changed.
const WALL_TURN: f32 = 0.1;
/// A confirming ray that reads nothing objects to a wall this much within its reach, m (its
/// readings near the end of its range are unreliable).
const REACH_MARGIN: f32 = 0.1;
/// Farthest reading (m) of a confirming ray that tests the pair's line.
const CONFIRM_RANGE: f32 = 0.5;
/// Largest distance (m) of a confirming point from the ultrasonic pair's line.
const STRAIGHTNESS: f32 = 0.035;
/// Disagreement (rad) allowed between the wall's and odometry's turn, for sensor noise...
pub(crate) const DRIFT_BASE: f32 = 0.03;
/// ...plus this much per metre driven (rad/m), for the drift being corrected.
const DRIFT_PER_METRE: f32 = 0.1;
/// Distance (m) a wall must stay consistent before it is used.
const PROBATION: f32 = 0.15;
/// Distance (m) after a dropped wall before another is taken.
pub(crate) const COOLDOWN: f32 = 0.5;

impl HeadingHold {
    #[cfg(test)]
    /// Whether a wall reference is held (possibly still on probation).
    pub(crate) fn is_holding(&self) -> bool {
        self.reference.is_some()
    }

    /// Whether a wall past its probation is held: the hold measures the heading now.
    pub(crate) fn is_measuring(&self) -> bool {
        self.reference.is_some_and(|r| r.travelled >= PROBATION)
    }

    /// The held wall's direction in the world frame (rad, modulo π) as the heading estimate
    /// put it when the hold began, once the probation is over and until the wall is placed.
    pub(crate) fn unplaced(&self) -> Option<f32> {
        self.reference
            .filter(|r| !r.placed && r.travelled >= PROBATION)
            .map(|r| wrap_angle(r.heading + r.wall_angle))
    }

    /// Marks the held wall placed: offered to the known walls, learnt or not.
    pub(crate) fn place(&mut self) {
        if let Some(r) = &mut self.reference {
            r.placed = true;
        }
    }

    /// A heading measurement from the wall for this tick, or `None` when no wall is held (the
    /// caller falls back to the compass).
    ///
    /// `travel` is this tick's raw odometry; `straight` says whether a straight move is under
    /// way, and when it is not the reference is dropped.
    pub(crate) fn observe(
        &mut self,
        config: &Config,
        walls: [Option<f32>; 2],
        heading_estimate: f32,
        travel: Option<WheelTravel>,
        straight: bool,
    ) -> Option<f32> {
        let (driven, turned) =
            travel.map_or((0.0, 0.0), |t| t.driven_and_turned(config.drive.axle_length));
        self.cooldown = (self.cooldown - driven).max(0.0);
        if !straight {
            self.reference = None;
            return None;
        }
        if let Some(mut reference) = self.reference.take() {
            let angle = walls[side_index(reference.side)];
            return match reference.follow(angle, driven, turned) {
                Some(measured) => {
                    self.reference = Some(reference);
                    measured
                }
                None => {
                    self.cooldown = COOLDOWN;
                    None
                }
            };
        }
        if self.cooldown > 0.0 {
            return None;
        }
        let parallel = [Side::Left, Side::Right].into_iter().find_map(|side| {
            let angle = walls[side_index(side)]?;
            (angle.abs() < PARALLEL).then_some((side, angle))
        });
        if let Some((side, angle)) = parallel {
            self.reference = Some(WallReference {
                side,
                wall_angle: angle,
                heading: wrap_angle(heading_estimate),
                odometry_turn: 0.0,
                travelled: 0.0,
                seen: angle,
                halves: [angle, 0.0],
                counts: [1, 0],
                placed: false,
            });
        }
        None
    }
}

/// Ticks of a survey a side's wall must be seen on to count.
const SURVEY_TICKS: u16 = 10;
/// A surveyed wall's readings must agree this well: the length of the mean of their unit
/// doubled-angle vectors (1 when all agree; 0.95 is about 0.16 rad of spread).
const SURVEY_AGREEMENT: f32 = 0.95;
/// Two walls surveyed within this of parallel are taken to be, rad (three times the spread
/// of the difference of two sides' mean angles over a 50-tick survey).
const SURVEY_PARALLEL: f32 = 0.03;

/// The walls beside a robot at rest (the start-up calibration window), their angles in the
/// robot frame and distances averaged over the ticks it stands: the first known walls.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct WallSurvey {
    /// Per side (left, right): the sums of the cosine and sine of twice the angle (angles of
    /// lines are averaged doubled) and of the distance, and the readings summed.
    sums: [(f32, f32, f32, u16); 2],
}

impl WallSurvey {
    /// Takes one tick's walls, as [`wall_lines`] reads them.
    pub(crate) fn observe(&mut self, walls: [Option<WallLine>; 2]) {
        for (wall, sums) in walls.into_iter().zip(&mut self.sums) {
            if let Some(line) = wall {
                let (sin, cos) = math::sin_cos(2.0 * line.angle);
                let (c, s, d, n) = sums;
                *c += cos;
                *s += sin;
                *d += line.distance;
                *n = n.saturating_add(1);
            }
        }
    }

    /// The walls surveyed, if seen often enough and steadily.
    pub(crate) fn lines(&self) -> [Option<WallLine>; 2] {
        let mut lines = self.sums.map(|(c, s, d, n)| {
            let steady = n >= SURVEY_TICKS && math::hypot(c, s) >= SURVEY_AGREEMENT * f32::from(n);
            steady.then(|| WallLine { angle: math::atan2(s, c) / 2.0, distance: d / f32::from(n) })
        });
        // A corridor's two walls are parallel: read together, their direction is surer than
        // either's.
        if let [Some(left), Some(right)] = &mut lines
            && super::direction_between(left.angle, right.angle).abs() < SURVEY_PARALLEL
        {
            let [(cl, sl, _, _), (cr, sr, _, _)] = self.sums;
            let both = math::atan2(sl + sr, cl + cr) / 2.0;
            left.angle = both;
            right.angle = both;
        }
        lines
    }
}

/// The straight walls beside the robot this tick (left, right), as [`wall_line`] reads them:
/// read once a tick for everything that holds a wall.
pub(crate) fn wall_lines(
    sensors: &SensorGeometry,
    scan: &Scan,
    max_range: f32,
) -> [Option<WallLine>; 2] {
    [Side::Left, Side::Right].map(|side| wall_line(sensors, scan, side, max_range))
}

/// Where `side`'s entry is in a (left, right) pair.
fn side_index(side: Side) -> usize {
    usize::from(side == Side::Right)
}

/// The straight wall seen by one side's ultrasonic pair (robot frame), if both
/// echoes are valid and within `max_range`, and the other sensors looking out of that side do
/// not object: one that reads near must see a point on the pair's line, and one that reads
/// nothing must have been too short to reach the line. A wall near enough for them to test
/// must be confirmed by one of them; beyond, in a wide corridor, only the pair sees it (the
/// probation of [`HeadingHold`] and the known walls' directions still test it).
fn wall_line(
    sensors: &SensorGeometry,
    scan: &Scan,
    side: Side,
    max_range: f32,
) -> Option<WallLine> {
    let (front, rear) = sensors.ultrasonic_pair(side)?;
    let rays = sensors.rays();
    let readings = scan.readings();
    // A scan read with another layout may be shorter than these indices: no wall then.
    let (df, dr) = ((*readings.get(front)?)?, (*readings.get(rear)?)?);
    let (ray_front, ray_rear) = (rays.get(front)?, rays.get(rear)?);
    if df > max_range || dr > max_range {
        return None;
    }
    let (pf, pr) = (ray_front.point_at(df), ray_rear.point_at(dr));
    let norm = length(pf - pr);
    let along = normalize_with_norm(pf - pr, norm);
    let nearest = df.min(dr);
    let mut confirmed = false;
    // The rays looking straight out of `side`, other than the pair, in frame order.
    let mut confirmers = sensors.confirmers(side);
    while confirmers != 0 {
        let i = confirmers.trailing_zeros() as usize;
        confirmers &= confirmers - 1;
        let Some(ray) = rays.get(i) else { continue };
        match readings.get(i) {
            // An IR reading near the end of its curve is too coarse (several cm) to test a
            // line with: no objection, and no confirmation.
            Some(Some(r)) if *r > CONFIRM_RANGE => {}
            Some(Some(r)) => {
                if cross(along, ray.point_at(*r) - pr).abs() > STRAIGHTNESS {
                    return None;
                }
                confirmed = true;
            }
            // Nothing seen where the wall is well within reach: it is not where the pair says.
            _ if nearest < ray.max_range - REACH_MARGIN => return None,
            _ => {}
        }
    }
    // `heading_of(along)`: a vector normalized by its length has a direction whenever that
    // length allowed the normalization, so the length of `along` need not be taken.
    ((confirmed || nearest > CONFIRM_RANGE) && direction_defined(norm)).then(|| WallLine {
        angle: math::atan2(along.y, along.x),
        distance: cross(along, pr).abs(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::SensorFrame;

    /// A frame beside a wall along y = `offset` + 0.18 on the left, turned by `angle`.
    fn wall_frame(offset: f32, angle: f32) -> SensorFrame {
        let config = Config::paper_robot();
        let mut frame = SensorFrame::empty();
        for i in [0, 1, 12, 13] {
            let x = config.sensors.sensors()[i].pose.x;
            frame.ranges[i] = offset - x * math::sin(angle) / math::cos(angle);
        }
        frame
    }

    /// The walls the paper robot's hold sees in `scan`.
    fn walls(sensors: &SensorGeometry, scan: &Scan) -> [Option<f32>; 2] {
        wall_lines(sensors, scan, Config::paper_robot().wall_hold_range).map(|l| l.map(|l| l.angle))
    }

    fn forward(metres: f32) -> Option<WheelTravel> {
        Some(WheelTravel { left: metres, right: metres })
    }

    #[test]
    fn heading_hold_reads_a_turn_against_the_wall() {
        let config = Config::paper_robot();
        let sensors = SensorGeometry::new(&config.sensors);
        let mut hold = HeadingHold::default();
        let scan = Scan::new(&sensors, &wall_frame(0.30, 0.0));
        assert_eq!(
            hold.observe(&config, walls(&sensors, &scan), 1.0, forward(0.0), true),
            None,
            "captured"
        );
        assert!(hold.is_holding());
        // On probation for the first 0.15 m.
        assert_eq!(hold.observe(&config, walls(&sensors, &scan), 1.0, forward(0.1), true), None);
        assert_eq!(
            hold.observe(&config, walls(&sensors, &scan), 1.0, forward(0.1), true),
            Some(1.0)
        );
        // The robot turned left 0.03 rad unseen by odometry (a crooked drive): the wall says so.
        // One reading moves the smoothed angle a tenth of the way; a few dozen, all of it.
        let scan = Scan::new(&sensors, &wall_frame(0.30, 0.03));
        let h = hold
            .observe(&config, walls(&sensors, &scan), 1.0, forward(0.001), true)
            .expect("wall held");
        assert!((h - 1.003).abs() < 1e-4, "{h}");
        let mut h = h;
        for _ in 0..60 {
            h = hold
                .observe(&config, walls(&sensors, &scan), 1.0, forward(0.001), true)
                .expect("held");
        }
        assert!((h - 1.03).abs() < 1e-3, "{h}");
        assert_eq!(hold.observe(&config, walls(&sensors, &scan), 1.0, forward(0.01), false), None);
        assert!(!hold.is_holding());
    }

    #[test]
    fn heading_hold_ignores_a_pillar() {
        let config = Config::paper_robot();
        let sensors = SensorGeometry::new(&config.sensors);
        let mut hold = HeadingHold::default();
        // Beside a pillar the side IR sees it nearer than the ultrasonic line: not straight.
        let mut frame = wall_frame(0.30, 0.0);
        frame.ranges[1] = 0.22;
        let scan = Scan::new(&sensors, &frame);
        assert_eq!(hold.observe(&config, walls(&sensors, &scan), 1.0, forward(0.0), true), None);
        assert!(!hold.is_holding());
    }

    #[test]
    fn a_survey_at_rest_finds_the_wall_beside_the_robot() {
        let config = Config::paper_robot();
        let sensors = SensorGeometry::new(&config.sensors);
        let mut survey = WallSurvey::default();
        assert_eq!(survey.lines(), [None, None]);
        for _ in 0..SURVEY_TICKS {
            survey.observe(wall_lines(
                &sensors,
                &Scan::new(&sensors, &wall_frame(0.30, 0.05)),
                1.5,
            ));
        }
        let [left, right] = survey.lines();
        // The robot turned 0.05 rad left of the wall: the wall runs 0.05 rad to its right, its
        // face 0.48 m from the robot's centre across the wall.
        let expected = 0.48 * math::cos(0.05);
        assert!(
            left.is_some_and(
                |l| (l.angle + 0.05).abs() < 1e-3 && (l.distance - expected).abs() < 1e-3
            ),
            "{left:?}"
        );
        assert_eq!(right, None);
    }

    #[test]
    fn a_corridor_surveyed_reads_one_direction_for_both_walls() {
        let config = Config::paper_robot();
        let sensors = SensorGeometry::new(&config.sensors);
        // The left wall as the robot turned 0.05 rad to it, the right as turned `right` rad.
        let survey = |right: f32| {
            let mut frame = wall_frame(0.30, 0.05);
            for i in [10, 11, 14, 15] {
                let x = config.sensors.sensors()[i].pose.x;
                frame.ranges[i] = 0.40 + x * math::sin(right) / math::cos(right);
            }
            let mut survey = WallSurvey::default();
            for _ in 0..SURVEY_TICKS {
                survey.observe(wall_lines(&sensors, &Scan::new(&sensors, &frame), 1.5));
            }
            survey.lines()
        };
        // Two readings of one corridor's direction, 0.01 rad apart: one direction for both.
        let [Some(left), Some(right)] = survey(0.06) else { panic!("both walls") };
        assert!((left.angle + 0.055).abs() < 1e-3, "{left:?}");
        assert_eq!(left.angle, right.angle);
        // Walls farther apart than the survey's spread are two directions.
        let [Some(left), Some(right)] = survey(0.15) else { panic!("both walls") };
        assert!((left.angle + 0.05).abs() < 1e-3 && (right.angle + 0.15).abs() < 1e-3);
    }

    #[test]
    fn a_wall_the_side_ir_should_see_but_does_not_is_no_wall() {
        let config = Config::paper_robot();
        let sensors = SensorGeometry::new(&config.sensors);
        // The ultrasonic pair reads 0.6 m, well within the side IR's 0.8 m, which read nothing:
        // the pair's echoes are not from a wall there.
        let mut frame = wall_frame(0.60, 0.0);
        frame.ranges[0] = f32::INFINITY;
        frame.ranges[1] = f32::INFINITY;
        let scan = Scan::new(&sensors, &frame);
        assert_eq!(wall_line(&sensors, &scan, Side::Left, 1.5), None);
        // At 1.2 m they cannot reach it, and only the pair sees the wall.
        let mut frame = wall_frame(1.20, 0.0);
        frame.ranges[0] = f32::INFINITY;
        frame.ranges[1] = f32::INFINITY;
        let scan = Scan::new(&sensors, &frame);
        assert!(wall_line(&sensors, &scan, Side::Left, 1.5).is_some_and(|l| l.angle.abs() < 1e-4));
    }

    #[test]
    fn heading_hold_drops_a_surface_that_turns_while_odometry_does_not() {
        let config = Config::paper_robot();
        let sensors = SensorGeometry::new(&config.sensors);
        let mut hold = HeadingHold::default();
        let mut angle = 0.0;
        let mut used = false;
        // Driving past a large round column: its tangent turns 1 rad per metre driven.
        for _ in 0..30 {
            let scan = Scan::new(&sensors, &wall_frame(0.30, angle));
            used |=
                hold.observe(&config, walls(&sensors, &scan), 1.0, forward(0.01), true).is_some();
            angle += 0.01;
        }
        assert!(!used, "a curved surface never corrected the heading");
    }
}

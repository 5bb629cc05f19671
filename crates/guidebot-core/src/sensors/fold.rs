//! Telling a corner infrared reading folded back from a near obstacle from a true one.
//!
//! Closer than its peak range an infrared triangulation sensor's output falls again
//! ([`IrCurve`]), so a post 3 cm from a front corner reads as one 0.4 m away. The corners are
//! where the body meets posts as it turns and creeps: six of the eight contacts in the
//! generated suites and BARN at the end of 2026 came with a corner sensor reading a fold
//! (`BENCHMARKS.md`). One reading cannot tell the two apart; the way it changes as the sensor
//! moves can. Driving towards what it sees, a true reading shrinks to the peak range, and
//! past it — into the fold — grows again. So the watch takes a reading that rises out of the
//! peak while the sensor nears what it sees for folded, and keeps it so while it grows as the
//! sensor nears and shrinks as it leaves, until it reads beyond the fold's reach, nothing, or
//! another surface.
//!
//! What a folded sensor stands for (the near range) goes to the motion guard only, kept six
//! seconds in the odometry frame: the behaviors and the obstacle memory read the sensors as
//! before. Fed to the memory as well, these near points stopped the robot short in so many
//! more tight places that it reached fewer goals than it saved from contacts (measured in
//! `BENCHMARKS.md`). The front sensors are not watched: six overlapping beams see a post ahead
//! before it is inside the peak range, and watching them too cost goals for no fewer contacts.

use super::{Scan, SensorGeometry, SensorGroup, SensorKind, SensorLayout};
use crate::geometry::{Pose2, Vec2, angle_between, rotate};
use crate::sensors::IrCurve;

/// How many sensors are watched: the first this many corner infrared sensors of the layout.
const WATCHED: usize = 4;

/// A reading within this of the peak range is at the peak, m: the obstacle is about the peak
/// range away whichever side of it.
const PEAK_BAND: f32 = 0.02;

/// A reading that rises this far out of the peak band has left the peak, m...
const RISE: f32 = 0.015;

/// ...into the fold if the sensor has come at least this much nearer what it sees since it
/// was at the peak, m (the fold's readings rise about as fast as the sensor nears there;
/// turning in place sweeps the beam from one surface onto another, and backing away leaves a
/// true one).
const ADVANCED: f32 = 0.012;

/// Once folded, the reading is checked over windows of this much travel along the beam, m
/// (three times a reading's noise at the middle of the fold, so the change seen is the
/// motion's)...
const WINDOW_TRAVEL: f32 = 0.015;

/// ...in which a folded reading changes at least this much per metre of it, the same way:
/// half the fold's slope at the peak, where it is least. One that changes less, or the other
/// way (nearer as the sensor nears), is true.
const FOLD_GAIN: f32 = 0.33;

/// A window is dropped once the robot has turned this far in it, rad: turning sweeps the
/// beam over other surfaces, so the change is no longer the travel's.
const WINDOW_TURN: f32 = 0.1;

/// A reading this much away from the last one is of another surface, m.
const JUMP: f32 = 0.05;

/// How many near obstacles seen folded are kept.
const RECENT: usize = 8;

/// How long they are kept, ms: a beam that sweeps back onto one jumps straight into the fold,
/// which the watch cannot tell from a true reading. Kept 2 s, the suites gave one contact more
/// over 1,700 worlds and two successes more, but a robot in the competence test's clutter-4
/// stood 14.7 s in front of a post it read folded without saying it was blocked
/// (`BENCHMARKS.md`).
const RECENT_MS: u32 = 6000;

/// Two near obstacles seen folded within this of each other are one, m.
const RECENT_APART: f32 = 0.04;

/// What is known of one watched sensor's readings.
#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    /// Readings are true.
    True,
    /// The reading was at the peak lately and has not risen far out of it; the sensor has
    /// moved this far along its beam since, m (towards what it sees positive).
    AtPeak { travel: f32 },
    /// Readings are folded back from a near obstacle; the window checking it began at the
    /// reading `start` m, and the sensor has moved `travel` m along its beam and the robot
    /// turned `turned` rad since.
    Folded { start: f32, travel: f32, turned: f32 },
}

/// One watched sensor: where it is in the layout, its curve, its state and last reading.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Track {
    index: usize,
    curve: IrCurve,
    state: State,
    /// Last tick's reading, m (NaN: none).
    last: f32,
}

impl Track {
    /// Takes in one tick's reading `range` within the fold's reach, the sensor having moved
    /// `travel` m along its beam while the robot turned `turned` rad; whether the reading is
    /// folded.
    fn observe(&mut self, range: f32, travel: f32, turned: f32) -> bool {
        let peak = self.curve.peak_range;
        // No reading last tick (NaN) is not the same surface.
        let same_surface = (range - self.last).abs() <= JUMP;
        self.last = range;
        let travel = if travel.is_finite() { travel } else { 0.0 };
        let turned = if turned.is_finite() { turned } else { f32::INFINITY };
        self.state = if range <= peak + PEAK_BAND {
            State::AtPeak { travel: 0.0 }
        } else if !same_surface {
            State::True
        } else {
            match self.state {
                State::True => State::True,
                State::AtPeak { travel: before } => {
                    let travel = before + travel;
                    if range < peak + PEAK_BAND + RISE {
                        State::AtPeak { travel }
                    } else if travel >= ADVANCED {
                        window(range)
                    } else {
                        State::True
                    }
                }
                State::Folded { start, travel: before, turned: turned_before } => {
                    let (travel, turned) = (before + travel, turned_before + turned);
                    let change = range - start;
                    if turned.abs() > WINDOW_TURN {
                        window(range)
                    } else if travel.abs() < WINDOW_TRAVEL {
                        State::Folded { start, travel, turned }
                    } else if change * travel.signum() < FOLD_GAIN * travel.abs() {
                        State::True
                    } else {
                        window(range)
                    }
                }
            }
        };
        matches!(self.state, State::Folded { .. })
    }

    /// Back to no history.
    fn reset(&mut self) {
        self.state = State::True;
        self.last = f32::NAN;
    }
}

/// A fresh check window from the reading `start` m.
fn window(start: f32) -> State {
    State::Folded { start, travel: 0.0, turned: 0.0 }
}

/// Watches the corner infrared sensors for readings folded back from a near obstacle, and
/// keeps where those obstacles were for the motion guard.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FoldWatch {
    tracks: heapless::Vec<Track, WATCHED>,
    /// The near obstacles seen lately (odometry frame), and when, ms.
    recent: [(Vec2, u32); RECENT],
    /// A bit per entry of `recent` that holds a point.
    recent_used: u8,
}

const _: () = assert!(RECENT <= u8::BITS as usize);

impl FoldWatch {
    /// A watch over `layout`'s corner infrared sensors, none taken for folded.
    pub(crate) fn new(layout: &SensorLayout) -> Self {
        let mut tracks = heapless::Vec::new();
        for (index, sensor) in layout.sensors().iter().enumerate() {
            if let (SensorKind::Infrared(curve), SensorGroup::Corner) = (sensor.kind, sensor.group)
            {
                // A layout with more corner sensors than are watched has the rest unwatched.
                let _ = tracks.push(Track { index, curve, state: State::True, last: f32::NAN });
            }
        }
        Self { tracks, recent: [(Vec2::zeros(), 0); RECENT], recent_used: 0 }
    }

    /// Forgets every sensor's history and the near obstacles (a new pose: the motion since is
    /// unknown).
    pub(crate) fn clear(&mut self) {
        self.tracks.iter_mut().for_each(Track::reset);
        self.recent_used = 0;
    }

    /// Takes in this tick's `scan` at `now_ms`, the robot having moved from `from` to `to`
    /// (odometry frame), and keeps where each folded sensor sees its near obstacle.
    pub(crate) fn observe(
        &mut self,
        sensors: &SensorGeometry,
        scan: &Scan,
        from: &Pose2,
        to: &Pose2,
        now_ms: u32,
    ) {
        let turned = angle_between(from.heading, to.heading);
        // The robot's travel in the frame it started the tick in.
        let moved = from.to_local(to.position());
        let mut seen: heapless::Vec<Vec2, WATCHED> = heapless::Vec::new();
        for track in &mut self.tracks {
            let (Some(ray), Some(reading)) =
                (sensors.rays().get(track.index), scan.readings().get(track.index))
            else {
                continue;
            };
            let fold = reading.and_then(|r| track.curve.fold_back(r).map(|near| (r, near)));
            let Some((range, near)) = fold else {
                track.reset();
                continue;
            };
            let travel = (moved + rotate(ray.origin, turned) - ray.origin).dot(&ray.direction);
            if track.observe(range, travel, turned) {
                let _ = seen.push(to.to_world(ray.point_at(near)));
            }
        }
        for p in seen.into_iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
            self.keep(p, now_ms);
        }
    }

    /// The near obstacles seen folded within the last [`RECENT_MS`] before `now_ms`, in the
    /// frame of the robot at `pose` (odometry frame).
    pub(crate) fn points<'a>(
        &'a self,
        pose: &'a Pose2,
        now_ms: u32,
    ) -> impl Iterator<Item = Vec2> + 'a {
        self.recent
            .iter()
            .enumerate()
            .filter(move |(k, (_, seen))| {
                self.recent_used & (1 << k) != 0 && now_ms.wrapping_sub(*seen) <= RECENT_MS
            })
            .map(move |(_, (p, _))| pose.to_local(*p))
    }

    /// Keeps a near obstacle seen at `p` (odometry frame) at `now_ms`: in the entry of one
    /// within [`RECENT_APART`] of it, else in a free or the oldest entry.
    fn keep(&mut self, p: Vec2, now_ms: u32) {
        let mut slot = 0;
        let mut oldest = 0;
        for (k, (q, seen)) in self.recent.iter().enumerate() {
            let used = self.recent_used & (1 << k) != 0;
            if used && (q - p).norm_squared() < RECENT_APART * RECENT_APART {
                slot = k;
                break;
            }
            let age = if used { now_ms.wrapping_sub(*seen) } else { u32::MAX };
            if age >= oldest {
                oldest = age;
                slot = k;
            }
        }
        self.recent[slot] = (p, now_ms);
        self.recent_used |= 1 << slot;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::SensorFrame;

    /// The paper robot's left corner sensor.
    const CORNER: usize = 2;

    fn setup() -> (FoldWatch, SensorGeometry) {
        let layout = SensorLayout::paper_robot();
        (FoldWatch::new(&layout), SensorGeometry::new(&layout))
    }

    /// The frame of the corner sensor seeing a surface `truth` m along its beam.
    fn frame(truth: f32) -> SensorFrame {
        let curve = IrCurve::LONG_RANGE;
        let mut frame = SensorFrame::empty();
        frame.ranges[CORNER] = curve.range_from_volts(curve.volts_at_range(truth));
        frame
    }

    /// Drives the robot along the corner beam (heading 0) from `from` m before a surface
    /// square to the beam to `to` m before it, 2 mm a tick; returns the last pose and time.
    fn drive(w: &mut FoldWatch, g: &SensorGeometry, from: f32, to: f32, t0: u32) -> (Pose2, u32) {
        let beam = g.rays()[CORNER].direction;
        let step = if to < from { 0.002 } else { -0.002 };
        let ticks = ((from - to).abs() / 0.002).round() as u32;
        let at = |k: u32| {
            let p = beam * (step * k as f32);
            Pose2::new(p.x, p.y, 0.0)
        };
        for k in 1..=ticks {
            let scan = Scan::new(g, &frame(from - step * k as f32));
            w.observe(g, &scan, &at(k - 1), &at(k), t0 + 10 * k);
        }
        (at(ticks), t0 + 10 * ticks)
    }

    #[test]
    fn the_fold_reads_the_same_as_the_far_range_it_mimics() {
        let curve = IrCurve::LONG_RANGE;
        for truth in [0.02, 0.05, 0.1, 0.15, 0.19] {
            let reads = curve.range_from_volts(curve.volts_at_range(truth));
            let back = curve.fold_back(reads).expect("a fold reading has a near root");
            assert!((back - truth).abs() < 1e-3, "{truth} reads {reads}, back {back}");
        }
        // Nearer than the peak, beyond the fold's reach, or not a number: no near root.
        assert_eq!(curve.fold_back(0.1), None);
        assert_eq!(curve.fold_back(1.0), None);
        assert_eq!(curve.fold_back(f32::NAN), None);
        assert_eq!(curve.fold_back(f32::INFINITY), None);
    }

    #[test]
    fn driving_into_the_fold_keeps_the_near_obstacle_for_a_while() {
        let (mut w, g) = setup();
        // Towards a surface: true readings shrink while the sensor nears it.
        let (pose, t) = drive(&mut w, &g, 0.5, 0.25, 0);
        assert_eq!(w.points(&pose, t).count(), 0);
        // Past the peak they grow: the watch keeps the obstacle where it truly is.
        let (pose, t) = drive(&mut w, &g, 0.25, 0.06, t);
        let ray = g.rays()[CORNER];
        let truth = ray.point_at(0.06);
        let near: heapless::Vec<Vec2, RECENT> = w.points(&pose, t).collect();
        assert!(near.iter().any(|p| (p - truth).norm() < 0.02), "{near:?} for {truth:?}");
        // Kept six seconds, then forgotten; a new pose forgets it at once.
        assert!(w.points(&pose, t + RECENT_MS).count() > 0);
        assert_eq!(w.points(&pose, t + RECENT_MS + 1).count(), 0);
        w.clear();
        assert_eq!(w.points(&pose, t).count(), 0);
    }

    #[test]
    fn backing_away_or_turning_past_the_peak_is_no_fold() {
        let (mut w, g) = setup();
        // Backing away from a surface it truly reads at the peak: the readings grow as the
        // sensor leaves.
        let (pose, t) = drive(&mut w, &g, 0.2, 0.45, 0);
        assert_eq!(w.points(&pose, t).count(), 0);
        // Turning in place while the reading rises out of the peak (the beam sweeping onto a
        // farther surface).
        let (mut w, g) = setup();
        let mut heading = 0.0;
        for k in 0..100 {
            let truth = 0.2 + 0.003 * k as f32;
            let (a, b) = (Pose2::new(0.0, 0.0, heading), Pose2::new(0.0, 0.0, heading + 0.01));
            heading += 0.01;
            w.observe(&g, &Scan::new(&g, &frame(truth)), &a, &b, 10 * k);
        }
        assert_eq!(w.points(&Pose2::default(), 1000).count(), 0);
    }

    #[test]
    fn hostile_poses_and_readings_keep_nothing_that_is_not_a_number() {
        let (mut w, g) = setup();
        let bad = Pose2::new(f32::NAN, f32::INFINITY, f32::NAN);
        for (k, raw) in [f32::NAN, -1.0, 0.2, 0.3, f32::INFINITY, 1e30].into_iter().enumerate() {
            let mut frame = SensorFrame::empty();
            frame.ranges = [raw; crate::sensors::MAX_RANGE_SENSORS];
            let scan = Scan::new(&g, &frame);
            w.observe(&g, &scan, &Pose2::default(), &bad, k as u32);
            w.observe(&g, &scan, &bad, &Pose2::default(), k as u32);
        }
        let here = Pose2::default();
        assert!(w.points(&here, 10).all(|p| p.x.is_finite() && p.y.is_finite()));
        // A layout with no corner sensors watches nothing.
        let mut none = FoldWatch::new(&SensorLayout::new());
        none.observe(&g, &Scan::new(&g, &frame(0.05)), &here, &here, 0);
        assert_eq!(none.points(&here, 0).count(), 0);
    }
}

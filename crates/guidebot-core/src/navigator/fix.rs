//! Position fixes: where the robot is, measured from outside it — a marker at a goal, a
//! beacon, an indoor positioning system — fused into the odometry's estimate.
//!
//! The estimate's doubt is one standard deviation for both axes, grown with the distance
//! driven as a random walk (odometry's drift with the heading held by compass and walls) and
//! set back by each fix, as a one-state Kalman filter per axis: a fix moves the estimate
//! by `P / (P + R)` of the way to it. A fix farther off than [`GATE`] standard deviations of
//! the two together is rejected as implausible; each rejection widens the doubt a little, so
//! that fixes which keep disagreeing (the robot really is lost) win in the end while a stray
//! one does not.

use super::*;
use crate::math;

/// Variance of the position at a known pose (the start, [`Navigator::set_pose`]), m² (1 cm).
pub(super) const START_VARIANCE: f32 = 0.01 * 0.01;

/// Odometry's drift as a random walk: the variance it adds per metre driven, m²/m (3 cm
/// after a metre, 10 cm after eleven). The heading's doubt is not added: it bounds the
/// heading for the gates that judge a compass or a wall, and as a standard deviation it would
/// make a 10 cm positioning system outweigh odometry that is good to 2 cm over a Table 2
/// run. Odometry worse than this is caught by the gate: fixes that keep being rejected
/// widen the doubt until they are believed.
const DRIFT_VARIANCE_PER_METRE: f32 = 0.03 * 0.03;

/// A fix farther from the estimate than this many standard deviations of the two together is
/// rejected (the 99% bound of a two-dimensional normal is 3.03).
const GATE: f32 = 3.0;

/// Each rejected fix widens the doubt by this factor and this much, m: about ten fixes in a
/// row that all disagree by a metre are believed.
const REJECT_GROWTH: f32 = 1.25;
const REJECT_ADD: f32 = 0.01;

/// The most the position's doubt grows to, m: doubt beyond the size of any building only
/// risks overflowing the variance, and fixes are believed well before.
const MAX_DOUBT: f32 = 100.0;

/// The least variance a fix is taken to have, m² or rad² (a tenth of a millimetre): a
/// standard deviation whose square is zero in `f32` would make the estimate certain.
const MIN_VARIANCE: f32 = 1e-8;

/// An absolute measurement of where the robot is, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFix {
    /// The robot's position (the axle centre), world frame, m.
    pub position: Vec2,
    /// The measurement's standard deviation on each axis, m (positive).
    pub std_dev: f32,
    /// Its heading too, if the source measures it.
    pub heading: Option<HeadingFix>,
}

impl PositionFix {
    /// A fix of the position alone, `std_dev` m on each axis.
    pub const fn at(position: Vec2, std_dev: f32) -> Self {
        Self { position, std_dev, heading: None }
    }

    /// The same fix with a heading measurement.
    pub const fn with_heading(self, heading: f32, std_dev: f32) -> Self {
        Self { heading: Some(HeadingFix { heading, std_dev }), ..self }
    }

    /// Whether every number is finite and each standard deviation positive.
    pub fn is_valid(&self) -> bool {
        let sd = |s: f32| s.is_finite() && s > 0.0;
        let position = self.position.x.is_finite() && self.position.y.is_finite();
        let heading = self.heading.is_none_or(|h| h.heading.is_finite() && sd(h.std_dev));
        position && sd(self.std_dev) && heading
    }
}

/// An absolute measurement of the robot's heading, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingFix {
    /// The heading, rad (counter-clockwise from the world's +x).
    pub heading: f32,
    /// The measurement's standard deviation, rad (positive).
    pub std_dev: f32,
}

/// What became of a fix given to [`Navigator::observe_fix`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[must_use]
pub enum FixOutcome {
    /// Fused: the position estimate moved by `shift` m (world frame) and the heading by
    /// `turn` rad.
    Fused {
        /// How far the position estimate moved, m.
        shift: Vec2,
        /// How far the heading estimate turned, rad (zero without a heading measurement).
        turn: f32,
    },
    /// Too far from the estimate to be believed: `distance` m away, beyond the gate.
    Rejected {
        /// How far the fix was from the estimate, m.
        distance: f32,
    },
    /// A number in it was not finite, or a standard deviation not positive: nothing changed.
    Invalid,
}

impl Navigator {
    /// Takes in an absolute position fix (and heading, if it has one), at any tick: the
    /// estimate moves towards it by how sure the fix is against how sure the estimate is.
    /// A fix implausibly far off is rejected; an invalid one changes nothing.
    ///
    /// The obstacle memory, the trail and the places the navigator keeps (where a boundary
    /// was met, where the watchdog last saw progress) move with the estimate: they were seen
    /// from where the robot was believed to be, so they keep their place relative to it. A
    /// heading fix turns the estimate only, not them: its turns are small.
    ///
    /// ```
    /// use guidebot_core::{Config, FixOutcome, Navigator, Pose2, PositionFix, Route, Vec2};
    ///
    /// let route = Route::from_points(&[Vec2::new(4.0, 0.0)]).expect("one point fits");
    /// let mut nav = Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid");
    /// // A marker under the robot says it is 5 mm from where it believes, good to 5 mm.
    /// let outcome = nav.observe_fix(&PositionFix::at(Vec2::new(0.005, 0.0), 0.005));
    /// assert!(matches!(outcome, FixOutcome::Fused { .. }));
    /// // A fix two metres off a pose known to a centimetre is not believed.
    /// let stray = nav.observe_fix(&PositionFix::at(Vec2::new(2.0, 0.0), 0.005));
    /// assert!(matches!(stray, FixOutcome::Rejected { .. }));
    /// ```
    pub fn observe_fix(&mut self, fix: &PositionFix) -> FixOutcome {
        if !fix.is_valid() {
            return FixOutcome::Invalid;
        }
        let pose = self.odometry.pose();
        let p = self.position_variance;
        let r = (fix.std_dev * fix.std_dev).max(MIN_VARIANCE);
        let innovation = fix.position - pose.position();
        let distance = length(innovation);
        let plausible = distance.is_finite() && distance * distance <= GATE * GATE * (p + r);
        if !plausible {
            // A fix too far off to measure (a saturated "no fix" value) says nothing of how
            // lost the robot is.
            if distance.is_finite() {
                let widened = (math::sqrt(p) * REJECT_GROWTH + REJECT_ADD).min(MAX_DOUBT);
                self.position_variance = widened * widened;
            }
            return FixOutcome::Rejected { distance };
        }
        let gain = p / (p + r);
        let shift = innovation * gain;
        self.position_variance = (1.0 - gain) * p;
        let turn = fix.heading.map_or(0.0, |h| self.fix_heading(pose.heading, h));
        let at = pose.position() + shift;
        self.odometry.set_pose(Pose2::new(at.x, at.y, wrap_angle(pose.heading + turn)));
        self.last_position += shift;
        self.last_heading = wrap_angle(self.last_heading + turn);
        for point in &mut self.trail {
            *point += shift;
        }
        if let Some(way) = &mut self.way {
            way.towards += shift;
        }
        if let Some(wall) = self.supervisor.mode_mut().wall_mut() {
            wall.hit += shift;
        }
        if let Some((wall, left_at)) = &mut self.left_wall {
            wall.hit += shift;
            *left_at += shift;
        }
        // Or the jump would count as progress, or as a stall's escape getting away.
        self.watchdog.shift(shift);
        self.memory.shift(shift);
        FixOutcome::Fused { shift, turn }
    }

    /// The turn a heading fix makes of the estimate `heading`, rad (zero if it is rejected),
    /// with the heading's doubt set back. That doubt is a bound that grows with the distance
    /// driven (for the gates that judge a compass or a wall), taken here for a standard
    /// deviation: a fix is weighed against a heading no worse than it says.
    fn fix_heading(&mut self, heading: f32, fix: HeadingFix) -> f32 {
        let doubt = self.doubt.get();
        let (p, r) = (doubt * doubt, (fix.std_dev * fix.std_dev).max(MIN_VARIANCE));
        let innovation = angle_between(heading, fix.heading);
        if innovation * innovation > GATE * GATE * (p + r) {
            // As for the position: heading fixes that keep disagreeing win in the end.
            self.doubt.set((doubt * REJECT_GROWTH + REJECT_ADD).min(core::f32::consts::PI));
            return 0.0;
        }
        let gain = p / (p + r);
        self.doubt.set(math::sqrt((1.0 - gain) * p));
        innovation * gain
    }

    /// How sure the position estimate is: one standard deviation on each axis, m.
    pub fn position_doubt(&self) -> f32 {
        math::sqrt(self.position_variance)
    }

    /// Grows the position's doubt for `moved` m driven (its variance, so the control loop
    /// adds and takes no root).
    pub(super) fn grow_position_doubt(&mut self, moved: f32) {
        let grown = self.position_variance + DRIFT_VARIANCE_PER_METRE * moved.abs();
        if grown.is_finite() {
            self.position_variance = grown.min(MAX_DOUBT * MAX_DOUBT);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn navigator() -> Navigator {
        let route = Route::from_points(&[Vec2::new(5.0, 0.0)]).expect("one point fits");
        Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid")
    }

    #[test]
    fn a_fix_moves_the_estimate_by_how_sure_each_is() {
        let mut nav = navigator();
        nav.position_variance = 0.1 * 0.1;
        let outcome = nav.observe_fix(&PositionFix::at(Vec2::new(0.1, 0.0), 0.1));
        let FixOutcome::Fused { shift, turn } = outcome else { panic!("{outcome:?}") };
        // Equally sure: half way, and the doubt of the two together.
        assert!((shift - Vec2::new(0.05, 0.0)).norm() < 1e-6 && turn == 0.0, "{shift:?}");
        assert!((nav.pose().x - 0.05).abs() < 1e-6);
        assert!((nav.position_doubt() - 0.1 / 2f32.sqrt()).abs() < 1e-6);
        // A fix far surer than the estimate is taken almost whole; the trail moves along.
        let outcome = nav.observe_fix(&PositionFix::at(Vec2::new(0.1, 0.05), 0.001));
        assert!(matches!(outcome, FixOutcome::Fused { .. }), "{outcome:?}");
        assert!((nav.pose().position() - Vec2::new(0.1, 0.05)).norm() < 1e-3);
        assert!((nav.trail[0] - nav.pose().position()).norm() < 1e-3);
        assert!(nav.position_doubt() < 0.0011);
    }

    #[test]
    fn driving_grows_the_doubt_and_a_known_pose_sets_it_back() {
        let mut nav = navigator();
        assert!((nav.position_doubt() - 0.01).abs() < 1e-6);
        nav.grow_position_doubt(2.0);
        let expected = (START_VARIANCE + 2.0 * DRIFT_VARIANCE_PER_METRE).sqrt();
        assert!((nav.position_doubt() - expected).abs() < 1e-6);
        nav.grow_position_doubt(f32::NAN);
        assert!(nav.position_doubt().is_finite());
        nav.set_pose(Pose2::new(1.0, 2.0, 0.5)).expect("a valid pose");
        assert!((nav.position_doubt() - 0.01).abs() < 1e-6);
    }

    #[test]
    fn a_stray_fix_is_rejected_but_fixes_that_keep_disagreeing_win() {
        let mut nav = navigator();
        let far = PositionFix::at(Vec2::new(1.0, 0.0), 0.05);
        let FixOutcome::Rejected { distance } = nav.observe_fix(&far) else {
            panic!("a fix a metre off a pose known to a centimetre is implausible")
        };
        assert!((distance - 1.0).abs() < 1e-6);
        assert_eq!(nav.pose().position(), Vec2::zeros());
        let mut rejected = 1;
        while let FixOutcome::Rejected { .. } = nav.observe_fix(&far) {
            rejected += 1;
            assert!(rejected < 30, "the robot is lost, and fixes never say so");
        }
        assert!(rejected >= 5, "believed after only {rejected} disagreeing fixes");
        for _ in 0..20 {
            let _ = nav.observe_fix(&far);
        }
        assert!((nav.pose().position() - far.position).norm() < 0.05, "{:?}", nav.pose());
    }

    #[test]
    fn a_heading_fix_turns_the_estimate_by_how_sure_each_is() {
        let mut nav = navigator();
        nav.doubt.set(0.1);
        let fix = PositionFix::at(Vec2::zeros(), 0.01).with_heading(0.1, 0.1);
        let FixOutcome::Fused { turn, .. } = nav.observe_fix(&fix) else { panic!() };
        assert!((turn - 0.05).abs() < 1e-6 && (nav.pose().heading - 0.05).abs() < 1e-6);
        assert!((nav.doubt.get() - 0.1 / 2f32.sqrt()).abs() < 1e-6);
        // Across the ±π seam the short way round is taken; an implausible heading is left out
        // (widening the heading's doubt) while the position is still fused.
        nav.set_pose(Pose2::new(0.0, 0.0, 3.1)).expect("valid");
        nav.doubt.set(0.1);
        let fix = PositionFix::at(Vec2::zeros(), 0.01).with_heading(-3.1, 0.1);
        let FixOutcome::Fused { turn, .. } = nav.observe_fix(&fix) else { panic!() };
        assert!(turn > 0.0 && turn < 0.1, "{turn}");
        let wild = PositionFix::at(Vec2::zeros(), 0.01).with_heading(1.5, 0.01);
        let doubt = nav.doubt.get();
        assert!(matches!(nav.observe_fix(&wild), FixOutcome::Fused { turn: 0.0, .. }));
        assert!(nav.doubt.get() > doubt);
    }

    #[test]
    fn saturated_fixes_leave_the_doubt_bounded_and_the_estimate_a_number() {
        let mut nav = navigator();
        let saturated = PositionFix::at(Vec2::new(f32::MAX, f32::MAX), 0.05);
        let far = PositionFix::at(Vec2::new(1.0e6, 0.0), 0.05);
        for _ in 0..300 {
            assert!(matches!(nav.observe_fix(&saturated), FixOutcome::Rejected { .. }));
            let _ = nav.observe_fix(&far);
        }
        assert!(nav.position_doubt() <= MAX_DOUBT);
        let sane = PositionFix::at(Vec2::new(0.3, 0.1), 0.05);
        assert!(matches!(nav.observe_fix(&sane), FixOutcome::Fused { .. }));
        let pose = nav.pose();
        assert!(pose.x.is_finite() && pose.y.is_finite() && nav.position_doubt().is_finite());
        let huge = PositionFix::at(Vec2::new(0.3, 0.1), f32::MAX).with_heading(0.1, f32::MAX);
        assert!(matches!(nav.observe_fix(&huge), FixOutcome::Fused { .. }));
        assert!(nav.pose().x.is_finite() && nav.pose().heading.is_finite());
    }

    #[test]
    fn places_kept_move_with_the_estimate() {
        let mut nav = navigator();
        nav.position_variance = 1.0;
        let before = nav.watchdog;
        let _ = nav.observe_fix(&PositionFix::at(Vec2::new(0.5, 0.0), 0.001));
        let mut expected = before;
        expected.shift(nav.pose().position());
        assert_eq!(nav.watchdog, expected, "the stall clock's anchor moves with the fix");
    }

    #[test]
    fn an_invalid_fix_changes_nothing() {
        let mut nav = navigator();
        nav.position_variance = 0.5 * 0.5;
        let good = PositionFix::at(Vec2::new(0.2, 0.1), 0.05);
        let bad = [
            PositionFix::at(Vec2::new(f32::NAN, 0.0), 0.05),
            PositionFix::at(Vec2::new(0.0, f32::INFINITY), 0.05),
            PositionFix::at(Vec2::zeros(), 0.0),
            PositionFix::at(Vec2::zeros(), -0.1),
            PositionFix::at(Vec2::zeros(), f32::NAN),
            good.with_heading(f32::NAN, 0.1),
            good.with_heading(0.0, 0.0),
            good.with_heading(0.0, f32::INFINITY),
        ];
        for fix in bad {
            assert!(!fix.is_valid());
            assert_eq!(nav.observe_fix(&fix), FixOutcome::Invalid, "{fix:?}");
            assert_eq!((nav.pose(), nav.position_doubt()), (Pose2::default(), 0.5));
        }
        assert!(good.is_valid() && matches!(nav.observe_fix(&good), FixOutcome::Fused { .. }));
    }
}

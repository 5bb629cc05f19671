//! The estimate phase: odometry (eq. 3) with its heading corrected from walls of known
//! direction (on straight moves) or from the compass while its gates let it through, the
//! right wheel's scale learnt from the corrections, and the obstacle memory and the fold watch
//! brought up to date with this tick's readings.

use super::*;

/// The heading's doubt when it learns the walls surveyed at rest, over its own, rad (the
/// survey's mean angle is that good).
pub(super) const SURVEY_DOUBT: f32 = 0.01;

/// The heading's doubt while a known wall is seen, over the wall's own, rad.
pub(super) const SIGHTING_DOUBT: f32 = 0.01;

/// A compass reading may differ from the heading estimate by this much, rad, plus three times
/// the heading's doubt.
pub(super) const COMPASS_AGREE: f32 = 0.05;

/// A proven compass farther than this from the heading both side walls agree on (their
/// smoothed sightings) is held disturbed, and the walls are believed, rad: the same bound by
/// which a proven compass contradicts a wall. Measured against 0.03-0.1 on 400 steel-corridor
/// worlds (BENCHMARKS.md).
const PAIR_OVERRULES: f32 = 0.04;

/// The position fix across a surveyed wall takes out its shift over this much driving, m (half
/// a second at cruise speed; a side pair's distance is good to a centimetre a tick, and the
/// fix averages some fifty). By distance, not time: the position drifts across only as the
/// robot drives, and a fix that moved a robot standing still would look like progress to the
/// watchdog that starts an escape.
const WALL_FIX_DISTANCE: f32 = 0.15;

/// The smoothed shift across surveyed walls within this is left alone, m (twice a side pair's
/// noise a tick).
const FIX_DEAD_BAND: f32 = 0.02;

/// A wall seen is taken for a surveyed face within this of it, m (four times a side pair's
/// noise: a person walking beside a wall reads nearer)...
const FIX_NEAR: f32 = 0.04;
/// ...plus this much per metre driven since the last fix (a heading 0.1 rad off moves the
/// robot that far across), up to `wall_map::SAME_PLACE`.
const FIX_GROWTH: f32 = 0.1;

impl Navigator {
    /// Estimate: the pose (odometry and heading fusion), the obstacle memory and the fold
    /// watch.
    pub(super) fn estimate(
        &mut self,
        frame: &SensorFrame,
        scan: &Scan,
        travel: Option<WheelTravel>,
        measured: Option<WheelSpeeds>,
        dt: f32,
    ) -> Estimate {
        self.fuse_heading(frame, scan, travel, dt);
        let pose = self.odometry.pose();
        let keep_ms = (self.config.memory_time * 1000.0) as u32;
        self.memory.update(&self.sensors, scan, &pose, self.clock_ms, keep_ms);
        let last = Pose2::new(self.last_position.x, self.last_position.y, self.last_heading);
        self.folds.observe(&self.sensors, scan, &last, &pose, self.clock_ms);
        let moved = length(pose.position() - self.last_position);
        let moved = if moved.is_finite() { moved } else { 0.0 };
        self.grow_position_doubt(moved);
        let turned = angle_between(self.last_heading, pose.heading);
        self.last_position = pose.position();
        if (pose.position() - self.trail[0]).norm_squared() >= TRAIL_SPACING * TRAIL_SPACING {
            self.trail.copy_within(0..TRAIL_POINTS - 1, 1);
            self.trail[0] = pose.position();
        }
        self.last_heading = pose.heading;
        Estimate { pose, measured, moved, turned }
    }

    /// Corrects the odometry heading from the wall (on straight moves) or the compass (while
    /// its gate lets it through), and learns the right wheel's scale from the corrections.
    pub(super) fn fuse_heading(
        &mut self,
        frame: &SensorFrame,
        scan: &Scan,
        travel: Option<WheelTravel>,
        dt: f32,
    ) {
        if !self.config.mitigations.heading_hold {
            return;
        }
        let pose = self.odometry.pose();
        let heading = pose.heading;
        self.learn_surveyed_walls(&pose);
        let straight = *self.supervisor.mode() == Mode::GoToGoal
            && self.last_heading_error.abs() < self.config.straight_tolerance;
        let odometry = travel.map(|t| t.driven_and_turned(self.config.drive.axle_length));
        let (driven, turned) = odometry.unwrap_or((0.0, 0.0));
        let compass = self.compass_heading(frame, heading);
        let allowance = self.wheel_scale.drift_allowance();
        let compass = self.compass_gate.check(
            compass,
            heading,
            odometry.map(|(driven, turned)| (turned, driven)),
            allowance,
            dt,
        );
        let compass = compass.map(|c| self.rezero_if_resumed_off(c, heading));
        // Walls of known direction measure the heading itself; a wall held since the move
        // began, only how far the robot has turned since. Both only on a straight move.
        let lines = if straight {
            wall_lines(&self.sensors, scan, self.config.wall_hold_range)
        } else {
            [None; 2]
        };
        let walls = lines.map(|line| line.map(|l| l.angle));
        let from_wall =
            self.wall_heading(walls, heading, (turned, driven), travel, straight, allowance);
        // A compass far from a sure heading is near steel, however steadily it reads (without
        // encoders there is no sure heading to judge it by).
        let compass_gate = COMPASS_AGREE + 3.0 * self.doubt.get();
        let compass = compass
            .filter(|c| travel.is_none() || angle_between(heading, *c).abs() <= compass_gate);
        let (measured, time_constant) = match from_wall {
            Some(from_wall) => (Some(from_wall), self.config.wall_time_constant),
            None => (compass, self.config.compass_time_constant),
        };
        self.fix_across(&pose, &lines, driven);
        if let Some(measured) = measured {
            let fused = HeadingFusion { time_constant }.fuse(heading, measured, dt);
            self.odometry.set_heading(fused);
            if let Some(travel) = travel {
                let innovation = angle_between(heading, measured);
                let scale = self.wheel_scale.learn(innovation, travel.right);
                self.odometry.set_right_scale(scale);
            }
        }
    }

    /// Learns the walls surveyed at rest (if a survey ended this tick): their directions, and
    /// where their faces lie for the position fix across them.
    fn learn_surveyed_walls(&mut self, pose: &Pose2) {
        let surveyed = core::mem::take(&mut self.survey).lines();
        for (line, side) in surveyed.iter().zip([Side::Left, Side::Right]) {
            if let Some(line) = line {
                self.walls.learn(pose.heading + line.angle, self.doubt.get() + SURVEY_DOUBT);
                self.wall_map.learn(pose, side, line);
            }
        }
    }

    /// The heading the walls seen this tick measure (`walls`: each side's wall's angle in the
    /// robot frame, on a straight move), with the heading's doubt brought up to date: a
    /// known wall sighted, or else a wall held since the move began (its doubt growing with
    /// the drive by `drift_allowance`, rad/m). `(turned, driven)` is this tick's raw odometry.
    fn wall_heading(
        &mut self,
        walls: [Option<f32>; 2],
        heading: f32,
        (turned, driven): (f32, f32),
        travel: Option<WheelTravel>,
        straight: bool,
        drift_allowance: f32,
    ) -> Option<f32> {
        let known = self.sight_known_walls(heading, walls, turned, driven);
        let held = self.hold.observe(&self.config, walls, heading, travel, straight);
        if let Some(direction) = self.hold.unplaced() {
            // A wall held past its probation, met while the heading is sure, becomes known.
            self.walls.learn(direction, self.doubt.get());
            self.hold.place();
        }
        match known {
            Some((measured, learnt)) => {
                self.doubt.set(learnt + SIGHTING_DOUBT);
                Some(measured)
            }
            None => {
                if !self.hold.is_measuring()
                    && let Some(travel) = travel
                {
                    self.doubt.grow(drift_allowance, travel.right);
                }
                held
            }
        }
    }

    /// The heading the known walls seen this tick say the robot has, with their doubt
    /// ([`KnownWalls::heading_from`]), refereed by the compass.
    ///
    /// A sighting a steady compass contradicts ([`CompassGate::contradicts`]) is of
    /// something else than the known wall: a door's jamb, a cupboard. Unless both side walls
    /// have been seen steadily and agree ([`KnownWalls::paired`]), and the compass is farther
    /// than [`PAIR_OVERRULES`] from the heading they set: a corridor's two walls are not
    /// mimicked by furniture on one side, so then the compass is the one that reads wrong
    /// (steel nearby bends it smoothly, too smoothly for its gate), and it is held disturbed.
    /// The pair is judged by its smoothed sightings, not this tick's: both sides' echoes can
    /// read a tenth of a radian off together for a tick.
    fn sight_known_walls(
        &mut self,
        heading: f32,
        walls: [Option<f32>; 2],
        turned: f32,
        driven: f32,
    ) -> Option<(f32, f32)> {
        let sighted = self.walls.heading_from(heading, walls, self.doubt.get(), turned, driven);
        let pair = self.walls.paired().map(|correction| wrap_angle(heading + correction));
        let against = pair.and_then(|pair| self.compass_gate.contradiction(pair));
        if against.is_some_and(|by| by > PAIR_OVERRULES) {
            // Held disturbed, the compass contradicts nothing: the walls are believed.
            self.compass_gate.distrust();
        }
        sighted.filter(|(measured, _)| !self.compass_gate.contradicts(*measured))
    }

    /// The compass reading `compass` (world frame, rad) as the fusion takes it: once its gate
    /// trusts it again by its turns alone while it reads away from the estimate `heading`,
    /// the compass's zero is turned to put it on the estimate.
    ///
    /// Its turns were proven to match the wheels', its reading was not: what is left between
    /// the two is the compass's zero, off since it was calibrated (near steel at the start,
    /// say), as much as the estimate's drift while it was left out, and a wrong zero kept
    /// would pull the heading off for the rest of the run. The compass goes on refereeing
    /// turns and walls from there.
    fn rezero_if_resumed_off(&mut self, compass: f32, heading: f32) -> f32 {
        if self.compass_gate.take_resumed_off() {
            self.compass.turn(angle_between(compass, heading));
            heading
        } else {
            compass
        }
    }

    /// Moves the position estimate (at `pose`) across the walls sighted this tick that lie
    /// near a surveyed face, by what their shift, smoothed over the distance `driven`, is
    /// beyond the dead band: a drive that keeps its place is left alone.
    fn fix_across(&mut self, pose: &Pose2, lines: &[Option<WallLine>; 2], driven: f32) {
        let within = FIX_NEAR + FIX_GROWTH * self.unfixed;
        let driven = if driven.is_finite() { driven.abs() } else { 0.0 };
        self.unfixed += driven;
        let shift = lines
            .iter()
            .zip([Side::Left, Side::Right])
            .zip(self.walls.sighted())
            .filter_map(|((line, side), sighted)| {
                line.as_ref()
                    .filter(|_| sighted)
                    .and_then(|l| self.wall_map.fix(pose, side, l, within))
            })
            .reduce(|a, b| a + b);
        let Some(shift) = shift else { return };
        self.unfixed = 0.0;
        let gain = driven / (WALL_FIX_DISTANCE + driven);
        self.across += (shift - self.across) * gain;
        let off = length(self.across);
        if off > FIX_DEAD_BAND {
            let step = self.across * ((off - FIX_DEAD_BAND) / off * gain);
            let at = pose.position() + step;
            self.odometry.set_pose(Pose2::new(at.x, at.y, pose.heading));
            self.across -= step;
        }
    }

    /// The compass reading in the world frame. The offset between the compass's zero and the
    /// world's +x is the mean of the calibration window, or, if no reading came during it, the
    /// offset of the first reading after it.
    pub(super) fn compass_heading(&mut self, frame: &SensorFrame, heading: f32) -> Option<f32> {
        let raw = frame.compass.filter(|c| c.is_finite())?;
        Some(raw + self.compass.fix(raw, heading))
    }
}

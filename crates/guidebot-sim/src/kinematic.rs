//! IR-SIM's kinematic robots: the `dash` and `rvo` behaviours for its omni, omni-angular,
//! ackermann and differential models, `wander`, and each model's motion equation, so a robot of
//! those kinds moves here as IR-SIM moves it (a kinematic body following the equations, not
//! wheels pushing a body).

use guidebot_core::{Behavior, Command, Events, Pose2, Route, Unicycle, Vec2, wrap_angle};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::controller::Dash;
use crate::rvo::{self, Rvo};
use crate::surroundings::{self, Surroundings};

/// IR-SIM's motion models for a robot that is not pushed by its wheels: its pose follows the
/// model's equations each tick, as IR-SIM moves it (a kinematic body, stopped for good by its
/// first contact, as IR-SIM's `stop` collision mode stops it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// Moves in any direction without turning: commands are forward and lateral speeds.
    Omni,
    /// Moves in any direction and turns: forward and lateral speeds and a yaw rate.
    OmniAngular,
    /// A car: a speed and a steering angle, turning at `speed · tan(steer) / wheelbase`.
    Acker,
    /// A differential drive as IR-SIM moves it (not pushed by wheels): a speed along the
    /// heading and a yaw rate.
    Diff,
}

/// A robot moved by one of IR-SIM's kinematic models with IR-SIM's `dash` behaviour for it; the
/// goal threshold, angle tolerance and shuttling are the robot's [`Dash`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kinematic {
    /// The motion model.
    pub model: Model,
    /// The largest command of each component: forward m/s, lateral m/s (the steering angle,
    /// rad, for `acker`) and yaw rate rad/s (`omni-angular` only); zeros stand still.
    pub vel_max: [f32; 3],
    /// The smallest command of each component, in the same units (IR-SIM's `vel_min`).
    pub vel_min: [f32; 3],
    /// Distance between the axles, m (`acker` only).
    #[serde(default)]
    pub wheelbase: f32,
    /// The largest change of each component per second (IR-SIM's `acce`), if limited.
    #[serde(default)]
    pub acce: Option<[f32; 3]>,
    /// Steered by IR-SIM's `rvo` (avoiding the other robots and the obstacles) instead of
    /// `dash`, if set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rvo: Option<Rvo>,
    /// At each goal reached, a new one drawn uniformly in this box (IR-SIM's `wander`), if set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wander: Option<Wander>,
}

/// Where IR-SIM's `wander` draws a robot's goals: uniformly between two corners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wander {
    /// The corner of the smallest x and y, m.
    pub low: [f32; 2],
    /// The corner of the largest, m.
    pub high: [f32; 2],
}

/// IR-SIM's `dash` command for `model` at `pose` towards `goal`, clipped to the limits: body
/// frame [forward, lateral, yaw rate] (omni, omni-angular) or [speed, steering angle, 0]
/// (acker). Zero within `threshold` of the goal (omni-angular then turns to `goal_heading`).
pub(crate) fn dash(
    k: &Kinematic,
    pose: Pose2,
    goal: Vec2,
    goal_heading: f32,
    threshold: f32,
    tolerance: f32,
    dt: f32,
) -> [f32; 3] {
    let to_goal = goal - pose.position();
    let (distance, radian) = (to_goal.norm(), to_goal.y.atan2(to_goal.x));
    let error = wrap_angle(radian - pose.heading);
    let far = distance > threshold;
    let raw = match k.model {
        Model::Omni if far => [k.vel_max[0] * error.cos(), k.vel_max[1] * error.sin(), 0.0],
        Model::Omni => [0.0; 3],
        Model::OmniAngular => {
            let (forward, lateral, target) = if far {
                (k.vel_max[0] * error.cos(), k.vel_max[1] * error.sin(), radian)
            } else {
                (0.0, 0.0, goal_heading)
            };
            let turn = wrap_angle(target - pose.heading);
            let yaw = if turn.abs() <= tolerance {
                0.0
            } else {
                // With an angular acceleration limit the yaw rate ramps down so the robot can
                // stop within the angle left (IR-SIM's exact discrete-time ramp).
                let most = k.vel_max[2].abs();
                let most = match k.acce.map(|a| a[2]).filter(|a| a.is_finite() && *a > 0.0) {
                    Some(a) => {
                        let left = turn.abs() - tolerance;
                        // It turns ω·dt this step before braking: ω·dt + ω²/(2a) ≤ left.
                        let a_dt = a * dt;
                        most.min(-a_dt + (a_dt * a_dt + 2.0 * a * left).sqrt())
                    }
                    None => most,
                };
                most.copysign(turn)
            };
            [forward, lateral, yaw]
        }
        Model::Acker if far => {
            let steer = if error.abs() < tolerance { 0.0 } else { error };
            [k.vel_max[0], steer.clamp(-k.vel_max[1], k.vel_max[1]), 0.0]
        }
        Model::Acker => [0.0; 3],
        // IR-SIM's `DiffDash` (its acceleration ramp aside: `acce` limits the command's rate).
        Model::Diff if distance >= threshold => {
            let turn =
                if error.abs() < tolerance { 0.0 } else { k.vel_max[1].abs().copysign(error) };
            [k.vel_max[0] * error.cos(), turn, 0.0]
        }
        Model::Diff => [0.0; 3],
    };
    clip(k, raw)
}

/// `raw` clipped to the model's `vel_min`..`vel_max`, component by component.
fn clip(k: &Kinematic, raw: [f32; 3]) -> [f32; 3] {
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = raw[i].clamp(k.vel_min[i].min(k.vel_max[i]), k.vel_max[i].max(k.vel_min[i]));
    }
    out
}

/// A command's velocity in the world frame, m/s, at `heading`.
pub(crate) fn world_velocity(model: Model, heading: f32, command: [f32; 3]) -> [f32; 2] {
    let (c, s) = (heading.cos(), heading.sin());
    match model {
        Model::Omni | Model::OmniAngular => {
            [c * command[0] - s * command[1], s * command[0] + c * command[1]]
        }
        Model::Acker | Model::Diff => [command[0] * c, command[0] * s],
    }
}

/// IR-SIM's `vel_world2diff`: a world-frame velocity as a differential drive's [speed, yaw
/// rate] at `heading`, turning at most 1.5 rad/s to face it within 0.2 s, never backwards.
fn world_to_diff(heading: f64, v: [f64; 2]) -> [f64; 2] {
    let speed = v[0].hypot(v[1]);
    if speed <= 0.02 {
        return [0.0; 2];
    }
    let off = wrap_angle((heading - v[1].atan2(v[0])) as f32) as f64;
    let yaw = if off.abs() < 0.1 { 0.0 } else { (-off / 0.2).clamp(-1.5, 1.5) };
    [(speed * off.cos()).max(0.0), yaw]
}

/// IR-SIM's `rvo` command for a robot of `k`'s model at `pose`, going at `command` now,
/// heading for `goal`: the velocity [`rvo::velocity`] picks among what is `around`, in
/// the model's command (a `diff` robot with nothing near turns in place towards its goal
/// rather than stand), clipped to the limits.
fn avoid(
    k: &Kinematic,
    p: &rvo::Rvo,
    pose: Pose2,
    command: [f32; 3],
    goal: Vec2,
    radius: f32,
    around: &Surroundings,
) -> [f32; 3] {
    let to_goal = goal - pose.position();
    // IR-SIM's desired velocity: towards the goal until 0.1 m from it, at the top speeds
    // (the forward one on both axes for diff and acker robots).
    let (sx, sy) = match k.model {
        Model::Diff | Model::Acker => (k.vel_max[0], k.vel_max[0]),
        _ => (k.vel_max[0], k.vel_max[1]),
    };
    let bearing = f64::from(to_goal.y).atan2(f64::from(to_goal.x));
    let desired = if to_goal.norm() > 0.1 {
        [f64::from(sx) * bearing.cos(), f64::from(sy) * bearing.sin()]
    } else {
        [0.0; 2]
    };
    let v = world_velocity(k.model, pose.heading, command);
    let ego = surroundings::robot(pose, radius, v);
    let (chosen, crowded) = rvo::velocity(&ego, desired, &around.discs, &around.lines, p);
    let heading = f64::from(pose.heading);
    let raw = match k.model {
        Model::Diff => {
            let mut d = world_to_diff(heading, chosen);
            if d == [0.0; 2] && !crowded {
                d = world_to_diff(heading, desired);
                d[0] = 0.0;
            }
            [d[0] as f32, d[1] as f32, 0.0]
        }
        _ => {
            let (c, s) = (heading.cos(), heading.sin());
            let [x, y] = chosen;
            [(c * x + s * y) as f32, (-s * x + c * y) as f32, 0.0]
        }
    };
    clip(k, raw)
}

/// One step of `dt` s of IR-SIM's motion equation for `model` from `pose` with the ackermann
/// steering angle `steer` (rad) under `command` (as [`dash`] gives it): the next pose and
/// steering angle. Omni models move in the body frame rotated by the heading; ackermann turns
/// by the steering angle it had at the step's start, then takes the commanded one.
pub(crate) fn step(
    k: &Kinematic,
    pose: Pose2,
    steer: f32,
    command: [f32; 3],
    dt: f32,
) -> (Pose2, f32) {
    let (c, s) = (pose.heading.cos(), pose.heading.sin());
    match k.model {
        Model::Omni | Model::OmniAngular => {
            let [forward, lateral, yaw] = command;
            let yaw = if k.model == Model::Omni { 0.0 } else { yaw };
            let x = pose.x + (c * forward - s * lateral) * dt;
            let y = pose.y + (s * forward + c * lateral) * dt;
            (Pose2::new(x, y, wrap_angle(pose.heading + yaw * dt)), steer)
        }
        Model::Acker => {
            let v = command[0];
            let wheelbase = k.wheelbase.max(f32::MIN_POSITIVE);
            let heading = wrap_angle(pose.heading + v * steer.tan() / wheelbase * dt);
            (Pose2::new(pose.x + v * c * dt, pose.y + v * s * dt, heading), command[1])
        }
        Model::Diff => {
            let [v, yaw, _] = command;
            let heading = wrap_angle(pose.heading + yaw * dt);
            (Pose2::new(pose.x + v * c * dt, pose.y + v * s * dt, heading), steer)
        }
    }
}

/// A kinematic robot's controller: IR-SIM's `dash` over the route's points, with the command's
/// rate limited by `acce`, and the pose it moves to each tick.
#[derive(Debug, Clone)]
pub(crate) struct KinematicDrive {
    model: Kinematic,
    params: Dash,
    /// The start, then the route's points.
    points: Vec<Vec2>,
    target: usize,
    forward: bool,
    pub(crate) finished: bool,
    /// Stopped for good by a contact.
    stopped: bool,
    /// The command of the last tick.
    command: [f32; 3],
    /// The ackermann steering angle, rad.
    steer: f32,
    pub(crate) pose: Pose2,
    /// Its footprint's radius, m (for `rvo`).
    radius: f32,
    /// What it avoids this tick (for `rvo`).
    pub(crate) around: Surroundings,
    /// Where `wander`'s goals are drawn from.
    rng: ChaCha8Rng,
}

impl KinematicDrive {
    pub(crate) fn new(model: Kinematic, params: Dash, start: Pose2, route: &Route) -> Self {
        let points =
            std::iter::once(start.position()).chain(route.points().iter().copied()).collect();
        Self {
            model,
            params,
            points,
            target: 1,
            forward: true,
            finished: false,
            stopped: false,
            command: [0.0; 3],
            steer: 0.0,
            pose: start,
            radius: 0.0,
            around: Surroundings::default(),
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// Gives it its footprint's `radius` (what `rvo` keeps clear) and the `seed` its `wander`
    /// goals are drawn from.
    pub(crate) fn prepare(&mut self, radius: f32, seed: u64) {
        self.radius = radius;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// Whether it steers by `rvo`, and so needs its surroundings each tick.
    pub(crate) fn avoids(&self) -> bool {
        self.model.rvo.is_some()
    }

    /// Its velocity in the world frame at `heading` under its last command, m/s.
    pub(crate) fn velocity(&self, heading: f32) -> [f32; 2] {
        world_velocity(self.model.model, heading, self.command)
    }

    /// Where its last command takes it in `dt` s from `pose` (what [`advance`](Self::advance)
    /// will give, without taking the new steering angle).
    pub(crate) fn next_pose(&self, pose: Pose2, dt: f32) -> Pose2 {
        step(&self.model, pose, self.steer, self.command, dt).0
    }

    /// What reaching its target at `truth` does: the next point of the route, turning round
    /// at the end if it shuttles, a new goal if it wanders, or the end.
    fn arrive(&mut self, truth: Pose2) -> Events {
        let reached =
            (self.points[self.target] - truth.position()).norm() < self.params.goal_threshold;
        if self.finished || !reached {
            return Events::empty();
        }
        let last = self.points.len() - 1;
        let at_end = if self.forward { self.target == last } else { self.target == 0 };
        if let Some(w) = self.model.wander.filter(|_| at_end) {
            let mut draw = |i: usize| {
                let (low, high) = (w.low[i].min(w.high[i]), w.high[i].max(w.low[i]));
                if high > low { self.rng.random_range(low..high) } else { low }
            };
            self.points[self.target] = Vec2::new(draw(0), draw(1));
            return Events::WAYPOINT;
        }
        if at_end && !self.params.shuttle {
            self.finished = true;
            return Events::AT_GOAL;
        }
        if at_end {
            self.forward = !self.forward;
        }
        self.target = if self.forward { self.target + 1 } else { self.target - 1 };
        Events::WAYPOINT
    }

    /// Decides the command for a tick of `dt` s from the true pose (as IR-SIM's behaviours
    /// do), and reports it as a core command with no wheel set-points.
    pub(crate) fn decide(&mut self, truth: Pose2, dt: f32) -> Command {
        self.pose = truth;
        let events = self.arrive(truth);
        let goal = self.points[self.target];
        let p = &self.params;
        let wanted = match self.model.rvo {
            _ if self.stopped => [0.0; 3],
            // IR-SIM's `rvo` runs on at the goal: it keeps clear of the others there.
            Some(r) => avoid(&self.model, &r, truth, self.command, goal, self.radius, &self.around),
            None if self.finished => [0.0; 3],
            None => {
                let (threshold, tolerance) = (p.goal_threshold, p.angle_tolerance);
                dash(&self.model, truth, goal, truth.heading, threshold, tolerance, dt)
            }
        };
        for (i, w) in wanted.into_iter().enumerate() {
            self.command[i] = match self.model.acce {
                // A stopped robot stands at once, as IR-SIM zeroes its velocity.
                Some(a) if !self.stopped => {
                    let most = a[i].abs() * dt;
                    self.command[i] + (w - self.command[i]).clamp(-most, most)
                }
                _ => w,
            };
        }
        let to_goal = goal - truth.position();
        let error = wrap_angle(to_goal.y.atan2(to_goal.x) - truth.heading);
        let requested = match self.model.model {
            Model::Acker => {
                let wheelbase = self.model.wheelbase.max(f32::MIN_POSITIVE);
                Unicycle::new(self.command[0], self.command[0] * self.steer.tan() / wheelbase)
            }
            Model::Diff => Unicycle::new(self.command[0], self.command[1]),
            _ => Unicycle::new(self.command[0], self.command[2]),
        };
        Command {
            wheels: Default::default(),
            behavior: if self.finished { Behavior::AtGoal } else { Behavior::GoToGoal },
            events,
            transition: None,
            pose: truth,
            target: self.target,
            dist_to_goal: to_goal.norm(),
            desired_heading: wrap_angle(truth.heading + error),
            heading_error: error,
            requested,
            measured: None,
            heading_pid: Default::default(),
            crooked_pid: Default::default(),
        }
    }

    /// Where the robot is after `dt` s of the last command from `pose`, and takes the new
    /// steering angle.
    pub(crate) fn advance(&mut self, pose: Pose2, dt: f32) -> Pose2 {
        let (next, steer) = step(&self.model, pose, self.steer, self.command, dt);
        self.steer = steer;
        next
    }

    /// Stops the robot for good (IR-SIM's `stop` collision mode).
    pub(crate) fn stop(&mut self) {
        self.stopped = true;
        self.command = [0.0; 3];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(model: Model, vel_max: [f32; 3]) -> Kinematic {
        let vel_min = vel_max.map(|v| -v);
        Kinematic { model, vel_max, vel_min, wheelbase: 3.0, acce: None, rvo: None, wander: None }
    }

    #[test]
    fn omni_dashes_in_the_body_frame_and_keeps_its_heading() {
        let k = model(Model::Omni, [1.0, 1.0, 0.0]);
        let pose = Pose2::new(0.0, 0.0, std::f32::consts::FRAC_PI_2);
        let cmd = dash(&k, pose, Vec2::new(3.0, 0.0), 0.0, 0.1, 0.1, 0.1);
        // The goal is to the right of a robot facing +y: all lateral, to the right.
        assert!(cmd[0].abs() < 1e-6 && (cmd[1] + 1.0).abs() < 1e-6, "{cmd:?}");
        let (next, _) = step(&k, pose, 0.0, cmd, 0.1);
        assert!((next.x - 0.1).abs() < 1e-6 && next.y.abs() < 1e-6);
        assert_eq!(next.heading, pose.heading);
        assert_eq!(
            dash(&k, pose, Vec2::new(0.05, 0.0), 0.0, 0.1, 0.1, 0.1),
            [0.0; 3],
            "at the goal"
        );
    }

    #[test]
    fn ackermann_turns_by_the_steering_angle_it_had() {
        let k = model(Model::Acker, [4.0, 1.0, 0.0]);
        let pose = Pose2::new(1.0, 1.0, 0.0);
        let cmd = dash(&k, pose, Vec2::new(40.0, 40.0), 0.0, 0.3, 0.1, 0.1);
        // 45 degrees to the goal, more than the 1 rad steering limit allows? No: 0.785 < 1.
        assert_eq!(cmd[0], 4.0);
        assert!((cmd[1] - std::f32::consts::FRAC_PI_4).abs() < 1e-5, "{cmd:?}");
        let (next, steer) = step(&k, pose, 0.0, cmd, 0.1);
        // The first step goes straight (the old angle was 0) and then takes the new one.
        assert!((next.x - 1.4).abs() < 1e-6 && next.heading == 0.0 && steer == cmd[1]);
        let (then, _) = step(&k, next, steer, cmd, 0.1);
        let turned = 4.0 * steer.tan() / 3.0 * 0.1;
        assert!((then.heading - turned).abs() < 1e-6, "{} vs {turned}", then.heading);
        let sharp = dash(&k, pose, Vec2::new(-5.0, 1.0), 0.0, 0.3, 0.1, 0.1);
        assert_eq!(sharp[1], 1.0, "clipped to the steering limit");
    }

    #[test]
    fn omni_angular_turns_towards_the_goal_while_it_moves() {
        let k = model(Model::OmniAngular, [1.0, 1.0, 2.0]);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let cmd = dash(&k, pose, Vec2::new(0.0, 5.0), 0.0, 0.1, 0.1, 0.1);
        assert!(cmd[0].abs() < 1e-6 && (cmd[1] - 1.0).abs() < 1e-6 && cmd[2] == 2.0, "{cmd:?}");
        let (next, _) = step(&k, pose, 0.0, cmd, 0.1);
        assert!((next.y - 0.1).abs() < 1e-6 && (next.heading - 0.2).abs() < 1e-6);
    }

    #[test]
    fn acceleration_limits_ramp_the_command() {
        let mut k = model(Model::Omni, [2.0, 2.0, 0.0]);
        k.acce = Some([1.0, 1.0, 0.0]);
        let dash = Dash { goal_threshold: 0.1, ..Dash::default() };
        let route = Route::from_points(&[Vec2::new(10.0, 0.0)]).expect("a route");
        let mut drive = KinematicDrive::new(k, dash, Pose2::new(0.0, 0.0, 0.0), &route);
        drive.decide(Pose2::new(0.0, 0.0, 0.0), 0.1);
        assert!((drive.command[0] - 0.1).abs() < 1e-6, "{:?}", drive.command);
        drive.decide(Pose2::new(0.0, 0.0, 0.0), 0.1);
        assert!((drive.command[0] - 0.2).abs() < 1e-6, "{:?}", drive.command);
    }
}

//! Checks on a scenario's values that its types alone cannot express: signs and ranges, shapes
//! that are not degenerate, goals that are not inside obstacles, a start pose that is clear.

use rapier2d::parry::shape::SharedShape;
use rapier2d::prelude::{Pose, Vector};

use super::Scenario;
use super::error::Problem;
use crate::body::MotorModel;
use crate::motor::IDENTIFIED_PERIOD;
use crate::world::{Obstacle, separation, vector};

struct Checks(Vec<Problem>);

impl Checks {
    fn require(&mut self, ok: bool, field: impl Into<String>, message: impl Into<String>) {
        if !ok {
            self.0.push(Problem::new(field, message));
        }
    }

    fn positive(&mut self, field: impl Into<String>, x: f32) {
        self.require(
            x.is_finite() && x > 0.0,
            field,
            format!("must be a positive number, not {x}"),
        );
    }

    fn non_negative(&mut self, field: impl Into<String>, x: f32) {
        self.require(x.is_finite() && x >= 0.0, field, format!("must be zero or more, not {x}"));
    }

    fn finite(&mut self, field: impl Into<String>, xs: &[f32]) {
        let ok = xs.iter().all(|x| x.is_finite());
        self.require(ok, field, "must be finite numbers");
    }

    fn within(&mut self, field: impl Into<String>, x: f32, lo: f32, hi: f32) {
        let ok = x.is_finite() && x >= lo && x <= hi;
        self.require(ok, field, format!("must be between {lo} and {hi}, not {x}"));
    }
}

/// Every problem with a resolved scenario's values.
pub(crate) fn check(s: &Scenario) -> Vec<Problem> {
    let mut c = Checks(Vec::new());
    c.within("duration", s.duration, 0.01, super::limits::MAX_DURATION);
    c.within("control_period", s.control_period, 0.001, 0.1);
    c.require(
        (1..=50).contains(&s.physics_substeps),
        "physics_substeps",
        format!("must be between 1 and 50, not {}", s.physics_substeps),
    );
    c.finite("start", &[s.start.x, s.start.y, s.start.heading]);
    c.finite("route.goal", &s.goal);
    for (i, w) in s.waypoints.iter().enumerate() {
        c.finite(format!("route.waypoints[{i}]"), w);
    }
    if let Some(hall) = &s.hall {
        c.finite("world.hall", &[hall.min[0], hall.min[1], hall.max[0], hall.max[1]]);
        c.require(
            hall.min[0] < hall.max[0] && hall.min[1] < hall.max[1],
            "world.hall",
            "`min` must be below and left of `max`",
        );
        c.positive("world.hall.wall_thickness", hall.wall_thickness);
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        check_obstacle(&mut c, &format!("obstacles[{i}]"), o);
    }
    for (i, p) in s.people.iter().enumerate() {
        let at = format!("people[{i}]");
        c.positive(format!("{at}.radius"), p.radius);
        c.positive(format!("{at}.speed"), p.speed);
        c.non_negative(format!("{at}.start_delay"), p.start_delay);
        c.require(p.path.len() >= 2, format!("{at}.path"), "needs at least two points");
        for (j, q) in p.path.iter().enumerate() {
            c.finite(format!("{at}.path[{j}]"), q);
        }
        c.require(
            p.path.len() < 2 || p.path_length() > 0.0,
            format!("{at}.path"),
            "has zero length",
        );
    }
    s.config
        .for_each_problem(|e| c.0.push(Problem::new(format!("config.{}", e.path()), e.problem)));
    check_body(&mut c, s);
    check_faults(&mut c, s);
    check_fixes(&mut c, s);
    check_excitation(&mut c, s);
    check_extras(&mut c, s);
    check_success(&mut c, s);
    if c.0.is_empty() {
        check_placement(&mut c, s);
    }
    c.0
}

fn check_obstacle(c: &mut Checks, at: &str, o: &Obstacle) {
    match o {
        Obstacle::Wall { from, to, thickness } => {
            c.finite(format!("{at}.from"), from);
            c.finite(format!("{at}.to"), to);
            c.positive(format!("{at}.thickness"), *thickness);
            c.require(from != to, format!("{at}.to"), "a wall needs two different ends");
        }
        Obstacle::Box { centre, size, heading } => {
            c.finite(format!("{at}.centre"), centre);
            c.positive(format!("{at}.size[0]"), size[0]);
            c.positive(format!("{at}.size[1]"), size[1]);
            c.finite(format!("{at}.heading"), &[*heading]);
        }
        Obstacle::Circle { centre, radius } => {
            c.finite(format!("{at}.centre"), centre);
            c.positive(format!("{at}.radius"), *radius);
        }
        Obstacle::Polygon { points } => {
            c.require(
                points.len() >= 3,
                format!("{at}.points"),
                "a polygon needs at least 3 points",
            );
            for (j, p) in points.iter().enumerate() {
                c.finite(format!("{at}.points[{j}]"), p);
            }
            if points.len() >= 3 && points.iter().flatten().all(|x| x.is_finite()) {
                c.require(
                    is_convex(points),
                    format!("{at}.points"),
                    "must be a convex polygon with non-zero area",
                );
            }
        }
    }
}

/// Whether the vertices, in either order, form a strictly convex polygon with non-zero area.
fn is_convex(points: &[[f32; 2]]) -> bool {
    let n = points.len();
    let mut sign = 0.0f32;
    for i in 0..n {
        let (a, b, c) =
            (vector(points[i]), vector(points[(i + 1) % n]), vector(points[(i + 2) % n]));
        let turn = (b - a).perp_dot(c - b);
        if turn.abs() < 1e-9 {
            return false;
        }
        if sign == 0.0 {
            sign = turn.signum();
        } else if turn.signum() != sign {
            return false;
        }
    }
    true
}

fn check_body(c: &mut Checks, s: &Scenario) {
    let b = &s.body;
    c.positive("robot.mass", b.mass);
    c.positive("robot.length", b.length);
    c.positive("robot.width", b.width);
    c.positive("robot.wheel_radius", b.wheel_radius);
    c.positive("robot.axle_length", b.axle_length);
    c.require(
        b.ticks_per_rev.is_finite() && b.ticks_per_rev >= 1.0,
        "robot.ticks_per_rev",
        "must be at least 1",
    );
    c.within("robot.drive_load", b.drive_load, 0.05, 1.0);
    c.positive("robot.friction", b.friction);
    c.non_negative("robot.caster_rolling_resistance", b.caster_rolling_resistance);
    c.positive("robot.motor_time_constant", b.motor_time_constant);
    c.positive("robot.motor_max_speed", b.motor_max_speed);
    c.non_negative("robot.motor_stall_speed", b.motor_stall_speed);
    c.finite("robot.compass_zero", &[b.compass_zero]);
    c.require(
        (1..=32).contains(&b.ultrasonic_rays),
        "robot.ultrasonic_rays",
        "must be between 1 and 32",
    );
    if let MotorModel::TransferFunction(tf) = b.motor_model {
        c.require(
            (tf.sample_time - s.control_period).abs() < 1e-6,
            "robot.motor_model.transfer-function.sample_time",
            format!(
                "the transfer function runs once a control tick: its sample time {} s must be \
                 the scenario's control_period, {} s",
                tf.sample_time, s.control_period
            ),
        );
        c.require(
            tf.is_stable(),
            "robot.motor_model.transfer-function.denominator",
            "the motor model is not stable (a pole on or outside the unit circle): a speed \
             model must settle",
        );
    }
    if b.motor_model == MotorModel::Identified {
        c.require(
            (s.control_period - IDENTIFIED_PERIOD).abs() < 1e-6,
            "robot.motor_model",
            "the identified model runs at its 10 ms sample time: set control_period = 0.01",
        );
    }
}

fn check_excitation(c: &mut Checks, s: &Scenario) {
    use crate::excitation::ExcitationKind;
    let Some(e) = &s.excitation else { return };
    c.non_negative("excitation.amplitude", e.amplitude);
    c.finite("excitation.offset", &[e.offset]);
    match e.kind {
        ExcitationKind::Prbs | ExcitationKind::Multilevel => {
            c.require(
                e.bit_period.is_finite() && e.bit_period >= s.control_period,
                "excitation.bit_period",
                format!(
                    "must be at least the control period ({} s), not {}",
                    s.control_period, e.bit_period
                ),
            );
        }
        ExcitationKind::Steps => {
            c.require(!e.levels.is_empty(), "excitation.levels", "steps need at least one level");
            c.require(e.levels.len() <= 1000, "excitation.levels", "at most 1000 levels");
            c.finite("excitation.levels", &e.levels);
            c.require(
                e.step_duration.is_finite() && e.step_duration >= s.control_period,
                "excitation.step_duration",
                format!(
                    "must be at least the control period ({} s), not {}",
                    s.control_period, e.step_duration
                ),
            );
        }
    }
}

fn check_fixes(c: &mut Checks, s: &Scenario) {
    // A source gives at most one fix a control tick.
    let most = 1.0 / s.control_period;
    let rate = |c: &mut Checks, field: String, rate: f32| {
        let ok = rate.is_finite() && rate > 0.0 && rate <= most;
        let message =
            format!("must be above 0 and at most one a control tick ({most} Hz), not {rate}");
        c.require(ok, field, message);
    };
    for (i, m) in s.fixes.markers.iter().enumerate() {
        let at = format!("fixes.markers[{i}]");
        c.finite(format!("{at}.at"), &m.at);
        c.positive(format!("{at}.range"), m.range);
        c.positive(format!("{at}.noise"), m.noise);
        if let Some(sd) = m.heading_noise {
            c.positive(format!("{at}.heading_noise"), sd);
        }
        rate(c, format!("{at}.rate"), m.rate);
    }
    if let Some(p) = &s.fixes.positioning {
        c.positive("fixes.positioning.noise", p.noise);
        rate(c, "fixes.positioning.rate".into(), p.rate);
    }
}

fn check_faults(c: &mut Checks, s: &Scenario) {
    let f = &s.faults;
    if let Some(skid) = &f.skid {
        c.positive("faults.skid.friction", skid.friction);
        c.positive("faults.skid.motor_time_constant", skid.motor_time_constant);
    }
    if let Some(k) = &f.crooked {
        c.within("faults.crooked.wheel_radius_mismatch", k.wheel_radius_mismatch, -0.5, 0.5);
        c.within("faults.crooked.motor_gain_mismatch", k.motor_gain_mismatch, -0.5, 0.5);
        c.within("faults.crooked.axle_yaw", k.axle_yaw, -0.5, 0.5);
        c.finite("faults.crooked.com_offset", &k.com_offset);
        let half = [s.body.length / 2.0, s.body.width / 2.0];
        c.require(
            k.com_offset[0].abs() < half[0] && k.com_offset[1].abs() < half[1] * 0.9,
            "faults.crooked.com_offset",
            "must lie inside the footprint, clear of the wheels",
        );
    }
    if let Some(n) = &f.sensors {
        c.non_negative("faults.sensors.ir_noise", n.ir_noise);
        c.non_negative("faults.sensors.ultrasonic_noise", n.ultrasonic_noise);
        c.finite("faults.sensors.bias", &[n.bias]);
        c.within("faults.sensors.dropout", n.dropout, 0.0, 1.0);
    }
    if let Some(e) = &f.encoders {
        c.require(e.quantum >= 1, "faults.encoders.quantum", "must be at least 1");
    }
    if let Some(k) = &f.compass {
        c.non_negative("faults.compass.noise", k.noise);
        c.finite("faults.compass.bias", &[k.bias]);
        c.finite("faults.compass.hard_iron", &[k.hard_iron]);
        for (i, d) in k.disturbances.iter().enumerate() {
            let at = format!("faults.compass.disturbances[{i}]");
            c.finite(format!("{at}.centre"), &d.centre);
            c.positive(format!("{at}.radius"), d.radius);
            c.finite(format!("{at}.deflection"), &[d.deflection]);
        }
    }
}

fn check_extras(c: &mut Checks, s: &Scenario) {
    if let Some(l) = &s.lidar {
        c.require((1..=4096).contains(&l.beams), "lidar.beams", "must be between 1 and 4096");
        c.non_negative("lidar.range_min", l.range_min);
        c.positive("lidar.range_max", l.range_max);
        c.require(l.range_max > l.range_min, "lidar.range_max", "must exceed range_min");
        c.within("lidar.angle_range", l.angle_range, 0.0, std::f32::consts::TAU);
        c.non_negative("lidar.noise", l.noise);
    }
    // A speed and turn rate of 0 stand the robot still (an IR-SIM robot without a behaviour).
    let dashes = std::iter::once(("dash".to_owned(), s.dash))
        .chain(s.robots.iter().enumerate().map(|(i, r)| (format!("robots[{i}].dash"), r.dash)));
    for (at, d) in dashes {
        if let Some(d) = d {
            c.non_negative(format!("{at}.speed"), d.speed);
            c.non_negative(format!("{at}.turn_rate"), d.turn_rate);
            c.non_negative(format!("{at}.angle_tolerance"), d.angle_tolerance);
            c.positive(format!("{at}.goal_threshold"), d.goal_threshold);
        }
    }
    let models = std::iter::once(("kinematic".to_owned(), s.kinematic)).chain(
        s.robots.iter().enumerate().map(|(i, r)| (format!("robots[{i}].kinematic"), r.kinematic)),
    );
    for ((at, k), (dash, _)) in models.zip(s.all_drives()) {
        let Some(k) = k else { continue };
        c.require(dash.is_some(), at.clone(), "a kinematic model is driven by `dash`: add one");
        c.finite(format!("{at}.vel_max"), &k.vel_max);
        c.finite(format!("{at}.vel_min"), &k.vel_min);
        if k.model == crate::kinematic::Model::Acker {
            c.positive(format!("{at}.wheelbase"), k.wheelbase);
        }
        if let Some(a) = k.acce {
            for (i, x) in a.iter().enumerate() {
                c.require(*x > 0.0, format!("{at}.acce[{i}]"), "must be positive (or no limit)");
            }
        }
        if let Some(r) = k.rvo {
            c.non_negative(format!("{at}.rvo.vxmax"), r.vxmax);
            c.non_negative(format!("{at}.rvo.vymax"), r.vymax);
            c.non_negative(format!("{at}.rvo.acce"), r.acce);
            c.non_negative(format!("{at}.rvo.factor"), r.factor);
            c.non_negative(format!("{at}.rvo.neighbor_threshold"), r.neighbor_threshold);
        }
        if let Some(w) = k.wander {
            c.finite(format!("{at}.wander.low"), &w.low);
            c.finite(format!("{at}.wander.high"), &w.high);
        }
    }
    if let Some(l) = &s.link {
        c.require(
            (300..=10_000_000).contains(&l.baud),
            "link.baud",
            format!("must be between 300 and 10000000 bit/s, not {}", l.baud),
        );
        c.within("link.byte_error_rate", l.byte_error_rate, 0.0, 1.0);
        c.within("link.dropped_byte_rate", l.dropped_byte_rate, 0.0, 1.0);
        c.within("link.latency", l.latency, 0.0, 1.0);
        if let Some(cut) = l.cut_time {
            c.non_negative("link.cut_time", cut);
        }
        c.require(
            l.watchdog_timeout.is_finite() && l.watchdog_timeout >= s.control_period,
            "link.watchdog_timeout",
            format!(
                "must be at least the control period ({} s), not {}",
                s.control_period, l.watchdog_timeout
            ),
        );
    }
    for (i, r) in s.robots.iter().enumerate() {
        let at = format!("robots[{i}]");
        c.finite(format!("{at}.start"), &[r.start.x, r.start.y, r.start.heading]);
        c.finite(format!("{at}.goal"), &r.goal);
        for (j, w) in r.waypoints.iter().enumerate() {
            c.finite(format!("{at}.waypoints[{j}]"), w);
        }
    }
}

fn check_success(c: &mut Checks, s: &Scenario) {
    let k = &s.success;
    c.positive("success.goal_tolerance", k.goal_tolerance);
    c.positive("success.waypoint_tolerance", k.waypoint_tolerance);
    if let Some(length) = k.reference_length {
        c.positive("success.reference_length", length);
    }
}

/// Goals clear of obstacles and a start pose that is not already in collision.
fn check_placement(c: &mut Checks, s: &Scenario) {
    let shapes: Vec<(String, Pose, SharedShape)> = s
        .all_obstacles()
        .into_iter()
        .filter_map(|(field, o)| o.shape().map(|(pose, shape)| (field, pose, shape)))
        .collect();
    let clearance = s.body.half_width();
    let mut targets: Vec<(String, [f32; 2])> = s
        .waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| (format!("route.waypoints[{i}]"), *w))
        .collect();
    targets.push(("route.goal".into(), s.goal));
    for (i, robot) in s.robots.iter().enumerate() {
        let at = format!("robots[{i}]");
        let waypoints = robot.waypoints.iter().enumerate();
        targets.extend(waypoints.map(|(j, w)| (format!("{at}.waypoints[{j}]"), *w)));
        targets.push((format!("{at}.goal"), robot.goal));
    }
    for (field, point) in &targets {
        if let Some(hall) = &s.hall {
            c.require(hall.contains(*point), field.clone(), "lies outside the hall");
        }
        for (obstacle, pose, shape) in &shapes {
            let d = shape.distance_to_point(pose, vector(*point), true);
            c.require(
                d > clearance,
                field.clone(),
                format!("is inside or within {clearance} m of {obstacle}: the robot's centre cannot get there"),
            );
        }
    }
    let footprint = s.body.footprint();
    let starts: Vec<(String, Pose)> = s
        .all_robots()
        .iter()
        .enumerate()
        .map(|(i, (p, _))| {
            let field =
                if i == 0 { "start".to_owned() } else { format!("robots[{}].start", i - 1) };
            (field, Pose::new(Vector::new(p.x, p.y), p.heading))
        })
        .collect();
    for (field, start) in &starts {
        for (obstacle, pose, shape) in &shapes {
            c.require(
                separation((start, &footprint), (pose, shape)) > 0.0,
                field.clone(),
                format!("the robot's footprint at the start overlaps {obstacle}"),
            );
        }
        for (i, p) in s.people.iter().enumerate() {
            let at = Pose::new(vector(p.position_after(0.0)), 0.0);
            c.require(
                separation((start, &footprint), (&at, &SharedShape::ball(p.radius))) > 0.0,
                field.clone(),
                format!("the robot's footprint at the start overlaps people[{i}]"),
            );
        }
    }
    for (i, (a, pa)) in starts.iter().enumerate() {
        for (b, pb) in &starts[i + 1..] {
            c.require(
                separation((pa, &footprint), (pb, &footprint)) > 0.0,
                b.clone(),
                format!("the robot's footprint at the start overlaps the robot at {a}"),
            );
        }
    }
    if let Some(hall) = &s.hall {
        for (field, start) in &starts {
            let at = [start.translation.x, start.translation.y];
            c.require(hall.contains(at), field.clone(), "lies outside the hall");
        }
    }
}

//! Every public entry point of the core, given hostile input (NaN, infinities, negatives,
//! huge values, layouts that do not match): none panics, and what promises a finite or
//! bounded answer gives one.

use guidebot_core::behaviors::{
    avoid_obstacles, blended, follow_wall, go_to_goal, sliding, wall_points,
};
use guidebot_core::geometry::{
    angle_between, cross, heading_of, length, normalize_or_zero, rotate, unit,
};
use guidebot_core::odometry::Odometry;
use guidebot_core::pid::{Pid, PidGains};
use guidebot_core::quadrature::QuadratureDecoder;
use guidebot_core::ramp::Ramp;
use guidebot_core::sensors::{IrCurve, Scan, SensorSpec};
use guidebot_core::{
    Config, DiffDrive, EncoderCounts, Footprint, MAX_RANGE_SENSORS, MotorLimits, Navigator, Pose2,
    PositionFix, Route, SensorFrame, SensorGeometry, SensorLayout, Side, Unicycle, Vec2,
    WheelSpeeds, wrap_angle,
};
use proptest::prelude::*;

/// Any f32, with the hostile ones often.
fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => any::<f32>(),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(-1.0e30f32),
        1 => Just(0.0f32),
        2 => -10.0f32..10.0,
    ]
}

fn any_vec() -> impl Strategy<Value = Vec2> {
    (any_f32(), any_f32()).prop_map(|(x, y)| Vec2::new(x, y))
}

fn any_pose() -> impl Strategy<Value = Pose2> {
    (any_f32(), any_f32(), any_f32()).prop_map(|(x, y, h)| Pose2::new(x, y, h))
}

fn unit_or_zero(v: Vec2) -> bool {
    let n = v.norm();
    n == 0.0 || (n - 1.0).abs() < 1e-4
}

/// A layout of the paper's sensors with the first `n` kept, each field possibly hostile.
fn any_layout() -> impl Strategy<Value = SensorLayout> {
    (0..=MAX_RANGE_SENSORS, proptest::collection::vec((any_f32(), any_f32(), any_f32()), 0..4))
        .prop_map(|(n, spoils)| {
            let paper = SensorLayout::paper_robot();
            let mut layout = SensorLayout::new();
            for spec in paper.sensors().iter().take(n) {
                let _ = layout.push(*spec);
            }
            for (k, (a, b, c)) in spoils.into_iter().enumerate() {
                let len = layout.len();
                if let Some(spec) = layout.sensors_mut().get_mut(k % len.max(1)) {
                    *spec = SensorSpec { min_range: a, max_range: b, weight: c, ..*spec };
                }
            }
            layout
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn geometry_functions_answer_anything(a in any_vec(), b in any_vec(), angle in any_f32(), pose in any_pose()) {
        let w = wrap_angle(angle);
        prop_assert!(!angle.is_finite() || (-core::f32::consts::PI..=core::f32::consts::PI).contains(&w));
        let _ = (angle_between(angle, w), rotate(a, angle), unit(angle), heading_of(a), length(a), cross(a, b));
        prop_assert!(unit_or_zero(normalize_or_zero(a)));
        let _ = (pose.to_world(a), pose.to_local(a), pose.compose(&pose), pose.position());
        let sane = |x: f32| x.is_finite() && x.abs() < 1.0e6;
        if [a.x, a.y, pose.x, pose.y, pose.heading].into_iter().all(sane) {
            let g = go_to_goal(&pose, a);
            let d = length(a - pose.position());
            prop_assert!((g.norm() - d).abs() <= 1.0e-3 * d.max(1.0), "{:?} for {}", g, d);
        }
    }

    #[test]
    fn behaviors_are_unit_or_zero_or_none(g in any_vec(), a in any_vec(), f in any_vec(), alpha in any_f32(), d in any_f32(), left in any::<bool>()) {
        let side = if left { Side::Left } else { Side::Right };
        prop_assert!(unit_or_zero(blended(g, a, alpha)) || !alpha.is_finite());
        let fw = follow_wall(a, f, side, d);
        prop_assert!(fw.x.is_finite() && fw.y.is_finite(), "{:?}", fw);
        if let Some((s, t)) = sliding(g, a, f) {
            prop_assert!(s.is_finite() && t.is_finite());
        }
    }

    #[test]
    fn a_scan_and_a_geometry_of_other_layouts_do_not_panic(big in any_layout(), small in any_layout(), ranges in proptest::collection::vec(any_f32(), MAX_RANGE_SENSORS), index in any::<usize>(), pose in any_pose()) {
        let (geometry, other) = (SensorGeometry::new(&big), SensorGeometry::new(&small));
        let mut frame = SensorFrame::empty();
        frame.ranges.copy_from_slice(&ranges);
        let scan = Scan::new(&other, &frame);
        prop_assert!(unit_or_zero(avoid_obstacles(&geometry, &scan)));
        for side in [Side::Left, Side::Right] {
            let _ = wall_points(&geometry, &scan, side);
            let _ = geometry.ultrasonic_pair(side);
        }
        let _ = (scan.point(&geometry, index), scan.world_point(&geometry, index, &pose));
        let _ = (scan.points(&geometry).count(), scan.nearest_by_group(&geometry));
        let _ = (geometry.senses(index), geometry.sensed_range(index));
        for reading in scan.readings().iter().flatten() {
            prop_assert!(reading.is_finite() && *reading >= 0.0, "{}", reading);
        }
    }

    #[test]
    fn a_navigator_on_a_hostile_layout_steps_within_limits(layout in any_layout(), ranges in proptest::collection::vec(any_f32(), MAX_RANGE_SENSORS), compass in any_f32(), dt in any_f32()) {
        let config = Config { sensors: layout, ..Config::paper_robot() };
        let route = Route::from_points(&[Vec2::new(2.0, 0.0)]).expect("fits");
        // A layout the navigator cannot use is refused; one it takes never makes it panic.
        let Ok(mut nav) = Navigator::new(config, Pose2::default(), route) else { return Ok(()) };
        let mut frame = SensorFrame::empty();
        frame.ranges.copy_from_slice(&ranges);
        frame.compass = Some(compass);
        for k in 0..80 {
            frame.encoders = Some(EncoderCounts::new(k * 7, k * 5));
            let command = nav.step(&frame, dt);
            let limits = nav.config().motors;
            prop_assert!(limits.allows(command.wheels.left) && limits.allows(command.wheels.right), "{:?}", command.wheels);
        }
        let _ = nav.set_pose(Pose2::new(compass, dt, compass));
    }

    #[test]
    fn position_fixes_of_any_numbers_leave_a_finite_estimate(fixes in proptest::collection::vec((any_vec(), any_f32(), proptest::option::of((any_f32(), any_f32()))), 1..12), ranges in proptest::collection::vec(any_f32(), MAX_RANGE_SENSORS)) {
        let route = Route::from_points(&[Vec2::new(2.0, 0.0)]).expect("fits");
        let mut nav = Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid");
        let mut frame = SensorFrame::empty();
        frame.ranges.copy_from_slice(&ranges);
        for (k, (position, std_dev, heading)) in fixes.into_iter().enumerate() {
            let fix = PositionFix::at(position, std_dev);
            let fix = heading.map_or(fix, |(h, sd)| fix.with_heading(h, sd));
            let _ = nav.observe_fix(&fix);
            let pose = nav.pose();
            prop_assert!(pose.x.is_finite() && pose.y.is_finite() && pose.heading.is_finite(), "{pose:?} after {fix:?}");
            prop_assert!(nav.position_doubt().is_finite() && nav.position_doubt() >= 0.0);
            frame.encoders = Some(EncoderCounts::new(k as i32 * 40, k as i32 * 40));
            let command = nav.step(&frame, 0.01);
            prop_assert!(command.wheels.left.is_finite() && command.wheels.right.is_finite());
        }
    }

    #[test]
    fn kinematics_stay_within_the_motor_limits(v in any_f32(), omega in any_f32(), l in any_f32(), r in any_f32(), heading in any_f32(), target in any_f32()) {
        let drive = DiffDrive { wheel_radius: 0.05, axle_length: 0.30 };
        let motors = MotorLimits { max_speed: 9.0, stall_speed: 0.7 };
        let w = motors.realize(&drive, Unicycle::new(v, omega));
        prop_assert!(motors.allows(w.left) && motors.allows(w.right), "{:?}", w);
        prop_assert!(motors.allows(motors.enforce(l)) && motors.allows(motors.enforce_towards(l, target)));
        let _ = (drive.to_wheels(Unicycle::new(v, omega)), drive.to_unicycle(WheelSpeeds::new(l, r)));
        let _ = Unicycle::new(v, omega).pose_rate(heading);
    }

    #[test]
    fn pid_and_ramp_outputs_are_finite(gains in (any_f32(), any_f32(), any_f32(), any_f32(), any_f32(), any_f32()), inputs in proptest::collection::vec((any_f32(), any_f32(), any_f32()), 1..20), rate in any_f32()) {
        let (kp, ki, kd, output_limit, integral_limit, derivative_filter) = gains;
        let gains = PidGains { kp, ki, kd, output_limit, integral_limit, derivative_filter };
        let mut pid = Pid::new(gains);
        let ramp = Ramp { max_rate: rate };
        for (setpoint, measurement, dt) in inputs {
            for out in [pid.update(setpoint, measurement, dt), pid.update_angle(setpoint, measurement, dt)] {
                prop_assert!(out.output.is_finite(), "{:?} from {:?}", out, gains);
            }
            let s = ramp.step(setpoint, measurement, dt);
            prop_assert!(s.is_finite() || !setpoint.is_finite(), "{}", s);
            let w = ramp.step_wheels(WheelSpeeds::new(setpoint, dt), WheelSpeeds::new(measurement, dt), dt);
            let _ = ramp.brake_wheels(w, WheelSpeeds::ZERO, dt);
        }
    }

    #[test]
    fn odometry_and_decoders_take_any_counts(pose in any_pose(), radius in any_f32(), axle in any_f32(), ticks in any_f32(), counts in proptest::collection::vec((any::<i32>(), any::<i32>()), 1..20), dt in any_f32(), bits in proptest::collection::vec(any::<(bool, bool)>(), 1..40)) {
        let drive = DiffDrive { wheel_radius: radius, axle_length: axle };
        let mut odometry = Odometry::new(pose, &drive, ticks);
        for (l, r) in counts {
            if let Some(travel) = odometry.update(EncoderCounts::new(l, r)) {
                let _ = odometry.wheel_speeds(travel, dt);
                let _ = travel.driven_and_turned(axle);
            }
        }
        odometry.set_right_scale(radius);
        odometry.set_heading(dt);
        let _ = odometry.pose();
        let mut decoder = QuadratureDecoder::new(false, false);
        for (a, b) in bits {
            let _ = decoder.edge(a, b);
        }
        let _ = (decoder.count(), decoder.errors());
    }

    #[test]
    fn footprint_and_ir_curve_answer_anything(p in any_vec(), sign in any_f32(), margin in any_f32(), angle in any_f32(), v in any_f32(), omega in any_f32(), volts in any_f32(), curve in (any_f32(), any_f32(), any_f32())) {
        let f = Footprint::PAPER_ROBOT;
        let _ = (f.locate(p), f.clearance(p), f.turn_hits(p, sign, margin, angle), f.turn_room(p, sign, margin));
        let _ = f.arc_hits(p, v, omega, angle, margin);
        let ir = IrCurve { scale: curve.0, exponent: curve.1, peak_range: curve.2 };
        let _ = (ir.range_from_volts(volts), ir.volts_at_range(volts));
        let mut config = Config::paper_robot();
        config.cruise_speed = v;
        config.footprint = Footprint { front: sign, rear: margin, half_width: angle };
        let _ = config.validate();
    }
}

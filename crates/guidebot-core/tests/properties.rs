//! Property tests for the core's maths and its never-panic, never-NaN contract.

use core::f32::consts::PI;

use guidebot_core::behaviors::{avoid_obstacles, blended, follow_wall};
use guidebot_core::geometry::{Side, rotate, unit, wrap_angle};
use guidebot_core::odometry::Odometry;
use guidebot_core::sensors::Scan;
use guidebot_core::{
    Config, DiffDrive, EncoderCounts, MAX_RANGE_SENSORS, MotorLimits, Navigator, Pose2, Route,
    SensorFrame, SensorGeometry, Unicycle, Vec2,
};
use proptest::prelude::*;

const DRIVE: DiffDrive = DiffDrive { wheel_radius: 0.05, axle_length: 0.30 };
const LIMITS: MotorLimits = MotorLimits { max_speed: 9.0, stall_speed: 0.7 };

fn allowed(w: f32) -> bool {
    w == 0.0 || (w.abs() >= 0.7 && w.abs() <= 9.0)
}

/// Any f32 at all, weighted towards the values that break naive code.
fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => -5.0f32..5.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => any::<f32>(),
    ]
}

fn any_frame() -> impl Strategy<Value = SensorFrame> {
    (
        proptest::option::of((any::<i32>(), any::<i32>())),
        proptest::option::of(any_f32()),
        proptest::collection::vec(any_f32(), MAX_RANGE_SENSORS),
    )
        .prop_map(|(encoders, compass, ranges)| {
            let mut frame = SensorFrame::empty();
            frame.encoders = encoders.map(|(l, r)| EncoderCounts::new(l, r));
            frame.compass = compass;
            frame.ranges.copy_from_slice(&ranges);
            frame
        })
}

/// Plausible frames: encoders that move a little each tick, ranges that are mostly valid.
fn plausible_ranges() -> impl Strategy<Value = Vec<f32>> {
    proptest::collection::vec(prop_oneof![4 => 0.0f32..2.0, 1 => Just(f32::NAN)], MAX_RANGE_SENSORS)
}

proptest! {
    #[test]
    fn equal_ticks_keep_the_heading(heading in -PI..PI, start in any::<i32>(), step in -300i32..300, n in 1usize..50) {
        let mut odo = Odometry::new(Pose2::new(1.0, 2.0, heading), &DRIVE, 8400.0);
        let h0 = odo.pose().heading;
        let mut c = start;
        odo.update(EncoderCounts::new(c, c));
        for _ in 0..n {
            c = c.wrapping_add(step);
            odo.update(EncoderCounts::new(c, c));
        }
        prop_assert_eq!(odo.pose().heading, h0);
    }

    #[test]
    fn opposite_ticks_keep_the_position(heading in -PI..PI, steps in proptest::collection::vec(-300i32..300, 1..50)) {
        let start = Pose2::new(-3.0, 0.5, heading);
        let mut odo = Odometry::new(start, &DRIVE, 8400.0);
        let (mut l, mut r) = (0i32, 0i32);
        odo.update(EncoderCounts::new(l, r));
        for s in steps {
            l -= s;
            r += s;
            odo.update(EncoderCounts::new(l, r));
        }
        prop_assert_eq!(odo.pose().x, start.x);
        prop_assert_eq!(odo.pose().y, start.y);
    }

    #[test]
    fn unicycle_diff_unicycle_round_trips_within_limits(v in -0.45f32..0.45, omega in -3.0f32..3.0) {
        let u = Unicycle::new(v, omega);
        let w = DRIVE.to_wheels(u);
        prop_assume!(allowed(w.left) && allowed(w.right));
        let back = DRIVE.to_unicycle(w);
        prop_assert!((back.v - v).abs() < 1e-5 && (back.omega - omega).abs() < 1e-4);
        // Already feasible: the motor limits leave it alone.
        let realized = LIMITS.realize(&DRIVE, u);
        prop_assert!((realized.left - w.left).abs() < 1e-4 && (realized.right - w.right).abs() < 1e-4);
    }

    #[test]
    fn realized_wheel_speeds_are_allowed(v in any_f32(), omega in any_f32()) {
        let w = LIMITS.realize(&DRIVE, Unicycle::new(v, omega));
        prop_assert!(allowed(w.left) && allowed(w.right), "{:?}", w);
    }

    #[test]
    fn realized_turn_is_kept_when_it_fits(v in -0.45f32..0.45, omega in -2.9f32..2.9) {
        // |ω| ≤ 2.9 rad/s fits the wheels (half difference 8.7 rad/s < 9); if the turn is
        // fast enough to run, the command keeps it exactly.
        let w = LIMITS.realize(&DRIVE, Unicycle::new(v, omega));
        let half_diff = omega * DRIVE.axle_length / (2.0 * DRIVE.wheel_radius);
        prop_assume!(half_diff.abs() >= 0.7);
        prop_assert!(((w.right - w.left) / 2.0 - half_diff).abs() < 1e-3, "{:?} for ω {}", w, omega);
    }

    #[test]
    fn avoid_and_blended_are_unit_or_zero(ranges in proptest::collection::vec(any_f32(), MAX_RANGE_SENSORS), gx in any_f32(), gy in any_f32(), alpha in 0.0f32..=1.0) {
        let config = Config::paper_robot();
        let mut frame = SensorFrame::empty();
        frame.ranges.copy_from_slice(&ranges);
        let sensors = SensorGeometry::new(&config.sensors);
        let scan = Scan::new(&sensors, &frame);
        let ao = avoid_obstacles(&sensors, &scan);
        let b = blended(Vec2::new(gx, gy), ao, alpha);
        for u in [ao, b] {
            let n = u.norm();
            prop_assert!(n == 0.0 || (n - 1.0).abs() < 1e-5, "{:?}", u);
        }
    }

    #[test]
    fn follow_wall_on_a_straight_wall(
        wall_angle in -PI..PI, distance in prop_oneof![1 => Just(0.45f32), 3 => 0.05f32..1.5], spread in 0.05f32..0.6, along in -0.5f32..0.5,
        left in any::<bool>(),
    ) {
        let d_fw = 0.45;
        let side = if left { Side::Left } else { Side::Right };
        // A wall at `distance` from the robot on `side`, running along `wall_angle`.
        let tangent = unit(wall_angle);
        let normal = rotate(tangent, side.sign() * PI / 2.0);
        let foot = normal * distance;
        let (p1, p2) = (foot + tangent * (along - spread / 2.0), foot + tangent * (along + spread / 2.0));
        let u = follow_wall(p1, p2, side, d_fw);
        let perpendicular = u.dot(&normal);
        // The wall is on `side`, so travel runs along +tangent for a left wall... or -tangent:
        // either way it is parallel to the wall.
        prop_assert!((u.dot(&tangent).abs() - d_fw).abs() < 1e-3);
        if (distance - d_fw).abs() < 1e-4 {
            prop_assert!(perpendicular.abs() < 1e-3, "parallel at d_FW: {:?}", u);
        } else if distance < d_fw {
            prop_assert!(perpendicular < 0.0, "away from a near wall: {:?}", u);
        } else {
            prop_assert!(perpendicular > 0.0, "towards a far wall: {:?}", u);
        }
        // Travelling with the wall on the chosen side.
        let travel = tangent * u.dot(&tangent).signum();
        prop_assert!(travel.perp(&normal) * side.sign() > 0.0);
    }

    #[test]
    fn step_never_panics_and_stays_within_limits(
        frames in proptest::collection::vec(any_frame(), 1..20),
        dts in proptest::collection::vec(any_f32(), 20),
        gx in -10.0f32..10.0, gy in -10.0f32..10.0,
    ) {
        let route = Route::from_points(&[Vec2::new(gx, gy)]).expect("one point");
        let mut nav = Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid");
        for (frame, dt) in frames.iter().zip(dts) {
            let c = nav.step(frame, dt);
            prop_assert!(allowed(c.wheels.left) && allowed(c.wheels.right), "{:?}", c.wheels);
            let values = [
                c.pose.x, c.pose.y, c.pose.heading, c.dist_to_goal, c.desired_heading,
                c.heading_error, c.requested.v, c.requested.omega, c.heading_pid.output,
                c.crooked_pid.output,
            ];
            prop_assert!(values.iter().all(|v| v.is_finite()), "{:?}", c);
            prop_assert!(c.heading_error.abs() <= PI && c.pose.heading.abs() <= PI);
        }
    }

    #[test]
    fn plausible_drive_stays_within_limits(
        ranges in proptest::collection::vec(plausible_ranges(), 50),
        ticks in proptest::collection::vec((-150i32..150, -150i32..150), 50),
        compass in proptest::collection::vec(-PI..PI, 50),
    ) {
        let route = Route::from_points(&[Vec2::new(2.0, 1.0), Vec2::new(-1.0, 3.0)]).expect("fits");
        let mut nav = Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid");
        let (mut l, mut r) = (0i32, 0i32);
        for i in 0..50 {
            let mut frame = SensorFrame::empty();
            l = l.wrapping_add(ticks[i].0);
            r = r.wrapping_add(ticks[i].1);
            frame.encoders = Some(EncoderCounts::new(l, r));
            frame.compass = Some(compass[i]);
            frame.ranges.copy_from_slice(&ranges[i]);
            let c = nav.step(&frame, 0.01);
            prop_assert!(allowed(c.wheels.left) && allowed(c.wheels.right), "{:?}", c.wheels);
            prop_assert!(c.pose.is_finite() && c.dist_to_goal.is_finite());
        }
    }

    #[test]
    fn wrap_angle_lands_in_range(a in any_f32()) {
        let w = wrap_angle(a);
        prop_assert!(w > -PI && w <= PI);
    }
}

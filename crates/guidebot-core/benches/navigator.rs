//! `Navigator::step` with a full frame (12 IR, 4 ultrasonic, compass, encoders), in open space
//! (go-to-goal) and in front of a wall (whichever behavior the navigator holds there: with the
//! look-ahead planning a way round every 10th tick). Run with `cargo bench -p guidebot-core`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use guidebot_core::{Behavior, Config, EncoderCounts, Navigator, Pose2, Route, SensorFrame, Vec2};

/// A navigator and a frame that keeps it in one behavior tick after tick: open space, or a
/// wall ahead when `wall`.
fn setup(wall: bool) -> (Navigator, SensorFrame) {
    let route = Route::from_points(&[Vec2::new(10.0, 0.0)]).expect("one point");
    // The encoders below keep the robot where it is: the stall watchdog, which would start
    // an escape after 5 s of that, waits longer than any bench runs.
    let config = Config { stall_time: 1e6, ..Config::paper_robot() };
    let mut nav = Navigator::new(config, Pose2::default(), route).expect("valid");
    let mut frame = SensorFrame::empty();
    frame.compass = Some(0.2);
    frame.encoders = Some(EncoderCounts::new(0, 0));
    // Every sensor reads something (the worst case for the scan and the sums).
    for (i, r) in frame.ranges.iter_mut().take(16).enumerate() {
        *r = 0.7 + 0.03 * i as f32;
    }
    if wall {
        for r in &mut frame.ranges[3..=8] {
            *r = 0.5;
        }
        frame.ranges[8] = 0.45;
    }
    // Past the start-up compass calibration and the dwell of any transition.
    for _ in 0..80 {
        let _ = nav.step(&frame, 0.01);
    }
    (nav, frame)
}

/// The encoder counts of tick `k`: the wheels turn 7 ticks forward, then back, so the pose
/// estimate stays put and the navigator stays in its behavior however many steps criterion
/// takes (driving on, the bench robot reached its goal within 40,000 steps, and the samples
/// then timed mostly at-goal ticks).
fn encoders(k: u32) -> EncoderCounts {
    let forward = (k % 2) as i32 * 7;
    EncoderCounts::new(forward, forward + 1)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("navigator_step");
    for (case, wall) in [("open", false), ("wall-ahead", true)] {
        let (nav, mut frame) = setup(wall);
        let behavior = nav.mode().behavior();
        assert!(!wall || behavior != Behavior::GoToGoal, "the wall is seen");
        // As many steps as criterion's longest sample, and the behavior holds.
        let mut check = nav.clone();
        for k in 0..1_000_000 {
            frame.encoders = Some(encoders(k));
            let _ = check.step(&frame, 0.01);
        }
        assert_eq!(check.mode().behavior(), behavior, "the bench stays in {behavior}");
        group.bench_function(format!("{case} ({})", behavior.name()), |b| {
            let mut nav = nav.clone();
            let mut k = 0u32;
            b.iter(|| {
                k = k.wrapping_add(1);
                frame.encoders = Some(encoders(k));
                black_box(nav.step(black_box(&frame), 0.01))
            });
        });
    }
    group.finish();
    println!("size_of::<Navigator>() = {} bytes", core::mem::size_of::<Navigator>());
}

criterion_group!(benches, bench);
criterion_main!(benches);

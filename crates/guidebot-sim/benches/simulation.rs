//! Simulation speed: control ticks per second of `table2-test5` (16 range sensors, a moving
//! person), and how the cost grows with obstacles, with rays, and on the IR-SIM peer worlds
//! with lidar beams and robots. Run with `cargo bench -p guidebot-sim`; the numbers go in
//! BENCHMARKS.md.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use guidebot_sim::{Obstacle, Scenario, Simulation};

/// Steps `scenario` tick after tick, starting over whenever a run ends.
fn bench_ticks(c: &mut Criterion, group: &str, id: BenchmarkId, scenario: &Scenario) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(1));
    g.bench_function(id, |b| {
        let fresh = || Simulation::new(scenario).expect("valid scenario").without_trace();
        let mut sim = fresh();
        b.iter(|| {
            if sim.is_done() {
                sim = fresh();
            }
            black_box(sim.step())
        });
    });
    g.finish();
}

/// `table2-test1` (open hall) with `n` extra pillars scattered off the robot's line.
fn with_obstacles(n: usize) -> Scenario {
    let mut s = Scenario::builtin("table2-test1").expect("built-in");
    // A fixed pseudo-random scatter (xorshift), kept 1.5 m off the straight line to the goal.
    let mut state = 0x9e37_79b9_u32;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state as f32 / u32::MAX as f32
    };
    let (gx, gy) = (s.goal[0], s.goal[1]);
    let length = (gx * gx + gy * gy).sqrt();
    while s.obstacles.len() < n {
        let (x, y) = (-1.5 + 26.0 * next(), -6.5 + 21.0 * next());
        let off_line = (x * gy - y * gx).abs() / length;
        if off_line > 1.5 && (x * x + y * y).sqrt() > 1.5 {
            s.obstacles.push(Obstacle::Circle { centre: [x, y], radius: 0.1 + 0.2 * next() });
        }
    }
    s
}

/// One of the IR-SIM peer worlds in `benches/peer/worlds/`, long enough never to end.
fn peer_world(name: &str) -> Scenario {
    let path: std::path::PathBuf =
        [env!("CARGO_MANIFEST_DIR"), "..", "..", "benches", "peer", "worlds", name]
            .iter()
            .collect();
    let mut s = Scenario::from_file(&path).expect("peer world");
    s.duration = 1e6;
    s
}

fn bench(c: &mut Criterion) {
    let test5 = Scenario::builtin("table2-test5").expect("built-in");
    bench_ticks(c, "tick", BenchmarkId::new("table2-test5", 16), &test5);

    for n in [10, 100, 1000] {
        bench_ticks(c, "tick_vs_obstacles", BenchmarkId::from_parameter(n), &with_obstacles(n));
    }
    for rays in [1, 3, 9, 27] {
        let mut s = test5.clone();
        s.body.ultrasonic_rays = rays;
        // 12 infrared rays plus 4 ultrasonic sensors of `rays` rays each.
        bench_ticks(c, "tick_vs_rays", BenchmarkId::from_parameter(12 + 4 * rays), &s);
    }

    let b16 = peer_world("b16.yaml");
    for beams in [1, 16, 64, 256] {
        let mut s = b16.clone();
        if let Some(lidar) = &mut s.lidar {
            lidar.beams = beams;
        }
        bench_ticks(c, "peer_b16_vs_beams", BenchmarkId::from_parameter(beams), &s);
    }
    let r10 = peer_world("r10.yaml");
    for robots in [1, 2, 5, 10] {
        let mut s = r10.clone();
        s.robots.truncate(robots - 1);
        bench_ticks(c, "peer_r10_vs_robots", BenchmarkId::from_parameter(robots), &s);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Every family's worlds over several seeds: valid scenario files that read back with no
//! problem, the same bytes for the same seed, solvable for the robot's footprint with the
//! reference length and time limit the file gives, and the family's own rules.

use guidebot_sim::generate::{self, Family, Params, generate};
use guidebot_sim::world::PathMode;
use guidebot_sim::{Obstacle, Scenario};

const SEEDS: std::ops::Range<u64> = 0..4;

/// Generates the family's worlds for [`SEEDS`], checks what every world must satisfy, and
/// hands each scenario to `family_rules`.
fn check_family(family: Family, family_rules: impl Fn(&Scenario)) {
    for seed in SEEDS {
        let world = generate(family, seed, &Params::default()).unwrap_or_else(|e| panic!("{e}"));
        let name = &world.name;
        assert_eq!(*name, format!("{family}-{seed}"));
        if seed == SEEDS.start {
            let again = generate(family, seed, &Params::default()).expect("generated");
            assert_eq!(world.toml, again.toml, "{name}: the same seed gives the same bytes");
        }
        let s = world.scenario().unwrap_or_else(|e| panic!("{name}:\n{e}\n{}", world.toml));
        assert_eq!((s.name.as_str(), s.seed), (name.as_str(), seed));
        let command = format!("guidebot generate {family} --count 1 --seed {seed} --out DIR");
        assert!(world.toml.lines().take(2).any(|l| l.ends_with(&command)), "{}", world.toml);

        assert_eq!(s.success.reference_length, Some(world.reference_length));
        assert_eq!(s.duration, world.time_limit(), "{name}");
        let limit = 30.0 + 3.0 * world.reference_length / 0.35;
        assert!((limit..limit + 0.11).contains(&s.duration), "{name}: {} for {limit}", s.duration);
        let solved =
            generate::reference_length(&s).unwrap_or_else(|| panic!("{name} is not solvable"));
        assert!((solved - world.reference_length).abs() < 1e-3, "{name}: {solved}");
        let mut route = vec![[s.start.x, s.start.y]];
        route.extend(s.waypoints.iter().copied());
        route.push(s.goal);
        let straight: f32 =
            route.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
        assert!(world.reference_length >= straight - 1e-3, "{name}: shorter than straight lines");

        let noise = s.faults.sensors.expect("light sensor noise");
        assert_eq!((noise.ir_noise, noise.ultrasonic_noise), (0.01, 0.01), "{name}");
        assert_eq!((s.body.length, s.body.width), (0.40, 0.36), "{name}: the paper robot");
        assert_eq!(s.config.sensors.sensors().len(), 16, "{name}: its 12 IR and 4 ultrasonic");
        family_rules(&s);
    }
}

/// The fixed obstacles besides the four walls of the hall.
fn inside(s: &Scenario) -> &[Obstacle] {
    &s.obstacles[4..]
}

#[test]
fn u_trap() {
    check_family(Family::UTrap, |s| {
        assert_eq!(inside(s).len(), 3, "three walls");
        assert!(s.waypoints.is_empty() && s.people.is_empty());
    });
}

#[test]
fn doorway() {
    check_family(Family::Doorway, |s| {
        // Each dividing wall is two pieces either side of its door.
        assert!([2, 4].contains(&inside(s).len()), "{}", inside(s).len());
    });
}

#[test]
fn long_wall() {
    check_family(Family::LongWall, |s| {
        let [Obstacle::Wall { from, to, thickness }] = inside(s) else { panic!("one wall") };
        let length = (to[0] - from[0]).hypot(to[1] - from[1]);
        assert!((6.0..=20.0).contains(&length) && (0.1..=0.2).contains(thickness), "{length}");
    });
}

#[test]
fn steel_corridor() {
    check_family(Family::SteelCorridor, |s| {
        assert_eq!(s.success.goal_tolerance, 0.10);
        let crooked = s.faults.crooked.expect("a crooked drive");
        assert!((0.02..=0.03).contains(&crooked.wheel_radius_mismatch.abs()));
        let compass = s.faults.compass.as_ref().expect("steel");
        assert!((1..=4).contains(&compass.disturbances.len()));
        for d in &compass.disturbances {
            assert!((0.2..=0.6).contains(&d.deflection.abs()) && (0.5..=1.5).contains(&d.radius));
        }
    });
}

#[test]
fn clutter() {
    check_family(Family::Clutter, |s| assert!(!inside(s).is_empty()));
    let bare = generate(Family::Clutter, 3, &Params { density: 0.0 }).expect("generated");
    assert_eq!(bare.scenario().expect("valid").obstacles.len(), 4, "only the hall at density 0");
    let dense = generate(Family::Clutter, 3, &Params { density: 0.3 }).expect("generated");
    let dense = dense.scenario().expect("valid");
    assert!(dense.obstacles.len() > 40, "{}", dense.obstacles.len());
    assert!(bare.toml.contains("--density 0 "), "the header says how to make it again");
}

#[test]
fn crowd() {
    check_family(Family::Crowd, |s| {
        assert!((3..=10).contains(&s.people.len()), "{}", s.people.len());
        for (i, p) in s.people.iter().enumerate() {
            assert!(p.yields && (0.2..=0.3).contains(&p.radius) && (0.5..=1.3).contains(&p.speed));
            for q in &s.people[i + 1..] {
                let (a, b) = (p.path[0], q.path[0]);
                assert!((a[0] - b[0]).hypot(a[1] - b[1]) > p.radius + q.radius, "people apart");
            }
            if p.mode == PathMode::Once {
                let end = p.path[p.path.len() - 1];
                assert!(
                    (end[0] - s.goal[0]).hypot(end[1] - s.goal[1]) > 1.0,
                    "nobody stays at the goal"
                );
            }
        }
        assert!((1..=4).contains(&inside(s).len()), "benches and bins");
    });
}

#[test]
fn office_tour() {
    check_family(Family::OfficeTour, |s| {
        let points = s.waypoints.len() + 1;
        assert!((10..=60).contains(&points), "{points}");
        let start = [s.start.x, s.start.y];
        assert!((s.goal[0] - start[0]).hypot(s.goal[1] - start[1]) < 2.5, "back to the start area");
    });
}

//! Property: in an empty hall, any start and goal are reached without a collision.

use guidebot_sim::{Override, Scenario, Simulation};
use proptest::prelude::*;

const HALL: &str = r#"
name = "empty-hall"
duration = 90.0
[route]
goal = [1.0, 0.0]
[world.hall]
min = [-6.0, -6.0]
max = [6.0, 6.0]
"#;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn any_start_any_goal(
        sx in -4.5f32..4.5, sy in -4.5f32..4.5, heading in -3.1f32..3.1,
        gx in -4.5f32..4.5, gy in -4.5f32..4.5, seed in 0u64..1000,
    ) {
        prop_assume!((sx - gx).hypot(sy - gy) > 0.3);
        let overrides = [
            Override::new("start.x", f64::from(sx)),
            Override::new("start.y", f64::from(sy)),
            Override::new("start.heading", f64::from(heading)),
            Override::new("route.goal", toml::Value::Array(vec![f64::from(gx).into(), f64::from(gy).into()])),
            Override::new("seed", seed as i64),
        ];
        let s = Scenario::from_toml(HALL, "empty-hall").expect("valid").with_overrides(overrides).expect("valid");
        let m = Simulation::new(&s).expect("valid").run().metrics;
        prop_assert!(m.reached, "{:?}", m);
        prop_assert_eq!(m.collisions, 0);
        prop_assert!(m.final_error <= 0.10, "{:?}", m);
    }
}

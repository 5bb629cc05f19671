//! The built-in scenarios: the TOML files in the workspace's `scenarios/` folder, compiled in so
//! the CLI, tests, benchmarks and Python all share one registry.

/// `(name, TOML text)` of every built-in scenario, in presentation order.
pub(crate) const BUILTINS: &[(&str, &str)] = &[
    ("paper-sim", include_str!("../../scenarios/paper-sim.toml")),
    ("table2-test1", include_str!("../../scenarios/table2-test1.toml")),
    ("table2-test2", include_str!("../../scenarios/table2-test2.toml")),
    ("table2-test3", include_str!("../../scenarios/table2-test3.toml")),
    ("table2-test4", include_str!("../../scenarios/table2-test4.toml")),
    ("table2-test5", include_str!("../../scenarios/table2-test5.toml")),
    ("table2-test6", include_str!("../../scenarios/table2-test6.toml")),
    ("table2-test7", include_str!("../../scenarios/table2-test7.toml")),
    ("table2-test8", include_str!("../../scenarios/table2-test8.toml")),
    ("sysid-prbs", include_str!("../../scenarios/sysid-prbs.toml")),
];

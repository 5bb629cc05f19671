//! Built without its `irsim` feature, the simulator still builds, and an IR-SIM world is an
//! error that says which feature reads it (run by `scripts/test` with
//! `--no-default-features`; with the feature on this file is empty).
#![cfg(not(feature = "irsim"))]

use guidebot_sim::Scenario;

#[test]
fn an_irsim_world_names_the_feature_that_reads_it() {
    let world = "robot:\n  shape: {name: 'circle', radius: 0.2}\n  state: [1, 1, 0]\n  goal: [4, 1, 0]\n  behavior: {name: 'dash'}\n";
    let e = Scenario::from_irsim(world, "w.yaml").expect_err("no IR-SIM support");
    assert_eq!(
        e.to_string(),
        "w.yaml: IR-SIM worlds need guidebot-sim's `irsim` feature, which this build leaves out"
    );
    // TOML scenarios are unaffected.
    assert!(Scenario::builtin("paper-sim").is_ok());
}

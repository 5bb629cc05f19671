//! Identifying the simulator's own motors from excitation runs: what is known must come back.
//!
//! The log's wheel speed at a tick is the speed over the tick before (sampled before that
//! tick's set-point acts), so a motor of delay `d` identifies with delay `d + 1`.

use guidebot_sim::motor::{G_A0, G_A1, identified_pole};
use guidebot_sim::{Override, Scenario, Simulation, Trace};
use guidebot_sysid::hammerstein;
use guidebot_sysid::{Orders, Record, arx, fit_percent, oe};

const FIRST_ORDER_LOG: Orders = Orders { poles: 1, zeros: 0, delay: 2 };

fn run(overrides: &[&str]) -> Trace {
    let overrides: Vec<Override> =
        overrides.iter().map(|o| o.parse().expect("an override")).collect();
    let scenario = Scenario::builtin("sysid-prbs")
        .and_then(|s| s.with_overrides(overrides))
        .expect("the scenario loads");
    Simulation::new(&scenario).expect("builds").run().trace
}

/// The left wheel's set-points and speeds.
fn wheel_record(trace: &Trace) -> Record {
    let u = trace.setpoints.iter().map(|w| f64::from(w.left)).collect();
    let y = trace.wheel_speeds.iter().map(|w| f64::from(w.left)).collect();
    Record::new(u, y, 0.01).expect("a record")
}

fn relative_error(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

#[test]
fn a_prbs_run_of_the_identified_motor_gives_back_eq_4() {
    let record = wheel_record(&run(&["duration=30"]));
    let (estimation, validation) = record.split(0.3);
    let pole = f64::from(identified_pole());
    for estimate in [arx::fit(&estimation, FIRST_ORDER_LOG), oe::fit(&estimation, FIRST_ORDER_LOG)]
    {
        let model = estimate.expect("identifies").model;
        let fit = fit_percent(&validation.y, &model.simulate_from(&validation.u, &validation.y));
        println!(
            "a1 {:.5} (−{pole:.5}), b0 {:.5} ({:.5}), validation fit {fit:.2} %",
            model.a[0],
            model.b[0],
            1.0 - pole
        );
        assert!(relative_error(-model.a[0], pole) < 0.02, "{model:?}");
        assert!(relative_error(model.b[0], 1.0 - pole) < 0.02, "{model:?}");
        assert!(fit >= 95.0, "validation fit {fit}");
    }
}

#[test]
fn the_encoder_angle_gives_back_eq_4s_denominator() {
    // The angle integrates the speed: two poles, the integrator and eq. 4's fast pole.
    let trace = run(&["duration=20"]);
    let u = trace.setpoints.iter().map(|w| f64::from(w.left)).collect();
    let ticks = trace.encoders.iter().map(|e| f64::from(e.left)).collect();
    let record = Record::new(u, ticks, 0.01).expect("a record");
    let orders = Orders { poles: 2, zeros: 0, delay: 2 };
    let model = arx::fit(&record, orders).expect("identifies").model;
    println!("denominator z² {:+.5} z {:+.5} (eq. 4: {G_A1:+} z {G_A0:+})", model.a[0], model.a[1]);
    assert!(relative_error(model.a[0], G_A1) < 0.02, "{model:?}");
    assert!(relative_error(model.a[1], G_A0) < 0.02, "{model:?}");
}

#[test]
fn with_a_dead_zone_hammerstein_wiener_beats_the_linear_model() {
    let trace = run(&[
        "duration=40",
        "robot.motor_stall_speed=2.0",
        "excitation.kind=\"multilevel\"",
        "excitation.amplitude=6.0",
        "excitation.bit_period=0.2",
    ]);
    let (estimation, validation) = wheel_record(&trace).split(0.3);
    let linear = oe::fit(&estimation, FIRST_ORDER_LOG).expect("linear").model;
    let hw = hammerstein::fit(&estimation, FIRST_ORDER_LOG).expect("hammerstein-wiener");
    let fit_linear =
        fit_percent(&validation.y, &linear.simulate_from(&validation.u, &validation.y));
    let fit_hw = fit_percent(&validation.y, &hw.simulate_from(&validation.u, &validation.y));
    println!(
        "validation fit: linear OE {fit_linear:.2} %, Hammerstein-Wiener {fit_hw:.2} % ({:?})",
        hw.input
    );
    assert!(fit_hw > fit_linear + 5.0, "HW {fit_hw} vs linear {fit_linear}");
    assert!(fit_hw > 97.0, "HW {fit_hw}");
    assert!((hw.input.dead_zone - 2.0).abs() < 0.2, "{:?}", hw.input);
}

#[test]
fn an_identified_model_run_as_the_motor_identifies_the_same() {
    let record = wheel_record(&run(&["duration=20"]));
    let first = oe::fit(&record, FIRST_ORDER_LOG).expect("identifies").model;
    // The motor runs the model one sample sooner than the log sees it.
    let (numerator, denominator) = first.advanced(1).expect("a delay").transfer_function();
    let list = |c: &[f64]| c.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", ");
    let model = format!(
        "robot.motor_model={{ transfer-function = {{ numerator = [{}], denominator = [{}], sample_time = 0.01 }} }}",
        list(&numerator),
        list(&denominator)
    );
    let again = wheel_record(&run(&["duration=20", &model]));
    let second = oe::fit(&again, FIRST_ORDER_LOG).expect("identifies").model;
    for (a, b) in first.parameters().iter().zip(second.parameters()) {
        assert!((a - b).abs() < 1e-4, "{first:?} then {second:?}");
    }
    let fit = fit_percent(&again.y, &first.simulate_from(&again.u, &again.y));
    assert!(fit > 99.0, "{fit}");
}

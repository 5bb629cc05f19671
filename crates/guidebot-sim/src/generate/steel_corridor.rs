//! `steel-corridor`: a closed corridor driven end to end by a crooked robot, past steel that
//! bends the compass near the walls; the goal must be met within 0.10 m.

use super::draw::Draw;
use super::layout::Layout;
use crate::faults::{CompassFaults, Crooked, Disturbance};
use crate::world::Hall;

pub(super) fn draw(d: &mut Draw) -> Option<Layout> {
    let width = d.uniform(1.4, 3.0);
    let length = d.uniform(6.0, 10.0);
    let half = width / 2.0;
    let start = [0.6, d.uniform(-(half - 0.6), half - 0.6)];
    let goal = [length - d.uniform(0.8, 1.5), d.uniform(-(half - 0.5), half - 0.5)];
    let mismatch = d.signed(0.02, 0.03);
    let disturbances = (0..d.int(1, 4))
        .map(|_| Disturbance {
            centre: [d.uniform(0.0, length), d.sign() * (half + d.uniform(-0.3, 0.3))],
            radius: d.uniform(0.5, 1.5),
            deflection: d.signed(0.2, 0.6),
        })
        .collect::<Vec<_>>();
    let mut layout = Layout::new(
        format!(
            "A corridor {width:.2} m wide and {length:.1} m long, a wheel {:.1}% off, {} patch(es) of steel bending the compass; the goal within 0.10 m.",
            100.0 * mismatch,
            disturbances.len()
        ),
        start,
        0.0,
        goal,
    );
    layout.hall = Some(Hall { min: [0.0, -half], max: [length, half], wall_thickness: 0.2 });
    layout.faults.crooked = Some(Crooked { wheel_radius_mismatch: mismatch, ..Crooked::default() });
    layout.faults.compass = Some(CompassFaults { disturbances, ..CompassFaults::default() });
    layout.goal_tolerance = Some(0.10);
    Some(layout)
}

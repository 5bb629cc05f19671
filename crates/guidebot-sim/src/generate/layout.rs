//! A world as a family draws it: plain geometry in the family's own frame, turned about the
//! start as a whole, then written as a scenario file.

use std::fmt::Write;

use crate::faults::{Crooked, Disturbance, Faults, SensorFaults};
use crate::world::{Hall, Obstacle, PathMode, Person, Point};

/// Infrared and ultrasonic noise every world gets: V and m.
const LIGHT_NOISE: f32 = 0.01;

/// A drawn world, before it is written.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// What the world is, with its main dimensions.
    pub(crate) description: String,
    pub(crate) start: Point,
    /// Start heading, rad.
    pub(crate) heading: f32,
    pub(crate) waypoints: Vec<Point>,
    pub(crate) goal: Point,
    /// Walls all round: written as four wall obstacles (the world may be turned).
    pub(crate) hall: Option<Hall>,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) people: Vec<Person>,
    pub(crate) faults: Faults,
    /// `success.goal_tolerance`, when the family sets one.
    pub(crate) goal_tolerance: Option<f32>,
}

impl Layout {
    /// A world from `start` (heading `heading`) to `goal`, with the light sensor noise.
    pub(crate) fn new(description: String, start: Point, heading: f32, goal: Point) -> Self {
        let sensors = SensorFaults {
            ir_noise: LIGHT_NOISE,
            ultrasonic_noise: LIGHT_NOISE,
            ..Default::default()
        };
        Self {
            description,
            start,
            heading,
            waypoints: Vec::new(),
            goal,
            hall: None,
            obstacles: Vec::new(),
            people: Vec::new(),
            faults: Faults { sensors: Some(sensors), ..Faults::default() },
            goal_tolerance: None,
        }
    }

    /// The whole world turned by `angle` rad about the start; the hall becomes four walls.
    pub(crate) fn turned(mut self, angle: f32) -> Self {
        let (sin, cos) = angle.sin_cos();
        let o = self.start;
        let turn = |p: Point| {
            let (x, y) = (p[0] - o[0], p[1] - o[1]);
            [o[0] + cos * x - sin * y, o[1] + sin * x + cos * y]
        };
        let mut obstacles: Vec<Obstacle> =
            self.hall.take().map(|h| h.walls().to_vec()).unwrap_or_default();
        obstacles.append(&mut self.obstacles);
        self.obstacles = obstacles
            .into_iter()
            .map(|o| match o {
                Obstacle::Wall { from, to, thickness } => {
                    Obstacle::Wall { from: turn(from), to: turn(to), thickness }
                }
                Obstacle::Box { centre, size, heading } => {
                    Obstacle::Box { centre: turn(centre), size, heading: wrap(heading + angle) }
                }
                Obstacle::Circle { centre, radius } => {
                    Obstacle::Circle { centre: turn(centre), radius }
                }
                Obstacle::Polygon { points } => {
                    Obstacle::Polygon { points: points.into_iter().map(turn).collect() }
                }
            })
            .collect();
        for person in &mut self.people {
            for p in &mut person.path {
                *p = turn(*p);
            }
        }
        if let Some(compass) = &mut self.faults.compass {
            for d in &mut compass.disturbances {
                d.centre = turn(d.centre);
            }
        }
        self.waypoints = self.waypoints.iter().map(|p| turn(*p)).collect();
        self.goal = turn(self.goal);
        self.heading = wrap(self.heading + angle);
        self
    }

    /// The scenario file: a header of comments, then the world. `judged` holds the reference
    /// length and the duration once the world is solved (a draft to solve leaves them out).
    pub(crate) fn to_toml(
        &self,
        header: &str,
        name: &str,
        seed: u64,
        judged: Option<(f32, f32)>,
    ) -> String {
        let mut t = String::new();
        for line in header.lines() {
            let _ = writeln!(t, "# {line}");
        }
        let _ = writeln!(t, "name = \"{name}\"");
        let _ = writeln!(t, "description = \"{}\"", self.description);
        let _ = writeln!(t, "seed = {seed}");
        if let Some((_, duration)) = judged {
            let _ = writeln!(
                t,
                "duration = {}  # s: 30 s + 3 x reference_length / 0.35 m/s",
                tenths(duration)
            );
        }
        t.push_str("\n# Fixed obstacles, the hall's walls first; m and rad.\nobstacles = [\n");
        for o in &self.obstacles {
            let _ = writeln!(t, "  {},", obstacle(o));
        }
        t.push_str("]\n");
        if !self.people.is_empty() {
            t.push_str("people = [\n");
            for p in &self.people {
                let _ = writeln!(t, "  {},", person(p));
            }
            t.push_str("]\n");
        }
        let _ = write!(
            t,
            "\n[start]\nx = {}\ny = {}\nheading = {}\n\n[route]\n",
            len(self.start[0]),
            len(self.start[1]),
            rad(self.heading)
        );
        if !self.waypoints.is_empty() {
            t.push_str("waypoints = [\n");
            for w in &self.waypoints {
                let _ = writeln!(t, "  {},", point(*w));
            }
            t.push_str("]\n");
        }
        let _ = writeln!(t, "goal = {}", point(self.goal));
        if self.goal_tolerance.is_some() || judged.is_some() {
            t.push_str("\n[success]\n");
        }
        if let Some(tolerance) = self.goal_tolerance {
            let _ = writeln!(t, "goal_tolerance = {}", len(tolerance));
        }
        if let Some((reference, _)) = judged {
            let _ = writeln!(
                t,
                "reference_length = {}  # m, the shortest feasible path",
                len(reference)
            );
        }
        write_faults(&mut t, &self.faults);
        t
    }
}

fn write_faults(t: &mut String, faults: &Faults) {
    if let Some(SensorFaults { ir_noise, ultrasonic_noise, .. }) = faults.sensors {
        let _ = write!(
            t,
            "\n[faults.sensors]\nir_noise = {}\nultrasonic_noise = {}\n",
            len(ir_noise),
            len(ultrasonic_noise)
        );
    }
    if let Some(Crooked { wheel_radius_mismatch, .. }) = faults.crooked {
        let _ = write!(
            t,
            "\n[faults.crooked]\nwheel_radius_mismatch = {}\n",
            rad(wheel_radius_mismatch)
        );
    }
    if let Some(compass) = &faults.compass {
        t.push_str("\n[faults.compass]\ndisturbances = [\n");
        for Disturbance { centre, radius, deflection } in &compass.disturbances {
            let _ = writeln!(
                t,
                "  {{ centre = {}, radius = {}, deflection = {} }},",
                point(*centre),
                len(*radius),
                rad(*deflection)
            );
        }
        t.push_str("]\n");
    }
}

/// An obstacle as an inline TOML table.
pub(crate) fn obstacle(o: &Obstacle) -> String {
    match o {
        Obstacle::Wall { from, to, thickness } => format!(
            "{{ kind = \"wall\", from = {}, to = {}, thickness = {} }}",
            point(*from),
            point(*to),
            len(*thickness)
        ),
        Obstacle::Box { centre, size, heading } => format!(
            "{{ kind = \"box\", centre = {}, size = {}, heading = {} }}",
            point(*centre),
            point(*size),
            rad(*heading)
        ),
        Obstacle::Circle { centre, radius } => {
            format!(
                "{{ kind = \"circle\", centre = {}, radius = {} }}",
                point(*centre),
                len(*radius)
            )
        }
        Obstacle::Polygon { points } => {
            let points: Vec<String> = points.iter().map(|p| point(*p)).collect();
            format!("{{ kind = \"polygon\", points = [{}] }}", points.join(", "))
        }
    }
}

fn person(p: &Person) -> String {
    let path: Vec<String> = p.path.iter().map(|q| point(*q)).collect();
    let mode = match p.mode {
        PathMode::Once => "once",
        PathMode::Loop => "loop",
        PathMode::BackAndForth => "back-and-forth",
    };
    format!(
        "{{ radius = {}, speed = {}, path = [{}], mode = \"{mode}\", start_delay = {}, yields = {} }}",
        len(p.radius),
        len(p.speed),
        path.join(", "),
        tenths(p.start_delay),
        p.yields
    )
}

/// A point as a TOML array.
pub(crate) fn point(p: Point) -> String {
    format!("[{}, {}]", len(p[0]), len(p[1]))
}

/// A length to the millimetre, as TOML: `1.25`, `2.0`.
fn len(x: f32) -> String {
    decimals(x, 3)
}

/// An angle to a tenth of a milliradian.
fn rad(x: f32) -> String {
    decimals(x, 4)
}

/// A time to a tenth of a second.
fn tenths(x: f32) -> String {
    decimals(x, 1)
}

/// `x` to `digits` decimals, trailing zeros dropped but one kept, never `-0.0`.
fn decimals(x: f32, digits: usize) -> String {
    let text = format!("{x:.digits$}");
    let text = text.trim_end_matches('0');
    let text = if text.ends_with('.') { format!("{text}0") } else { text.to_owned() };
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        "0.0".to_owned()
    } else {
        text
    }
}

/// An angle wrapped to (-π, π].
fn wrap(angle: f32) -> f32 {
    guidebot_core::wrap_angle(angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact_to_the_millimetre() {
        assert_eq!(len(1.4), "1.4");
        assert_eq!(len(2.0), "2.0");
        assert_eq!(len(-0.0001), "0.0");
        assert_eq!(len(0.12345), "0.123");
        assert_eq!(rad(-1.234567), "-1.2346");
        assert_eq!(tenths(93.66), "93.7");
    }

    #[test]
    fn turning_keeps_the_start_and_the_distances() {
        let mut layout = Layout::new("x".into(), [1.0, 2.0], 0.0, [4.0, 2.0]);
        layout.obstacles.push(Obstacle::Box { centre: [3.0, 2.0], size: [0.5, 0.2], heading: 0.0 });
        layout.hall = Some(Hall { min: [0.0, 0.0], max: [5.0, 4.0], wall_thickness: 0.2 });
        let turned = layout.turned(std::f32::consts::FRAC_PI_2);
        assert_eq!(turned.start, [1.0, 2.0]);
        assert!((turned.goal[0] - 1.0).abs() < 1e-5 && (turned.goal[1] - 5.0).abs() < 1e-5);
        assert_eq!(turned.obstacles.len(), 5, "four walls and the box");
        let Obstacle::Box { centre, heading, .. } = turned.obstacles[4] else { panic!("a box") };
        assert!(
            (centre[1] - 4.0).abs() < 1e-5 && (heading - std::f32::consts::FRAC_PI_2).abs() < 1e-6
        );
        assert!((turned.heading - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    }
}

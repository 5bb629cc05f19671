//! The page, embedded in the binary (no build step), and the venue as the page draws it.

use serde_json::{Value, json};

use crate::venue::Venue;

/// The kiosk page.
pub const INDEX_HTML: &str = include_str!("../assets/index.html");
/// Its style sheet.
pub const CSS: &str = include_str!("../assets/kiosk.css");
/// Its script.
pub const JS: &str = include_str!("../assets/kiosk.js");

/// `GET /api/venue`: the venue's name, home, destinations and everything the map draws.
pub fn venue_json(venue: &Venue, speed: f64) -> Value {
    let world = &venue.world;
    let obstacles: Vec<Value> = world
        .all_obstacles()
        .into_iter()
        .map(|(_, o)| serde_json::to_value(o).unwrap_or(Value::Null))
        .collect();
    let destinations: Vec<Value> = venue
        .destinations
        .iter()
        .map(|d| {
            json!({
                "id": d.id,
                "name": d.name,
                "description": d.description,
                "image": d.image.as_ref().map(|_| format!("/api/images/{}", d.id)),
                "position": d.position,
                "waypoints": d.waypoints,
            })
        })
        .collect();
    let home = &venue.home;
    json!({
        "name": venue.name,
        "description": venue.description,
        "home": { "name": home.name, "x": home.pose.x, "y": home.pose.y, "heading": home.pose.heading },
        "destinations": destinations,
        "arrival_tolerance": venue.arrival_tolerance,
        "obstacles": obstacles,
        "bounds": bounds(venue),
        "robot": { "length": world.body.length, "width": world.body.width },
        "speed": speed,
    })
}

/// The map's extent: the hall, or everything in the venue, with a margin, m.
fn bounds(venue: &Venue) -> Value {
    let (mut min, mut max) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    let mut add = |p: [f32; 2]| {
        for k in 0..2 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    };
    if let Some(hall) = venue.world.hall {
        add(hall.min);
        add(hall.max);
    } else {
        add(venue.home_position());
        for d in &venue.destinations {
            add(d.position);
            d.waypoints.iter().copied().for_each(&mut add);
        }
        for (_, o) in venue.world.all_obstacles() {
            for p in corners(&o) {
                add(p);
            }
        }
    }
    let margin = 0.5;
    json!({ "min": [min[0] - margin, min[1] - margin], "max": [max[0] + margin, max[1] + margin] })
}

/// Points that bound an obstacle.
fn corners(o: &guidebot_sim::Obstacle) -> Vec<[f32; 2]> {
    use guidebot_sim::Obstacle;
    match o {
        Obstacle::Wall { from, to, .. } => vec![*from, *to],
        Obstacle::Box { centre, size, .. } => {
            let r = size[0].hypot(size[1]) / 2.0;
            vec![[centre[0] - r, centre[1] - r], [centre[0] + r, centre[1] + r]]
        }
        Obstacle::Circle { centre, radius } => {
            vec![[centre[0] - radius, centre[1] - radius], [centre[0] + radius, centre[1] + radius]]
        }
        Obstacle::Polygon { points } => points.clone(),
    }
}

//! The page, embedded in the binary (no build step), and the venue as the page draws it.

use guidebot_sim::Obstacle;
use serde::Serialize;

use crate::venue::{Point, Venue};

/// The kiosk page.
pub const INDEX_HTML: &str = include_str!("../assets/index.html");
/// Its style sheet.
pub const CSS: &str = include_str!("../assets/kiosk.css");
/// Its script.
pub const JS: &str = include_str!("../assets/kiosk.js");

/// `GET /api/venue`: the venue's name, home, destinations and everything the map draws.
pub fn venue_json(venue: &Venue, speed: f64) -> impl Serialize + '_ {
    let world = &venue.world;
    let home = &venue.home;
    let (min, max) = bounds(venue);
    VenueJson {
        name: &venue.name,
        description: &venue.description,
        home: HomeJson {
            name: &home.name,
            x: home.pose.x,
            y: home.pose.y,
            heading: home.pose.heading,
        },
        destinations: venue
            .destinations
            .iter()
            .map(|d| DestinationJson {
                id: &d.id,
                name: &d.name,
                description: &d.description,
                image: d.image.as_ref().map(|_| format!("/api/images/{}", d.id)),
                position: d.position,
                waypoints: &d.waypoints,
            })
            .collect(),
        arrival_tolerance: venue.arrival_tolerance,
        obstacles: world.all_obstacles().into_iter().map(|(_, o)| o).collect(),
        bounds: BoundsJson { min, max },
        robot: RobotJson { length: world.body.length, width: world.body.width },
        speed,
    }
}

// The venue as JSON, its numbers written as the f32 they are (1.4, not 1.399999976).
#[derive(Serialize)]
struct VenueJson<'a> {
    name: &'a str,
    description: &'a str,
    home: HomeJson<'a>,
    destinations: Vec<DestinationJson<'a>>,
    arrival_tolerance: f32,
    obstacles: Vec<Obstacle>,
    bounds: BoundsJson,
    robot: RobotJson,
    speed: f64,
}

#[derive(Serialize)]
struct HomeJson<'a> {
    name: &'a str,
    x: f32,
    y: f32,
    heading: f32,
}

#[derive(Serialize)]
struct DestinationJson<'a> {
    id: &'a str,
    name: &'a str,
    description: &'a str,
    image: Option<String>,
    position: Point,
    waypoints: &'a [Point],
}

#[derive(Serialize)]
struct BoundsJson {
    min: Point,
    max: Point,
}

#[derive(Serialize)]
struct RobotJson {
    length: f32,
    width: f32,
}

/// The map's extent: the hall, or everything in the venue, with a margin, m.
fn bounds(venue: &Venue) -> (Point, Point) {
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
    ([min[0] - margin, min[1] - margin], [max[0] + margin, max[1] + margin])
}

/// Points that bound an obstacle.
fn corners(o: &Obstacle) -> Vec<Point> {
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

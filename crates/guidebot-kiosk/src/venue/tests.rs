use super::*;

const SMALL: &str = r#"
name = "Hall"

[home]
x = 0.0
y = 0.0

[[destinations]]
id = "far-end"
name = "The far end"
position = [4.0, 0.0]

[world.hall]
min = [-1.0, -2.0]
max = [6.0, 2.0]
"#;

fn problems(text: &str) -> Vec<String> {
    let e = Venue::from_toml(text, "v.toml", None).expect_err("has problems");
    e.to_string().lines().map(str::to_owned).collect()
}

#[test]
fn the_builtin_museum_is_a_venue() {
    let venue = Venue::builtin("museum").expect("the museum reads");
    assert!((5..=8).contains(&venue.destinations.len()));
    assert!(venue.destinations.iter().all(|d| d.image.is_some() && !d.description.is_empty()));
    assert_eq!(venue.world.start.x, venue.home.pose.x);
    assert_eq!(Venue::names().next(), Some("museum"));
    assert!(Venue::load("museum").is_ok());
}

#[test]
fn a_small_venue_reads_with_defaults() {
    let venue = Venue::from_toml(SMALL, "v.toml", None).expect("reads");
    assert_eq!(venue.home.name, "Home");
    assert_eq!(venue.arrival_tolerance, 0.5);
    let (i, d) = venue.destination("far-end").expect("there");
    assert_eq!((i, d.position, d.waypoints.len()), (0, [4.0, 0.0], 0));
    assert!(venue.destination("nowhere").is_none());
}

#[test]
fn a_destination_inside_an_obstacle_is_named_at_its_line() {
    let text =
        format!("{SMALL}\n[[obstacles]]\nkind = \"circle\"\ncentre = [4.0, 0.0]\nradius = 0.5\n");
    let lines = problems(&text);
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(lines[0].starts_with("v.toml:11:1: destinations[0].position: "), "{lines:?}");
}

#[test]
fn scenario_fields_keep_their_names_and_lines() {
    let text = SMALL.replace("max = [6.0, 2.0]", "max = [6.0, 2.0]\nwall_thickness = -1.0");
    let lines = problems(&text);
    assert!(
        lines.iter().any(|l| l.starts_with("v.toml:16:1: world.hall.wall_thickness")),
        "{lines:?}"
    );
}

#[test]
fn venue_fields_are_checked_together() {
    let text = SMALL.replace("id = \"far-end\"", "id = \"Far End!\"")
        + "\n[[destinations]]\nid = \"home\"\nname = \"\"\nposition = [1.0, 1.0]\n";
    let lines = problems(&text);
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(
        lines[0].starts_with("v.toml:9:1: destinations[0].id: `Far End!` is not an id"),
        "{lines:?}"
    );
    assert!(lines[1].contains("destinations[1].id: `home` is the robot's base"), "{lines:?}");
    assert!(lines[2].contains("destinations[1].name: must be 1 to 80 characters"), "{lines:?}");
}

#[test]
fn unknown_and_scenario_only_keys_are_refused() {
    let lines = problems(&format!("duration = 5.0\n{SMALL}"));
    assert!(lines[0].starts_with("v.toml:1:1: duration: not a venue field"), "{lines:?}");
    let lines = problems(&SMALL.replace("y = 0.0\n", "y = 0.0\nz = 1\n"));
    assert!(lines[0].contains("home.z: unknown field `z`"), "{lines:?}");
}

#[test]
fn invalid_toml_points_at_the_line() {
    let lines = problems("name = \"x\"\n[home\n");
    assert!(lines[0].starts_with("v.toml:2:"), "{lines:?}");
    assert!(lines[0].contains("invalid TOML"), "{lines:?}");
}

#[test]
fn images_are_read_beside_the_file() {
    let dir = tempfile::tempdir().expect("a folder");
    let with_image =
        SMALL.replace("position = [4.0, 0.0]", "position = [4.0, 0.0]\nimage = \"far.png\"");
    let file = dir.path().join("v.toml");
    std::fs::write(&file, &with_image).expect("written");
    let e = Venue::from_file(&file).expect_err("no image yet");
    assert!(e.to_string().contains("destinations[0].image: cannot read"), "{e}");
    std::fs::write(dir.path().join("far.png"), b"\x89PNG").expect("written");
    let venue = Venue::from_file(&file).expect("reads");
    let image = venue.destinations[0].image.as_ref().expect("an image");
    assert_eq!((image.content_type, &image.bytes[..]), ("image/png", &b"\x89PNG"[..]));
    let bad = with_image.replace("far.png", "far.exe");
    std::fs::write(&file, bad).expect("written");
    let e = Venue::from_file(&file).expect_err("not an image");
    assert!(e.to_string().contains("must be a .png"), "{e}");
}

#[test]
fn an_unknown_builtin_lists_the_builtins() {
    let e = Venue::load("castle").expect_err("none");
    assert!(e.to_string().contains("museum"), "{e}");
}

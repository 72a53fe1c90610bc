//! Scene parsing and docs/model.md §6 validation.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;

use exploder_sim::Scene;

const BASE: &str = r#"
[mesh]
path = "bunny.obj"
subdivision = 2

[simulation]
fps = 60.0
substeps = 4
duration = 1.0

[[bomb]]
position = [0.3, 0.0, 0.0]
start = 0.0
duration = 0.4
a = 1.0
b = 0.0
c = 0.05
expansion = 4.0

[ball]
position = [-2.0, 0.0, 0.0]
velocity = [3.0, 0.0, 0.0]
radius = 0.25

[camera]
eye = [0.0, 0.5, 3.0]

[render]
width = 320
height = 240
"#;

fn parse(text: &str) -> Result<Scene, String> {
    Scene::from_toml_str(text, Path::new("scenes/test.toml")).map_err(|e| e.to_string())
}

fn with(key_line: &str, replacement: &str) -> String {
    assert!(BASE.contains(key_line), "{key_line}");
    BASE.replacen(key_line, replacement, 1)
}

#[test]
fn base_scene_parses_with_defaults() {
    let s = parse(BASE).unwrap();
    assert_eq!(
        s.mesh.subdivision,
        exploder_sim::scene::Subdivision::Uniform(2)
    );
    assert!(s.mesh.normalize);
    assert_eq!(s.bombs.len(), 1);
    assert_eq!(s.ball.as_ref().unwrap().k, 2.0);
    assert_eq!(s.camera.as_ref().unwrap().fov_y_degrees, 40.0);
    assert_eq!(s.steps_until(1.0), 240);
    assert_eq!(s.frame_count(), 61);
}

#[test]
fn dynamics_carry_every_bomb_and_ball_value() {
    let s = parse(BASE).unwrap();
    let (bombs, ball) = s.dynamics();
    let b = bombs[0];
    assert_eq!(b.origin, [0.3, 0.0, 0.0]);
    assert_eq!((b.start, b.duration), (0.0, 0.4));
    assert_eq!((b.a, b.b, b.c, b.expansion), (1.0, 0.0, 0.05, 4.0));
    let ball = ball.unwrap();
    let spec = s.ball.as_ref().unwrap();
    assert_eq!(ball.position.to_array(), [-2.0, 0.0, 0.0]);
    assert_eq!(ball.velocity.to_array(), [3.0, 0.0, 0.0]);
    assert_eq!((ball.radius, ball.k), (0.25, spec.k));
    assert_eq!(ball.abc, [spec.a, spec.b, spec.c]);
    assert_eq!(
        (ball.start, ball.duration, ball.expansion),
        (spec.start, spec.duration, spec.expansion)
    );
}

#[test]
fn infinite_expansion_is_allowed_and_round_trips() {
    let s = parse(&with("expansion = 4.0", "expansion = inf")).unwrap();
    assert_eq!(s.bombs[0].expansion, f32::INFINITY);
    let again = parse(&s.to_toml_string()).unwrap();
    assert_eq!(again, s);
}

#[test]
fn unknown_key_is_rejected_with_line_and_column() {
    let e = parse(&with("a = 1.0", "a = 1.0\nstrength = 2.0")).unwrap_err();
    assert!(e.contains("scenes/test.toml"), "{e}");
    assert!(e.contains("strength"), "{e}");
    assert!(e.contains("line 16"), "{e}");
    assert!(e.contains("column"), "{e}");
}

#[test]
fn every_spec_section_6_value_is_rejected_by_name() {
    let cases: &[(&str, &str, &str)] = &[
        ("subdivision = 2", "subdivision = 0", "mesh.subdivision"),
        ("duration = 0.4", "duration = 0.0", "bomb[0].duration"),
        ("duration = 0.4", "duration = -1.0", "bomb[0].duration"),
        ("a = 1.0", "a = -1.0", "bomb[0].a"),
        ("b = 0.0", "b = -0.5", "bomb[0].b"),
        ("c = 0.05", "c = -0.05", "bomb[0].c"),
        ("c = 0.05", "c = 0.0", "bomb[0].c"),
        ("expansion = 4.0", "expansion = 0.0", "bomb[0].expansion"),
        ("expansion = 4.0", "expansion = -3.0", "bomb[0].expansion"),
        ("expansion = 4.0", "expansion = nan", "bomb[0].expansion"),
        ("expansion = 4.0", "expansion = -inf", "bomb[0].expansion"),
        ("radius = 0.25", "radius = 0.0", "ball.radius"),
        ("radius = 0.25", "radius = -1.0", "ball.radius"),
        ("fps = 60.0", "fps = 0.0", "simulation.fps"),
        ("fps = 60.0", "fps = -30.0", "simulation.fps"),
        ("substeps = 4", "substeps = 0", "simulation.substeps"),
        (
            "position = [0.3, 0.0, 0.0]",
            "position = [nan, 0.0, 0.0]",
            "bomb[0].position",
        ),
        (
            "position = [0.3, 0.0, 0.0]",
            "position = [0.3, inf, 0.0]",
            "bomb[0].position",
        ),
        ("start = 0.0", "start = nan", "bomb[0].start"),
        ("a = 1.0", "a = inf", "bomb[0].a"),
        (
            "velocity = [3.0, 0.0, 0.0]",
            "velocity = [3.0, nan, 0.0]",
            "ball.velocity",
        ),
        ("fps = 60.0", "fps = inf", "simulation.fps"),
        ("duration = 1.0", "duration = nan", "simulation.duration"),
        (
            "eye = [0.0, 0.5, 3.0]",
            "eye = [0.0, inf, 3.0]",
            "camera.eye",
        ),
        ("width = 320", "width = 0", "render.width"),
    ];
    for (from, to, key) in cases {
        let e = parse(&with(from, to)).unwrap_err();
        assert!(e.starts_with("scenes/test.toml: "), "{to}: {e}");
        assert!(e.contains(key), "{to}: error should name {key}: {e}");
    }
}

#[test]
fn ball_values_are_named() {
    let text = BASE.replace("radius = 0.25", "radius = 0.25\nduration = 0.0");
    assert!(parse(&text).unwrap_err().contains("ball.duration"));
    let text = BASE.replace("radius = 0.25", "radius = 0.25\nc = 0.0");
    assert!(parse(&text).unwrap_err().contains("ball.c"));
    let text = BASE.replace("radius = 0.25", "radius = 0.25\nexpansion = 0.0");
    assert!(parse(&text).unwrap_err().contains("ball.expansion"));
}

#[test]
fn memory_limit_says_how_much_is_needed() {
    let dir = tempfile::tempdir().unwrap();
    let bunny = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj");
    std::fs::copy(&bunny, dir.path().join("bunny.obj")).unwrap();
    let text = BASE
        .replace("subdivision = 2", "subdivision = 64")
        .replace("duration = 1.0", "duration = 1.0\nmemory_limit_mib = 512");
    let path = dir.path().join("big.toml");
    std::fs::write(&path, text).unwrap();
    let loaded = exploder_sim::LoadedScene::load(&path).unwrap();
    let e = loaded.build().unwrap_err().to_string();
    // 3674 triangles × 64² fragments × (60.125 bytes + 68.125 for the culled steps'
    // spatially ordered copy: the scene has a ball).
    assert!(e.contains("15048704 fragments"), "{e}");
    assert!(e.contains("1840.6 MiB"), "{e}");
    assert!(e.contains("512 MiB"), "{e}");
}

/// The rigid-fragment tables of docs/model.md §5 with every key set.
const RIGID: &str = r#"
[physics]
rotation = true
mass = "area"
gravity = [0.0, -9.81, 0.0]
drag = 0.1
angular_drag = 0.2
max_angular_speed = 30.0

[ground]
height = -1.0
restitution = 0.3
friction = 0.5
"#;

#[test]
fn physics_and_ground_tables_parse_into_physics_and_round_trip() {
    let s = parse(&format!("{BASE}{RIGID}")).unwrap();
    let p = s.physics();
    assert!(p.rotation && p.mass == exploder_sim::Mass::Area);
    assert_eq!(p.gravity, [0.0, -9.81, 0.0]);
    assert_eq!((p.drag, p.angular_drag), (0.1, 0.2));
    assert_eq!(p.max_angular_speed, 30.0);
    assert_eq!(p.spin_cap(s.step_size()), 30.0);
    let g = p.ground.unwrap();
    assert_eq!((g.height, g.restitution, g.friction), (-1.0, 0.3, 0.5));
    assert_eq!(parse(&s.to_toml_string()).unwrap(), s);
    // `inf` is allowed, round-trips, and leaves the quarter turn per step; absent, the
    // cap is 50 rad/s.
    let free = parse(&format!(
        "{BASE}{}",
        RIGID.replacen("max_angular_speed = 30.0", "max_angular_speed = inf", 1)
    ))
    .unwrap();
    assert_eq!(free.physics().max_angular_speed, f32::INFINITY);
    assert_eq!(parse(&free.to_toml_string()).unwrap(), free);
    let h = free.step_size();
    assert_eq!(free.physics().spin_cap(h), std::f32::consts::FRAC_PI_4 / h);
    let default = parse(&format!("{BASE}\n[physics]\nrotation = true\n")).unwrap();
    assert_eq!(default.physics().max_angular_speed, 50.0);
    // Absent tables, and tables with every key at its default, are paper mode.
    assert!(parse(BASE).unwrap().physics().is_paper());
    let defaults = "\n[physics]\nrotation = false\nmass = \"uniform\"\ndrag = 0.0\n";
    assert!(
        parse(&format!("{BASE}{defaults}"))
            .unwrap()
            .physics()
            .is_paper()
    );
}

/// Each bad §5 value of docs/model.md §6: (line of [`RIGID`], its replacement, what the error
/// must name).
pub const BAD_RIGID: &[(&str, &str, &str)] = &[
    (
        "restitution = 0.3",
        "restitution = 1.5",
        "ground.restitution",
    ),
    (
        "restitution = 0.3",
        "restitution = -0.1",
        "ground.restitution",
    ),
    (
        "restitution = 0.3",
        "restitution = nan",
        "ground.restitution",
    ),
    ("friction = 0.5", "friction = -0.5", "ground.friction"),
    ("friction = 0.5", "friction = inf", "ground.friction"),
    ("height = -1.0", "height = nan", "ground.height"),
    ("drag = 0.1", "drag = -0.1", "physics.drag"),
    (
        "angular_drag = 0.2",
        "angular_drag = -2.0",
        "physics.angular_drag",
    ),
    (
        "gravity = [0.0, -9.81, 0.0]",
        "gravity = [0.0, nan, 0.0]",
        "physics.gravity",
    ),
    (
        "gravity = [0.0, -9.81, 0.0]",
        "gravity = [-inf, 0.0, 0.0]",
        "physics.gravity",
    ),
    (
        "max_angular_speed = 30.0",
        "max_angular_speed = 0.0",
        "physics.max_angular_speed",
    ),
    (
        "max_angular_speed = 30.0",
        "max_angular_speed = -5.0",
        "physics.max_angular_speed",
    ),
    (
        "max_angular_speed = 30.0",
        "max_angular_speed = nan",
        "physics.max_angular_speed",
    ),
    (
        "max_angular_speed = 30.0",
        "max_angular_speed = -inf",
        "physics.max_angular_speed",
    ),
    ("mass = \"area\"", "mass = \"heavy\"", "mass"),
    ("rotation = true", "rotation = true\nspin = 2.0", "spin"),
    ("friction = 0.5", "friction = 0.5\nbounce = 0.2", "bounce"),
];

#[test]
fn every_bad_physics_or_ground_value_is_rejected_by_name() {
    for (from, to, key) in BAD_RIGID {
        assert!(RIGID.contains(from), "{from}");
        let text = format!("{BASE}{}", RIGID.replacen(from, to, 1));
        let e = parse(&text).unwrap_err();
        assert!(e.starts_with("scenes/test.toml: "), "{to}: {e}");
        assert!(e.contains(key), "{to}: error should name {key}: {e}");
    }
    let e = parse(&format!(
        "{BASE}{}",
        RIGID.replacen("mass = \"area\"", "mass = \"heavy\"", 1)
    ))
    .unwrap_err();
    assert!(
        e.contains("uniform") && e.contains("area"),
        "names the choices: {e}"
    );
}

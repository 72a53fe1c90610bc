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
    let f = spec.falloff;
    assert_eq!(ball.abc, [f.a, f.b, f.c]);
    assert_eq!(
        (ball.start, ball.duration, ball.expansion),
        (spec.start, spec.duration, f.expansion)
    );
}

#[test]
fn infinite_expansion_is_allowed_and_round_trips() {
    let s = parse(&with("expansion = 4.0", "expansion = inf")).unwrap();
    assert_eq!(s.bombs[0].falloff.expansion, f32::INFINITY);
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

/// The falloff keys (`a`, `b`, `c`, `expansion`) are read into one `Falloff` per table,
/// yet an unknown key of a `[[bomb]]` or the `[ball]` is still refused at its own line
/// and column, with every key of the table as the expected ones.
#[test]
fn unknown_bomb_and_ball_keys_are_named_with_the_keys_expected() {
    let e = parse(&with("a = 1.0", "a = 1.0\nstrength = 2.0")).unwrap_err();
    assert!(
        e.contains("line 16, column 1") && e.contains("16 | strength"),
        "{e}"
    );
    assert!(
        e.contains(
            "unknown field `strength`, expected one of `position`, `start`, `duration`, \
             `a`, `b`, `c`, `expansion`, `color`"
        ),
        "{e}"
    );
    // The Rust name of the group is no key.
    let e = parse(&with("a = 1.0", "falloff = 1.0")).unwrap_err();
    assert!(
        e.contains("line 15") && e.contains("unknown field `falloff`"),
        "{e}"
    );
    let e = parse(&with("radius = 0.25", "radius = 0.25\nspeed = 2.0")).unwrap_err();
    assert!(e.contains("line 24, column 1"), "{e}");
    assert!(
        e.contains(
            "unknown field `speed`, expected one of `position`, `velocity`, `radius`, \
             `start`, `k`, `duration`, `a`, `b`, `c`, `expansion`"
        ),
        "{e}"
    );
    // Inline tables too.
    let inline = "bomb = [{ position = [0.0, 0.0, 0.0], zz = 1 }]\n[mesh]\npath = \"m.obj\"\n";
    let e = parse(inline).unwrap_err();
    assert!(e.contains("line 1, column 39"), "{e}");
    assert!(
        e.contains("unknown field `zz`, expected one of `position`"),
        "{e}"
    );
}

/// A falloff value of the wrong type is reported at the value, like any other key's.
#[test]
fn bad_falloff_values_are_reported_at_their_line() {
    let e = parse(&with("a = 1.0", "a = \"x\"")).unwrap_err();
    assert!(
        e.contains("line 15, column 5") && e.contains("15 | a = \"x\""),
        "{e}"
    );
    assert!(
        e.contains("invalid type: string \"x\", expected f32"),
        "{e}"
    );
    let e = parse(&with("radius = 0.25", "radius = 0.25\nexpansion = true")).unwrap_err();
    assert!(e.contains("line 24, column 13"), "{e}");
    assert!(
        e.contains("invalid type: boolean `true`, expected f32"),
        "{e}"
    );
}

/// Absent falloff keys take the defaults (`a` 1, `b` 0, `c` 0.05, `expansion` 4), and
/// a saved scene writes them in their place among the table's keys.
#[test]
fn falloff_keys_default_and_are_written_in_file_order() {
    let bare = "[mesh]\npath = \"m.obj\"\n[[bomb]]\nposition = [0.0, 0.0, 0.0]\n\
                [ball]\nposition = [0.0, 0.0, 0.0]\nvelocity = [1.0, 0.0, 0.0]\n";
    let s = parse(bare).unwrap();
    let defaults = exploder_sim::scene::Falloff {
        a: 1.0,
        b: 0.0,
        c: 0.05,
        expansion: 4.0,
    };
    assert_eq!(s.bombs[0].falloff, defaults);
    assert_eq!(s.ball.as_ref().unwrap().falloff, defaults);
    let mut s = parse(&with(
        "expansion = 4.0",
        "expansion = 4.5\ncolor = [0.5, 0.25, 1.0]",
    ))
    .unwrap();
    s.ball.as_mut().unwrap().falloff.b = 0.5;
    let text = s.to_toml_string();
    assert!(
        text.contains("duration = 0.4\na = 1.0\nb = 0.0\nc = 0.05\nexpansion = 4.5\ncolor = ["),
        "{text}"
    );
    assert!(
        text.contains("k = 2.0\nduration = 0.3\na = 1.0\nb = 0.5\nc = 0.05\nexpansion = 4.0\n"),
        "{text}"
    );
    assert_eq!(parse(&text).unwrap(), s);
}

/// serde reads a table from an array of its values in key order too; the falloff's
/// stand in their place there.
#[test]
fn the_array_form_keeps_the_key_order() {
    let text = "bomb = [[[0.1, 0.2, 0.3], 0.5, 0.25, 2.0, 0.5, 0.125, 3.0, [0.5, 0.5, 0.5]]]\n\
        ball = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5, 0.25, 1.0, 0.75, 3.0, 0.25, 0.5, 6.0]\n\
        [mesh]\npath = \"m.obj\"\n";
    let s = parse(text).unwrap();
    let b = &s.bombs[0];
    assert_eq!(
        (b.position, b.start, b.duration),
        ([0.1, 0.2, 0.3], 0.5, 0.25)
    );
    assert_eq!(b.falloff.a, 2.0);
    assert_eq!(
        (b.falloff.b, b.falloff.c, b.falloff.expansion),
        (0.5, 0.125, 3.0)
    );
    assert_eq!(b.color, Some([0.5; 3]));
    let ball = s.ball.as_ref().unwrap();
    assert_eq!(
        (ball.radius, ball.start, ball.k, ball.duration),
        (0.5, 0.25, 1.0, 0.75)
    );
    assert_eq!(ball.falloff.a, 3.0);
    assert_eq!(
        (ball.falloff.b, ball.falloff.c, ball.falloff.expansion),
        (0.25, 0.5, 6.0)
    );
    // Shorter arrays leave the rest at the defaults.
    let short = "ball = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]\n[mesh]\npath = \"m.obj\"\n";
    let ball = parse(short).unwrap().ball.unwrap();
    assert_eq!((ball.radius, ball.falloff.c), (0.25, 0.05));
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
const RIGID: &str = include_str!("fixtures/rigid.toml");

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

/// Each bad §5 value of docs/model.md §6: (line of [`RIGID`], its replacement, what the
/// error must name).
const BAD_RIGID: &[(&str, &str, &str)] = include!("fixtures/bad_rigid.rs");

#[test]
fn every_bad_physics_or_ground_value_is_rejected_by_name() {
    for (from, to, key) in BAD_RIGID {
        assert!(RIGID.contains(from), "{from}");
        let text = format!("{BASE}{}", RIGID.replacen(from, to, 1));
        let e = parse(&text).unwrap_err();
        assert!(e.starts_with("scenes/test.toml: "), "{to}: {e}");
        assert!(e.contains(key), "{to}: error should name {key}: {e}");
    }
}

/// `[render] color_by`: `"material"` (the default, never written) or `"size"`; any
/// other value names the key and the values allowed, and a misspelt key stays unknown.
#[test]
fn color_by_is_material_or_size_and_anything_else_is_named() {
    use exploder_sim::scene::ColorBy;
    let render = |s: &Scene| s.render.as_ref().unwrap().color_by;
    let plain = parse(BASE).unwrap();
    assert_eq!(render(&plain), ColorBy::Material);
    assert!(!plain.to_toml_string().contains("color_by"));
    let explicit = parse(&with(
        "height = 240",
        "height = 240\ncolor_by = \"material\"",
    ))
    .unwrap();
    assert_eq!(explicit, plain);
    let size = parse(&with("height = 240", "height = 240\ncolor_by = \"size\"")).unwrap();
    assert_eq!(render(&size), ColorBy::Size);
    assert!(size.to_toml_string().contains("color_by = \"size\""));
    assert_eq!(parse(&size.to_toml_string()).unwrap(), size);
    for bad in ["\"area\"", "\"Size\"", "\"\""] {
        let e = parse(&with(
            "height = 240",
            &format!("height = 240\ncolor_by = {bad}"),
        ))
        .unwrap_err();
        assert!(e.starts_with("scenes/test.toml: "), "{bad}: {e}");
        assert!(e.contains("render.color_by"), "{bad}: {e}");
        assert!(e.contains("\"material\", \"size\""), "{bad}: {e}");
        assert!(e.contains("line 31"), "{bad}: {e}");
    }
    let e = parse(&with("height = 240", "height = 240\ncolor_by = 2")).unwrap_err();
    assert!(e.contains("color_by = 2") && e.contains("string"), "{e}");
    let e = parse(&with("height = 240", "height = 240\ncolour_by = \"size\"")).unwrap_err();
    assert!(
        e.contains("unknown field `colour_by`") && e.contains("`color_by`"),
        "{e}"
    );
}

/// `[render] thickness`: 0 by default and then never written; any finite value ≥ 0 is
/// kept and round-trips; negative, NaN and infinite values name the key.
#[test]
fn thickness_is_finite_and_non_negative_and_written_only_when_set() {
    let thickness = |s: &Scene| s.render.as_ref().expect("[render]").thickness;
    let plain = parse(BASE).expect("base scene");
    assert_eq!(thickness(&plain), 0.0);
    assert!(!plain.to_toml_string().contains("thickness"));
    let zero = parse(&with("height = 240", "height = 240\nthickness = 0.0")).expect("0");
    assert_eq!(zero, plain);
    let thick = parse(&with("height = 240", "height = 240\nthickness = 0.02")).expect("0.02");
    assert_eq!(thickness(&thick), 0.02);
    assert!(thick.to_toml_string().contains("thickness = 0.02"));
    assert_eq!(parse(&thick.to_toml_string()).expect("round trip"), thick);
    for bad in ["-0.1", "nan", "inf", "-inf"] {
        let e = parse(&with(
            "height = 240",
            &format!("height = 240\nthickness = {bad}"),
        ))
        .expect_err(bad);
        assert!(e.starts_with("scenes/test.toml: "), "{bad}: {e}");
        assert!(e.contains("render.thickness"), "{bad}: {e}");
    }
}

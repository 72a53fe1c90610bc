//! Writes `assets/meshes/rock.obj`, the rock thrown in `assets/scenes/collider.toml`: a
//! noise-displaced icosphere (`collider::shapes::rock_indexed`, level 3: 1,280 triangles),
//! deterministic, closed and outward-wound.
//!
//! `cargo run -p exploder-sim --example make_rock [OUT]`

use std::fmt::Write as _;

use exploder_sim::collider::shapes::rock_indexed;

fn main() -> std::io::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/meshes/rock.obj".into());
    let (v, f) = rock_indexed(3, 0x2026_1224, 0.35);
    let mut s = String::from(
        "# A rock for Exploder's collider scene: a noise-displaced icosphere.\n\
         # Made by `cargo run -p exploder-sim --example make_rock`; same licence as the project.\n",
    );
    for p in &v {
        writeln!(s, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z).expect("writing to a string");
    }
    for t in &f {
        writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).expect("writing to a string");
    }
    std::fs::write(&out, s)?;
    println!("{out}: {} vertices, {} triangles", v.len(), f.len());
    Ok(())
}

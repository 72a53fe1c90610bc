//! Colliders of any shape (docs/model.md §8): the watertight segment test, the BVH walk
//! against brute force, the sweep oracle, the ball against its icosphere twin, and
//! fragments that start inside.

mod common;

use common::Lcg;
use exploder_sim::collider::bvh::{
    Bvh, BvhError, BvhNode, BvhTriangle, MAX_DEPTH, Split, first_entry_brute_force,
};
use exploder_sim::collider::shapes::{icosphere, rock_indexed};
use exploder_sim::geometry::{Shear, segment_enters_triangle};
use glam::{DVec3, Vec3};

/// Where `o + σ·d` crosses the plane of `tri` inside it, in f64, with the sign of
/// `d·n` (n from the winding): the reference the watertight test is checked against.
fn reference(o: Vec3, d: Vec3, tri: &[Vec3; 3]) -> Option<(f64, f64, f64)> {
    let [a, b, c] = tri.map(|p| p.as_dvec3());
    let (o, d) = (o.as_dvec3(), d.as_dvec3());
    let n = (b - a).cross(c - a);
    let dn = d.dot(n);
    if dn == 0.0 {
        return None;
    }
    let s = (a - o).dot(n) / dn;
    let p = o + d * s;
    let inside = |u: DVec3, v: DVec3| (v - u).cross(p - u).dot(n);
    let m = inside(a, b).min(inside(b, c)).min(inside(c, a)) / n.length_squared();
    (0.0..=1.0).contains(&s).then_some((s, dn, m))
}

#[test]
fn the_segment_test_enters_front_faces_only_and_agrees_with_f64() {
    let mut rng = Lcg(7);
    let (mut front, mut back, mut checked) = (0, 0, 0);
    for _ in 0..20000 {
        let tri = [rng.v(2.0), rng.v(2.0), rng.v(2.0)];
        let o = rng.v(2.0);
        let d = rng.v(3.0);
        let Some(sh) = Shear::of(d) else { continue };
        let got = segment_enters_triangle(o, &sh, &tri);
        let Some((s, dn, margin)) = reference(o, d, &tri) else {
            // Clearly outside (or parallel): no entry, unless on the rim.
            continue;
        };
        if margin.abs() < 1e-4 || !(1e-4..=1.0 - 1e-4).contains(&s) {
            continue;
        }
        checked += 1;
        match (margin > 0.0, dn < 0.0) {
            (true, true) => {
                front += 1;
                let g = got.expect("a front-face crossing inside the triangle is an entry");
                assert!((g as f64 - s).abs() < 1e-4, "σ {g} vs {s}");
            }
            (true, false) => {
                back += 1;
                assert_eq!(got, None, "a back face is never entered");
            }
            (false, _) => assert_eq!(got, None, "outside the triangle"),
        }
    }
    assert!(
        checked > 1000 && front > 100 && back > 100,
        "{checked} {front} {back}"
    );
}

#[test]
fn a_segment_through_a_shared_edge_or_vertex_enters_the_mesh() {
    // Watertight: aimed exactly at every vertex and edge midpoint of an icosphere,
    // from outside, every segment enters some triangle.
    let tris = icosphere(2, 1.0);
    let mut aims = Vec::new();
    for t in &tris {
        aims.extend([t[0], (t[0] + t[1]) * 0.5, (t[1] + t[2]) * 0.5]);
    }
    for (k, p) in aims.iter().enumerate() {
        let o = *p * 2.0 + Vec3::new(0.0, 0.0, 0.001 * (k % 3) as f32);
        let d = *p * 0.5 - o;
        let sh = Shear::of(d).expect("d is not zero");
        assert!(
            first_entry_brute_force(&tris, o, &sh).is_some(),
            "segment {k} at {p} slipped through"
        );
    }
}

/// Random segments around `tris`, a third of them aimed at a vertex or an edge, a few
/// grazing along a face.
fn segments(tris: &[[Vec3; 3]], n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut rng = Lcg(seed);
    (0..n)
        .map(|i| {
            let o = rng.v(3.0);
            let t = tris[(rng.next() * tris.len() as f32) as usize % tris.len()];
            let target = match i % 6 {
                0 => t[0],
                1 => (t[1] + t[2]) * 0.5,
                2 => rng.v(2.0),
                // Grazing: along the face's plane, through its centre.
                3 => {
                    let c = (t[0] + t[1] + t[2]) / 3.0;
                    let e = t[1] - t[0];
                    return (c - e * 2.0, e * 4.0);
                }
                _ => (t[0] + t[1] + t[2]) / 3.0 + rng.v(0.05),
            };
            let d = (target - o) * (1.0 + rng.next());
            (o, d)
        })
        .collect()
}

#[test]
fn the_bvh_walk_finds_what_brute_force_finds() {
    let (v, f) = rock_indexed(3, 11, 0.4);
    let rock: Vec<[Vec3; 3]> = f.iter().map(|t| t.map(|i| v[i as usize])).collect();
    for (name, tris) in [("rock", rock), ("icosphere", icosphere(3, 1.0))] {
        for split in [Split::Sweep, Split::Binned(16), Split::Binned(4)] {
            let bvh = Bvh::build(&tris, split, MAX_DEPTH).expect("builds");
            let (mut hits, mut visited, mut tests) = (0, 0u64, 0u64);
            for (o, d) in segments(&tris, 4000, 3) {
                let Some(sh) = Shear::of(d) else { continue };
                let want = first_entry_brute_force(&tris, o, &sh);
                let (got, nodes) = bvh.first_entry(o, &sh);
                assert_eq!(got, want, "{name} {split:?}: segment {o} + σ·{d}");
                hits += usize::from(got.is_some());
                visited += u64::from(nodes);
                tests += 1;
            }
            assert!(hits > 800, "{name} {split:?}: only {hits} hits");
            // The walk visits a small part of the 2·N/4 nodes.
            assert!(
                (visited as f64 / tests as f64) < bvh.nodes.len() as f64 / 4.0,
                "{name} {split:?}: {visited} nodes over {tests} walks of {}",
                bvh.nodes.len()
            );
        }
    }
}

#[test]
fn every_triangle_is_in_exactly_one_leaf_under_boxes_that_hold_it() {
    let tris = icosphere(3, 1.0);
    let bvh = Bvh::build(&tris, Split::Binned(16), MAX_DEPTH).expect("builds");
    let mut seen = vec![0; tris.len()];
    let mut stack = vec![(0usize, 1u32)];
    let mut depth = 0;
    while let Some((i, d)) = stack.pop() {
        depth = depth.max(d);
        let n = bvh.nodes[i];
        if n.is_inner() {
            for child in [i + 1, n.first as usize] {
                let c = bvh.nodes[child];
                for k in 0..3 {
                    assert!(
                        c.lo[k] >= n.lo[k] && c.hi[k] <= n.hi[k],
                        "child box outside"
                    );
                }
                stack.push((child, d + 1));
            }
        } else {
            assert!((1..=4).contains(&n.count));
            for t in &bvh.triangles[n.first as usize..(n.first + n.count) as usize] {
                seen[t.index as usize] += 1;
                assert_eq!(t.vertices(), tris[t.index as usize]);
                for p in t.vertices() {
                    for k in 0..3 {
                        assert!(p[k] >= n.lo[k] && p[k] <= n.hi[k]);
                    }
                }
            }
        }
    }
    assert!(seen.iter().all(|&s| s == 1));
    assert_eq!(depth, bvh.depth);
    // Built twice, the same bits.
    assert_eq!(
        Bvh::build(&tris, Split::Binned(16), MAX_DEPTH).expect("builds"),
        bvh
    );
}

#[test]
fn a_bvh_deeper_than_the_bound_is_refused() {
    let tris = icosphere(3, 1.0);
    let depth = Bvh::build(&tris, Split::Binned(16), MAX_DEPTH)
        .expect("builds")
        .depth;
    assert_eq!(
        Bvh::build(&tris, Split::Binned(16), depth - 1),
        Err(BvhError::TooDeep {
            depth,
            max: depth - 1
        })
    );
    assert_eq!(
        Bvh::build(&[], Split::Sweep, MAX_DEPTH),
        Err(BvhError::Empty)
    );
}

#[test]
fn node_and_triangle_layouts_are_as_the_shaders_declare() {
    assert_eq!(size_of::<BvhNode>(), 32);
    assert_eq!(std::mem::offset_of!(BvhNode, first), 12);
    assert_eq!(std::mem::offset_of!(BvhNode, hi), 16);
    assert_eq!(std::mem::offset_of!(BvhNode, count), 28);
    assert_eq!(size_of::<BvhTriangle>(), 48);
    assert_eq!(std::mem::offset_of!(BvhTriangle, index), 12);
    assert_eq!(std::mem::offset_of!(BvhTriangle, b), 16);
    assert_eq!(std::mem::offset_of!(BvhTriangle, c), 32);
}

//! The contact of shaders/shared/contact.wesl (`contact_impulse`, docs/model.md §5.5
//! written for any unit normal) on the GPU with tilted normals, against an f64 model of
//! the push-out, the impulse, the spin cap (docs/model.md §5.6) and the resting rule:
//! bouncing and sliding, sticking, separating, capped and resting cases, with rotation
//! and without. The ground (`n = (0, 1, 0)`) is covered by the parity tests.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::readback::read_pod;
use exploder_gpu::{BackendChoice, GpuContext};
use glam::{DMat3, DQuat, DVec3, Vec3};
use wgpu::util::DeviceExt;

/// Keep in sync with `CASE_FLOATS` in contact_probe.wgsl.
const CASE_FLOATS: usize = 52;
/// Where the outputs start in a case (contact_probe.wgsl).
const OUT_AT: usize = 41;

/// One contact: a fragment, its state, and the contact's point, normal, depth and
/// constants (`Surface`).
#[derive(Clone, Copy, Debug)]
struct Case {
    rest: [Vec3; 3],
    x: Vec3,
    u: Vec3,
    q: [f32; 4],
    l: Vec3,
    s: f32,
    jd: Vec3,
    jo: Vec3,
    r: Vec3,
    n: Vec3,
    depth: f32,
    e: f32,
    mu: f32,
    bounce: f32,
    touch: f32,
    cap: f32,
}

impl Case {
    fn floats(&self) -> [f32; CASE_FLOATS] {
        let mut f = [0.0f32; CASE_FLOATS];
        let mut at = 0;
        let mut put = |v: &[f32]| {
            f[at..at + v.len()].copy_from_slice(v);
            at += v.len();
        };
        for v in self.rest {
            put(&v.to_array());
        }
        put(&self.x.to_array());
        put(&self.u.to_array());
        put(&self.q);
        put(&self.l.to_array());
        put(&[self.s]);
        put(&self.jd.to_array());
        put(&self.jo.to_array());
        put(&self.r.to_array());
        put(&self.n.to_array());
        put(&[
            self.depth,
            self.e,
            self.mu,
            self.bounce,
            self.touch,
            self.cap,
        ]);
        assert_eq!(at, OUT_AT);
        f
    }
}

/// What the model says the contact does, and which way it went.
#[derive(Clone, Copy, Debug)]
struct Outcome {
    x: DVec3,
    u: DVec3,
    l: DVec3,
    capped: bool,
    /// `v_n < 0`: an impulse was applied.
    impulse: bool,
    bounces: bool,
    held: bool,
    rested: bool,
}

/// docs/model.md §5.5 with normal `n` in f64, the inputs as given (f32 widened).
fn model(c: &Case, rotation: bool) -> Outcome {
    let d = |v: Vec3| v.as_dvec3();
    let q = DQuat::from_xyzw(c.q[0].into(), c.q[1].into(), c.q[2].into(), c.q[3].into());
    let rot = if rotation {
        DMat3::from_quat(q.normalize())
    } else {
        DMat3::IDENTITY
    };
    let (jd, jo) = (d(c.jd), d(c.jo));
    let jinv = DMat3::from_cols(
        DVec3::new(jd.x, jo.x, jo.y),
        DVec3::new(jo.x, jd.y, jo.z),
        DVec3::new(jo.y, jo.z, jd.z),
    );
    let w = |v: DVec3| {
        if rotation {
            rot * (jinv * (rot.transpose() * v))
        } else {
            DVec3::ZERO
        }
    };
    let rest = c.rest.map(d);
    let m = (rest[0] + rest[1] + rest[2]) / 3.0;
    let centre = m + d(c.x);
    let p = rest.map(|r| centre + rot * (r - m));
    let (n, r, u, l) = (d(c.n), d(c.r), d(c.u), d(c.l));
    let mut out = Outcome {
        x: d(c.x) + n * f64::from(c.depth),
        u,
        l,
        capped: false,
        impulse: false,
        bounces: false,
        held: false,
        rested: false,
    };
    let vp = u + w(l).cross(r);
    let vn = vp.dot(n);
    if vn >= 0.0 {
        return out;
    }
    out.impulse = true;
    out.bounces = -vn > f64::from(c.bounce);
    let e = if out.bounces { f64::from(c.e) } else { 0.0 };
    let jn = -(1.0 + e) * vn / (1.0 + n.dot(w(r.cross(n)).cross(r)));
    let vt = vp - n * vn;
    let speed = vt.length();
    let (jt, t) = if speed <= 1e-12 {
        out.held = true;
        (0.0, DVec3::ZERO)
    } else {
        let t = vt / speed;
        let stick = speed / (1.0 + t.dot(w(r.cross(t)).cross(r)));
        let limit = f64::from(c.mu) * jn;
        out.held = stick <= limit;
        (limit.min(stick), t)
    };
    let delta = n * jn - t * jt;
    out.u = u + delta;
    if rotation {
        out.l = l + r.cross(delta);
        let omega = w(out.l).length();
        let cap = f64::from(c.cap);
        if omega > cap {
            out.l *= cap / omega;
            out.capped = true;
        }
    }
    let h = p.map(|q| q.dot(n));
    let flat = h[0].max(h[1]).max(h[2]) - h[0].min(h[1]).min(h[2]) <= f64::from(c.touch);
    let slow = p
        .iter()
        .all(|&q| (out.u + w(out.l).cross(q - centre)).length() <= f64::from(c.bounce));
    if !out.bounces && out.held && flat && slow {
        out.u = DVec3::ZERO;
        out.l = DVec3::ZERO;
        out.rested = true;
    }
    out
}

/// `contact_impulse` of each case on `ctx`, through contact_probe.wgsl appended to the
/// linked `ground_contact` kernel: the outputs x, u, ℓ and the cap count per case.
fn probe(ctx: &GpuContext, rotation: bool, cases: &[Case]) -> Vec<[f32; 10]> {
    let src = format!(
        "{}\n{}",
        exploder_shaders::sim::ground_contact(rotation).wgsl,
        include_str!("contact_probe.wgsl")
    );
    let data: Vec<f32> = cases.iter().flat_map(|c| c.floats()).collect();
    let device = &ctx.device;
    let buf = ctx
        .scoped(|| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("contact_probe"),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            });
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("contact_probe"),
                layout: None,
                module: &module,
                entry_point: Some("contact_probe"),
                compilation_options: Default::default(),
                cache: None,
            });
            let buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("contact_probe io"),
                contents: bytemuck::cast_slice(&data),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            });
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("contact_probe"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[wgpu::BindGroupEntry {
                    binding: 12,
                    resource: buf.as_entire_binding(),
                }],
            });
            let mut enc = device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(cases.len() as u32, 1, 1);
            }
            ctx.queue.submit([enc.finish()]);
            buf
        })
        .unwrap();
    let out: Vec<f32> = read_pod(device, &ctx.queue, &ctx.errors, &buf, 0, data.len()).unwrap();
    out.chunks(CASE_FLOATS)
        .map(|c| c[OUT_AT..OUT_AT + 10].try_into().unwrap())
        .collect()
}

/// The device, or `None` (a skip) without an adapter outside CI.
fn gpu() -> Option<GpuContext> {
    match GpuContext::new(BackendChoice::Auto) {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0") => {
            panic!("CI=true and no GPU adapter: {e}")
        }
        Err(e) => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

/// A tilted contact (`n` far from every axis) of a skew fragment with skew `J⁻¹`, with
/// velocity `u`, `ℓ` scaled by `spin`, friction `mu`, bounce speed `bounce`, touch
/// distance `touch` and cap.
fn tilted(u: Vec3, spin: f32, mu: f32, bounce: f32, touch: f32, cap: f32) -> Case {
    let q = glam::Vec4::new(0.1, 0.3, -0.2, 0.9).normalize();
    Case {
        rest: [
            Vec3::new(0.3, -0.2, 0.1),
            Vec3::new(1.1, 0.2, -0.3),
            Vec3::new(0.2, 0.9, 0.4),
        ],
        x: Vec3::new(0.5, -1.0, 0.25),
        u,
        q: q.to_array(),
        l: Vec3::new(0.3, -0.2, 0.5) * spin,
        s: 1.0,
        jd: Vec3::new(2.0, 3.0, 1.5),
        jo: Vec3::new(0.2, -0.1, 0.3),
        r: Vec3::new(0.2, -0.3, 0.1),
        n: Vec3::new(0.3, 0.8, -0.5).normalize(),
        depth: 0.125,
        e: 0.5,
        mu,
        bounce,
        touch,
        cap,
    }
}

/// The cases, each with the path the model must take (impulse, bounces, held, capped,
/// rested) with rotation.
fn cases() -> Vec<(&'static str, Case, [bool; 5])> {
    let into = Vec3::new(1.5, -2.0, 0.7);
    vec![
        (
            "bounces and slides",
            tilted(into, 1.0, 0.1, 0.05, 0.01, 1e6),
            [true, true, false, false, false],
        ),
        (
            "sticks without bouncing",
            tilted(into * 0.1, 0.1, 5.0, 10.0, 0.0, 1e6),
            [true, false, true, false, false],
        ),
        (
            "separates: push-out only",
            tilted(-into, 1.0, 0.1, 0.05, 0.01, 1e6),
            [false, false, false, false, false],
        ),
        (
            "capped",
            tilted(into, 1.0, 0.1, 0.05, 0.01, 0.5),
            [true, true, false, true, false],
        ),
        (
            "comes to rest",
            tilted(into * 0.1, 0.1, 5.0, 100.0, 100.0, 1e6),
            [true, false, true, false, true],
        ),
    ]
}

fn close(what: &str, gpu: DVec3, want: DVec3) {
    let tol = 2e-5 * (1.0 + want.length());
    assert!(
        (gpu - want).length() <= tol,
        "{what}: GPU {gpu}, f64 model {want} (tolerance {tol:e})"
    );
}

#[test]
fn tilted_contacts_match_the_f64_model() {
    let Some(ctx) = gpu() else { return };
    let all = cases();
    let list: Vec<Case> = all.iter().map(|(_, c, _)| *c).collect();
    for rotation in [true, false] {
        let got = probe(&ctx, rotation, &list);
        for ((name, case, path), g) in all.iter().zip(&got) {
            let want = model(case, rotation);
            let what = format!("{name} (rotation {rotation})");
            if rotation {
                let taken = [
                    want.impulse,
                    want.bounces,
                    want.held,
                    want.capped,
                    want.rested,
                ];
                assert_eq!(taken, *path, "{what}: the model's path");
            }
            let v = |i: usize| Vec3::new(g[i], g[i + 1], g[i + 2]).as_dvec3();
            close(&format!("{what}: x"), v(0), want.x);
            close(&format!("{what}: u"), v(3), want.u);
            close(&format!("{what}: ℓ"), v(6), want.l);
            assert_eq!(g[9], f32::from(u8::from(want.capped)), "{what}: cap count");
            if want.rested {
                assert_eq!([g[3], g[4], g[5], g[6], g[7], g[8]], [0.0; 6], "{what}");
            }
            if !rotation && !want.rested {
                assert_eq!(v(6), case.l.as_dvec3(), "{what}: ℓ untouched");
            }
        }
    }
}

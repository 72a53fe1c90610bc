//! Bombs (docs/model.md §2): a bomb, its envelope at a time ([`Bomb::envelope`]: fade and
//! reach, the one definition every integrator reads), and the bombs active at a stage
//! time ([`active_bombs`]).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// A bomb as the simulation sees it: centre `o`, start `t`, active duration `ε`,
/// attenuation `a, b, c` and expansion rate `p` (may be `+inf`).
///
/// Keep in sync with `struct Bomb` in `shaders/shared/bomb.wesl` (nine `f32`, 36 bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct Bomb {
    /// Centre `o_k`.
    pub origin: [f32; 3],
    /// Start time `t_k`.
    pub start: f32,
    /// Active duration `ε_k > 0`.
    pub duration: f32,
    /// Quadratic attenuation `a_k ≥ 0`.
    pub a: f32,
    /// Linear attenuation `b_k ≥ 0`.
    pub b: f32,
    /// Constant attenuation `c_k > 0`.
    pub c: f32,
    /// Expansion rate `p_k > 0`, `+inf` for "everywhere at once".
    pub expansion: f32,
}

impl Bomb {
    /// The centre as a vector.
    pub fn origin(&self) -> Vec3 {
        Vec3::from_array(self.origin)
    }

    /// Whether the bomb pushes at time `t` (`0 ≤ t − t_k < ε`).
    pub fn is_active(&self, t: f32) -> bool {
        let delta = t - self.start;
        delta >= 0.0 && delta < self.duration
    }

    /// Whether the bomb is spent at time `t` (`t − t_k ≥ ε`).
    pub fn is_spent(&self, t: f32) -> bool {
        t - self.start >= self.duration
    }

    /// The bomb's envelope at time `t` (docs/model.md §2): its fade `1 − δ/ε` and how far
    /// its front has travelled, `δ·p` (`+inf` for `p = +inf`, also at `δ = 0`), or
    /// `None` when the bomb is not active (`δ = t − t_k` outside `[0, ε)`).
    pub fn envelope(&self, t: f32) -> Option<Envelope> {
        let delta = t - self.start;
        if !self.is_active(t) {
            return None;
        }
        let reach = if self.expansion == f32::INFINITY {
            f32::INFINITY
        } else {
            delta * self.expansion
        };
        Some(Envelope {
            fade: 1.0 - delta / self.duration,
            reach,
        })
    }

    /// How far the front has travelled at time `t` ([`Bomb::envelope`]'s reach), or
    /// `None` when the bomb is not active.
    pub fn reach(&self, t: f32) -> Option<f32> {
        self.envelope(t).map(|e| e.reach)
    }

    /// The reach at `t` when the bomb can push anything then: active, and a reach that
    /// is not 0 (at reach 0 every vertex has `d > 0 = reach` or `d = 0`).
    pub fn pushing_reach(&self, t: f32) -> Option<f32> {
        self.pushing_envelope(t).map(|e| e.reach)
    }

    /// [`Bomb::envelope`] at `t` when the bomb can push anything then
    /// ([`Bomb::pushing_reach`]).
    pub fn pushing_envelope(&self, t: f32) -> Option<Envelope> {
        self.envelope(t).filter(|e| e.reach != 0.0)
    }

    /// Whether the bomb can push anything at time `t` ([`Bomb::pushing_reach`]).
    pub fn pushes_at(&self, t: f32) -> bool {
        self.pushing_reach(t).is_some()
    }
}

/// A bomb's envelope at one time: what multiplies and bounds its push (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// `1 − δ/ε`.
    pub fade: f32,
    /// `δ·p` (or `+inf`).
    pub reach: f32,
}

/// A bomb that is active at one stage time, with its fade `1 − δ/ε` and reach `δ·p`
/// already computed: what the lane form of `g_k` reads
/// ([`crate::forces::bomb_sums_block`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveBomb {
    /// Centre.
    pub origin: [f32; 3],
    /// `a_k`, `b_k`, `c_k`.
    pub abc: [f32; 3],
    /// `1 − δ/ε`.
    pub fade: f32,
    /// `δ·p` (or `+inf`).
    pub reach: f32,
}

/// The bombs of `bombs` that can push anything at time `t` ([`Bomb::pushing_reach`]), in
/// order.
pub fn active_bombs(bombs: &[Bomb], t: f32, out: &mut Vec<ActiveBomb>) {
    out.clear();
    for bomb in bombs {
        let Some(Envelope { fade, reach }) = bomb.pushing_envelope(t) else {
            continue;
        };
        out.push(ActiveBomb {
            origin: bomb.origin,
            abc: [bomb.a, bomb.b, bomb.c],
            fade,
            reach,
        });
    }
}

/// How a moving contact (the ball of docs/model.md §4, a collider of §8) spawns bombs:
/// its velocity `v`, exponent `k`, duration `ε_c`, base attenuation `a_0, b_0, c_0` and
/// base expansion `p_0`. The one definition of `l` and of the spawned bomb.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpawnLaw {
    /// Velocity `v` of the contact.
    pub velocity: Vec3,
    /// Exponent `k` of `|v̂·n̂|^k`.
    pub k: f32,
    /// Duration `ε_c` of the spawned bombs.
    pub duration: f32,
    /// `a_0, b_0, c_0`.
    pub abc: [f32; 3],
    /// `p_0`.
    pub expansion: f32,
}

impl SpawnLaw {
    /// The strength `l = |v̂·n̂|^k · |v|` of the bomb a contact with a fragment of unit
    /// normal `n` spawns, or `None` when it spawns none (`v = 0`, or `l` is 0 or not
    /// finite). The GPU engine's host side uses it too: the engines agree bit for bit.
    pub fn strength(&self, n: Vec3) -> Option<f32> {
        let speed = self.velocity.length();
        if speed == 0.0 {
            return None;
        }
        let vhat = self.velocity / speed;
        let l = vhat.dot(n).abs().powf(self.k) * speed;
        (l != 0.0 && l.is_finite()).then_some(l)
    }

    /// The bomb of strength `l` spawned at `o` at time `t`: `a_0/l, b_0/l, c_0/l` and
    /// `p_0·l`.
    pub fn bomb(&self, o: Vec3, l: f32, t: f32) -> Bomb {
        let [a0, b0, c0] = self.abc;
        Bomb {
            origin: o.to_array(),
            start: t,
            duration: self.duration,
            a: a0 / l,
            b: b0 / l,
            c: c0 / l,
            expansion: self.expansion * l,
        }
    }

    /// The bomb a contact at `o` with a fragment of normal `n` spawns at `t`, or `None`
    /// when [`SpawnLaw::strength`] says it spawns none.
    pub fn spawned(&self, o: Vec3, n: Vec3, t: f32) -> Option<Bomb> {
        Some(self.bomb(o, self.strength(n)?, t))
    }
}

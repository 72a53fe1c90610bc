//! The rigid-fragment extensions of docs/model.md §5: which are on ([`Physics`]), the
//! mass model and the ground (the per-fragment constants they need are in
//! [`crate::inertia`]).
//!
//! With every extension off ([`Physics::is_paper`]) the simulation is the paper's,
//! bit for bit: no extra memory, the §2–4 code paths unchanged.

/// How bombs scale with fragment size (docs/model.md §5.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mass {
    /// Every fragment gets the same acceleration (paper mode, `s_i = 1`).
    #[default]
    Uniform,
    /// Mass ∝ area: the acceleration from bombs is scaled by `s_i = min(Ā / A_i, 100)`.
    Area,
}

/// The ground plane `y = height` (docs/model.md §5.5), normal `(0, 1, 0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// `y_g`.
    pub height: f32,
    /// `e ∈ [0, 1]`.
    pub restitution: f32,
    /// `μ ≥ 0`.
    pub friction: f32,
}

/// The default `max_angular_speed` in rad/s (docs/model.md §5.6), Unity's and PhysX's default.
pub const DEFAULT_MAX_ANGULAR_SPEED: f32 = 50.0;

/// The §5 extensions of one simulation. [`Physics::default`] is paper mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    /// Rotation from torque (§5.3): the state gains `q` and `ℓ`.
    pub rotation: bool,
    /// Mass model (§5.2).
    pub mass: Mass,
    /// Gravity `g` in scene units/s² (§5.4).
    pub gravity: [f32; 3],
    /// Linear drag `k_d` in 1/s (§5.4).
    pub drag: f32,
    /// Angular drag `k_a` in 1/s (§5.4).
    pub angular_drag: f32,
    /// The ground plane, when there is one (§5.5).
    pub ground: Option<Ground>,
    /// `ω_max` in rad/s (§5.6), `inf` allowed; it acts only with rotation on.
    pub max_angular_speed: f32,
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            rotation: false,
            mass: Mass::Uniform,
            gravity: [0.0; 3],
            drag: 0.0,
            angular_drag: 0.0,
            ground: None,
            max_angular_speed: DEFAULT_MAX_ANGULAR_SPEED,
        }
    }
}

impl Physics {
    /// True when every extension is off: the paper's model, computed by the paper-mode
    /// code paths bit for bit as before §5 existed. The cap (§5.6) acts only on
    /// rotation, so it does not count.
    pub fn is_paper(&self) -> bool {
        let uncapped = Physics {
            max_angular_speed: DEFAULT_MAX_ANGULAR_SPEED,
            ..*self
        };
        uncapped == Physics::default()
    }

    /// `ω_cap = min(ω_max, (π/4)/h)` for steps of size `h` (docs/model.md §5.6): no fragment
    /// turns more than π/4 in a step. Computed once in f32 and given to both engines.
    pub fn spin_cap(&self, h: f32) -> f32 {
        (std::f32::consts::FRAC_PI_4 / h).min(self.max_angular_speed)
    }

    /// Whether fragments carry per-fragment constants ([`BodyBlock`]): with rotation
    /// (`J⁻¹`) or with mass ∝ area (`s_i`).
    pub fn needs_body(&self) -> bool {
        self.rotation || self.mass == Mass::Area
    }

    /// `|g|`, used by the ground contact's micro-bounce rule.
    pub fn gravity_magnitude(&self) -> f32 {
        let [x, y, z] = self.gravity;
        (x * x + y * y + z * z).sqrt()
    }
}

//! `[mesh] subdivision`: an integer `n` (docs/model.md §1) or `"adaptive"` with its keys
//! `max_fragments`, `max_subdivision` and `adaptive_exponent` (docs/model.md §7).

use std::fmt;

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::MeshSpec;
use crate::subdivide::AdaptiveParams;

/// The default of `mesh.max_fragments` (docs/model.md §7).
pub const DEFAULT_MAX_FRAGMENTS: u64 = 200_000;
/// The default of `mesh.max_subdivision`.
pub const DEFAULT_MAX_SUBDIVISION: u32 = 64;
/// The default of `mesh.adaptive_exponent`.
pub const DEFAULT_ADAPTIVE_EXPONENT: f64 = 1.0;

/// How the mesh's triangles are cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subdivision {
    /// Every triangle into `n²` fragments (`subdivision = n`).
    Uniform(u32),
    /// One level per triangle under a budget (`subdivision = "adaptive"`).
    Adaptive,
}

impl Default for Subdivision {
    fn default() -> Self {
        Subdivision::Uniform(1)
    }
}

impl From<u32> for Subdivision {
    fn from(n: u32) -> Self {
        Subdivision::Uniform(n)
    }
}

impl Subdivision {
    /// `n` of a uniform subdivision.
    pub fn uniform_level(self) -> Option<u32> {
        match self {
            Subdivision::Uniform(n) => Some(n),
            Subdivision::Adaptive => None,
        }
    }
}

impl Serialize for Subdivision {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Subdivision::Uniform(n) => s.serialize_u32(*n),
            Subdivision::Adaptive => s.serialize_str("adaptive"),
        }
    }
}

struct SubdivisionVisitor;

impl Visitor<'_> for SubdivisionVisitor {
    type Value = Subdivision;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an integer n ≥ 1 or \"adaptive\"")
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Subdivision, E> {
        u32::try_from(v)
            .map(Subdivision::Uniform)
            .map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Subdivision, E> {
        u32::try_from(v)
            .map(Subdivision::Uniform)
            .map_err(|_| E::invalid_value(de::Unexpected::Unsigned(v), &self))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Subdivision, E> {
        if v == "adaptive" {
            Ok(Subdivision::Adaptive)
        } else {
            Err(E::invalid_value(de::Unexpected::Str(v), &self))
        }
    }
}

impl<'de> Deserialize<'de> for Subdivision {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Subdivision, D::Error> {
        d.deserialize_any(SubdivisionVisitor)
    }
}

impl MeshSpec {
    /// The adaptive keys with their defaults, when `subdivision = "adaptive"`.
    pub fn adaptive(&self) -> Option<AdaptiveParams> {
        (self.subdivision == Subdivision::Adaptive).then(|| AdaptiveParams {
            max_fragments: self.max_fragments.unwrap_or(DEFAULT_MAX_FRAGMENTS),
            max_subdivision: self.max_subdivision.unwrap_or(DEFAULT_MAX_SUBDIVISION),
            exponent: self.adaptive_exponent.unwrap_or(DEFAULT_ADAPTIVE_EXPONENT),
        })
    }

    /// The adaptive keys this mesh table sets, by name.
    pub(super) fn adaptive_keys_set(&self) -> Vec<&'static str> {
        [
            ("mesh.max_fragments", self.max_fragments.is_some()),
            ("mesh.max_subdivision", self.max_subdivision.is_some()),
            ("mesh.adaptive_exponent", self.adaptive_exponent.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, set)| set.then_some(k))
        .collect()
    }
}

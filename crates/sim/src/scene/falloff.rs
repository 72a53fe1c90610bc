//! `a`, `b`, `c` and `expansion`: the blast keys that a `[[bomb]]` and the `[ball]` (for
//! the bombs it spawns) share, one [`Falloff`] in each, read as keys of the table itself.
//!
//! serde's `flatten` would read them, but it buffers the keys it does not know, so an
//! unknown key or a bad value would be reported at the table's header instead of its own
//! line and column, and without the list of expected keys. Here the table's derived
//! deserializer (`#[serde(remote = "Self")]`, its own keys) reads through a map that
//! takes the falloff keys out as they come, inside the TOML reader's spans.

use std::fmt;
use std::marker::PhantomData;

use serde::Serialize;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer, StrDeserializer};
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};

/// A blast's attenuation `a·d² + b·d + c` and expansion rate `p` (docs/model.md §2): a
/// bomb's own, or the base `a₀, b₀, c₀, p₀` of the bombs a ball spawns (§4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Falloff {
    /// Quadratic attenuation `a`.
    pub a: f32,
    /// Linear attenuation `b`.
    pub b: f32,
    /// Constant attenuation `c`.
    pub c: f32,
    /// Expansion rate `p` (TOML's `inf` allowed).
    pub expansion: f32,
}

impl Default for Falloff {
    fn default() -> Self {
        Self {
            a: 1.0,
            b: 0.0,
            c: 0.05,
            expansion: 4.0,
        }
    }
}

impl Falloff {
    /// The keys, in file order.
    pub const KEYS: [&'static str; 4] = ["a", "b", "c", "expansion"];

    /// The value of key `Falloff::KEYS[i]`.
    fn value_mut(&mut self, i: usize) -> &mut f32 {
        match i {
            0 => &mut self.a,
            1 => &mut self.b,
            2 => &mut self.c,
            _ => &mut self.expansion,
        }
    }
}

/// A scene table with the [`Falloff`] keys among its own (see the module doc).
pub(super) trait FalloffTable: Sized {
    /// The type's name in serde's messages (`struct BombSpec`).
    const NAME: &'static str;
    /// Every key of the table in file order, the falloff's included: the list an
    /// unknown key's error gives, and the order of the array form.
    const KEYS: &'static [&'static str];
    /// The table's falloff.
    fn falloff_mut(&mut self) -> &mut Falloff;
    /// serde's derived deserializer of the table's own keys (the falloff at its default).
    fn deserialize_own<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error>;
}

/// Reads a [`FalloffTable`] from a table (or, as serde's derive allows, an array of its
/// values in [`FalloffTable::KEYS`] order).
pub(super) fn deserialize<'de, T: FalloffTable, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_struct(T::NAME, T::KEYS, TableVisitor(PhantomData))
}

struct TableVisitor<T>(PhantomData<T>);

impl<'de, T: FalloffTable> Visitor<'de> for TableVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "struct {}", T::NAME)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        let mut falloff = Falloff::default();
        let keys = OwnKeys {
            map,
            falloff: &mut falloff,
            keys: T::KEYS,
        };
        let mut table = T::deserialize_own(MapAccessDeserializer::new(keys))?;
        *table.falloff_mut() = falloff;
        Ok(table)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<T, A::Error> {
        let mut falloff = Falloff::default();
        let at = T::KEYS.iter().position(|k| *k == Falloff::KEYS[0]);
        let mut values = OwnValues {
            seq,
            falloff: &mut falloff,
            at: at.unwrap_or(T::KEYS.len()),
            given: 0,
        };
        let mut table = T::deserialize_own(SeqAccessDeserializer::new(&mut values))?;
        // The falloff's values come last in a table that has no own key after them.
        values.take_falloff()?;
        *table.falloff_mut() = falloff;
        Ok(table)
    }
}

/// The table's map with the falloff keys taken out into `falloff`.
struct OwnKeys<'f, A> {
    map: A,
    falloff: &'f mut Falloff,
    keys: &'static [&'static str],
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for OwnKeys<'_, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        mut seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        let keys = self.keys;
        loop {
            match self.map.next_key_seed(KeyProbe { seed, keys })? {
                None => return Ok(None),
                Some(Key::Own(key)) => return Ok(Some(key)),
                Some(Key::Falloff(i, unused)) => {
                    *self.falloff.value_mut(i) = self.map.next_value()?;
                    seed = unused;
                }
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

/// A key of the table: one of its own (as the derived deserializer reads it), or the
/// falloff's `i`-th with the seed not used.
enum Key<K, V> {
    Own(V),
    Falloff(usize, K),
}

/// Reads a key inside the TOML reader's key, so that an unknown one is reported at its
/// line and column, with every key of the table as the expected ones.
struct KeyProbe<K> {
    seed: K,
    keys: &'static [&'static str],
}

impl<'de, K: DeserializeSeed<'de>> DeserializeSeed<'de> for KeyProbe<K> {
    type Value = Key<K, K::Value>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl<'de, K: DeserializeSeed<'de>> Visitor<'de> for KeyProbe<K> {
    type Value = Key<K, K::Value>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("field identifier")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        if let Some(i) = Falloff::KEYS.iter().position(|k| *k == v) {
            return Ok(Key::Falloff(i, self.seed));
        }
        if !self.keys.contains(&v) {
            return Err(E::unknown_field(v, self.keys));
        }
        self.seed
            .deserialize(StrDeserializer::<E>::new(v))
            .map(Key::Own)
    }
}

/// The array form's values with the falloff's, at `at`, taken out into `falloff`.
struct OwnValues<'f, A> {
    seq: A,
    falloff: &'f mut Falloff,
    /// Where the falloff's values stand.
    at: usize,
    /// Own values handed out so far.
    given: usize,
}

impl<'de, A: SeqAccess<'de>> OwnValues<'_, A> {
    /// Reads the falloff's values (those the array has) once they are next.
    fn take_falloff(&mut self) -> Result<(), A::Error> {
        if self.given == self.at {
            self.at = usize::MAX;
            for i in 0..Falloff::KEYS.len() {
                match self.seq.next_element()? {
                    Some(v) => *self.falloff.value_mut(i) = v,
                    None => break,
                }
            }
        }
        Ok(())
    }
}

impl<'de, A: SeqAccess<'de>> SeqAccess<'de> for OwnValues<'_, A> {
    type Error = A::Error;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, A::Error> {
        self.take_falloff()?;
        self.given += 1;
        self.seq.next_element_seed(seed)
    }
}

/// Makes `$t`, whose derives are `#[serde(remote = "Self")]` and whose falloff is its
/// field `falloff`, a [`FalloffTable`] with keys `$key…` (in file order, the falloff's
/// included), serialised by its derive (the falloff flattened in) and read by
/// [`deserialize`].
macro_rules! falloff_table {
    ($t:ident, [$($key:literal),+ $(,)?]) => {
        impl $crate::scene::falloff::FalloffTable for $t {
            const NAME: &'static str = stringify!($t);
            const KEYS: &'static [&'static str] = &[$($key),+];

            fn falloff_mut(&mut self) -> &mut $crate::scene::Falloff {
                &mut self.falloff
            }

            fn deserialize_own<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                // The derived (remote) function, not the trait's method below.
                $t::deserialize(d)
            }
        }

        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                $t::serialize(self, s)
            }
        }

        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $crate::scene::falloff::deserialize(d)
            }
        }
    };
}
pub(super) use falloff_table;

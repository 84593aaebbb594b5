//! Serde helpers for fixed-length arrays that refuse every other length.
//!
//! Serde's own `[T; N]` reads the first `N` elements and leaves the rest to the format:
//! the `toml` crate then ignores them, so `gravity_m_s2 = [0, 0, -9.81, 100]` would load
//! as if the 100 were not there, and `serde_json` reports "trailing characters". With
//! `#[serde(deserialize_with = "rsp_model::exact_length::array")]` (or [`rows`] for a matrix) any
//! other length is "invalid length 4, expected an array of length 3", at the value.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, SeqAccess, Visitor};

/// Exactly `N` elements.
struct Exact<T, const N: usize>([T; N]);

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ExactVisitor<T, const N: usize>(PhantomData<T>);

        impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ExactVisitor<T, N> {
            type Value = Exact<T, N>;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of length {N}")
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut values = Vec::with_capacity(N);
                while values.len() < N {
                    match seq.next_element()? {
                        Some(v) => values.push(v),
                        None => return Err(de::Error::invalid_length(values.len(), &self)),
                    }
                }
                let mut len = N;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    len += 1;
                }
                if len != N {
                    return Err(de::Error::invalid_length(len, &self));
                }
                values
                    .try_into()
                    .map(Exact)
                    .map_err(|_| de::Error::invalid_length(len, &self))
            }
        }

        deserializer.deserialize_seq(ExactVisitor(PhantomData))
    }
}

/// An array of exactly `N` elements.
pub fn array<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Exact::deserialize(deserializer).map(|Exact(values)| values)
}

/// `R` rows of exactly `C` elements each.
pub fn rows<'de, D, T, const R: usize, const C: usize>(
    deserializer: D,
) -> Result<[[T; C]; R], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Exact::<Exact<T, C>, R>::deserialize(deserializer).map(|Exact(rows)| rows.map(|Exact(row)| row))
}

//! Deserialisers of the scene's 3-vectors (points, directions, colours) that take exactly
//! three numbers: serde's `[f64; 3]` reads the first three of a longer TOML array and
//! ignores the rest, so `eye = [0, 5, 1, 2]` rendered, and `up = [0, 1, 0, "junk"]` too.

use serde::{Deserialize, Deserializer, de::Error};

fn exactly_three<E: Error>(v: Vec<f64>) -> Result<[f64; 3], E> {
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
        E::custom(format!(
            "expected an array of 3 numbers, found {} elements",
            v.len()
        ))
    })
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    exactly_three(Vec::<f64>::deserialize(d)?)
}

pub fn option<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    Option::<Vec<f64>>::deserialize(d)?
        .map(exactly_three)
        .transpose()
}

//! Deserialisers of the scene's 3-vectors (points, directions, colours) that take exactly
//! three numbers: serde's `[f64; 3]` reads the first three of a longer TOML array and
//! ignores the rest, so `eye = [0, 5, 1, 2]` rendered, and `up = [0, 1, 0, "junk"]` too.
//! Also their command-line form, "X,Y,Z" ([`parse_triple`]).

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

/// Parses "X,Y,Z" (a point, a direction or an sRGB colour): three finite numbers.
pub fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || "expected three comma-separated numbers X,Y,Z".to_string();
    let [x, y, z] = parts[..] else {
        return Err(bad());
    };
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip([x, y, z]) {
        *o = p.parse::<f64>().map_err(|_| bad())?;
        if !o.is_finite() {
            return Err(bad());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn triples_are_three_finite_numbers() {
        assert_eq!(super::parse_triple(" 1, -2.5,3e2"), Ok([1.0, -2.5, 300.0]));
        for bad in ["1,2", "1,2,3,4", "1,x,3", "1,inf,3", ""] {
            assert!(super::parse_triple(bad).is_err(), "{bad}");
        }
    }
}

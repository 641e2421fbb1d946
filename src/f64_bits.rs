//! `f64` values in serde as their IEEE 754 bit patterns (`u64`), for files that must restore a
//! computation exactly: every value round-trips bit for bit, infinities and NaN included (JSON
//! has no number for them). Use with `#[serde(with = "crate::f64_bits::vec")]` and the like.

use serde::{Deserialize, Deserializer, Serializer};

/// One `f64` as its bit pattern.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(v.to_bits())
}

/// One `f64` from its bit pattern.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    u64::deserialize(d).map(f64::from_bits)
}

/// A `Vec<f64>` as a sequence of bit patterns.
pub mod vec {
    use super::*;

    /// Writes each value's bit pattern.
    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.to_bits()))
    }

    /// Reads a sequence of bit patterns.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<u64>::deserialize(d)?
            .into_iter()
            .map(f64::from_bits)
            .collect())
    }
}

/// An `Option<f64>` as an optional bit pattern.
pub mod option {
    use super::*;

    /// Writes the bit pattern, or nothing (`null`).
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => s.serialize_some(&x.to_bits()),
            None => s.serialize_none(),
        }
    }

    /// Reads an optional bit pattern.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Ok(Option::<u64>::deserialize(d)?.map(f64::from_bits))
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Serialize, Deserialize)]
    struct Values {
        #[serde(with = "super")]
        one: f64,
        #[serde(with = "super::vec")]
        many: Vec<f64>,
        #[serde(with = "super::option")]
        maybe: Option<f64>,
        #[serde(with = "super::option")]
        none: Option<f64>,
    }

    /// Every value comes back with the same bits, the non-finite ones and the sign of zero too.
    #[test]
    fn every_bit_pattern_round_trips_through_json() {
        let special = [
            0.1 + 0.2,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::from_bits(0x7ff8_dead_beef_0001), // a NaN with a payload
            f64::MIN_POSITIVE / 3.0,               // subnormal
            f64::MAX,
        ];
        let v = Values {
            one: std::f64::consts::PI,
            many: special.to_vec(),
            maybe: Some(f64::NAN),
            none: None,
        };
        let text = serde_json::to_string(&v).unwrap();
        let back: Values = serde_json::from_str(&text).unwrap();
        assert_eq!(back.one.to_bits(), v.one.to_bits());
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.many), bits(&v.many));
        assert_eq!(back.maybe.map(f64::to_bits), v.maybe.map(f64::to_bits));
        assert_eq!(back.none, None);
        assert!(
            serde_json::from_str::<Values>(r#"{"one":-1,"many":[],"maybe":null,"none":null}"#)
                .is_err()
        );
    }
}

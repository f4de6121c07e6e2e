//! JSON has no NaN: serde_json writes a non-finite `f64` as `null`. These helpers read such a
//! `null` back as NaN, so that a summary with an undefined number (e.g. no stopping time)
//! survives a round trip through a file.

use serde::{Deserialize, Deserializer};

/// Reads a number, or `null` as NaN.
pub fn f64_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Option::<f64>::deserialize(d).map(|v| v.unwrap_or(f64::NAN))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct S {
        #[serde(deserialize_with = "super::f64_or_nan")]
        x: f64,
    }

    #[test]
    fn nan_survives_a_json_round_trip() {
        let text = serde_json::to_string(&S { x: f64::NAN }).expect("serialise");
        assert_eq!(text, r#"{"x":null}"#);
        let back: S = serde_json::from_str(&text).expect("deserialise");
        assert!(back.x.is_nan());
        let back: S = serde_json::from_str(r#"{"x":1.5}"#).expect("deserialise");
        assert_eq!(back.x, 1.5);
    }
}

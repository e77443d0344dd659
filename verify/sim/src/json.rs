//! Numbers in JSON reports: how a value that is not a finite number is written.
//!
//! `serde_json` writes `NaN` and `±∞` as `null`, the same as an absent optional value, so
//! a reader cannot tell "no value" from "the arithmetic failed". FXT's reports never do
//! that: a run's outputs are finite or the run is refused
//! ([`crate::scenario::RunError::NonFinite`]); and the few report fields where a
//! non-finite number has a meaning (a bound or region of `verify check` that does not
//! exist for gains outside the paper's conditions, a settling bound that is infinite)
//! are serialised with these functions, as a string that says so:
//!
//! | value | JSON |
//! |---|---|
//! | finite `x` | the number `x` |
//! | `NaN` | `"undefined"` (no such bound or region for these gains) |
//! | `+∞` | `"infinite"` |
//! | `−∞` | `"-infinite"` |
//!
//! `null` keeps its one meaning: an optional value that is absent. `docs/bounds.md`
//! ("Reports") states the rule for users.

use serde::ser::{SerializeSeq, Serializer};

/// The string for a non-finite `x` ([module docs](self)), `None` for a finite one.
pub fn non_finite_word(x: f64) -> Option<&'static str> {
    if x.is_nan() {
        Some("undefined")
    } else if x == f64::INFINITY {
        Some("infinite")
    } else if x == f64::NEG_INFINITY {
        Some("-infinite")
    } else {
        None
    }
}

/// One number ([module docs](self)).
pub fn number<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    match non_finite_word(*x) {
        Some(w) => s.serialize_str(w),
        None => s.serialize_f64(*x),
    }
}

/// A sequence of numbers (a `Vec<f64>` or an array), each as [`number`].
pub fn numbers<S: Serializer, V: AsRef<[f64]>>(v: &V, s: S) -> Result<S::Ok, S::Error> {
    let v = v.as_ref();
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for x in v {
        seq.serialize_element(&Explicit(*x))?;
    }
    seq.end()
}

/// An optional number: `null` when absent, else as [`number`].
pub fn option_number<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match x {
        Some(x) => number(x, s),
        None => s.serialize_none(),
    }
}

/// A number serialised as [`number`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Explicit(pub f64);

/// In text (`{}`, `{:.4}`, `{:e}`, `{:.3e}`), a non-finite value is its word as well,
/// so that messages and text reports say what the JSON says.
impl std::fmt::Display for Explicit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match non_finite_word(self.0) {
            Some(w) => word(f, w),
            None => std::fmt::Display::fmt(&self.0, f),
        }
    }
}

impl std::fmt::LowerExp for Explicit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match non_finite_word(self.0) {
            Some(w) => word(f, w),
            None => std::fmt::LowerExp::fmt(&self.0, f),
        }
    }
}

/// `w` right-aligned to the formatter's width, whole: a precision (`{:.3e}`) is for the
/// digits of a number and must not cut `infinite` to `inf`.
fn word(f: &mut std::fmt::Formatter<'_>, w: &str) -> std::fmt::Result {
    match f.width() {
        Some(n) => write!(f, "{w:>n$}"),
        None => f.write_str(w),
    }
}

impl serde::Serialize for Explicit {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        number(&self.0, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    struct R {
        #[serde(serialize_with = "number")]
        a: f64,
        #[serde(serialize_with = "numbers")]
        b: Vec<f64>,
        #[serde(serialize_with = "numbers")]
        c: [f64; 2],
        #[serde(serialize_with = "option_number")]
        d: Option<f64>,
    }

    #[test]
    fn non_finite_numbers_are_words_and_null_means_absent() {
        let r = R {
            a: f64::NAN,
            b: vec![1.5, f64::INFINITY],
            c: [f64::NEG_INFINITY, 0.0],
            d: None,
        };
        assert_eq!(
            serde_json::to_string(&r).unwrap(),
            r#"{"a":"undefined","b":[1.5,"infinite"],"c":["-infinite",0.0],"d":null}"#
        );
        let text = format!(
            "{:.3e} {:>9} {:.2}",
            Explicit(f64::INFINITY),
            Explicit(f64::NAN),
            Explicit(0.125)
        );
        assert_eq!(text, "infinite undefined 0.12");
    }
}

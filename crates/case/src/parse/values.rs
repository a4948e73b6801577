//! Typed values of a case file: numbers, quantities with units, arrays and directions,
//! each read from the spanned TOML tree with its problems reported under its key path.

use std::ops::Range;

use toml::de::{DeArray, DeValue};
use toml::Spanned;

use super::problems::Problems;
use crate::units::{parse_as, Dimension, UnitError};

/// A TOML value with its byte span in the case text.
pub(super) type SpannedValue<'i> = Spanned<DeValue<'i>>;

/// `a.b` from a table path `a` and a key `b` (just `b` at the top level).
pub(super) fn join_key(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The kind of a TOML value with its article, for messages: "a string", "an array".
pub(super) fn kind_of(v: &DeValue) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// What a key of this dimension expects, for messages.
pub(super) fn expected_form(dim: Dimension) -> String {
    if dim == Dimension::DIMENSIONLESS {
        "a number".to_string()
    } else {
        format!("{}, e.g. \"1 {}\"", dim.describe(), dim.example_unit())
    }
}

/// A TOML integer that fits an `i64`.
pub(super) fn integer(problems: &mut Problems, key: &str, v: &SpannedValue) -> Option<i64> {
    match v.get_ref() {
        DeValue::Integer(i) => {
            let digits: String = i.as_str().chars().filter(|c| *c != '_').collect();
            match i64::from_str_radix(&digits, i.radix()) {
                Ok(n) => Some(n),
                Err(_) => {
                    problems.push(Some(v.span()), key, "integer out of range");
                    None
                }
            }
        }
        other => {
            problems.push(
                Some(v.span()),
                key,
                format!("expected an integer, found {}", kind_of(other)),
            );
            None
        }
    }
}

/// A finite TOML integer or float; `None` without a report for any other kind.
fn number(problems: &mut Problems, key: &str, v: &SpannedValue) -> Option<f64> {
    let f = match v.get_ref() {
        DeValue::Integer(_) => integer(problems, key, v)? as f64,
        DeValue::Float(f) => {
            let digits: String = f.as_str().chars().filter(|c| *c != '_').collect();
            match digits.parse::<f64>() {
                Ok(x) => x,
                Err(_) => {
                    problems.push(
                        Some(v.span()),
                        key,
                        format!("cannot read the number '{}'", f.as_str()),
                    );
                    return None;
                }
            }
        }
        _ => return None,
    };
    if !f.is_finite() {
        problems.push(Some(v.span()), key, "must be a finite number");
        return None;
    }
    Some(f)
}

/// A quantity in SI units: a bare number (SI) or a string "<number> <unit>" of
/// dimension `dim`.
pub(super) fn quantity(
    problems: &mut Problems,
    key: &str,
    v: &SpannedValue,
    dim: Dimension,
) -> Option<f64> {
    match v.get_ref() {
        DeValue::Integer(_) | DeValue::Float(_) => number(problems, key, v),
        DeValue::String(s) => match parse_as(s, dim) {
            Ok(x) => Some(x),
            Err(e) => {
                let reason = match &e {
                    UnitError::NoNumber(_) if dim != Dimension::DIMENSIONLESS => {
                        format!("{e}; expected {}", expected_form(dim))
                    }
                    _ => e.to_string(),
                };
                problems.push(Some(v.span()), key, reason);
                None
            }
        },
        other => {
            let expect = if dim == Dimension::DIMENSIONLESS {
                "a number".to_string()
            } else {
                format!(
                    "{} (a number in SI units or a string such as \"1 {}\")",
                    dim.describe(),
                    dim.example_unit()
                )
            };
            problems.push(
                Some(v.span()),
                key,
                format!("expected {expect}, found {}", kind_of(other)),
            );
            None
        }
    }
}

/// A TOML array, of exactly `len` items when given.
pub(super) fn array<'a, 'i>(
    problems: &mut Problems,
    key: &str,
    v: &'a SpannedValue<'i>,
    len: Option<usize>,
) -> Option<&'a DeArray<'i>> {
    match v.get_ref() {
        DeValue::Array(a) => {
            if let Some(n) = len {
                if a.len() != n {
                    problems.push(
                        Some(v.span()),
                        key,
                        format!("expected an array of {n} values, found {}", a.len()),
                    );
                    return None;
                }
            }
            Some(a)
        }
        other => {
            let n = len.map(|n| format!("of {n} values ")).unwrap_or_default();
            problems.push(
                Some(v.span()),
                key,
                format!("expected an array {n}found {}", kind_of(other)),
            );
            None
        }
    }
}

/// Three quantities of dimension `dim`, each reported under `key[i]`.
pub(super) fn vec3(
    problems: &mut Problems,
    key: &str,
    v: &SpannedValue,
    dim: Dimension,
) -> Option<[f64; 3]> {
    let a = array(problems, key, v, Some(3))?;
    let xs: Vec<Option<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, x)| quantity(problems, &format!("{key}[{i}]"), x, dim))
        .collect();
    Some([xs[0]?, xs[1]?, xs[2]?])
}

/// Normalise a direction; reports a zero vector.
pub(super) fn unit_vector(
    problems: &mut Problems,
    key: &str,
    span: Option<Range<usize>>,
    v: [f64; 3],
) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(n.is_finite() && n > 1e-12) {
        problems.push(span, key, "a direction cannot be the zero vector");
        return None;
    }
    Some(v.map(|x| x / n))
}

/// A value in a display unit, for messages: `format_in(30e6, "MPa")` is "30 MPa",
/// `format_in(-3e-6, "m/s^0.5")` is "-3e-6 m/s^0.5" (six decimals, or the exponent form
/// below 1e-4, which six decimals would round away). Units other than those listed (and
/// "") take the SI value as it is.
pub(super) fn format_in(si: f64, unit: &str) -> String {
    let f = match unit {
        "MPa" => 1e6,
        "GPa" => 1e9,
        "GPa/m" => 1e9,
        "um" => 1e-6,
        "deg" => std::f64::consts::PI / 180.0,
        "L/s" => 1e-3,
        "cP" => 1e-3,
        "MPa m^0.5" => 1e6,
        _ => 1.0,
    };
    let v = si / f;
    let s = if v != 0.0 && v.abs() < 1e-4 {
        format!("{v:e}")
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if unit.is_empty() {
        s.to_string()
    } else {
        format!("{s} {unit}")
    }
}

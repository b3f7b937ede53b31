//! Conversions between Rhai values and the master's types.

use rhai::{Array, Dynamic, Map};

use super::{rt, RhaiResult};
use crate::fmu::Value;

/// A number (int or float) as f64.
pub fn num(d: &Dynamic, what: &str) -> RhaiResult<f64> {
    if let Ok(f) = d.as_float() {
        return Ok(f);
    }
    if let Ok(i) = d.as_int() {
        return Ok(i as f64);
    }
    rt(format!("{what} must be a number, got {}", d.type_name()))
}

/// A map field as a number, or the default.
pub fn field_num(m: &Map, key: &str, default: Option<f64>) -> RhaiResult<f64> {
    match m.get(key) {
        Some(d) => num(d, key),
        None => default.map_or_else(|| rt(format!("missing field '{key}'")), Ok),
    }
}

/// A map field as a non-negative integer, or the default.
pub fn field_usize(m: &Map, key: &str, default: usize) -> RhaiResult<usize> {
    match m.get(key) {
        Some(d) => {
            let x = num(d, key)?;
            if x < 0.0 || x.fract() != 0.0 {
                return rt(format!(
                    "'{key}' must be a non-negative whole number, got {x}"
                ));
            }
            Ok(x as usize)
        }
        None => Ok(default),
    }
}

/// A map field as a string, if present.
pub fn field_str(m: &Map, key: &str) -> RhaiResult<Option<String>> {
    match m.get(key) {
        None => Ok(None),
        Some(d) if d.is_string() => Ok(Some(d.clone().into_string().unwrap_or_default())),
        Some(d) => rt(format!("'{key}' must be a string, got {}", d.type_name())),
    }
}

/// A map field as a bool, or the default.
pub fn field_bool(m: &Map, key: &str, default: bool) -> RhaiResult<bool> {
    match m.get(key) {
        None => Ok(default),
        Some(d) => d.as_bool().or_else(|_| {
            rt(format!(
                "'{key}' must be true or false, got {}",
                d.type_name()
            ))
        }),
    }
}

/// A map field as an array of strings.
pub fn field_strings(m: &Map, key: &str) -> RhaiResult<Vec<String>> {
    match m.get(key) {
        None => Ok(Vec::new()),
        Some(d) => strings(d, key),
    }
}

/// An array of strings (a single string is accepted as one element).
pub fn strings(d: &Dynamic, what: &str) -> RhaiResult<Vec<String>> {
    if d.is_string() {
        return Ok(vec![d.clone().into_string().unwrap_or_default()]);
    }
    let Some(a) = d.clone().try_cast::<Array>() else {
        return rt(format!("{what} must be an array of strings"));
    };
    a.into_iter()
        .map(|x| {
            if x.is_string() {
                Ok(x.into_string().unwrap_or_default())
            } else {
                rt(format!(
                    "{what} must contain strings, got {}",
                    x.type_name()
                ))
            }
        })
        .collect()
}

/// An array of numbers.
pub fn floats(d: &Dynamic, what: &str) -> RhaiResult<Vec<f64>> {
    let Some(a) = d.clone().try_cast::<Array>() else {
        return rt(format!(
            "{what} must be an array of numbers, got {}",
            d.type_name()
        ));
    };
    a.iter().map(|x| num(x, what)).collect()
}

/// Numbers to a Rhai array.
pub fn to_array(v: &[f64]) -> Array {
    v.iter().map(|&x| Dynamic::from_float(x)).collect()
}

/// A Rhai value as an FMU value (float, int, bool, string).
pub fn to_value(d: &Dynamic, what: &str) -> RhaiResult<Value> {
    if let Ok(f) = d.as_float() {
        return Ok(Value::Real(f));
    }
    if let Ok(i) = d.as_int() {
        return i32::try_from(i)
            .map(Value::Integer)
            .or_else(|_| rt(format!("{what}: {i} does not fit a 32-bit FMI Integer")));
    }
    if let Ok(b) = d.as_bool() {
        return Ok(Value::Boolean(b));
    }
    if d.is_string() {
        return Ok(Value::String(d.clone().into_string().unwrap_or_default()));
    }
    rt(format!(
        "{what}: cannot pass a {} to an FMU (use a number, bool or string)",
        d.type_name()
    ))
}

/// An FMU value as a Rhai value.
pub fn from_value(v: Value) -> Dynamic {
    match v {
        Value::Real(x) => Dynamic::from_float(x),
        Value::Integer(i) => Dynamic::from_int(i64::from(i)),
        Value::Boolean(b) => Dynamic::from_bool(b),
        Value::String(s) => Dynamic::from(s),
    }
}

/// Format a number for tables and CSV: shortest round-trip representation.
pub fn cell(d: &Dynamic) -> String {
    if let Ok(f) = d.as_float() {
        return fmt_float(f);
    }
    d.to_string()
}

/// Shortest representation that round-trips (Rust's `Display` for f64), `NaN`/`inf` kept.
pub fn fmt_float(f: f64) -> String {
    format!("{f}")
}

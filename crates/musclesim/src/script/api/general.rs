//! General script services: the run's options (`quick`, `jobs`, `param`, `out_dir`), number
//! formatting, arrays and grids, the 3-harmonic fit and a monotonic clock.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map};

use super::super::convert::{floats, num};
use super::super::{rt, Ctx, RhaiResult};
use musclestats::harmonic::Fourier3;

/// `param(name, default)`: the value given with `--set name=value`, converted to the type of
/// `default` (string, float, integer or bool), else `default`. A value that does not parse
/// as that type is an error naming the parameter.
fn parse_param(name: &str, given: Option<&str>, default: Dynamic) -> RhaiResult<Dynamic> {
    let Some(v) = given else {
        return Ok(default);
    };
    let bad = |kind: &str| {
        rt(format!(
            "parameter '{name}': '{v}' is not {kind} (--set {name}=...)"
        ))
    };
    if default.is_string() {
        Ok(Dynamic::from(v.to_owned()))
    } else if default.is_float() {
        match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Dynamic::from_float(x)),
            _ => bad("a finite number"),
        }
    } else if default.is_int() {
        v.trim()
            .parse::<i64>()
            .map(Dynamic::from_int)
            .or_else(|_| bad("an integer"))
    } else if default.is_bool() {
        match v.trim() {
            "true" | "yes" | "1" => Ok(Dynamic::TRUE),
            "false" | "no" | "0" => Ok(Dynamic::FALSE),
            _ => bad("true or false"),
        }
    } else {
        rt(format!(
            "param('{name}', ..): the default must be a string, number or bool, not {}",
            default.type_name()
        ))
    }
}

/// Register these functions with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
    // The 3-harmonic least-squares fit of thesis Chapter 5 (musclestats::harmonic).
    e.register_fn(
        "harmonic_fit",
        |t: Dynamic, x: Dynamic, omega: Dynamic| -> RhaiResult<Fourier3> {
            let (t, x) = (floats(&t, "harmonic_fit times")?, floats(&x, "harmonic_fit values")?);
            let omega = num(&omega, "harmonic_fit omega")?;
            if t.len() != x.len() || t.len() < 7 || !(omega.is_finite() && omega > 0.0) {
                return rt(format!(
                    "harmonic_fit needs as many times as values (at least 7) and omega > 0, got {} times, {} values, omega {omega}",
                    t.len(),
                    x.len()
                ));
            }
            Fourier3::fit(omega, &t, &x)
                .map_or_else(|| rt("harmonic_fit: the samples do not determine the 7 coefficients"), Ok)
        },
    );
    e.register_fn("value", |f: &mut Fourier3, t: f64| f.value(t));
    e.register_fn("acceleration", |f: &mut Fourier3, t: f64| f.acceleration(t));
    e.register_fn(
        "acceleration_extrema",
        |f: &mut Fourier3, t0: f64, n: i64| -> RhaiResult<Array> {
            if n < 1 {
                return rt("acceleration_extrema needs n >= 1");
            }
            let (mx, mn) = f.acceleration_extrema(t0, n as usize);
            Ok(vec![Dynamic::from_float(mx), Dynamic::from_float(mn)])
        },
    );
    let c = ctx.clone();
    e.register_fn("quick", move || c.opts.quick);
    let c = ctx.clone();
    e.register_fn("jobs", move || c.opts.jobs as i64);
    let c = ctx.clone();
    e.register_fn(
        "param",
        move |name: &str, default: Dynamic| -> RhaiResult<Dynamic> {
            if let Ok(mut read) = c.params_read.lock() {
                read.insert(name.to_owned());
            }
            parse_param(name, c.opts.params.get(name).map(String::as_str), default)
        },
    );
    let c = ctx.clone();
    e.register_fn("out_dir", move || c.opts.out_dir.display().to_string());
    e.register_fn(
        "linspace",
        |a: Dynamic, b: Dynamic, n: i64| -> RhaiResult<Array> {
            let (a, b) = (num(&a, "linspace start")?, num(&b, "linspace end")?);
            if n < 1 {
                return rt("linspace needs n >= 1");
            }
            if n == 1 {
                return Ok(vec![Dynamic::from_float(a)]);
            }
            Ok((0..n)
                .map(|i| Dynamic::from_float(a + (b - a) * i as f64 / (n - 1) as f64))
                .collect())
        },
    );
    e.register_fn("grid", |m: Map| -> RhaiResult<Array> {
        // Cartesian product; the first key (alphabetical, as Rhai orders maps) varies slowest.
        let mut out: Vec<Map> = vec![Map::new()];
        for (k, v) in &m {
            let Some(vals) = v.clone().try_cast::<Array>() else {
                return rt(format!("grid: '{k}' must be an array of values"));
            };
            let mut next = Vec::with_capacity(out.len() * vals.len());
            for base in &out {
                for val in &vals {
                    let mut p = base.clone();
                    p.insert(k.clone(), val.clone());
                    next.push(p);
                }
            }
            out = next;
        }
        Ok(out.into_iter().map(Dynamic::from_map).collect())
    });
    e.register_fn("fmt", |x: Dynamic, decimals: i64| -> RhaiResult<String> {
        let x = num(&x, "fmt")?;
        Ok(format!("{:.*}", decimals.clamp(0, 17) as usize, x))
    });
    e.register_fn("sci", |x: Dynamic, digits: i64| -> RhaiResult<String> {
        let x = num(&x, "sci")?;
        Ok(format!("{:.*e}", digits.clamp(0, 17) as usize, x))
    });
    e.register_fn("mean", |a: Array| -> RhaiResult<f64> {
        let v = floats(&Dynamic::from_array(a), "mean")?;
        if v.is_empty() {
            return rt("mean of an empty array");
        }
        Ok(v.iter().sum::<f64>() / v.len() as f64)
    });
    e.register_fn("amax", |a: Array| -> RhaiResult<f64> {
        let v = floats(&Dynamic::from_array(a), "amax")?;
        Ok(v.into_iter().fold(f64::NAN, f64::max))
    });
    e.register_fn("amin", |a: Array| -> RhaiResult<f64> {
        let v = floats(&Dynamic::from_array(a), "amin")?;
        Ok(v.into_iter().fold(f64::NAN, f64::min))
    });
    e.register_fn("argmax", |a: Array| -> RhaiResult<i64> {
        let v = floats(&Dynamic::from_array(a), "argmax")?;
        Ok((0..v.len())
            .max_by(|&i, &j| v[i].total_cmp(&v[j]))
            .map_or(-1, |i| i as i64))
    });
    e.register_fn("now_seconds", || {
        // Monotonic seconds since the first call (for timing inside scripts).
        static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
    });
}

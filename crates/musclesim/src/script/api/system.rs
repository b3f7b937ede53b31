//! Building a system: components and their parameters, signals, connections, the coupling
//! algorithm and its step, tolerance and input order.

use std::sync::Arc;

use rhai::{Dynamic, Engine, Map};

use super::super::convert::{field_num, from_value, num, to_value};
use super::super::{lift, rt, Ctx, RhaiResult};
use super::{check_keys, FmuRef};
use crate::signal::Signal;
use crate::system::{Algorithm, Simulation, SystemSpec};

fn signal_from_map(kind: &str, m: &Map) -> RhaiResult<Signal> {
    Ok(match kind {
        "square" => Signal::Square {
            frequency: field_num(m, "frequency", None)?,
            duty: field_num(m, "duty", None)?,
            amplitude: field_num(m, "amplitude", Some(1.0))?,
            phase: field_num(m, "phase", Some(0.0))?,
        },
        "sine" => Signal::Sine {
            frequency: field_num(m, "frequency", None)?,
            amplitude: field_num(m, "amplitude", None)?,
            offset: field_num(m, "offset", Some(0.0))?,
            phase: field_num(m, "phase", Some(0.0))?,
        },
        _ => return rt(format!("unknown signal kind '{kind}'")),
    })
}

/// Register these functions with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
    e.register_fn("system", SystemSpec::default);
    e.register_fn(
        "add",
        |s: &mut SystemSpec, name: &str, f: FmuRef| -> RhaiResult<()> {
            lift(s.add_component(name, f.0)).map(|_| ())
        },
    );
    e.register_fn(
        "add",
        |s: &mut SystemSpec, name: &str, f: FmuRef, params: Map| -> RhaiResult<()> {
            lift(s.add_component(name, f.0))?;
            for (k, v) in &params {
                let path = format!("{name}.{k}");
                let val = to_value(v, &path)?;
                lift(s.set_parameter(&path, val))?;
            }
            Ok(())
        },
    );
    e.register_fn(
        "set",
        |s: &mut SystemSpec, path: &str, v: Dynamic| -> RhaiResult<()> {
            let val = to_value(&v, path)?;
            lift(s.set_parameter(path, val))
        },
    );
    e.register_fn(
        "square",
        |s: &mut SystemSpec, name: &str, m: Map| -> RhaiResult<()> {
            check_keys(&m, &["frequency", "duty", "amplitude", "phase"], "square")?;
            let sig = signal_from_map("square", &m)?;
            lift(s.add_signal(name, sig)).map(|_| ())
        },
    );
    e.register_fn(
        "sine",
        |s: &mut SystemSpec, name: &str, m: Map| -> RhaiResult<()> {
            check_keys(&m, &["frequency", "amplitude", "offset", "phase"], "sine")?;
            let sig = signal_from_map("sine", &m)?;
            lift(s.add_signal(name, sig)).map(|_| ())
        },
    );
    e.register_fn(
        "constant",
        |s: &mut SystemSpec, name: &str, v: Dynamic| -> RhaiResult<()> {
            let v = num(&v, "constant")?;
            lift(s.add_signal(name, Signal::Constant(v))).map(|_| ())
        },
    );
    let c = ctx.clone();
    e.register_fn(
        "table",
        move |s: &mut SystemSpec,
              name: &str,
              path: &str,
              tcol: &str,
              ycol: &str|
              -> RhaiResult<()> {
            let sig = lift(Signal::from_csv(&c.resolve_input(path), tcol, ycol))?;
            lift(s.add_signal(name, sig)).map(|_| ())
        },
    );
    e.register_fn(
        "update",
        |s: &mut SystemSpec, name: &str, m: Map| -> RhaiResult<()> {
            let i = lift(s.signal_index(name))?;
            let new = match s.signals[i].1.clone() {
                Signal::Square {
                    frequency,
                    duty,
                    amplitude,
                    phase,
                } => {
                    check_keys(&m, &["frequency", "duty", "amplitude", "phase"], "update")?;
                    Signal::Square {
                        frequency: field_num(&m, "frequency", Some(frequency))?,
                        duty: field_num(&m, "duty", Some(duty))?,
                        amplitude: field_num(&m, "amplitude", Some(amplitude))?,
                        phase: field_num(&m, "phase", Some(phase))?,
                    }
                }
                Signal::Sine {
                    frequency,
                    amplitude,
                    offset,
                    phase,
                } => {
                    check_keys(&m, &["frequency", "amplitude", "offset", "phase"], "update")?;
                    Signal::Sine {
                        frequency: field_num(&m, "frequency", Some(frequency))?,
                        amplitude: field_num(&m, "amplitude", Some(amplitude))?,
                        offset: field_num(&m, "offset", Some(offset))?,
                        phase: field_num(&m, "phase", Some(phase))?,
                    }
                }
                Signal::Constant(v) => {
                    check_keys(&m, &["value"], "update")?;
                    Signal::Constant(field_num(&m, "value", Some(v))?)
                }
                Signal::Table { .. } => {
                    return rt(format!("signal '{name}' is a table; replace it instead"))
                }
            };
            lift(s.replace_signal(name, new))
        },
    );
    e.register_fn(
        "connect",
        |s: &mut SystemSpec, from: &str, to: &str| -> RhaiResult<()> { lift(s.connect(from, to)) },
    );
    e.register_fn(
        "algorithm",
        |s: &mut SystemSpec, a: &str| -> RhaiResult<()> {
            s.algorithm = lift(a.parse::<Algorithm>())?;
            Ok(())
        },
    );
    e.register_fn("step", |s: &mut SystemSpec, h: Dynamic| -> RhaiResult<()> {
        let h = num(&h, "step")?;
        if !(h.is_finite() && h > 0.0) {
            return rt(format!("step must be > 0, got {h}"));
        }
        s.step = h;
        Ok(())
    });
    e.register_fn(
        "tolerance",
        |s: &mut SystemSpec, t: Dynamic| -> RhaiResult<()> {
            let t = num(&t, "tolerance")?;
            if t.is_nan() || t <= 0.0 {
                return rt(format!("tolerance must be > 0, got {t}"));
            }
            s.tolerance = t;
            Ok(())
        },
    );
    e.register_fn(
        "fmu_tolerance",
        |s: &mut SystemSpec, t: Dynamic| -> RhaiResult<()> {
            s.fmu_tolerance = Some(num(&t, "fmu_tolerance")?);
            Ok(())
        },
    );
    e.register_fn(
        "max_iterations",
        |s: &mut SystemSpec, n: i64| -> RhaiResult<()> {
            if n < 1 {
                return rt("max_iterations must be >= 1");
            }
            s.max_iterations = n as usize;
            Ok(())
        },
    );
    e.register_fn(
        "input_order",
        |s: &mut SystemSpec, n: i64| -> RhaiResult<()> {
            if !(0..=2).contains(&n) {
                return rt(format!("input_order must be 0, 1 or 2, got {n}"));
            }
            s.input_order = n as u32;
            Ok(())
        },
    );
    e.register_get("step", |s: &mut SystemSpec| s.step);
    e.register_get("algorithm", |s: &mut SystemSpec| s.algorithm.to_string());
    e.register_fn("to_string", |s: &mut SystemSpec| {
        format!(
            "System({} FMUs, {} signals, {} connections, {}, h = {})",
            s.components.len(),
            s.signals.len(),
            s.connections.len(),
            s.algorithm,
            s.step
        )
    });
    let c = ctx.clone();
    e.register_fn(
        "initial",
        move |s: &mut SystemSpec, path: &str| -> RhaiResult<Dynamic> {
            let mut spec = s.clone();
            spec.echo_log |= c.opts.verbose;
            let mut sim = lift(Simulation::new(&spec, &[]))?;
            let v = lift(sim.read_variable(path))?;
            Ok(from_value(v))
        },
    );
}

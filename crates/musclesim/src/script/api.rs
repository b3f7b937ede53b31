//! Registration of the scenario API with a Rhai engine.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use rayon::prelude::*;
use rhai::{Array, Dynamic, Engine, FnPtr, Map, NativeCallContext};

use super::convert::{
    field_bool, field_num, field_str, field_strings, field_usize, floats, from_value, num, strings,
    to_array, to_value,
};
use super::plot::{self, Figure, Series};
use super::table::Table;
use super::{lift, rt, Ctx, RhaiResult};
use crate::cycles::{run_steady, CycleResult, CycleSpec};
use crate::fmu::Fmu;
use crate::optimize::{brent, differential_evolution, DeOptions, Minimum};
use crate::signal::Signal;
use crate::system::{simulate, Algorithm, RunResult, Simulation, SystemSpec, Trace};
use musclestats::harmonic::Fourier3;

/// A loaded FMU as seen by scripts.
#[derive(Debug, Clone)]
pub struct FmuRef(pub Arc<Fmu>);

/// A steady-state result with the mass and period it was computed with.
#[derive(Debug, Clone)]
pub struct Cycle {
    r: CycleResult,
    mass: f64,
}

/// Build an engine with the whole API; every worker thread builds its own.
pub(crate) fn engine(ctx: &Arc<Ctx>) -> Engine {
    let mut e = Engine::new();
    e.set_max_operations(ctx.opts.max_operations);
    e.set_max_call_levels(64);
    e.set_max_expr_depths(128, 64);
    e.set_max_string_size(16 << 20);
    e.set_max_array_size(10_000_000);
    e.set_max_map_size(100_000);
    e.disable_symbol("eval");

    e.register_type_with_name::<FmuRef>("Fmu")
        .register_type_with_name::<SystemSpec>("System")
        .register_type_with_name::<RunResult>("Run")
        .register_type_with_name::<Cycle>("Cycle")
        .register_type_with_name::<Table>("Table")
        .register_type_with_name::<Fourier3>("HarmonicFit");

    register_misc(&mut e, ctx);
    register_fmu(&mut e, ctx);
    register_system(&mut e, ctx);
    register_runs(&mut e, ctx);
    register_parallel(&mut e, ctx);
    register_output(&mut e, ctx);
    super::extra_scenb::register(&mut e, ctx);
    super::extra_scena::register(&mut e, ctx);
    e
}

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

fn register_misc(e: &mut Engine, ctx: &Arc<Ctx>) {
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

fn register_fmu(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c = ctx.clone();
    e.register_fn("fmu", move |path: &str| -> RhaiResult<FmuRef> {
        // `--set fmi=3` loads the FMI 3.0 build of every FMU (dist/fmi3/<name>.fmu).
        if let Ok(mut read) = c.params_read.lock() {
            read.insert("fmi".to_owned());
        }
        let fmi = c.opts.params.get("fmi").map_or(Ok(2), |v| {
            v.trim().parse::<u32>().map_err(|_| {
                crate::error::Error::Config(format!("fmi = {v}: the FMI version must be 2 or 3"))
            })
        });
        let full = lift(fmi.and_then(|v| crate::fmu::versioned_path(&c.resolve_input(path), v)))?;
        if let Ok(cache) = c.fmus.lock() {
            if let Some((_, f)) = cache.iter().find(|(p, _)| *p == full) {
                return Ok(FmuRef(f.clone()));
            }
        }
        let f = lift(Fmu::load(&full))?;
        if let Ok(mut cache) = c.fmus.lock() {
            cache.push((full, f.clone()));
        }
        Ok(FmuRef(f))
    });
    e.register_fn("info", |f: &mut FmuRef| f.0.summary());
    e.register_get("name", |f: &mut FmuRef| f.0.name.clone());
    e.register_get("model_name", |f: &mut FmuRef| f.0.md.model_name.clone());
    e.register_fn("variables", |f: &mut FmuRef| -> Array {
        f.0.md
            .variables
            .iter()
            .map(|v| Dynamic::from(v.name.clone()))
            .collect()
    });
    e.register_fn("has", |f: &mut FmuRef, name: &str| {
        f.0.md.variables.iter().any(|v| v.name == name)
    });
    e.register_fn("to_string", |f: &mut FmuRef| format!("Fmu({})", f.0.name));
}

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

fn check_keys(m: &Map, allowed: &[&str], what: &str) -> RhaiResult<()> {
    for k in m.keys() {
        if !allowed.contains(&k.as_str()) {
            let hint = crate::suggest::closest(k, allowed.iter().copied())
                .map(|s| format!("; did you mean '{s}'?"))
                .unwrap_or_default();
            return rt(format!(
                "{what}: unknown option '{k}'{hint} (options: {})",
                allowed.join(", ")
            ));
        }
    }
    Ok(())
}

fn register_system(e: &mut Engine, ctx: &Arc<Ctx>) {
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
    e.register_fn(
        "muscle_oscillator",
        |mtu: FmuRef, osc: FmuRef, m: Map| -> RhaiResult<SystemSpec> {
            check_keys(
                &m,
                &[
                    "preset",
                    "n_masses",
                    "scale",
                    "frequency",
                    "duty",
                    "amplitude",
                    "phase",
                    "initial_length",
                    "muscle",
                ],
                "muscle_oscillator",
            )?;
            let d = crate::loops::MuscleOscillator::chapter3_control(0, 1.0);
            let n = field_usize(&m, "n_masses", 0)?;
            let mut muscle_params = Vec::new();
            if let Some(extra) = m.get("muscle") {
                let Some(extra) = extra.clone().try_cast::<Map>() else {
                    return rt("muscle_oscillator: 'muscle' must be a map of muscle parameters");
                };
                for (k, v) in &extra {
                    muscle_params.push((k.to_string(), to_value(v, k)?));
                }
            }
            let spec = crate::loops::MuscleOscillator {
                preset: field_str(&m, "preset")?.unwrap_or(d.preset),
                n_masses: i32::try_from(n).or_else(|_| rt("n_masses is too large"))?,
                scale: field_num(&m, "scale", Some(d.scale))?,
                frequency: field_num(&m, "frequency", Some(d.frequency))?,
                duty: field_num(&m, "duty", Some(d.duty))?,
                amplitude: field_num(&m, "amplitude", Some(d.amplitude))?,
                phase: field_num(&m, "phase", Some(d.phase))?,
                initial_length: field_num(&m, "initial_length", Some(d.initial_length))?,
                muscle_params,
            };
            lift(spec.build(&mtu.0, &osc.0))
        },
    );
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

/// Write a partial trace, then either return (keep_going) or raise the FMU's error.
fn failed(ctx: &Ctx, error: &str, trace: &Trace, keep_going: bool) -> RhaiResult<()> {
    let n = ctx.partial.fetch_add(1, Ordering::SeqCst) + 1;
    let name = format!("partial-{n}.csv");
    let path = ctx.resolve_output(&name).or_else(rt)?;
    let mut text = format!("# PARTIAL RESULT: the run stopped early: {error}\n");
    text.push_str(&trace_csv(trace));
    std::fs::write(&path, text).or_else(|e| rt(format!("{}: {e}", path.display())))?;
    if keep_going {
        return Ok(());
    }
    let span = match (trace.columns[0].first(), trace.columns[0].last()) {
        (Some(a), Some(b)) => format!("{} samples, t = {a} .. {b}", trace.len()),
        _ => "no samples".into(),
    };
    rt(format!(
        "simulation failed {error}; partial results ({span}) kept in {}",
        path.display()
    ))
}

fn trace_csv(t: &Trace) -> String {
    let mut s = t.names.join(",");
    s.push('\n');
    for i in 0..t.len() {
        let row: Vec<String> = t.columns.iter().map(|c| format!("{}", c[i])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

fn default_period(s: &SystemSpec) -> Option<f64> {
    s.signals
        .iter()
        .find_map(|(_, sig)| sig.frequency())
        .map(|f| 1.0 / f)
}

fn cycle_spec(s: &mut SystemSpec, m: &Map, ctx: &Ctx) -> RhaiResult<(CycleSpec, bool)> {
    check_keys(
        m,
        &[
            "force",
            "length",
            "work",
            "mass",
            "period",
            "energies",
            "record",
            "min_cycles",
            "max_cycles",
            "rtol",
            "keep_going",
        ],
        "steady",
    )?;
    let force = field_str(m, "force")?
        .ok_or("steady: the option 'force' (e.g. \"mtu.force\") is required")?;
    let length = field_str(m, "length")?
        .ok_or("steady: the option 'length' (e.g. \"osc.position\") is required")?;
    let period = match m.get("period") {
        Some(d) => num(d, "period")?,
        None => {
            default_period(s).ok_or("steady: no periodic signal in the system; give 'period'")?
        }
    };
    let mass = match m.get("mass") {
        None => return rt("steady: the option 'mass' (muscle mass in kg, or a variable such as \"mtu.muscle_mass\") is required"),
        Some(d) if d.is_string() => {
            let path = d.clone().into_string().unwrap_or_default();
            let mut spec = s.clone();
            spec.echo_log |= ctx.opts.verbose;
            let mut sim = lift(Simulation::new(&spec, &[]))?;
            match lift(sim.read_variable(&path))? {
                crate::fmu::Value::Real(x) => x,
                v => return rt(format!("steady: mass '{path}' is not a Real ({v:?})")),
            }
        }
        Some(d) => num(d, "mass")?,
    };
    let mut c = CycleSpec::new(period, &force, &length, mass);
    c.work = field_str(m, "work")?;
    c.energies = field_strings(m, "energies")?;
    c.extra = field_strings(m, "record")?;
    c.min_cycles = field_usize(m, "min_cycles", c.min_cycles)?;
    c.max_cycles = field_usize(m, "max_cycles", c.max_cycles)?;
    c.rtol = field_num(m, "rtol", Some(c.rtol))?;
    Ok((c, field_bool(m, "keep_going", false)?))
}

fn register_runs(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c = ctx.clone();
    let sim_fn = move |s: &mut SystemSpec,
                       t_end: Dynamic,
                       record: Vec<String>,
                       keep: bool|
          -> RhaiResult<RunResult> {
        let t_end = num(&t_end, "end time")?;
        let record = if record.is_empty() {
            let mut r = Vec::new();
            for conn in &s.connections {
                let name = match &conn.from {
                    crate::system::Endpoint::Var { comp, var } => {
                        format!("{}.{}", s.components[*comp].name, var.name)
                    }
                    crate::system::Endpoint::Signal(i) => s.signals[*i].0.clone(),
                    crate::system::Endpoint::Time => continue,
                };
                if !r.contains(&name) {
                    r.push(name);
                }
            }
            r
        } else {
            record
        };
        let mut spec = s.clone();
        spec.echo_log |= c.opts.verbose;
        let res = lift(simulate(&spec, t_end, &record))?;
        if !res.ok {
            failed(&c, res.error.as_deref().unwrap_or("?"), &res.trace, keep)?;
        }
        Ok(res)
    };
    let f = sim_fn.clone();
    e.register_fn("simulate", move |s: &mut SystemSpec, t_end: Dynamic| {
        f(s, t_end, Vec::new(), false)
    });
    let f = sim_fn.clone();
    e.register_fn(
        "simulate",
        move |s: &mut SystemSpec, t_end: Dynamic, record: Dynamic| -> RhaiResult<RunResult> {
            f(s, t_end, strings(&record, "record")?, false)
        },
    );
    let f = sim_fn;
    e.register_fn(
        "simulate",
        move |s: &mut SystemSpec,
              t_end: Dynamic,
              record: Dynamic,
              opts: Map|
              -> RhaiResult<RunResult> {
            check_keys(&opts, &["keep_going"], "simulate")?;
            f(
                s,
                t_end,
                strings(&record, "record")?,
                field_bool(&opts, "keep_going", false)?,
            )
        },
    );
    let c = ctx.clone();
    e.register_fn(
        "steady",
        move |s: &mut SystemSpec, m: Map| -> RhaiResult<Cycle> {
            let (cyc, keep) = cycle_spec(s, &m, &c)?;
            let mut spec = s.clone();
            spec.echo_log |= c.opts.verbose;
            let r = lift(run_steady(&spec, &cyc))?;
            if !r.ok {
                failed(&c, r.error.as_deref().unwrap_or("?"), &r.trace, keep)?;
            }
            Ok(Cycle { r, mass: cyc.mass })
        },
    );

    // Run results.
    e.register_get("ok", |r: &mut RunResult| r.ok);
    e.register_get("error", |r: &mut RunResult| {
        r.error.clone().unwrap_or_default()
    });
    e.register_get("names", |r: &mut RunResult| -> Array {
        r.trace
            .names
            .iter()
            .map(|n| Dynamic::from(n.clone()))
            .collect()
    });
    e.register_get("time", |r: &mut RunResult| to_array(&r.trace.columns[0]));
    e.register_get("samples", |r: &mut RunResult| r.trace.len() as i64);
    e.register_fn(
        "get",
        |r: &mut RunResult, name: &str| -> RhaiResult<Array> {
            Ok(to_array(lift(r.trace.column(name))?))
        },
    );
    e.register_fn("last", |r: &mut RunResult, name: &str| -> RhaiResult<f64> {
        Ok(lift(r.trace.column(name))?
            .last()
            .copied()
            .unwrap_or(f64::NAN))
    });
    e.register_get("stats", |r: &mut RunResult| stats_map(&r.stats, r.wall));

    // Cycle results.
    e.register_get("ok", |c: &mut Cycle| c.r.ok);
    e.register_get("error", |c: &mut Cycle| {
        c.r.error.clone().unwrap_or_default()
    });
    e.register_get("steady", |c: &mut Cycle| c.r.steady);
    e.register_get("cycles", |c: &mut Cycle| c.r.cycles as i64);
    e.register_get("work", |c: &mut Cycle| c.r.work);
    e.register_get("w_star", |c: &mut Cycle| c.r.w_star);
    e.register_get("p_star", |c: &mut Cycle| c.r.p_star);
    e.register_get("mass", |c: &mut Cycle| c.mass);
    e.register_get("peak_force", |c: &mut Cycle| c.r.peak_force);
    e.register_get("peak_power", |c: &mut Cycle| c.r.peak_power);
    e.register_get("length_min", |c: &mut Cycle| c.r.length_range.0);
    e.register_get("length_max", |c: &mut Cycle| c.r.length_range.1);
    e.register_get("work_history", |c: &mut Cycle| to_array(&c.r.work_history));
    e.register_get("time", |c: &mut Cycle| to_array(&c.r.trace.columns[0]));
    e.register_get("names", |c: &mut Cycle| -> Array {
        c.r.trace
            .names
            .iter()
            .map(|n| Dynamic::from(n.clone()))
            .collect()
    });
    e.register_fn("get", |c: &mut Cycle, name: &str| -> RhaiResult<Array> {
        Ok(to_array(lift(c.r.trace.column(name))?))
    });
    e.register_fn("delta", |c: &mut Cycle, name: &str| -> RhaiResult<f64> {
        cycle_delta(c, name)
    });
    e.register_fn("e_star", |c: &mut Cycle, name: &str| -> RhaiResult<f64> {
        Ok(cycle_delta(c, name)? / c.mass)
    });
    e.register_fn("eta", |c: &mut Cycle, name: &str| -> RhaiResult<f64> {
        Ok(c.r.work / cycle_delta(c, name)?)
    });
    e.register_get("stats", |c: &mut Cycle| stats_map(&c.r.stats, c.r.wall));
    e.register_fn("to_string", |c: &mut Cycle| {
        format!(
            "Cycle(P* = {:.4} W/kg, W* = {:.4} J/kg, {} cycles{})",
            c.r.p_star,
            c.r.w_star,
            c.r.cycles,
            if c.r.steady { "" } else { ", NOT steady" }
        )
    });
}

fn cycle_delta(c: &Cycle, name: &str) -> RhaiResult<f64> {
    if let Some((_, d)) = c.r.deltas.iter().find(|(n, _)| n == name) {
        return Ok(*d);
    }
    let col = lift(c.r.trace.column(name))?;
    match (col.first(), col.last()) {
        (Some(a), Some(b)) => Ok(b - a),
        _ => rt(format!("'{name}' has no samples")),
    }
}

fn stats_map(s: &crate::system::Stats, wall: std::time::Duration) -> Map {
    let mut m = Map::new();
    m.insert(
        "macro_steps".into(),
        Dynamic::from_int(s.macro_steps as i64),
    );
    m.insert("do_steps".into(), Dynamic::from_int(s.do_steps as i64));
    m.insert(
        "do_step_seconds".into(),
        Dynamic::from_float(s.do_step_time.as_secs_f64()),
    );
    m.insert(
        "wall_seconds".into(),
        Dynamic::from_float(wall.as_secs_f64()),
    );
    m.insert(
        "repetitions".into(),
        Dynamic::from_int(s.repetitions as i64),
    );
    m.insert(
        "unconverged_steps".into(),
        Dynamic::from_int(s.unconverged_steps as i64),
    );
    m.insert("max_residual".into(), Dynamic::from_float(s.max_residual));
    m
}

/// Call `f` on every item in parallel (order kept), each worker with its own engine; in a
/// batch pass, the items are tasks of the store (`site` is the call's position).
fn par_call(
    ctx: &Arc<Ctx>,
    site: rhai::Position,
    f: &FnPtr,
    items: Vec<Dynamic>,
) -> RhaiResult<Vec<Dynamic>> {
    if let Some(b) = ctx.opts.batch.as_ref() {
        if !b.in_task() {
            return super::tasks::batch_call(ctx, b, site, f, items);
        }
    }
    let Some(ast) = ctx.ast.get().cloned() else {
        return rt("par_map is not available here");
    };
    let bar = progress(ctx, items.len());
    let out: Vec<RhaiResult<Dynamic>> = ctx.pool.install(|| {
        items
            .into_par_iter()
            .map_init(
                || engine(ctx),
                |eng, item| {
                    let r = f.call::<Dynamic>(eng, &ast, (item,));
                    if let Some(b) = &bar {
                        b.inc(1);
                    }
                    r
                },
            )
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    out.into_iter().collect()
}

fn progress(ctx: &Ctx, n: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !ctx.opts.progress || n < 2 || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(n as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} (eta {eta})",
    ) {
        b.set_style(style);
    }
    Some(b)
}

fn minimum_map(m: &Minimum, negate: bool, scalar: bool) -> Map {
    let mut out = Map::new();
    if scalar {
        out.insert("x".into(), Dynamic::from_float(m.x[0]));
    } else {
        out.insert("x".into(), Dynamic::from_array(to_array(&m.x)));
    }
    out.insert(
        "f".into(),
        Dynamic::from_float(if negate { -m.f } else { m.f }),
    );
    out.insert(
        "evaluations".into(),
        Dynamic::from_int(m.evaluations as i64),
    );
    out.insert("iterations".into(), Dynamic::from_int(m.iterations as i64));
    out.insert("converged".into(), Dynamic::from_bool(m.converged));
    out
}

fn register_parallel(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c = ctx.clone();
    e.register_fn(
        "par_map",
        move |nc: NativeCallContext, a: Array, f: FnPtr| -> RhaiResult<Array> {
            par_call(&c, nc.call_position(), &f, a)
        },
    );

    // Brent's bounded 1-D search.
    let scalar = |negate: bool| {
        move |nc: NativeCallContext,
              f: FnPtr,
              lo: Dynamic,
              hi: Dynamic,
              opts: Map|
              -> RhaiResult<Map> {
            check_keys(&opts, &["xtol", "max_iterations"], "minimize/maximize")?;
            let (lo, hi) = (num(&lo, "lower bound")?, num(&hi, "upper bound")?);
            let xtol = field_num(&opts, "xtol", Some(1e-4 * (hi - lo).abs()))?;
            let max_iter = field_usize(&opts, "max_iterations", 100)?;
            let mut script_err = None;
            let r = brent(
                |x| {
                    let v = f
                        .call_within_context::<Dynamic>(&nc, (Dynamic::from_float(x),))
                        .map_err(|e| {
                            script_err = Some(e);
                            crate::Error::Config("objective failed".into())
                        })?;
                    let v = num(&v, "objective value")
                        .map_err(|e| crate::Error::Config(e.to_string()))?;
                    Ok(if negate { -v } else { v })
                },
                lo,
                hi,
                xtol,
                max_iter,
            );
            if let Some(e) = script_err {
                return Err(e);
            }
            let m = lift(r)?;
            Ok(minimum_map(&m, negate, true))
        }
    };
    let fmin = scalar(false);
    e.register_fn("minimize", fmin);
    let fmax = scalar(true);
    e.register_fn("maximize", fmax);
    let fmin = scalar(false);
    e.register_fn(
        "minimize",
        move |nc: NativeCallContext, f: FnPtr, lo: Dynamic, hi: Dynamic| {
            fmin(nc, f, lo, hi, Map::new())
        },
    );
    let fmax = scalar(true);
    e.register_fn(
        "maximize",
        move |nc: NativeCallContext, f: FnPtr, lo: Dynamic, hi: Dynamic| {
            fmax(nc, f, lo, hi, Map::new())
        },
    );

    // Differential evolution, each generation evaluated in parallel.
    let c = ctx.clone();
    e.register_fn(
        "optimize_de",
        move |nc: NativeCallContext, f: FnPtr, bounds: Array, opts: Map| -> RhaiResult<Map> {
            let site = nc.call_position();
            check_keys(
                &opts,
                &[
                    "population",
                    "generations",
                    "weight",
                    "crossover",
                    "ftol",
                    "seed",
                    "maximize",
                ],
                "optimize_de",
            )?;
            let mut b = Vec::new();
            for (i, d) in bounds.iter().enumerate() {
                let v = floats(d, "bounds")?;
                if v.len() != 2 {
                    return rt(format!("bound {i} must be [lo, hi]"));
                }
                b.push((v[0], v[1]));
            }
            let mut o = DeOptions::new(b.len());
            o.population = field_usize(&opts, "population", o.population)?;
            o.generations = field_usize(&opts, "generations", o.generations)?;
            o.weight = field_num(&opts, "weight", Some(o.weight))?;
            o.crossover = field_num(&opts, "crossover", Some(o.crossover))?;
            o.ftol = field_num(&opts, "ftol", Some(o.ftol))?;
            o.seed = field_usize(&opts, "seed", 1)? as u64;
            let negate = field_bool(&opts, "maximize", false)?;
            let mut script_err = None;
            let r = differential_evolution(&b, &o, |pop| {
                let items: Vec<Dynamic> = pop
                    .iter()
                    .map(|x| Dynamic::from_array(to_array(x)))
                    .collect();
                let vals = par_call(&c, site, &f, items).map_err(|e| {
                    script_err = Some(e);
                    crate::Error::Config("objective failed".into())
                })?;
                vals.iter()
                    .map(|v| {
                        num(v, "objective value")
                            .map(|x| if negate { -x } else { x })
                            .map_err(|e| crate::Error::Config(e.to_string()))
                    })
                    .collect()
            });
            if let Some(e) = script_err {
                return Err(e);
            }
            let m = lift(r)?;
            Ok(minimum_map(&m, negate, false))
        },
    );
}

fn register_output(e: &mut Engine, ctx: &Arc<Ctx>) {
    e.register_fn("table", |cols: Dynamic| -> RhaiResult<Table> {
        Ok(Table::new(strings(&cols, "table columns")?))
    });
    e.register_fn("add", |t: &mut Table, row: Array| -> RhaiResult<()> {
        t.push(&row).or_else(rt)
    });
    e.register_fn("markdown", |t: &mut Table| t.markdown());
    e.register_get("rows", |t: &mut Table| t.rows.len() as i64);

    let c = ctx.clone();
    e.register_fn("write_csv", move |path: &str, t: Table| -> RhaiResult<()> {
        let p = c.resolve_output(path).or_else(rt)?;
        let mut w = lift(csv::Writer::from_path(&p).map_err(crate::Error::from))?;
        lift(w.write_record(&t.columns).map_err(crate::Error::from))?;
        for r in &t.rows {
            lift(w.write_record(r).map_err(crate::Error::from))?;
        }
        lift(w.flush().map_err(|e| crate::Error::io(&p, e)))
    });
    let c = ctx.clone();
    e.register_fn(
        "write_csv",
        move |path: &str, r: RunResult| -> RhaiResult<()> {
            write_trace(&c, path, &r.trace, r.error.as_deref())
        },
    );
    let c = ctx.clone();
    e.register_fn("write_csv", move |path: &str, r: Cycle| -> RhaiResult<()> {
        write_trace(&c, path, &r.r.trace, r.r.error.as_deref())
    });
    let c = ctx.clone();
    e.register_fn(
        "write_text",
        move |path: &str, text: &str| -> RhaiResult<()> {
            let p = c.resolve_output(path).or_else(rt)?;
            std::fs::write(&p, text).or_else(|e| rt(format!("{}: {e}", p.display())))
        },
    );
    let c = ctx.clone();
    e.register_fn("read_csv", move |path: &str| -> RhaiResult<Array> {
        let p = c.resolve_input(path);
        let mut rdr = lift(csv::Reader::from_path(&p).map_err(crate::Error::from))?;
        let headers = lift(rdr.headers().map_err(crate::Error::from))?.clone();
        let mut out = Array::new();
        for rec in rdr.records() {
            let rec = lift(rec.map_err(crate::Error::from))?;
            let mut m = Map::new();
            for (h, v) in headers.iter().zip(rec.iter()) {
                let v = v.trim();
                let d = v
                    .parse::<f64>()
                    .map(Dynamic::from_float)
                    .unwrap_or_else(|_| Dynamic::from(v.to_owned()));
                m.insert(h.trim().into(), d);
            }
            out.push(Dynamic::from_map(m));
        }
        Ok(out)
    });
    let c = ctx.clone();
    e.register_fn("plot", move |path: &str, m: Map| -> RhaiResult<()> {
        check_keys(&m, &["title", "x_label", "y_label", "series"], "plot")?;
        let mut fig = Figure {
            title: field_str(&m, "title")?.unwrap_or_default(),
            x_label: field_str(&m, "x_label")?.unwrap_or_default(),
            y_label: field_str(&m, "y_label")?.unwrap_or_default(),
            series: Vec::new(),
        };
        let Some(series) = m.get("series").and_then(|s| s.clone().try_cast::<Array>()) else {
            return rt("plot: 'series' must be an array of #{ name, x, y } maps");
        };
        for s in series {
            let Some(sm) = s.try_cast::<Map>() else {
                return rt("plot: each series must be a map #{ name, x, y }");
            };
            check_keys(&sm, &["name", "x", "y", "points"], "plot series")?;
            fig.series.push(Series {
                name: field_str(&sm, "name")?.unwrap_or_default(),
                x: floats(sm.get("x").unwrap_or(&Dynamic::UNIT), "series x")?,
                y: floats(sm.get("y").unwrap_or(&Dynamic::UNIT), "series y")?,
                points: field_bool(&sm, "points", false)?,
            });
        }
        let p = c.resolve_output(path).or_else(rt)?;
        lift(plot::draw(&p, &fig))
    });
}

fn write_trace(ctx: &Ctx, path: &str, t: &Trace, error: Option<&str>) -> RhaiResult<()> {
    let p = ctx.resolve_output(path).or_else(rt)?;
    let mut text = String::new();
    if let Some(e) = error {
        text.push_str(&format!("# PARTIAL RESULT: the run stopped early: {e}\n"));
    }
    text.push_str(&trace_csv(t));
    std::fs::write(&p, text).or_else(|e| rt(format!("{}: {e}", p.display())))
}

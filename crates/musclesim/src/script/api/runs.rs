//! Running a system (`simulate`, `steady`) and reading its results (`Run`, `Cycle`).

use std::sync::atomic::Ordering;
use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map};

use super::super::convert::{
    field_bool, field_num, field_str, field_strings, field_usize, num, strings, to_array,
};
use super::super::{lift, rt, Ctx, RhaiResult};
use super::{check_keys, Cycle};
use crate::cycles::{run_steady, CycleSpec};
use crate::system::{simulate, RunResult, Simulation, SystemSpec, Trace};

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

pub(super) fn trace_csv(t: &Trace) -> String {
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

/// Register these functions with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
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

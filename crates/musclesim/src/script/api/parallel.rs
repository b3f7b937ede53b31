//! `par_map` (each worker with its own engine; tasks of the store in a batch pass) and the
//! optimisers (Brent's bounded search, differential evolution).

use std::sync::Arc;

use rayon::prelude::*;
use rhai::{Array, Dynamic, Engine, FnPtr, Map, NativeCallContext};

use super::super::convert::{field_bool, field_num, field_usize, floats, num, to_array};
use super::super::{lift, rt, Ctx, RhaiResult};
use super::check_keys;
use crate::optimize::{brent, differential_evolution, DeOptions, Minimum};

/// Call `f` on every item in parallel (order kept), each worker with its own engine; in a
/// batch pass, the items are tasks of the store (`site` is the call's position).
pub(crate) fn par_call(
    ctx: &Arc<Ctx>,
    site: rhai::Position,
    f: &FnPtr,
    items: Vec<Dynamic>,
) -> RhaiResult<Vec<Dynamic>> {
    if let Some(b) = ctx.opts.batch.as_ref() {
        if !b.in_task() {
            return super::super::tasks::batch_call(ctx, b, site, f, items);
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
                || super::engine(ctx),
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

/// Register these functions with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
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

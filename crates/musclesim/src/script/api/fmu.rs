//! Loading FMUs (`fmu(path)`, cached per run) and looking at their variables.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine};

use super::super::{lift, Ctx, RhaiResult};
use super::FmuRef;
use crate::fmu::Fmu;

/// Register these functions with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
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

//! Registration of the scenario API with a Rhai engine.

mod fmu;
mod general;
mod output;
mod parallel;
mod runs;
mod system;

use std::sync::Arc;

use rhai::{Engine, Map};

use super::table::Table;
use super::{rt, Ctx, RhaiResult};
use crate::cycles::CycleResult;
use crate::fmu::Fmu;
use crate::system::{RunResult, SystemSpec};
use musclestats::harmonic::Fourier3;

/// A loaded FMU as seen by scripts.
#[derive(Debug, Clone)]
pub struct FmuRef(pub Arc<Fmu>);

/// A steady-state result with the mass and period it was computed with.
#[derive(Debug, Clone)]
pub struct Cycle {
    pub(crate) r: CycleResult,
    pub(crate) mass: f64,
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

    general::register(&mut e, ctx);
    fmu::register(&mut e, ctx);
    system::register(&mut e, ctx);
    runs::register(&mut e, ctx);
    parallel::register(&mut e, ctx);
    output::register(&mut e, ctx);
    super::report::register(&mut e, ctx);
    crate::thesis::register(&mut e, ctx);
    e
}

/// An error naming the first key of `m` not in `allowed` (with the closest allowed one).
pub(crate) fn check_keys(m: &Map, allowed: &[&str], what: &str) -> RhaiResult<()> {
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

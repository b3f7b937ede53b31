//! What the master knows of the thesis: its reported values and verdict rules
//! (`data/thesis.toml`, [`values`]), the muscle + oscillator loop of its experiments
//! ([`oscillator_loop`]) and the Chapter 4 statistics. [`register`] adds them to a scenario
//! engine:
//!
//! - `thesis(key)`: the value the thesis reports (`thesis("table_2_3.duty")`);
//!   `thesis_source(key)`: the table, figure or section it comes from.
//! - `verdict(thesis, ours, rule)`: whether `ours` matches `thesis` under a rule of
//!   `data/thesis.toml` (`"reduction"`, `"value"`, ...) or an inline map with the same keys
//!   (`#{ abs_tolerance: 0.05 }`).
//! - `muscle_oscillator(mtu, osc, #{..})`: the loop of Chapters 2, 3 and 6 (defaults: the
//!   Chapter 3 control condition).
//! - `ch4_statistics(path)`, `ch4_pairwise(path)`: the section 4.2.4 statistics
//!   (`musclestats::chapter4`).

mod chapter4;
pub mod oscillator_loop;
pub mod values;

use std::sync::{Arc, OnceLock};

use rhai::{Dynamic, Engine, Map};

use crate::script::convert::{field_num, field_str, field_usize, num, to_value};
use crate::script::{check_keys, lift, rt, Ctx, FmuRef, RhaiResult};
use crate::system::SystemSpec;
pub use oscillator_loop::MuscleOscillator;
pub use values::{Reported, Rule, ThesisData};

/// Where the thesis's values live, relative to the base directory.
pub const THESIS_FILE: &str = "data/thesis.toml";

/// The thesis data of this run (read once per engine).
fn data(cell: &Cell) -> RhaiResult<Arc<ThesisData>> {
    match cell.1.get_or_init(|| {
        let path = cell.0.resolve_input(THESIS_FILE);
        ThesisData::load(&path)
            .map(Arc::new)
            .map_err(|e| format!("{e} (the thesis's reported values: thesis(), verdict() and muscle_oscillator read them)"))
    }) {
        Ok(d) => Ok(d.clone()),
        Err(e) => rt(e.clone()),
    }
}

type Cell = Arc<(Arc<Ctx>, OnceLock<Result<Arc<ThesisData>, String>>)>;

fn rule_from(data: &ThesisData, rule: &Dynamic) -> RhaiResult<Rule> {
    if rule.is_string() {
        let name = rule.clone().into_string().unwrap_or_default();
        return data.rule(&name).cloned().or_else(rt);
    }
    let Some(m) = rule.clone().try_cast::<Map>() else {
        return rt("verdict: the rule must be a rule name of data/thesis.toml or a map #{ same_sign, abs_tolerance, rel_tolerance }");
    };
    check_keys(
        &m,
        &["same_sign", "abs_tolerance", "rel_tolerance"],
        "verdict rule",
    )?;
    let opt = |k: &str| -> RhaiResult<Option<f64>> { m.get(k).map(|d| num(d, k)).transpose() };
    Ok(Rule {
        same_sign: m
            .get("same_sign")
            .map(|d| {
                d.as_bool()
                    .or_else(|_| rt("same_sign must be true or false"))
            })
            .transpose()?
            .unwrap_or(false),
        abs_tolerance: opt("abs_tolerance")?,
        rel_tolerance: opt("rel_tolerance")?,
        ..Rule::default()
    })
}

/// Register the thesis functions with `e`.
pub(crate) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c: Cell = Arc::new((ctx.clone(), OnceLock::new()));
    let cc = c.clone();
    e.register_fn("thesis", move |key: &str| -> RhaiResult<f64> {
        let d = data(&cc)?;
        d.get(key).map(|r| r.value).or_else(rt)
    });
    let cc = c.clone();
    e.register_fn("thesis_source", move |key: &str| -> RhaiResult<String> {
        let d = data(&cc)?;
        d.get(key).map(|r| r.source.clone()).or_else(rt)
    });
    let cc = c.clone();
    e.register_fn(
        "verdict",
        move |thesis: Dynamic, ours: Dynamic, rule: Dynamic| -> RhaiResult<bool> {
            let (t, o) = (num(&thesis, "verdict thesis")?, num(&ours, "verdict ours")?);
            let d = data(&cc)?;
            Ok(rule_from(&d, &rule)?.matches(t, o))
        },
    );
    register_loop(e, &c);
    chapter4::register(e, ctx);
}

fn register_loop(e: &mut Engine, c: &Cell) {
    let c = c.clone();
    e.register_fn(
        "muscle_oscillator",
        move |mtu: FmuRef, osc: FmuRef, m: Map| -> RhaiResult<SystemSpec> {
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
            let data = data(&c)?;
            let d = lift(MuscleOscillator::chapter3_control(&data, 0, 1.0))?;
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
            let spec = MuscleOscillator {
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
}

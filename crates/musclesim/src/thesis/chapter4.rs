//! The Chapter 4 statistics for `scenarios/ch4.rhai`.
//!
//! - `ch4_statistics(path)`: the section 4.2.4 statistics of the thesis re-derived from the
//!   in situ work-loop data (Table 4.2, `data/insitu_work_loops.csv`) by
//!   `musclestats::chapter4::analyse` (random-intercept linear mixed model by exact profile
//!   maximum likelihood, Wald chi-square main effects, Holm-adjusted Wald z pairwise tests).
//!   Returns an array of maps `#{ model, quantity, source, thesis, decimals, ours, matches }`,
//!   one per number the thesis (or the spec) reports, in the order `musclestats` lists them.
//! - `ch4_pairwise(path)`: every Holm-adjusted pairwise comparison of the four models, as maps
//!   `#{ model, term, a, b, percent, percent_se, p_holm }` (`percent` is the change of the
//!   fitted mean from level `a` to level `b`, in % of the mean at `a`).

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map};

use crate::script::{rt, Ctx, RhaiResult};

fn load(ctx: &Ctx, path: &str) -> RhaiResult<musclestats::chapter4::Chapter4Report> {
    let full = ctx.resolve_input(path);
    let records =
        musclestats::data::load_csv(&full).or_else(|e| rt(format!("{}: {e}", full.display())))?;
    musclestats::chapter4::analyse(&records).or_else(|e| rt(format!("chapter 4 statistics: {e}")))
}

/// Register `ch4_statistics` and `ch4_pairwise` with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
    let c = ctx.clone();
    e.register_fn("ch4_statistics", move |path: &str| -> RhaiResult<Array> {
        let report = load(&c, path)?;
        Ok(report
            .comparison
            .iter()
            .map(|r| {
                let mut m = Map::new();
                m.insert("model".into(), Dynamic::from(r.model.clone()));
                m.insert("quantity".into(), Dynamic::from(r.quantity.clone()));
                m.insert("source".into(), Dynamic::from(r.source.clone()));
                m.insert("thesis".into(), Dynamic::from_float(r.thesis));
                m.insert("decimals".into(), Dynamic::from_int(i64::from(r.decimals)));
                m.insert("ours".into(), Dynamic::from_float(r.ours));
                m.insert("matches".into(), Dynamic::from_bool(r.matches));
                Dynamic::from_map(m)
            })
            .collect())
    });
    let c = ctx.clone();
    e.register_fn("ch4_pairwise", move |path: &str| -> RhaiResult<Array> {
        let report = load(&c, path)?;
        let mut out = Array::new();
        for model in &report.models {
            for p in &model.pairwise {
                let mut m = Map::new();
                m.insert("model".into(), Dynamic::from(model.key.clone()));
                m.insert("term".into(), Dynamic::from(p.comparison.term.clone()));
                m.insert("a".into(), Dynamic::from(p.comparison.level_a.clone()));
                m.insert("b".into(), Dynamic::from(p.comparison.level_b.clone()));
                m.insert("percent".into(), Dynamic::from_float(p.percent));
                m.insert("percent_se".into(), Dynamic::from_float(p.percent_se));
                m.insert("p_holm".into(), Dynamic::from_float(p.comparison.p_holm));
                out.push(Dynamic::from_map(m));
            }
        }
        Ok(out)
    });
}

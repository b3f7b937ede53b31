//! Output: tables, CSV and text files below the output directory, CSV input, SVG plots.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map};

use super::super::convert::{field_bool, field_str, floats, strings};
use super::super::plot::{self, Figure, Series};
use super::super::table::Table;
use super::super::{lift, rt, Ctx, RhaiResult};
use super::{check_keys, Cycle};
use crate::system::{RunResult, Trace};

/// Register these functions with `e`.
pub(super) fn register(e: &mut Engine, ctx: &Arc<Ctx>) {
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
    text.push_str(&super::runs::trace_csv(t));
    std::fs::write(&p, text).or_else(|e| rt(format!("{}: {e}", p.display())))
}

//! Metabolic rates of muscle states read from a CSV file, written as CSV: the command-line
//! face of the pure functions in `muscle::metabolics`, so that other tools (the OpenSim
//! cross-check in `tests/python/test_opensim_metabolics.py`) can evaluate our models on
//! states they produce.
//!
//! ```text
//! cargo run --release -p muscle --example metabolic_rates -- [OPTIONS] [INPUT.csv] > rates.csv
//! ```
//!
//! Input (stdin when no file is given): a header line, then one state per line,
//! comma-separated numbers (no quoting). Columns, in any order:
//!
//! | column | meaning | required |
//! |---|---|---|
//! | `a`, `u`, `l`, `v`, `force`, `f_a` | [`MuscleState`] fields (SI) | yes |
//! | `f_v`, `dforce_dt`, `t_stim`, `t_reset` | [`MuscleState`] fields | no: 1, 0, 0, 0 |
//! | `l0`, `f0`, `mass`, `edot0` | [`MuscleProps`] fields | unless given as options |
//! | `fibre` | `fast` or `slow` | unless given as an option |
//! | `model` | `b04`, `h06`, `lw05`, `ma97`, `u03`, `u10` | unless given as an option |
//! | `heat_floor`, `no_negative_power` | [`MetabolicOptions`] flags, `0`/`1`/`true`/`false` | no: the options, else off |
//! | `label` | free text for the caller, ignored (no commas) | no |
//!
//! A per-row column overrides the option of the same name. Unknown columns are an error
//! (a typo must not silently fall back to a default).
//!
//! Options: `--model M`, `--l0 X`, `--f0 X`, `--mass X`, `--edot0 X`, `--fibre fast|slow`,
//! `--heat-floor`, `--no-negative-power`.
//!
//! Output (stdout): header `model,heat,wdot,e,e_abs`, one line per input state, in W
//! (whole muscle, [`Rates`]); numbers in Rust's shortest round-trip form, so they parse back
//! to the same `f64`.

use std::collections::HashMap;
use std::error::Error;
use std::fmt::Write as _;
use std::io::{self, BufRead, Write};

use muscle::metabolics::{rates, CostModel, FibreType, MetabolicOptions, MuscleProps, MuscleState};

/// Row-independent defaults from the command line.
#[derive(Default)]
struct Defaults {
    model: Option<CostModel>,
    l0: Option<f64>,
    f0: Option<f64>,
    mass: Option<f64>,
    edot0: Option<f64>,
    fibre: Option<FibreType>,
    opts: MetabolicOptions,
    input: Option<String>,
}

const STATE_COLUMNS: [&str; 10] = [
    "a",
    "u",
    "l",
    "v",
    "force",
    "f_a",
    "f_v",
    "dforce_dt",
    "t_stim",
    "t_reset",
];
const OTHER_COLUMNS: [&str; 9] = [
    "l0",
    "f0",
    "mass",
    "edot0",
    "fibre",
    "model",
    "heat_floor",
    "no_negative_power",
    "label",
];

fn parse_fibre(s: &str) -> Result<FibreType, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "fast" => Ok(FibreType::Fast),
        "slow" => Ok(FibreType::Slow),
        other => Err(format!("fibre must be fast or slow, got {other:?}")),
    }
}

fn parse_flag(s: &str) -> Result<bool, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "1" | "true" => Ok(true),
        "0" | "false" => Ok(false),
        other => Err(format!("flag must be 0, 1, true or false, got {other:?}")),
    }
}

fn parse_args() -> Result<Defaults, Box<dyn Error>> {
    let mut d = Defaults::default();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("option {name} needs a value"))
        };
        match arg.as_str() {
            "--model" => d.model = Some(value("--model")?.parse()?),
            "--l0" => d.l0 = Some(value("--l0")?.parse()?),
            "--f0" => d.f0 = Some(value("--f0")?.parse()?),
            "--mass" => d.mass = Some(value("--mass")?.parse()?),
            "--edot0" => d.edot0 = Some(value("--edot0")?.parse()?),
            "--fibre" => d.fibre = Some(parse_fibre(&value("--fibre")?)?),
            "--heat-floor" => d.opts.heat_floor_1w_per_kg = true,
            "--no-negative-power" => d.opts.no_negative_power = true,
            "-h" | "--help" => {
                return Err(
                    "usage: metabolic_rates [--model M] [--l0 X] [--f0 X] [--mass X] \
                     [--edot0 X] [--fibre fast|slow] [--heat-floor] [--no-negative-power] \
                     [INPUT.csv]"
                        .into(),
                )
            }
            s if s.starts_with("--") => return Err(format!("unknown option {s}").into()),
            s => {
                if d.input.is_some() {
                    return Err("more than one input file".into());
                }
                d.input = Some(s.to_string());
            }
        }
    }
    Ok(d)
}

/// One CSV row, by column name.
struct Row<'a> {
    line: usize,
    cells: HashMap<&'a str, &'a str>,
}

impl Row<'_> {
    fn num(&self, name: &str) -> Result<Option<f64>, String> {
        match self.cells.get(name) {
            None => Ok(None),
            Some(s) => s
                .trim()
                .parse::<f64>()
                .map(Some)
                .map_err(|e| format!("line {}: column {name}: {e} ({s:?})", self.line)),
        }
    }

    fn num_or(&self, name: &str, default: Option<f64>) -> Result<f64, String> {
        self.num(name)?.or(default).ok_or_else(|| {
            format!(
                "line {}: no column {name} and no --{name} option",
                self.line
            )
        })
    }

    fn flag_or(&self, name: &str, default: bool) -> Result<bool, String> {
        match self.cells.get(name) {
            None => Ok(default),
            Some(s) => parse_flag(s).map_err(|e| format!("line {}: {e}", self.line)),
        }
    }
}

fn evaluate(row: &Row<'_>, d: &Defaults) -> Result<(CostModel, f64, f64, f64, f64), String> {
    let model = match row.cells.get("model") {
        Some(s) => s
            .parse::<CostModel>()
            .map_err(|e| format!("line {}: {e}", row.line))?,
        None => d
            .model
            .ok_or_else(|| format!("line {}: no column model and no --model", row.line))?,
    };
    let fibre = match row.cells.get("fibre") {
        Some(s) => parse_fibre(s).map_err(|e| format!("line {}: {e}", row.line))?,
        None => d
            .fibre
            .ok_or_else(|| format!("line {}: no column fibre and no --fibre", row.line))?,
    };
    let props = MuscleProps {
        l0: row.num_or("l0", d.l0)?,
        f0: row.num_or("f0", d.f0)?,
        mass: row.num_or("mass", d.mass)?,
        edot0: row.num_or("edot0", d.edot0)?,
        fibre,
    };
    props
        .validate()
        .map_err(|e| format!("line {}: {e}", row.line))?;
    let state = MuscleState {
        a: row.num_or("a", None)?,
        u: row.num_or("u", None)?,
        l: row.num_or("l", None)?,
        v: row.num_or("v", None)?,
        force: row.num_or("force", None)?,
        f_a: row.num_or("f_a", None)?,
        f_v: row.num_or("f_v", Some(1.0))?,
        dforce_dt: row.num_or("dforce_dt", Some(0.0))?,
        t_stim: row.num_or("t_stim", Some(0.0))?,
        t_reset: row.num_or("t_reset", Some(0.0))?,
    };
    let opts = MetabolicOptions {
        heat_floor_1w_per_kg: row.flag_or("heat_floor", d.opts.heat_floor_1w_per_kg)?,
        no_negative_power: row.flag_or("no_negative_power", d.opts.no_negative_power)?,
    };
    let r = rates(model, &props, &state, &opts);
    Ok((model, r.heat, r.wdot, r.e, r.e_abs))
}

fn run() -> Result<(), Box<dyn Error>> {
    let d = parse_args()?;
    let reader: Box<dyn BufRead> = match &d.input {
        Some(path) => Box::new(io::BufReader::new(std::fs::File::open(path)?)),
        None => Box::new(io::BufReader::new(io::stdin())),
    };
    let mut lines = reader.lines();
    let header_line = lines.next().ok_or("empty input: no header line")??;
    let header: Vec<String> = header_line
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    for name in &header {
        if !STATE_COLUMNS.contains(&name.as_str()) && !OTHER_COLUMNS.contains(&name.as_str()) {
            return Err(format!("unknown column {name:?}").into());
        }
    }
    let mut out = String::from("model,heat,wdot,e,e_abs\n");
    for (i, line) in lines.enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != header.len() {
            return Err(format!(
                "line {}: {} fields, header has {}",
                i + 2,
                fields.len(),
                header.len()
            )
            .into());
        }
        let row = Row {
            line: i + 2,
            cells: header.iter().map(String::as_str).zip(fields).collect(),
        };
        let (model, heat, wdot, e, e_abs) = evaluate(&row, &d)?;
        writeln!(out, "{model},{heat},{wdot},{e},{e_abs}")?;
    }
    io::stdout().lock().write_all(out.as_bytes())?;
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("metabolic_rates: {e}");
        std::process::exit(2);
    }
}

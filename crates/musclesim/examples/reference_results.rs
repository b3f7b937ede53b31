//! Writes the reference results of the three FMUs, as modelica/Reference-FMUs ship them:
//! for each FMU crate folder `crates/<name>-fmu/reference/`, it reads `experiment.csv`
//! (`startTime`, `stopTime`, `stepSize` and parameter start values) and `input.csv` (time
//! and input columns, piecewise constant: a switch is two rows with the same time, the
//! second one holding the value after it), runs `dist/<name>.fmu` through this crate's FMI
//! 2.0 importer and writes every output at every communication point to `<name>_ref.csv`.
//!
//! ```text
//! cargo xtask dist && cargo run --release -p musclesim --example reference_results [names...]
//! ```
//!
//! The call sequence is the one fmpy's `simulate_fmu` makes for a Co-Simulation FMU
//! (`tests/python/test_reference_results.py` checks that fmpy reproduces the files):
//! parameters, `fmi2SetupExperiment(start, stop)`, the inputs at `startTime` in
//! initialization mode, then on the grid `t_k = startTime + k stepSize` the inputs at `t_k`
//! (after a switch at `t_k`), `fmi2DoStep(t_k, stepSize)` and the outputs at `t_{k+1}`.

use std::error::Error;
use std::path::{Path, PathBuf};

use musclesim::fmu::{Causality, Fmu, Instance, Value};

type Res<T> = Result<T, Box<dyn Error>>;

/// The FMUs with reference results: (name, crate folder).
const FMUS: &[(&str, &str)] = &[
    ("mtu", "crates/mtu-fmu"),
    ("oscillator", "crates/oscillator-fmu"),
    ("continuum", "crates/continuum-fmu"),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `experiment.csv`: `name,value` rows.
fn read_experiment(path: &Path) -> Res<Vec<(String, String)>> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec?;
        out.push((rec[0].trim().to_owned(), rec[1].trim().to_owned()));
    }
    Ok(out)
}

/// `input.csv`: the header (time first) and the rows.
fn read_input(path: &Path) -> Res<(Vec<String>, Vec<Vec<f64>>)> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let names: Vec<String> = r.headers()?.iter().map(|s| s.trim().to_owned()).collect();
    if names.first().map(String::as_str) != Some("time") {
        return Err(format!("{}: the first column must be 'time'", path.display()).into());
    }
    let mut rows = Vec::new();
    for rec in r.records() {
        let row = rec?
            .iter()
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    Ok((names, rows))
}

/// The input values at `t`: the last row with time <= t (so after a switch at `t`), or the
/// first row before it. Inputs are piecewise constant, so no interpolation is needed.
fn inputs_at(rows: &[Vec<f64>], t: f64) -> &[f64] {
    let k = rows.partition_point(|r| r[0] <= t);
    &rows[k.saturating_sub(1)][1..]
}

fn value_text(v: &Value) -> String {
    match v {
        // `{:e}` is the shortest text that reads back to the same f64.
        Value::Real(x) => format!("{x:e}"),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => u8::from(*b).to_string(),
        Value::String(s) => s.clone(),
    }
}

fn parse_start(var: &musclesim::fmu::Variable, text: &str) -> Res<Value> {
    use musclesim::fmu::VarType as T;
    Ok(match var.ty {
        T::Real => Value::Real(text.parse()?),
        T::Integer | T::Enumeration => Value::Integer(text.parse()?),
        T::Boolean => Value::Boolean(matches!(text, "1" | "true")),
        T::String => Value::String(text.to_owned()),
    })
}

fn run(name: &str, folder: &Path) -> Res<usize> {
    let fmu = Fmu::load(&root().join("dist").join(format!("{name}.fmu")))?;
    let dir = folder.join("reference");
    let experiment = read_experiment(&dir.join("experiment.csv"))?;
    let (in_names, rows) = read_input(&dir.join("input.csv"))?;
    let get = |key: &str| -> Res<f64> {
        let v = experiment
            .iter()
            .find(|(k, _)| k == key)
            .ok_or_else(|| format!("{name}: experiment.csv has no {key}"))?;
        Ok(v.1.parse()?)
    };
    let (start, stop, h) = (get("startTime")?, get("stopTime")?, get("stepSize")?);
    let inputs = in_names[1..]
        .iter()
        .map(|n| fmu.md.input(n, &fmu.name).map(|v| v.vr))
        .collect::<Result<Vec<u32>, _>>()?;
    let outputs: Vec<_> = fmu
        .md
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .cloned()
        .collect();

    let mut inst = Instance::new(fmu.clone(), name, false)?;
    for (k, text) in experiment
        .iter()
        .filter(|(k, _)| !matches!(k.as_str(), "startTime" | "stopTime" | "stepSize"))
    {
        let var = fmu.md.parameter(k, &fmu.name)?.clone();
        inst.set_value(&var, &parse_start(&var, text)?)?;
    }
    inst.setup_experiment(None, start, Some(stop))?;
    inst.enter_initialization_mode()?;
    inst.set_reals(&inputs, inputs_at(&rows, start))?;
    inst.exit_initialization_mode()?;

    let mut text = String::from("time");
    for v in &outputs {
        text.push(',');
        text.push_str(&v.name);
    }
    text.push('\n');
    let sample = |inst: &mut Instance, t: f64, text: &mut String| -> Res<()> {
        text.push_str(&format!("{t:e}"));
        for v in &outputs {
            text.push(',');
            text.push_str(&value_text(&inst.get_value(v)?));
        }
        text.push('\n');
        Ok(())
    };
    sample(&mut inst, start, &mut text)?;
    let n = ((stop - start) / h).round() as u64;
    let mut t = start;
    for k in 0..n {
        inst.set_reals(&inputs, inputs_at(&rows, t))?;
        inst.do_step(t, h, true)?;
        t = start + (k + 1) as f64 * h;
        sample(&mut inst, t, &mut text)?;
    }
    inst.terminate()?;
    let out = dir.join(format!("{name}_ref.csv"));
    std::fs::write(&out, text)?;
    println!("{}: {} rows", out.display(), n + 1);
    Ok(n as usize + 1)
}

fn main() -> Res<()> {
    let wanted: Vec<String> = std::env::args().skip(1).collect();
    for (name, folder) in FMUS {
        if wanted.is_empty() || wanted.iter().any(|w| w == name) {
            run(name, &root().join(folder))?;
        }
    }
    Ok(())
}

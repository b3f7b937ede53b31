//! FMI 3.0 `modelDescription.xml` and the instantiation token, generated from the same
//! [`Model::info`] and [`Model::variables`] as the FMI 2.0 description.
//!
//! Differences from the FMI 2.0 rendering: `fmiVersion="3.0"`, `instantiationToken` instead
//! of `guid`; Real becomes `Float64`, Integer `Int32`; type attributes sit on the variable
//! element; a String start value is a `<Start value=".."/>` child; the independent variable
//! `time` (required by FMI 3.0) is added with the value reference after the highest one of
//! the table; units carry `DisplayUnit`s; `ModelStructure` lists `Output` and
//! `InitialUnknown` elements by value reference.

use std::fmt::Write as _;

use fmi2_slave::state::fnv1a64;
use fmi2_slave::variables::{Causality, Initial, TableError, Value, VarTable, VarType, Variable};
use fmi2_slave::xml::{base_unit, escape, fmt_real, log_categories};
use fmi2_slave::{Model, ModelInfo};

/// The value reference of the independent variable `time`: one above the highest value
/// reference of the model's table (0 for an empty table).
pub fn time_vr(vars: &[Variable]) -> u32 {
    vars.iter()
        .map(|v| v.vr)
        .max()
        .map_or(0, |m| m.saturating_add(1))
}

/// The FMI 3.0 variable list: `time` (causality independent) followed by the model's table.
pub fn variables<M: Model>() -> Vec<Variable> {
    let vars = M::variables();
    let mut out = Vec::with_capacity(vars.len() + 1);
    out.push(
        Variable::real(time_vr(&vars), "time")
            .unit("s")
            .description("Simulation time"),
    );
    out[0].causality = Causality::Independent;
    out.extend(vars);
    out
}

/// The validated FMI 3.0 variable table of `M`.
pub fn table<M: Model>() -> Result<VarTable, TableError> {
    VarTable::new(variables::<M>())
}

/// FMI 3.0 element name of a base type (FMI 2.0 Integer is exported as Int32).
pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// Base unit of the units the FMI 2.0 table does not know: exponents (kg, m, s, rad) and
/// factor.
fn base_unit3(unit: &str) -> Option<(i32, i32, i32, i32, f64)> {
    if let Some((kg, m, s, f)) = base_unit(unit) {
        return Some((kg, m, s, 0, f));
    }
    Some(match unit {
        "J/m3" => (1, -1, -2, 0, 1.0),
        "m3" => (0, 3, 0, 0, 1.0),
        "deg" => (0, 0, 0, 1, std::f64::consts::PI / 180.0),
        "rad" => (0, 0, 0, 1, 1.0),
        _ => return None,
    })
}

/// Display units offered with a unit (name, factor: display value = factor * value).
fn display_units(unit: &str) -> &'static [(&'static str, f64)] {
    match unit {
        "m" => &[("mm", 1000.0), ("cm", 100.0)],
        "m/s" => &[("mm/s", 1000.0)],
        "s" => &[("ms", 1000.0)],
        "Pa" => &[("kPa", 1e-3), ("MPa", 1e-6)],
        "J/m3" => &[("kJ/m3", 1e-3)],
        "N" => &[("kN", 1e-3)],
        "W" => &[("mW", 1000.0)],
        "J" => &[("mJ", 1000.0)],
        "kg" => &[("g", 1000.0)],
        "m3" => &[("cm3", 1e6)],
        _ => &[],
    }
}

fn fmt_bound(var: &Variable, x: f64) -> String {
    match var.var_type {
        VarType::Integer => format!("{}", x as i64),
        _ => fmt_real(x),
    }
}

fn render(info: &ModelInfo, table: &VarTable, token: &str) -> String {
    let mut x = String::new();
    // Writing into a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" author="{}" version="{}" license="{}" generationTool="fmi3-slave {}" variableNamingConvention="flat">"#,
        escape(&info.model_name),
        escape(token),
        escape(&info.description),
        escape(&info.author),
        escape(&info.version),
        escape(&info.license),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="{}" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>"#,
        escape(&info.model_identifier),
        info.max_output_derivative_order,
    );
    let mut units: Vec<&str> = table
        .variables()
        .iter()
        .filter_map(|v| v.unit.as_deref())
        .collect();
    units.sort_unstable();
    units.dedup();
    if !units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for u in &units {
            let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(u));
            if let Some((kg, m, s, rad, factor)) = base_unit3(u) {
                let mut attrs = String::new();
                for (name, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
                    if e != 0 {
                        let _ = write!(attrs, r#" {name}="{e}""#);
                    }
                }
                if factor != 1.0 {
                    let _ = write!(attrs, r#" factor="{}""#, fmt_real(factor));
                }
                let _ = writeln!(x, "      <BaseUnit{attrs}/>");
            }
            for (name, factor) in display_units(u) {
                let _ = writeln!(
                    x,
                    r#"      <DisplayUnit name="{}" factor="{}"/>"#,
                    escape(name),
                    fmt_real(*factor)
                );
            }
            let _ = writeln!(x, "    </Unit>");
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    let _ = writeln!(x, "  <LogCategories>");
    for (name, desc) in log_categories(info) {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            escape(&name),
            escape(&desc.replace("fmi2", "fmi3"))
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    if let Some(d) = &info.default_experiment {
        let _ = writeln!(
            x,
            r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
            fmt_real(d.start_time),
            fmt_real(d.stop_time),
            fmt_real(d.step_size)
        );
    }
    let _ = writeln!(x, "  <ModelVariables>");
    for v in table.variables() {
        let elem = type_name(v.var_type);
        let mut attrs = format!(r#"name="{}" valueReference="{}""#, escape(&v.name), v.vr);
        if !v.description.is_empty() {
            let _ = write!(attrs, r#" description="{}""#, escape(&v.description));
        }
        let _ = write!(
            attrs,
            r#" causality="{}" variability="{}""#,
            v.causality.as_str(),
            v.variability.as_str()
        );
        if !matches!(v.causality, Causality::Input | Causality::Independent) {
            if let Some(init) = v.effective_initial() {
                let _ = write!(attrs, r#" initial="{}""#, init.as_str());
            }
        }
        if let Some(u) = &v.unit {
            let _ = write!(attrs, r#" unit="{}""#, escape(u));
        }
        if let Some(m) = v.min {
            let _ = write!(attrs, r#" min="{}""#, fmt_bound(v, m));
        }
        if let Some(m) = v.max {
            let _ = write!(attrs, r#" max="{}""#, fmt_bound(v, m));
        }
        match &v.start {
            Some(Value::String(s)) => {
                let _ = writeln!(x, "    <{elem} {attrs}>");
                let _ = writeln!(x, r#"      <Start value="{}"/>"#, escape(s));
                let _ = writeln!(x, "    </{elem}>");
            }
            Some(s) => {
                let sv = match s {
                    Value::Real(r) => fmt_real(*r),
                    Value::Integer(i) => i.to_string(),
                    Value::Boolean(b) => b.to_string(),
                    Value::String(_) => String::new(),
                };
                let _ = writeln!(x, r#"    <{elem} {attrs} start="{sv}"/>"#);
            }
            None => {
                let _ = writeln!(x, "    <{elem} {attrs}/>");
            }
        }
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for v in table.variables() {
        if v.causality != Causality::Output {
            continue;
        }
        match &v.dependencies {
            None => {
                let _ = writeln!(x, r#"    <Output valueReference="{}"/>"#, v.vr);
            }
            Some(deps) => {
                let mut d = deps.clone();
                d.sort_unstable();
                if d.is_empty() {
                    let _ = writeln!(
                        x,
                        r#"    <Output valueReference="{}" dependencies=""/>"#,
                        v.vr
                    );
                } else {
                    let ds: Vec<String> = d.iter().map(|r| r.to_string()).collect();
                    let ks: Vec<&str> = d.iter().map(|_| "dependent").collect();
                    let _ = writeln!(
                        x,
                        r#"    <Output valueReference="{}" dependencies="{}" dependenciesKind="{}"/>"#,
                        v.vr,
                        ds.join(" "),
                        ks.join(" ")
                    );
                }
            }
        }
    }
    // Initial unknowns (FMI 3.0 CS): outputs with initial approx/calculated and all
    // calculated parameters; dependencies omitted (= depends on all knowns).
    for v in table.variables() {
        let unknown = (v.causality == Causality::Output
            && matches!(
                v.effective_initial(),
                Some(Initial::Approx) | Some(Initial::Calculated)
            ))
            || v.causality == Causality::CalculatedParameter;
        if unknown {
            let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

fn token_of(info: &ModelInfo, table: &VarTable) -> String {
    let body = render(info, table, "");
    let a = fnv1a64(body.as_bytes());
    let mut salted = body.into_bytes();
    salted.extend_from_slice(b"#fmi3-slave-token");
    let b = fnv1a64(&salted);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// The instantiation token of the model: a hash of its whole FMI 3.0 model description (it
/// differs from the FMI 2.0 GUID, so a state serialized by one export is refused by the
/// other). An invalid table yields a token no importer can match.
pub fn instantiation_token<M: Model>() -> String {
    match table::<M>() {
        Ok(t) => token_of(&M::info(), &t),
        Err(e) => format!("invalid-variable-table: {e}"),
    }
}

/// Generates the FMI 3.0 Co-Simulation `modelDescription.xml`.
pub fn model_description<M: Model>() -> Result<String, TableError> {
    let t = table::<M>()?;
    let info = M::info();
    let token = token_of(&info, &t);
    Ok(render(&info, &t, &token))
}

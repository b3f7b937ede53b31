//! `modelDescription.xml`, the GUID and `documentation/index.html`, all generated from the
//! model's [`ModelInfo`] and variable table.

use std::fmt::Write as _;

use crate::log::{LogCategory, LOG_ALL};
use crate::model::{Model, ModelInfo};
use crate::state::fnv1a64;
use crate::variables::{Causality, Initial, TableError, Value, VarTable, VarType, Variable};

/// Escapes text for XML attributes and content.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// Formats a Real for XML: round-trip exact, exponent notation for very small/large values.
pub fn fmt_real(x: f64) -> String {
    format!("{x:?}")
}

fn fmt_value(v: &Value) -> String {
    match v {
        Value::Real(x) => fmt_real(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => escape(s),
    }
}

fn fmt_bound(var: &Variable, x: f64) -> String {
    match var.var_type {
        VarType::Integer => format!("{}", x as i64),
        _ => fmt_real(x),
    }
}

/// SI base-unit exponents (kg, m, s) and factor of the units this project uses; unknown
/// units are declared without a `BaseUnit`.
pub fn base_unit(unit: &str) -> Option<(i32, i32, i32, f64)> {
    Some(match unit {
        "1" => (0, 0, 0, 1.0),
        "m" => (0, 1, 0, 1.0),
        "m/s" => (0, 1, -1, 1.0),
        "m/s2" => (0, 1, -2, 1.0),
        "m/s3" => (0, 1, -3, 1.0),
        "s" => (0, 0, 1, 1.0),
        "1/s" | "Hz" => (0, 0, -1, 1.0),
        "kg" => (1, 0, 0, 1.0),
        "N" => (1, 1, -2, 1.0),
        "N/m" => (1, 0, -2, 1.0),
        "N.s/m" | "kg/s" => (1, 0, -1, 1.0),
        "kg/N" | "s2/m" => (0, -1, 2, 1.0),
        "J" => (1, 2, -2, 1.0),
        "W" => (1, 2, -3, 1.0),
        "W/kg" => (0, 2, -3, 1.0),
        "J/kg" => (0, 2, -2, 1.0),
        "Pa" => (1, -1, -2, 1.0),
        "kPa" => (1, -1, -2, 1000.0),
        "kg/m3" => (1, -3, 0, 1.0),
        "m2" => (0, 2, 0, 1.0),
        _ => return None,
    })
}

fn units(table: &VarTable) -> Vec<String> {
    let mut u: Vec<String> = table
        .variables()
        .iter()
        .filter_map(|v| v.unit.clone())
        .collect();
    u.sort();
    u.dedup();
    u
}

/// The log categories declared by every FMU of this glue plus the model's own.
pub fn log_categories(info: &ModelInfo) -> Vec<(String, String)> {
    let mut cats: Vec<(String, String)> = LogCategory::ALL
        .iter()
        .map(|c| (c.name().to_owned(), c.description().to_owned()))
        .collect();
    cats.extend(info.log_categories.iter().cloned());
    cats.push((LOG_ALL.to_owned(), "All categories".to_owned()));
    cats
}

fn render(info: &ModelInfo, table: &VarTable, guid: &str) -> String {
    let mut x = String::new();
    // Writing into a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" author="{}" version="{}" license="{}" generationTool="fmi2-slave {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(&info.model_name),
        escape(guid),
        escape(&info.description),
        escape(&info.author),
        escape(&info.version),
        escape(&info.license),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="{}" maxOutputDerivativeOrder="{}" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        escape(&info.model_identifier),
        info.max_input_derivative_order >= 1,
        info.max_output_derivative_order,
    );
    let us = units(table);
    if !us.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for u in &us {
            match base_unit(u) {
                Some((kg, m, s, factor)) => {
                    let mut attrs = String::new();
                    for (name, e) in [("kg", kg), ("m", m), ("s", s)] {
                        if e != 0 {
                            let _ = write!(attrs, r#" {name}="{e}""#);
                        }
                    }
                    if factor != 1.0 {
                        let _ = write!(attrs, r#" factor="{}""#, fmt_real(factor));
                    }
                    let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(u));
                    let _ = writeln!(x, "      <BaseUnit{attrs}/>");
                    let _ = writeln!(x, "    </Unit>");
                }
                None => {
                    let _ = writeln!(x, r#"    <Unit name="{}"/>"#, escape(u));
                }
            }
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    let _ = writeln!(x, "  <LogCategories>");
    for (name, desc) in log_categories(info) {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            escape(&name),
            escape(&desc)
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
    for (i, v) in table.variables().iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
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
        let mut tattrs = String::new();
        if let Some(u) = &v.unit {
            let _ = write!(tattrs, r#" unit="{}""#, escape(u));
        }
        if let Some(m) = v.min {
            let _ = write!(tattrs, r#" min="{}""#, fmt_bound(v, m));
        }
        if let Some(m) = v.max {
            let _ = write!(tattrs, r#" max="{}""#, fmt_bound(v, m));
        }
        if let Some(s) = &v.start {
            let _ = write!(tattrs, r#" start="{}""#, fmt_value(s));
        }
        let _ = writeln!(x, "    <ScalarVariable {attrs}>");
        let _ = writeln!(x, "      <{}{tattrs}/>", v.var_type.as_str());
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let outputs: Vec<&Variable> = table
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        let _ = writeln!(x, "    <Outputs>");
        for v in &outputs {
            let idx = table.index_of(v.vr).unwrap_or(0);
            match &v.dependencies {
                None => {
                    let _ = writeln!(x, r#"      <Unknown index="{idx}"/>"#);
                }
                Some(deps) => {
                    let mut d: Vec<usize> =
                        deps.iter().filter_map(|&r| table.index_of(r)).collect();
                    d.sort_unstable();
                    let ds: Vec<String> = d.iter().map(|i| i.to_string()).collect();
                    let ks: Vec<&str> = d.iter().map(|_| "dependent").collect();
                    let _ = writeln!(
                        x,
                        r#"      <Unknown index="{idx}" dependencies="{}" dependenciesKind="{}"/>"#,
                        ds.join(" "),
                        ks.join(" ")
                    );
                }
            }
        }
        let _ = writeln!(x, "    </Outputs>");
    }
    // InitialUnknowns (FMI 2.0 CS): outputs with initial approx/calculated and all calculated
    // parameters, ascending by index; dependencies omitted (= depends on all knowns).
    let initial_unknowns: Vec<usize> = table
        .variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(
                    v.effective_initial(),
                    Some(Initial::Approx) | Some(Initial::Calculated)
                ))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| i + 1)
        .collect();
    if !initial_unknowns.is_empty() {
        let _ = writeln!(x, "    <InitialUnknowns>");
        for i in initial_unknowns {
            let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
        }
        let _ = writeln!(x, "    </InitialUnknowns>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

fn table<M: Model>() -> Result<VarTable, TableError> {
    VarTable::new(M::variables())
}

fn guid_of(info: &ModelInfo, table: &VarTable) -> String {
    let body = render(info, table, "");
    let a = fnv1a64(body.as_bytes());
    let mut salted = body.into_bytes();
    salted.extend_from_slice(b"#fmi2-slave-guid");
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

/// The GUID of the model: a hash of its whole model description (so it changes whenever the
/// variable table or the model information changes). An invalid table yields a GUID no
/// master can match.
pub fn guid<M: Model>() -> String {
    match table::<M>() {
        Ok(t) => guid_of(&M::info(), &t),
        Err(e) => format!("invalid-variable-table: {e}"),
    }
}

/// Generates `modelDescription.xml` (FMI 2.0 Co-Simulation).
pub fn model_description<M: Model>() -> Result<String, TableError> {
    let t = table::<M>()?;
    let info = M::info();
    let g = guid_of(&info, &t);
    Ok(render(&info, &t, &g))
}

/// Generates `documentation/index.html`: the model, its capabilities, log categories and a
/// table of every variable.
pub fn documentation_html<M: Model>() -> Result<String, TableError> {
    let t = table::<M>()?;
    let info = M::info();
    let mut h = String::new();
    let title = escape(&info.model_name);
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>"
    );
    let _ = writeln!(
        h,
        "<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px;text-align:left}}</style>\n</head>\n<body>"
    );
    let _ = writeln!(h, "<h1>{title}</h1>\n<p>{}</p>", escape(&info.description));
    let _ = writeln!(
        h,
        "<p>FMI 2.0 Co-Simulation, model identifier <code>{}</code>, version {}, GUID <code>{}</code>.</p>",
        escape(&info.model_identifier),
        escape(&info.version),
        escape(&guid_of(&info, &t))
    );
    let _ = writeln!(
        h,
        "<p>Capabilities: variable communication step size; get/set and serialize FMU state; \
         input interpolation up to order {}; output derivatives up to order {}.</p>",
        info.max_input_derivative_order, info.max_output_derivative_order
    );
    let _ = writeln!(h, "<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>initial</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>");
    for v in t.variables() {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.vr,
            v.var_type,
            v.causality.as_str(),
            v.variability.as_str(),
            v.effective_initial().map(Initial::as_str).unwrap_or(""),
            escape(v.unit.as_deref().unwrap_or("")),
            v.start.as_ref().map(fmt_value).unwrap_or_default(),
            v.min.map(|m| fmt_bound(v, m)).unwrap_or_default(),
            v.max.map(|m| fmt_bound(v, m)).unwrap_or_default(),
            escape(&v.description)
        );
    }
    let _ = writeln!(h, "</table>\n<h2>Log categories</h2>\n<ul>");
    for (n, d) in log_categories(&info) {
        let _ = writeln!(h, "<li><code>{}</code>: {}</li>", escape(&n), escape(&d));
    }
    let _ = writeln!(h, "</ul>\n</body>\n</html>");
    Ok(h)
}

//! The parameter and variable reference of an FMU, generated from its model description.
//!
//! `cargo xtask dist` writes `modelDescription/<name>.md` next to `modelDescription/<name>.xml`,
//! from the same XML text the built library emits, so the reference cannot drift from the
//! FMU: every `ScalarVariable` becomes one table row (name, type, unit, range, start value,
//! variability, value reference, description), grouped by causality; outputs also list the
//! inputs they depend on directly (`ModelStructure/Outputs`). Nothing here knows a variable by
//! name, so new variables, types or causalities appear without a change to this module.
//!
//! The XML is read with the `xmlparser` tokenizer into a small element tree; attribute values
//! are unescaped (the five predefined entities and character references).

use std::fmt::Write as _;

/// One XML element: name, attributes in document order, child elements (text is ignored).
#[derive(Debug, Default)]
pub struct Element {
    /// Local name (namespace prefixes are dropped; FMI 2.0 uses none).
    pub name: String,
    /// Attributes, unescaped.
    pub attrs: Vec<(String, String)>,
    /// Child elements.
    pub children: Vec<Element>,
}

impl Element {
    /// The value of attribute `key`, if present.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The first child called `name`.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// All children called `name`.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children.iter().filter(move |c| c.name == name)
    }
}

/// Replaces `&lt;`, `&gt;`, `&amp;`, `&quot;`, `&apos;`, `&#N;` and `&#xN;`.
fn unescape(s: &str) -> Result<String, String> {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let tail = &rest[i + 1..];
        let end = tail
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {s:?}"))?;
        let ent = &tail[..end];
        let c = match ent {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = ent.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()
                } else if let Some(dec) = ent.strip_prefix('#') {
                    dec.parse().ok()
                } else {
                    None
                };
                code.and_then(char::from_u32)
                    .ok_or_else(|| format!("unknown entity &{ent}; in {s:?}"))?
            }
        };
        out.push(c);
        rest = &tail[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Parses an XML document into its root element.
pub fn parse_xml(text: &str) -> Result<Element, String> {
    use xmlparser::{ElementEnd, Token, Tokenizer};
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    for token in Tokenizer::from(text) {
        match token.map_err(|e| format!("XML: {e}"))? {
            Token::ElementStart { local, .. } => stack.push(Element {
                name: local.as_str().to_owned(),
                ..Element::default()
            }),
            Token::Attribute { local, value, .. } => {
                let el = stack
                    .last_mut()
                    .ok_or("XML: attribute outside an element")?;
                el.attrs
                    .push((local.as_str().to_owned(), unescape(value.as_str())?));
            }
            Token::ElementEnd { end, .. } => {
                let close = match end {
                    ElementEnd::Open => false,
                    ElementEnd::Empty => true,
                    ElementEnd::Close(_, local) => {
                        let open = stack.last().map(|e| e.name.as_str()).unwrap_or("");
                        if open != local.as_str() {
                            return Err(format!("XML: </{}> closes <{open}>", local.as_str()));
                        }
                        true
                    }
                };
                if close {
                    let el = stack.pop().ok_or("XML: unbalanced end tag")?;
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
            }
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err(format!("XML: <{}> is not closed", stack[0].name));
    }
    root.ok_or_else(|| "XML: no root element".into())
}

/// One `ScalarVariable` with its type element.
#[derive(Debug)]
struct ScalarVariable<'a> {
    sv: &'a Element,
    ty: &'a Element,
    /// Direct dependencies of an output on other variables (indices), from ModelStructure;
    /// `None`: not listed, or listed without a `dependencies` attribute (depends on all).
    dependencies: Option<Vec<usize>>,
}

/// The causality groups in the order the reference lists them; any other causality follows.
const GROUPS: [(&str, &str); 6] = [
    ("input", "Inputs"),
    ("output", "Outputs"),
    ("parameter", "Parameters"),
    ("calculatedParameter", "Calculated parameters"),
    ("local", "Local variables"),
    ("independent", "Independent variable"),
];

/// FMI 2.0 default causality of a ScalarVariable without the attribute.
const DEFAULT_CAUSALITY: &str = "local";
/// FMI 2.0 default variability.
const DEFAULT_VARIABILITY: &str = "continuous";

/// A Markdown table cell: `|`, `\`, `*`, `<` and backticks escaped, line breaks as spaces.
fn cell(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '|' | '\\' | '*' | '<' | '`' => {
                out.push('\\');
                out.push(c);
            }
            '\n' | '\r' => out.push(' '),
            _ => out.push(c),
        }
    }
    out
}

/// `[min, max]`, `>= min`, `<= max` or empty, with the numbers as written in the XML.
fn range(ty: &Element) -> String {
    match (ty.attr("min"), ty.attr("max")) {
        (Some(lo), Some(hi)) => format!("[{lo}, {hi}]"),
        (Some(lo), None) => format!(">= {lo}"),
        (None, Some(hi)) => format!("<= {hi}"),
        (None, None) => String::new(),
    }
}

/// The start value as a cell: strings quoted, absent start empty.
fn start(ty: &Element) -> String {
    match ty.attr("start") {
        None => String::new(),
        Some(s) if ty.name == "String" => format!("\"{}\"", cell(s)),
        Some(s) => cell(s),
    }
}

fn type_name(ty: &Element) -> String {
    match ty.attr("declaredType") {
        Some(d) => format!("{} ({})", ty.name, cell(d)),
        None => ty.name.clone(),
    }
}

/// The Markdown reference of the FMU `name` (the archive `dist/<name>.fmu`) from the text of
/// its model description.
pub fn markdown(name: &str, xml: &str) -> Result<String, String> {
    let root = parse_xml(xml)?;
    if root.name != "fmiModelDescription" {
        return Err(format!(
            "root element is <{}>, not <fmiModelDescription>",
            root.name
        ));
    }
    let vars_el = root
        .child("ModelVariables")
        .ok_or("no <ModelVariables> element")?;
    let mut vars = Vec::new();
    for sv in vars_el.children_named("ScalarVariable") {
        let vname = sv.attr("name").ok_or("a ScalarVariable without a name")?;
        let ty = sv
            .children
            .first()
            .ok_or_else(|| format!("ScalarVariable `{vname}` has no type element"))?;
        vars.push(ScalarVariable {
            sv,
            ty,
            dependencies: None,
        });
    }
    if let Some(outputs) = root
        .child("ModelStructure")
        .and_then(|m| m.child("Outputs"))
    {
        for u in outputs.children_named("Unknown") {
            let index: usize = u
                .attr("index")
                .and_then(|i| i.parse().ok())
                .ok_or("an Outputs/Unknown without a valid index")?;
            let v = index
                .checked_sub(1)
                .and_then(|i| vars.get_mut(i))
                .ok_or_else(|| format!("Outputs/Unknown index {index} is out of range"))?;
            v.dependencies = match u.attr("dependencies") {
                None => None,
                Some(d) => Some(
                    d.split_whitespace()
                        .map(|x| x.parse::<usize>().map_err(|e| format!("dependencies: {e}")))
                        .collect::<Result<Vec<_>, _>>()?,
                ),
            };
        }
    }
    let var_name = |index: usize| -> String {
        index
            .checked_sub(1)
            .and_then(|i| vars.get(i))
            .and_then(|v| v.sv.attr("name"))
            .map(|n| format!("`{n}`"))
            .unwrap_or_else(|| format!("index {index}"))
    };

    let mut md = String::new();
    let model_name = root.attr("modelName").unwrap_or(name);
    let _ = writeln!(md, "# `{name}.fmu`: parameters and variables\n");
    let _ = writeln!(
        md,
        "Generated by `cargo xtask dist` from `modelDescription/{name}.xml`, the model \
         description that the built library emits; do not edit by hand (`cargo test -p xtask` \
         fails when this file is stale). How to use the FMU: `docs/using-the-fmus.md`.\n"
    );
    if let Some(d) = root.attr("description") {
        let _ = writeln!(md, "{}\n", d.trim());
    }
    let mut facts = vec![format!(
        "FMI {} model `{}`",
        root.attr("fmiVersion").unwrap_or("?"),
        model_name
    )];
    if let Some(v) = root.attr("version") {
        facts.push(format!("version {v}"));
    }
    if let Some(g) = root.attr("generationTool") {
        facts.push(format!("generated by {g}"));
    }
    let _ = writeln!(md, "{}.\n", facts.join(", "));
    for kind in ["CoSimulation", "ModelExchange"] {
        if let Some(cs) = root.child(kind) {
            let _ = writeln!(md, "**{kind}**:\n");
            for (k, v) in &cs.attrs {
                let _ = writeln!(md, "- `{k}` = `{v}`");
            }
            md.push('\n');
        }
    }
    if let Some(de) = root.child("DefaultExperiment") {
        let list: Vec<String> = de
            .attrs
            .iter()
            .map(|(k, v)| format!("`{k}` = {v}"))
            .collect();
        let _ = writeln!(md, "**DefaultExperiment**: {}.\n", list.join(", "));
    }
    let counts: Vec<String> = {
        let mut c = Vec::new();
        for (caus, title) in group_order(&vars) {
            let n = vars.iter().filter(|v| causality(v) == caus).count();
            c.push(format!("{} {n}", title.to_lowercase()));
        }
        c
    };
    let _ = writeln!(md, "{} variables ({}).\n", vars.len(), counts.join(", "));

    for (caus, title) in group_order(&vars) {
        let _ = writeln!(md, "## {title} (causality `{caus}`)\n");
        let outputs = caus == "output";
        if outputs {
            let _ = writeln!(
                md,
                "\"depends on\": the inputs an output depends on directly within a step \
                 (direct feedthrough, `ModelStructure/Outputs`); \"none\" means the output \
                 changes only in `fmi2DoStep`.\n"
            );
        }
        let _ = write!(
            md,
            "| name | type | unit | range | start | variability | initial | vr |"
        );
        if outputs {
            md.push_str(" depends on |");
        }
        md.push_str(" description |\n|---|---|---|---|---|---|---|---|");
        if outputs {
            md.push_str("---|");
        }
        md.push_str("---|\n");
        for v in vars.iter().filter(|v| causality(v) == caus) {
            let sv = v.sv;
            let _ = write!(
                md,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} |",
                sv.attr("name").unwrap_or(""),
                type_name(v.ty),
                cell(v.ty.attr("unit").unwrap_or("")),
                range(v.ty),
                start(v.ty),
                sv.attr("variability").unwrap_or(DEFAULT_VARIABILITY),
                sv.attr("initial").unwrap_or(""),
                sv.attr("valueReference").unwrap_or(""),
            );
            if outputs {
                let deps = match &v.dependencies {
                    None => "all inputs".to_owned(),
                    Some(d) if d.is_empty() => "none".to_owned(),
                    Some(d) => d
                        .iter()
                        .map(|&i| var_name(i))
                        .collect::<Vec<_>>()
                        .join(", "),
                };
                let _ = write!(md, " {deps} |");
            }
            let _ = writeln!(md, " {} |", cell(sv.attr("description").unwrap_or("")));
        }
        md.push('\n');
    }

    if let Some(cats) = root.child("LogCategories") {
        let _ = writeln!(
            md,
            "## Log categories\n\nEnabled with `fmi2SetDebugLogging` (fmpy: `debug_logging=True`, \
             `fmi_call_logger`); messages with status fmi2Error or fmi2Fatal are always logged.\n"
        );
        md.push_str("| category | description |\n|---|---|\n");
        for c in cats.children_named("Category") {
            let _ = writeln!(
                md,
                "| `{}` | {} |",
                c.attr("name").unwrap_or(""),
                cell(c.attr("description").unwrap_or(""))
            );
        }
    }
    Ok(md)
}

fn causality<'a>(v: &ScalarVariable<'a>) -> &'a str {
    v.sv.attr("causality").unwrap_or(DEFAULT_CAUSALITY)
}

/// The causalities present, known ones first in [`GROUPS`] order, then the others in order
/// of appearance, each with its section title.
fn group_order<'a>(vars: &[ScalarVariable<'a>]) -> Vec<(&'a str, String)> {
    let mut out: Vec<(&'a str, String)> = Vec::new();
    for (caus, title) in GROUPS {
        if let Some(v) = vars.iter().find(|v| causality(v) == caus) {
            out.push((causality(v), title.to_owned()));
        }
    }
    for v in vars {
        let c = causality(v);
        if !out.iter().any(|(k, _)| *k == c) {
            out.push((c, format!("Causality {c}")));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="toy" description="A &quot;toy&quot; &amp; friends" version="1.2">
  <CoSimulation modelIdentifier="toy" canGetAndSetFMUstate="true"/>
  <DefaultExperiment startTime="0.0" stopTime="1.0"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="u" valueReference="0" description="in | out &lt;ok&gt;" causality="input" variability="continuous">
      <Real unit="N" min="0.0" max="1.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" description="W* per kg" causality="output" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="output">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="3" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="4" causality="parameter" variability="fixed" initial="exact">
      <Integer max="9" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="hidden" valueReference="5">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="odd" valueReference="6" causality="futureCausality">
      <Enumeration declaredType="Mode" start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="3"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
"#;

    #[test]
    fn unescapes_entities_and_character_references() {
        assert_eq!(
            unescape("a &lt;b&gt; &amp; &quot;c&apos; &#65;&#x42;").unwrap(),
            "a <b> & \"c' AB"
        );
        assert!(unescape("a & b").is_err());
        assert!(unescape("&nope;").is_err());
    }

    #[test]
    fn every_variable_is_one_row_in_its_causality_group() {
        let md = markdown("toy", SMALL).unwrap();
        assert!(md.contains("A \"toy\" & friends"), "{md}");
        assert!(md.contains("- `canGetAndSetFMUstate` = `true`"), "{md}");
        assert!(md.contains("**DefaultExperiment**: `startTime` = 0.0, `stopTime` = 1.0."));
        // escaped description, range, start
        assert!(
            md.contains(
                "| `u` | Real | N | [0.0, 1.0] | 0.5 | continuous |  | 0 | in \\| out \\<ok> |"
            ),
            "{md}"
        );
        // direct dependency named; no dependencies attribute = all inputs; defaults filled in
        assert!(
            md.contains(
                "| `y` | Real | J |  |  | continuous | calculated | 1 | `u` | W\\* per kg |"
            ),
            "{md}"
        );
        assert!(
            md.contains("| `z` | Real |  |  |  | continuous |  | 2 | all inputs |  |"),
            "{md}"
        );
        assert!(
            md.contains("| `label` | String |  |  | \"\" | fixed | exact | 3 |"),
            "{md}"
        );
        assert!(
            md.contains("| `n` | Integer |  | <= 9 | 3 | fixed | exact | 4 |"),
            "{md}"
        );
        // default causality local; an unknown causality gets its own section, last
        assert!(
            md.contains("## Local variables (causality `local`)"),
            "{md}"
        );
        assert!(md.contains("| `hidden` | Boolean |  |  | true |"), "{md}");
        let odd = md
            .find("## Causality futureCausality")
            .expect("unknown causality listed");
        assert!(odd > md.find("## Local variables").unwrap());
        assert!(md.contains("| `odd` | Enumeration (Mode) |"), "{md}");
        assert!(md.contains("7 variables (inputs 1, outputs 2, parameters 2, local variables 1, causality futurecausality 1)."), "{md}");
        // sections in the fixed order
        let pos: Vec<usize> = ["## Inputs", "## Outputs", "## Parameters", "## Local"]
            .iter()
            .map(|h| md.find(h).unwrap())
            .collect();
        assert!(pos.windows(2).all(|w| w[0] < w[1]), "{pos:?}");
        let rows = md.lines().filter(|l| l.starts_with("| `")).count();
        assert_eq!(rows, 7);
    }

    #[test]
    fn malformed_descriptions_are_errors() {
        assert!(markdown("x", "<fmiModelDescription>").is_err());
        assert!(markdown("x", "<other/>").is_err());
        assert!(markdown("x", "<fmiModelDescription/>").is_err());
        let bad_index = SMALL.replace("index=\"3\"", "index=\"30\"");
        assert!(markdown("toy", &bad_index)
            .unwrap_err()
            .contains("out of range"));
    }
}

//! The thesis's reported values and the verdict rules, read from `data/thesis.toml`.
//!
//! Every entry of the file is a table with `value`, `source` (table, figure or section) and
//! `what`; its key is the dotted path of the table (`table_2_3.duty`, `ch3.control_p_star`).
//! The rules under `[rules]` say how a computed value is judged against the thesis's
//! ([`Rule::matches`]).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

/// A value the thesis reports.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Reported {
    /// The number.
    pub value: f64,
    /// Where the thesis gives it (table, figure or section).
    pub source: String,
    /// What it is (with its unit).
    pub what: String,
}

/// How a computed value `ours` is judged against the thesis's `thesis`: it matches when every
/// condition the rule sets holds.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rule {
    /// `ours` has the sign of `thesis` (not required when `thesis` is 0).
    #[serde(default)]
    pub same_sign: bool,
    /// Bound on `|ours - thesis|`; with `rel_tolerance` too the bound is
    /// `max(abs_tolerance, rel_tolerance |thesis|)`.
    pub abs_tolerance: Option<f64>,
    /// Bound on `|ours - thesis| / |thesis|` (alone), or see `abs_tolerance`.
    pub rel_tolerance: Option<f64>,
    /// Where the rule comes from.
    #[serde(default)]
    pub source: String,
    /// What it checks.
    #[serde(default)]
    pub what: String,
}

impl Rule {
    /// Whether `ours` matches `thesis` under this rule.
    pub fn matches(&self, thesis: f64, ours: f64) -> bool {
        let sign_ok = !self.same_sign
            || thesis == 0.0
            || (thesis > 0.0 && ours > 0.0)
            || (thesis < 0.0 && ours < 0.0);
        let diff = (ours - thesis).abs();
        let within = match (self.abs_tolerance, self.rel_tolerance) {
            (Some(a), Some(r)) => diff <= (r * thesis.abs()).max(a),
            (Some(a), None) => diff <= a,
            (None, Some(r)) => ((ours - thesis) / thesis).abs() <= r,
            (None, None) => true,
        };
        sign_ok && within
    }
}

/// Errors reading `data/thesis.toml`.
#[derive(Debug, thiserror::Error)]
pub enum ThesisError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The reason.
        source: std::io::Error,
    },
    /// The file is not valid TOML or an entry lacks a field.
    #[error("{path}: {msg}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        msg: String,
    },
}

/// The contents of `data/thesis.toml`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ThesisData {
    /// Reported values by dotted key.
    pub values: BTreeMap<String, Reported>,
    /// Verdict rules by name.
    pub rules: BTreeMap<String, Rule>,
}

impl ThesisData {
    /// Read the file.
    pub fn load(path: &Path) -> Result<ThesisData, ThesisError> {
        let text = std::fs::read_to_string(path).map_err(|source| ThesisError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text).map_err(|msg| ThesisError::Format {
            path: path.display().to_string(),
            msg,
        })
    }

    /// Parse the text of the file.
    pub fn parse(text: &str) -> Result<ThesisData, String> {
        let root: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        let mut data = ThesisData::default();
        for (key, item) in root {
            if key == "rules" {
                let toml::Value::Table(rules) = item else {
                    return Err("[rules] must be a table of rules".into());
                };
                for (name, r) in rules {
                    let rule: Rule = r.try_into().map_err(|e| format!("rule '{name}': {e}"))?;
                    data.rules.insert(name, rule);
                }
            } else {
                collect(&key, item, &mut data.values)?;
            }
        }
        Ok(data)
    }

    /// The value with this key.
    pub fn get(&self, key: &str) -> Result<&Reported, String> {
        self.values.get(key).ok_or_else(|| {
            let hint = crate::suggest::closest(key, self.values.keys().map(String::as_str))
                .map(|s| format!("; did you mean '{s}'?"))
                .unwrap_or_default();
            format!("no thesis value '{key}' in data/thesis.toml{hint}")
        })
    }

    /// The rule with this name.
    pub fn rule(&self, name: &str) -> Result<&Rule, String> {
        self.rules.get(name).ok_or_else(|| {
            let names: Vec<&str> = self.rules.keys().map(String::as_str).collect();
            format!(
                "no verdict rule '{name}' in data/thesis.toml (rules: {})",
                names.join(", ")
            )
        })
    }
}

/// Gather the entries below `prefix`: a table with a `value` is one entry, any other table
/// a group of entries.
fn collect(
    prefix: &str,
    item: toml::Value,
    out: &mut BTreeMap<String, Reported>,
) -> Result<(), String> {
    let toml::Value::Table(t) = item else {
        return Err(format!("'{prefix}' must be a table"));
    };
    if t.contains_key("value") {
        let r: Reported = toml::Value::Table(t)
            .try_into()
            .map_err(|e| format!("'{prefix}': {e}"))?;
        out.insert(prefix.to_owned(), r);
        return Ok(());
    }
    for (k, v) in t {
        collect(&format!("{prefix}.{k}"), v, out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reduction() -> Rule {
        Rule {
            same_sign: true,
            abs_tolerance: Some(2.0),
            rel_tolerance: Some(0.3),
            ..Rule::default()
        }
    }

    #[test]
    fn the_reduction_rule_needs_the_sign_and_the_larger_tolerance() {
        let r = reduction();
        assert!(r.matches(-12.0, -8.5)); // 3.5 <= 3.6
        assert!(!r.matches(-12.0, -8.3)); // 3.7 > 3.6
        assert!(r.matches(-4.0, -2.1)); // 1.9 <= 2
        assert!(!r.matches(-4.0, -1.9)); // 2.1 > 2
        assert!(!r.matches(-1.0, 0.5)); // within 2 but the other sign
        assert!(r.matches(0.0, 1.5)); // no sign for a zero thesis value
        assert!(!r.matches(0.0, 2.5));
    }

    #[test]
    fn relative_and_absolute_rules() {
        let rel = Rule {
            rel_tolerance: Some(0.1),
            ..Rule::default()
        };
        assert!(rel.matches(0.66, 0.72));
        assert!(!rel.matches(0.66, 0.74));
        let abs = Rule {
            abs_tolerance: Some(0.05),
            ..Rule::default()
        };
        assert!(abs.matches(0.52, 0.56));
        assert!(!abs.matches(0.52, 0.58));
    }

    #[test]
    fn nested_entries_get_dotted_keys_and_bad_entries_are_errors() {
        let d = ThesisData::parse(
            "[a.b]\nvalue = 1.5\nsource = \"Table 1\"\nwhat = \"x\"\n[rules.r]\nabs_tolerance = 1.0\n",
        )
        .unwrap();
        assert_eq!(d.get("a.b").unwrap().value, 1.5);
        assert!(d.get("a.c").unwrap_err().contains("did you mean 'a.b'"));
        assert_eq!(d.rule("r").unwrap().abs_tolerance, Some(1.0));
        assert!(d.rule("q").unwrap_err().contains("rules: r"));
        let e = ThesisData::parse("[a]\nvalue = 1.0\n").unwrap_err();
        assert!(e.contains("'a'"), "{e}");
        let e = ThesisData::parse("[rules.r]\nabs = 1.0\n").unwrap_err();
        assert!(e.contains("rule 'r'"), "{e}");
    }

    #[test]
    fn the_shipped_file_parses_and_has_table_2_3() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/thesis.toml");
        let d = ThesisData::load(&path).unwrap();
        assert_eq!(d.get("table_2_3.duty").unwrap().value, 0.528821);
        assert!(d.values.values().all(|r| !r.source.is_empty()));
        for name in ["reduction", "value", "control", "duty"] {
            d.rule(name).unwrap();
        }
    }
}

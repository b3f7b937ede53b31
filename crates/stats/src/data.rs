//! The in situ work-loop data of the thesis's Table 4.2 (`data/insitu_work_loops.csv`).

use crate::error::{Result, StatsError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Whether the muscle was stimulated during the work loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ForceCondition {
    /// Nerve stimulated (work normalised by the trial's maximum isometric force).
    Active,
    /// Not stimulated (work normalised by the passive force at `L0`).
    Passive,
}

/// One trial condition of one rat: the mean dimensionless work per cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkLoop {
    /// Rat identification number (the subject).
    pub rat: u32,
    /// Active or passive trial.
    pub condition: ForceCondition,
    /// Added effective mass, % of muscle mass (0, 85 or 123).
    pub added_mass_pct: u32,
    /// Strain amplitude `Delta L / L0` (0.05, 0.075 or 0.1).
    pub strain_amplitude: f64,
    /// Mean work per cycle, dimensionless (normalised to `L0` and a force); replaced by the
    /// ratio to the unloaded trial in [`relative_to_unloaded`].
    pub work: f64,
}

/// The shipped copy of Table 4.2: `data/insitu_work_loops.csv` at the workspace root.
pub fn default_data_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/insitu_work_loops.csv")
}

/// Column header the parser expects.
pub const CSV_HEADER: &str = "rat,force_condition,added_mass_pct,strain_amplitude,mean_work";

/// One line of the file, as the `csv` reader deserializes it (columns by header name).
#[derive(Debug, Deserialize)]
struct Row {
    rat: u32,
    force_condition: ForceCondition,
    added_mass_pct: u32,
    strain_amplitude: f64,
    mean_work: f64,
}

/// Parses the CSV text of Table 4.2 (header [`CSV_HEADER`], one trial condition a line;
/// fields may be padded with spaces, blank lines are skipped). Errors name the line.
pub fn parse_csv(text: &str) -> Result<Vec<WorkLoop>> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let parse_error = |e: csv::Error| StatsError::Parse {
        line: e.position().map_or(1, |p| p.line() as usize),
        message: e.to_string(),
    };
    let header = reader.headers().map_err(parse_error)?.clone();
    if header.is_empty() {
        return Err(StatsError::Parse {
            line: 1,
            message: "empty file".into(),
        });
    }
    let joined = header.iter().collect::<Vec<_>>().join(",");
    if joined != CSV_HEADER {
        return Err(StatsError::Parse {
            line: header.position().map_or(1, |p| p.line() as usize),
            message: format!("header `{joined}`, expected `{CSV_HEADER}`"),
        });
    }
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(parse_error)?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let row: Row = record
            .deserialize(Some(&header))
            .map_err(|e| StatsError::Parse {
                line,
                message: e.to_string(),
            })?;
        if !row.strain_amplitude.is_finite()
            || row.strain_amplitude <= 0.0
            || !row.mean_work.is_finite()
        {
            return Err(StatsError::Parse {
                line,
                message: "strain must be positive and work finite".into(),
            });
        }
        out.push(WorkLoop {
            rat: row.rat,
            condition: row.force_condition,
            added_mass_pct: row.added_mass_pct,
            strain_amplitude: row.strain_amplitude,
            work: row.mean_work,
        });
    }
    Ok(out)
}

/// Reads and parses a CSV file in the format of [`parse_csv`].
pub fn load_csv(path: &Path) -> Result<Vec<WorkLoop>> {
    let text = std::fs::read_to_string(path).map_err(|source| StatsError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_csv(&text)
}

/// The records of one force condition.
pub fn select(records: &[WorkLoop], condition: ForceCondition) -> Vec<WorkLoop> {
    records
        .iter()
        .filter(|r| r.condition == condition)
        .cloned()
        .collect()
}

/// Work relative to the unloaded (0 % added mass) trial of the same rat, force condition and
/// strain, for the loaded trials only (the unloaded ones would all be exactly 1: the thesis
/// excludes them, section 4.2.4).
pub fn relative_to_unloaded(records: &[WorkLoop]) -> Result<Vec<WorkLoop>> {
    let mut out = Vec::new();
    for r in records.iter().filter(|r| r.added_mass_pct != 0) {
        let base: Vec<&WorkLoop> = records
            .iter()
            .filter(|b| {
                b.added_mass_pct == 0
                    && b.rat == r.rat
                    && b.condition == r.condition
                    && b.strain_amplitude == r.strain_amplitude
            })
            .collect();
        match base.as_slice() {
            [b] if b.work != 0.0 => out.push(WorkLoop {
                work: r.work / b.work,
                ..r.clone()
            }),
            [_] => {
                return Err(StatsError::InvalidData(format!(
                    "rat {}: unloaded work is zero",
                    r.rat
                )))
            }
            _ => {
                return Err(StatsError::InvalidData(format!(
                    "rat {} {:?} strain {}: {} unloaded trials, expected 1",
                    r.rat,
                    r.condition,
                    r.strain_amplitude,
                    base.len()
                )))
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "rat,force_condition,added_mass_pct,strain_amplitude,mean_work\n\
        67,active,85,0.05,0.04\n67,active,0,0.05,0.05\n67,passive,0,0.05,-0.02\n67,passive,123,0.05,-0.03\n";

    #[test]
    fn parses_and_normalises() {
        let r = parse_csv(SAMPLE).unwrap();
        assert_eq!(r.len(), 4);
        assert_eq!(r[0].rat, 67);
        assert_eq!(r[2].condition, ForceCondition::Passive);
        let rel = relative_to_unloaded(&r).unwrap();
        assert_eq!(rel.len(), 2);
        approx::assert_relative_eq!(rel[0].work, 0.8, max_relative = 1e-15);
        approx::assert_relative_eq!(rel[1].work, 1.5, max_relative = 1e-15);
        assert_eq!(select(&r, ForceCondition::Active).len(), 2);
    }

    #[test]
    fn rejects_malformed_files() {
        assert!(parse_csv("").is_err());
        assert!(parse_csv("a,b\n").is_err());
        let bad = format!("{CSV_HEADER}\n67,active,85,0.05\n");
        assert!(matches!(
            parse_csv(&bad),
            Err(StatsError::Parse { line: 2, .. })
        ));
        let sleeping = parse_csv(&format!(
            "{CSV_HEADER}\n67,active,0,0.05,1\n67,sleeping,85,0.05,1\n"
        ));
        match sleeping {
            Err(StatsError::Parse { line: 3, message }) => {
                assert!(message.contains("sleeping"), "{message}")
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            parse_csv(&format!("{CSV_HEADER}\n67,active,85,-0.05,1\n")),
            Err(StatsError::Parse { line: 2, .. })
        ));
        assert!(parse_csv(&format!("{CSV_HEADER}\n67,active,85,0.05,nan\n")).is_err());
        let missing = parse_csv(&format!("{CSV_HEADER}\n67,active,85,0.05,0.04\n")).unwrap();
        assert!(relative_to_unloaded(&missing).is_err());
    }
}

//! What a run records: probe samples ([`Trace`]) and counters ([`Stats`]).

use std::time::Duration;

use crate::error::{Error, Result};

/// Counters of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Macro steps taken.
    pub macro_steps: u64,
    /// `fmi2DoStep` calls (including repetitions).
    pub do_steps: u64,
    /// Wall time spent inside `fmi2DoStep`.
    pub do_step_time: Duration,
    /// Repetitions beyond the first (iterative scheme).
    pub repetitions: u64,
    /// Macro steps whose residual stayed above the tolerance after `max_iterations`.
    pub unconverged_steps: u64,
    /// Largest residual accepted.
    pub max_residual: f64,
}

/// Recorded samples: one column per probe, one row per macro step (plus the start).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Probe names (`time` first).
    pub names: Vec<String>,
    /// Column-major samples; `columns[0]` is time.
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Column by name.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| {
                let hint = crate::suggest::closest(name, self.names.iter().map(String::as_str))
                    .map(|s| format!("; did you mean '{s}'?"))
                    .unwrap_or_default();
                Error::Config(format!(
                    "'{name}' was not recorded{hint} (recorded: {})",
                    self.names.join(", ")
                ))
            })
    }
    /// Keep only the samples with `t >= t0` (minus a rounding margin).
    pub fn keep_from(&mut self, t0: f64) {
        let eps = 1e-9 * t0.abs().max(1.0);
        let k = self.columns[0].partition_point(|&t| t < t0 - eps);
        for c in &mut self.columns {
            c.drain(..k);
        }
    }
    /// Drop all samples.
    pub fn clear(&mut self) {
        for c in &mut self.columns {
            c.clear();
        }
    }
}

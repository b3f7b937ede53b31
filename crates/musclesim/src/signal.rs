//! Built-in signal sources: square wave, sinusoid, constant, and a table read from CSV.

use std::f64::consts::PI;
use std::path::Path;

use crate::error::{Error, Result};

/// A source signal `u(t)`.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// `amplitude` while `frac(f t - phase) < duty`, else 0 (the thesis's excitation; same
    /// convention as `muscle::excitation::SquareWave`: on for the fraction `duty` of each
    /// cycle, starting at `t = phase / f`).
    Square {
        /// Frequency (Hz).
        frequency: f64,
        /// Duty cycle in [0, 1].
        duty: f64,
        /// Value while on.
        amplitude: f64,
        /// Onset as a fraction of the cycle.
        phase: f64,
    },
    /// `offset + amplitude sin(2 pi (f t + phase))`.
    Sine {
        /// Frequency (Hz).
        frequency: f64,
        /// Amplitude.
        amplitude: f64,
        /// Offset.
        offset: f64,
        /// Phase as a fraction of the cycle (0.25 gives a cosine).
        phase: f64,
    },
    /// A constant.
    Constant(f64),
    /// Piecewise-linear interpolation of `(t, y)` points, held constant outside.
    Table {
        /// Strictly increasing times.
        t: Vec<f64>,
        /// Values.
        y: Vec<f64>,
    },
}

impl Signal {
    /// Check the parameters.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Config(m));
        match self {
            Signal::Square {
                frequency,
                duty,
                amplitude,
                phase,
            } => {
                if !(frequency.is_finite() && *frequency > 0.0) {
                    return bad(format!(
                        "square wave: frequency must be > 0, got {frequency}"
                    ));
                }
                if !(0.0..=1.0).contains(duty) {
                    return bad(format!("square wave: duty must be in [0, 1], got {duty}"));
                }
                if !amplitude.is_finite() || !phase.is_finite() {
                    return bad("square wave: amplitude and phase must be finite".into());
                }
            }
            Signal::Sine {
                frequency,
                amplitude,
                offset,
                phase,
            } => {
                if !(frequency.is_finite() && *frequency > 0.0) {
                    return bad(format!("sine: frequency must be > 0, got {frequency}"));
                }
                if !(amplitude.is_finite() && offset.is_finite() && phase.is_finite()) {
                    return bad("sine: amplitude, offset and phase must be finite".into());
                }
            }
            Signal::Constant(c) => {
                if !c.is_finite() {
                    return bad(format!("constant must be finite, got {c}"));
                }
            }
            Signal::Table { t, y } => {
                if t.is_empty() || t.len() != y.len() {
                    return bad("table: needs matching, non-empty time and value columns".into());
                }
                if t.windows(2)
                    .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                {
                    return bad("table: times must be strictly increasing".into());
                }
                if t.iter().chain(y).any(|v| !v.is_finite()) {
                    return bad("table: values must be finite".into());
                }
            }
        }
        Ok(())
    }

    /// Read a table from a CSV file with a header row, taking the named columns.
    pub fn from_csv(path: &Path, time_col: &str, value_col: &str) -> Result<Signal> {
        let mut rdr = csv::Reader::from_path(path).map_err(|e| match e.kind() {
            csv::ErrorKind::Io(_) => Error::Config(format!("{}: {e}", path.display())),
            _ => Error::Csv(e),
        })?;
        let headers = rdr.headers()?.clone();
        let col = |name: &str| -> Result<usize> {
            headers
                .iter()
                .position(|h| h.trim() == name)
                .ok_or_else(|| {
                    let hint = crate::suggest::closest(name, headers.iter())
                        .map(|s| format!("; did you mean '{s}'?"))
                        .unwrap_or_default();
                    Error::Config(format!(
                        "{}: no column named '{name}'{hint}",
                        path.display()
                    ))
                })
        };
        let (ct, cy) = (col(time_col)?, col(value_col)?);
        let (mut t, mut y) = (Vec::new(), Vec::new());
        for (i, rec) in rdr.records().enumerate() {
            let rec = rec?;
            let num = |c: usize| -> Result<f64> {
                let s = rec.get(c).unwrap_or("").trim();
                s.parse().map_err(|_| {
                    Error::Config(format!(
                        "{}: row {}: '{s}' is not a number",
                        path.display(),
                        i + 2
                    ))
                })
            };
            t.push(num(ct)?);
            y.push(num(cy)?);
        }
        let s = Signal::Table { t, y };
        s.validate()?;
        Ok(s)
    }

    /// The value to hold over `[t0, t1)`; for a square wave the value inside the interval
    /// (the master aligns steps with its switches), otherwise the value at `t0`.
    pub fn value_over(&self, t0: f64, t1: f64) -> f64 {
        match self {
            Signal::Square { .. } => self.value(0.5 * (t0 + t1)),
            _ => self.value(t0),
        }
    }

    /// `u(t)` (right-continuous).
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Square {
                frequency,
                duty,
                amplitude,
                phase,
            } => {
                let x = (frequency * t - phase).rem_euclid(1.0);
                if x < *duty {
                    *amplitude
                } else {
                    0.0
                }
            }
            Signal::Sine {
                frequency,
                amplitude,
                offset,
                phase,
            } => offset + amplitude * (2.0 * PI * (frequency * t + phase)).sin(),
            Signal::Constant(c) => *c,
            Signal::Table { t: ts, y } => {
                let n = ts.len();
                if t <= ts[0] {
                    return y[0];
                }
                if t >= ts[n - 1] {
                    return y[n - 1];
                }
                let i = ts.partition_point(|&x| x <= t).saturating_sub(1);
                let w = (t - ts[i]) / (ts[i + 1] - ts[i]);
                y[i] + w * (y[i + 1] - y[i])
            }
        }
    }

    /// Time derivative of order 1 or 2 at `t` (0 for a square wave between switches).
    pub fn derivative(&self, t: f64, order: u32) -> f64 {
        match self {
            Signal::Sine {
                frequency,
                amplitude,
                phase,
                ..
            } => {
                let w = 2.0 * PI * frequency;
                let arg = w * t + 2.0 * PI * phase;
                match order {
                    1 => amplitude * w * arg.cos(),
                    2 => -amplitude * w * w * arg.sin(),
                    _ => 0.0,
                }
            }
            Signal::Table { t: ts, y } if order == 1 => {
                let n = ts.len();
                if n < 2 || t < ts[0] || t >= ts[n - 1] {
                    return 0.0;
                }
                let i = ts.partition_point(|&x| x <= t).saturating_sub(1);
                (y[i + 1] - y[i]) / (ts[i + 1] - ts[i])
            }
            _ => 0.0,
        }
    }

    /// The first time strictly after `t` at which the signal jumps or kinks (square-wave
    /// switches, table breakpoints); infinity if none. Macro steps end there.
    pub fn next_event(&self, t: f64) -> f64 {
        match self {
            Signal::Square {
                frequency,
                duty,
                phase,
                ..
            } => {
                if *duty <= 0.0 || *duty >= 1.0 {
                    return f64::INFINITY;
                }
                let period = 1.0 / frequency;
                let eps = 1e-12 * t.abs().max(period);
                let cycle = (frequency * t - phase).floor();
                let mut best = f64::INFINITY;
                for k in [cycle - 1.0, cycle, cycle + 1.0, cycle + 2.0] {
                    for off in [0.0, *duty] {
                        let ts = (k + phase + off) * period;
                        if ts > t + eps && ts < best {
                            best = ts;
                        }
                    }
                }
                best
            }
            Signal::Table { t: ts, .. } => {
                let eps = 1e-12 * t.abs().max(1.0);
                let i = ts.partition_point(|&x| x <= t + eps);
                ts.get(i).copied().unwrap_or(f64::INFINITY)
            }
            _ => f64::INFINITY,
        }
    }

    /// Frequency of a periodic signal.
    pub fn frequency(&self) -> Option<f64> {
        match self {
            Signal::Square { frequency, .. } | Signal::Sine { frequency, .. } => Some(*frequency),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_matches_the_library_convention() {
        let s = Signal::Square {
            frequency: 2.0,
            duty: 0.4,
            amplitude: 0.8,
            phase: -0.05,
        };
        assert_eq!(s.value(0.0), 0.8);
        assert_eq!(s.value(0.2), 0.0);
        assert_eq!(s.value(0.476), 0.8);
        assert!((s.next_event(0.0) - 0.175).abs() < 1e-12);
        assert!((s.next_event(0.175) - 0.475).abs() < 1e-12);
    }

    #[test]
    fn sine_derivatives() {
        let s = Signal::Sine {
            frequency: 1.5,
            amplitude: 2.0,
            offset: 1.0,
            phase: 0.1,
        };
        let h = 1e-5;
        let t = 0.3;
        let d1 = (s.value(t + h) - s.value(t - h)) / (2.0 * h);
        let d2 = (s.value(t + h) - 2.0 * s.value(t) + s.value(t - h)) / (h * h);
        assert!((d1 - s.derivative(t, 1)).abs() < 1e-6);
        assert!((d2 - s.derivative(t, 2)).abs() < 1e-3);
    }

    #[test]
    fn table_interpolates_and_holds() {
        let s = Signal::Table {
            t: vec![0.0, 1.0, 3.0],
            y: vec![0.0, 2.0, 0.0],
        };
        assert_eq!(s.value(-1.0), 0.0);
        assert_eq!(s.value(0.5), 1.0);
        assert_eq!(s.value(2.0), 1.0);
        assert_eq!(s.value(9.0), 0.0);
        assert_eq!(s.derivative(2.0, 1), -1.0);
        assert_eq!(s.next_event(0.5), 1.0);
        assert!(Signal::Table {
            t: vec![0.0, 0.0],
            y: vec![1.0, 1.0]
        }
        .validate()
        .is_err());
    }
}

//! Excitation signals (spec section 2): the square wave every experiment uses.
//!
//! `u(t) = u_max` while `frac(f t - phase) < D`, else 0: on for the fraction `D` of each
//! cycle, starting at `t = phase / f` (mod `1/f`). Switch times are exact so that an
//! integrator can restart there.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Square-wave excitation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SquareWave {
    /// Frequency `f` (Hz).
    pub frequency: f64,
    /// Duty cycle `D` in `[0, 1]`.
    pub duty: f64,
    /// Amplitude `u_max` in `[0, 1]`.
    pub amplitude: f64,
    /// Onset as a fraction of the cycle (any real; taken mod 1).
    pub phase: f64,
}

impl SquareWave {
    /// Validate the parameters, naming the offending field.
    pub fn validate(&self) -> Result<()> {
        let bad = |f: &str, v: f64, a: &str| Err(Error::param(f, v, a));
        if !(self.frequency.is_finite() && self.frequency > 0.0) {
            return bad("frequency", self.frequency, "must be > 0 Hz");
        }
        if !(0.0..=1.0).contains(&self.duty) {
            return bad("duty", self.duty, "must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.amplitude) {
            return bad("amplitude", self.amplitude, "must be in [0, 1]");
        }
        if !self.phase.is_finite() {
            return bad("phase", self.phase, "must be finite");
        }
        Ok(())
    }

    /// The excitation of the Chapter 3 control condition: 1 Hz, u_max = 1, the duty cycle of
    /// Table 2.3 ([`crate::params::TABLE_2_3_DUTY`]), onset at `t = 0`.
    pub fn chapter3_control() -> Self {
        SquareWave {
            frequency: 1.0,
            duty: crate::params::TABLE_2_3_DUTY,
            amplitude: 1.0,
            phase: 0.0,
        }
    }

    /// The in situ work-loop excitation of Chapter 4 (rat plantaris): 2 Hz, duty 0.4,
    /// onset 5 % of the cycle (25 ms) before the start of shortening (which
    /// [`crate::chain::Motion::sinusoid`] puts at `t = 0`).
    pub fn chapter4(amplitude: f64) -> Self {
        SquareWave {
            frequency: 2.0,
            duty: 0.4,
            amplitude,
            phase: -0.05,
        }
    }

    /// Period `1/f` (s).
    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }

    /// Value at `t` (right-continuous at switches).
    pub fn value(&self, t: f64) -> f64 {
        let x = (self.frequency * t - self.phase).rem_euclid(1.0);
        if x < self.duty {
            self.amplitude
        } else {
            0.0
        }
    }

    /// Value on the open interval `(t0, t1)` that contains no switch.
    pub fn value_between(&self, t0: f64, t1: f64) -> f64 {
        self.value(0.5 * (t0 + t1))
    }

    /// The first switch time strictly after `t` (+ a relative tolerance).
    pub fn next_switch(&self, t: f64) -> f64 {
        if self.duty <= 0.0 || self.duty >= 1.0 {
            return f64::INFINITY;
        }
        let period = self.period();
        let eps = 1e-12 * t.abs().max(period);
        let cycle = (self.frequency * t - self.phase).floor();
        let mut best = f64::INFINITY;
        for k in [cycle - 1.0, cycle, cycle + 1.0, cycle + 2.0] {
            for off in [0.0, self.duty] {
                let ts = (k + self.phase + off) * period;
                if ts > t + eps && ts < best {
                    best = ts;
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_wave_switches() {
        let w = SquareWave {
            frequency: 2.0,
            duty: 0.4,
            amplitude: 0.8,
            phase: -0.05,
        };
        // on from -0.025 s to 0.175 s, period 0.5 s
        assert_eq!(w.value(0.0), 0.8);
        assert_eq!(w.value(0.2), 0.0);
        assert_eq!(w.value(0.474), 0.0);
        assert_eq!(w.value(0.476), 0.8);
        assert!((w.next_switch(0.0) - 0.175).abs() < 1e-12);
        assert!((w.next_switch(0.175) - 0.475).abs() < 1e-12);
        assert!((w.next_switch(0.3) - 0.475).abs() < 1e-12);
        assert!(SquareWave { duty: 1.5, ..w }.validate().is_err());
    }
}

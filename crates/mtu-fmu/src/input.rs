//! The `mtu_length` input between communication points (`canInterpolateInputs`).
//!
//! At each communication point `t_k` the master may set the value `x_k` and, with
//! `fmi2SetRealInputDerivatives`, the first and second time derivatives. The FMU keeps a
//! Taylor polynomial of the master's signal anchored at the last point that brought new
//! input, `M(t) = x + v tau + a tau^2 / 2 + j tau^3 / 6` (`tau = t - t_k`), where the
//! derivatives the master did not supply are estimated from the previous communication
//! points (divided differences), one order above what was supplied:
//!
//! | supplied at `t_k` | `v` | `a` | `j` |
//! |---|---|---|---|
//! | value, order 1, order 2 | given | given | `(a_k - a_{k-1}) / (t_k - t_{k-1})` |
//! | value, order 1 | given | `(v_k - v_{k-1}) / (t_k - t_{k-1})` | 0 |
//! | value only | slope at `t_k` of the parabola through the last three values | its curvature | 0 |
//! | nothing new | the previous `M` continues | | |
//!
//! (With fewer previous points the estimate drops one order: two values give the secant
//! slope and `a = 0`; the first point gives `v = 0`.) **Jumps** of a value-only input: when
//! the parabola through the three previous values misses the new value by more than half of
//! the last change (a smooth signal misses by `O(h^3)`, a jump by about its size), the new
//! value is held (`v = a = 0`) and the values before the jump are forgotten, so a step input
//! is followed without overshoot. With fewer than three previous values there is no such
//! test, and a jump overshoots by the extrapolation (the secant slope: once by the jump's
//! size).
//!
//! The step's end motion is then the cubic Hermite polynomial that **starts at the current
//! end position and velocity** (so the prescribed motion is continuous in position and
//! velocity, `C^1`, and the stiff integrator need not restart at the communication point) and
//! **ends at `M(t_k + h)`, `M'(t_k + h)`**. When the start already agrees with `M` in value
//! and velocity, as for consistent derivatives, the Hermite cubic is exactly the cubic Taylor
//! polynomial `M`. Any mismatch (the master's new sample versus the FMU's extrapolation, or a
//! deliberate jump of the input) is absorbed within one step instead of a position or velocity
//! jump of the prescribed end, which would be an infinite velocity or acceleration of the
//! muscle's end mass.

/// One communication point at which the master's input was sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Position (m).
    pub x: f64,
    /// Velocity in use (supplied or estimated, m/s).
    pub v: f64,
    /// Acceleration in use (supplied or estimated, m/s^2).
    pub a: f64,
}

/// The master's input signal and what was set since the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTrack {
    /// Anchor time of the current polynomial `M`.
    pub t_k: f64,
    /// `[x, v, a, j]` of `M` at `t_k`.
    pub taylor: [f64; 4],
    /// Value set since the last step.
    pub pending_x: Option<f64>,
    /// First derivative set since the last step.
    pub pending_v: Option<f64>,
    /// Second derivative set since the last step.
    pub pending_a: Option<f64>,
    /// The last four communication points with new input, most recent first (four, so
    /// that a sample replaced at the same time still leaves three earlier ones).
    pub history: [Option<Sample>; 4],
}

impl InputTrack {
    /// A constant input `x` from `t`.
    pub fn new(t: f64, x: f64) -> Self {
        InputTrack {
            t_k: t,
            taylor: [x, 0.0, 0.0, 0.0],
            pending_x: Some(x),
            pending_v: None,
            pending_a: None,
            history: [None, None, None, None],
        }
    }

    /// `M(t)` and `M'(t)`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let tau = t - self.t_k;
        let [x, v, a, j] = self.taylor;
        (
            x + tau * (v + tau * (0.5 * a + tau * j / 6.0)),
            v + tau * (a + 0.5 * j * tau),
        )
    }

    /// The value a master reads back: what it set, or the signal at `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.pending_x.unwrap_or_else(|| self.eval(t).0)
    }

    /// True when something was set since the last step.
    pub fn has_pending(&self) -> bool {
        self.pending_x.is_some() || self.pending_v.is_some() || self.pending_a.is_some()
    }

    /// Turns what was set since the last step into the new polynomial `M` anchored at `t`
    /// (see the module documentation), and records the sample.
    pub fn commit(&mut self, t: f64) {
        if !self.has_pending() {
            return;
        }
        let (x_now, v_now) = self.eval(t);
        let x = self.pending_x.take().unwrap_or(x_now);
        let v_set = self.pending_v.take();
        let a_set = self.pending_a.take();
        // Previous samples strictly before t (a second sample at the same time replaces).
        let prev: Vec<Sample> = self
            .history
            .iter()
            .flatten()
            .copied()
            .filter(|s| s.t < t)
            .collect();
        let p1 = prev.first().copied();
        let p2 = prev.get(1).copied();
        let p3 = prev.get(2).copied();
        let mut jump = false;
        let (v, a, j) = match (v_set, a_set) {
            (Some(v), Some(a)) => {
                let j = p1.map_or(0.0, |p| (a - p.a) / (t - p.t));
                (v, a, j)
            }
            (Some(v), None) => {
                let a = p1.map_or(0.0, |p| (v - p.v) / (t - p.t));
                (v, a, 0.0)
            }
            (None, a_set) => {
                // A jump: the parabola through the three previous values misses the new one
                // by more than half the last change (a smooth signal misses by O(h^3)).
                if let (Some(p1), Some(p2), Some(p3)) = (p1, p2, p3) {
                    let (pv, pa) = parabola(p3, p2, p1.t, p1.x);
                    let dt = t - p1.t;
                    let miss = (x - (p1.x + pv * dt + 0.5 * pa * dt * dt)).abs();
                    jump = miss > 0.5 * (x - p1.x).abs() && miss > 1e-12 * x.abs();
                }
                let (v, a) = match (p1, p2) {
                    _ if jump => (0.0, 0.0),
                    (Some(p1), Some(p2)) => parabola(p2, p1, t, x),
                    (Some(p1), None) => ((x - p1.x) / (t - p1.t), 0.0),
                    _ => (
                        if self.history[0].is_some() {
                            v_now
                        } else {
                            0.0
                        },
                        0.0,
                    ),
                };
                (v, a_set.unwrap_or(a), 0.0)
            }
        };
        // Estimates from wildly uneven or tiny intervals can overflow: fall back to the
        // supplied orders only.
        let (v, a, j) = if v.is_finite() && a.is_finite() && j.is_finite() {
            (v, a, j)
        } else {
            (v_set.unwrap_or(0.0), a_set.unwrap_or(0.0), 0.0)
        };
        self.t_k = t;
        self.taylor = [x, v, a, j];
        let s = Sample { t, x, v, a };
        // After a jump the values before it say nothing about the signal after it.
        self.history = if jump {
            [Some(s), None, None, None]
        } else {
            [Some(s), p1, p2, p3]
        };
    }
}

/// Slope and curvature at `t` of the parabola through `p2`, `p1` (earlier) and `(t, x)`.
fn parabola(p2: Sample, p1: Sample, t: f64, x: f64) -> (f64, f64) {
    // Newton divided differences on (t2, t1, t).
    let d1 = (p1.x - p2.x) / (p1.t - p2.t);
    let d0 = (x - p1.x) / (t - p1.t);
    let dd = (d0 - d1) / (t - p2.t);
    // p(s) = x + d0 (s - t) + dd (s - t)(s - t1): p'(t) = d0 + dd (t - t1), p'' = 2 dd.
    (d0 + dd * (t - p1.t), 2.0 * dd)
}

/// Coefficients `[c0, c1, c2, c3]` (in `tau = t - t0`) of the cubic with `p(0) = x0`,
/// `p'(0) = v0`, `p(h) = x1`, `p'(h) = v1`.
pub fn hermite(x0: f64, v0: f64, x1: f64, v1: f64, h: f64) -> [f64; 4] {
    let s = (x1 - x0) / h;
    let c2 = (3.0 * s - 2.0 * v0 - v1) / h;
    let c3 = (v0 + v1 - 2.0 * s) / (h * h);
    [x0, v0, c2, c3]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(c: [f64; 4], tau: f64) -> (f64, f64) {
        (
            ((c[3] * tau + c[2]) * tau + c[1]) * tau + c[0],
            (3.0 * c[3] * tau + 2.0 * c[2]) * tau + c[1],
        )
    }

    #[test]
    fn hermite_meets_its_four_conditions_and_reproduces_a_cubic() {
        let c = hermite(0.04, -0.01, 0.0401, 0.02, 1e-3);
        let (x0, v0) = eval(c, 0.0);
        let (x1, v1) = eval(c, 1e-3);
        assert_eq!((x0, v0), (0.04, -0.01));
        assert!((x1 - 0.0401).abs() < 1e-15 && (v1 - 0.02).abs() < 1e-12);
        // consistent data of a cubic give the cubic back
        let q = [0.04, 0.01, -0.3, 2.0];
        let h = 2e-3;
        let (xe, ve) = eval(q, h);
        let c = hermite(q[0], q[1], xe, ve, h);
        for (a, b) in c.iter().zip(q) {
            assert!((a - b).abs() <= 1e-9 * b.abs(), "{c:?} vs {q:?}");
        }
    }

    #[test]
    fn value_only_input_estimates_slope_and_curvature_from_three_points() {
        // x(t) = 0.04 + 0.01 t - 0.2 t^2 sampled at uneven points
        let f = |t: f64| 0.04 + 0.01 * t - 0.2 * t * t;
        let mut m = InputTrack::new(0.0, f(0.0));
        m.commit(0.0);
        assert_eq!(m.taylor, [f(0.0), 0.0, 0.0, 0.0]);
        m.pending_x = Some(f(0.001));
        m.commit(0.001);
        // secant slope
        assert!((m.taylor[1] - (f(0.001) - f(0.0)) / 0.001).abs() < 1e-12);
        m.pending_x = Some(f(0.003));
        m.commit(0.003);
        assert!((m.taylor[1] - (0.01 - 0.4 * 0.003)).abs() < 1e-10, "{m:?}");
        assert!((m.taylor[2] + 0.4).abs() < 1e-7, "{m:?}");
        // the same time again replaces the sample, it does not divide by zero
        m.pending_x = Some(f(0.003));
        m.commit(0.003);
        assert!(m.taylor.iter().all(|v| v.is_finite()));
        assert!((m.taylor[1] - (0.01 - 0.4 * 0.003)).abs() < 1e-10);
    }

    #[test]
    fn a_step_of_a_value_only_input_is_held_not_extrapolated() {
        let h = 1e-3;
        let mut m = InputTrack::new(0.0, 0.04);
        m.commit(0.0);
        for k in 1..=3 {
            m.pending_x = Some(0.04);
            m.commit(k as f64 * h);
        }
        assert_eq!(m.taylor, [0.04, 0.0, 0.0, 0.0]);
        // step to 0.041: held, the end aims at the new value (no overshoot)
        for k in 4..10 {
            m.pending_x = Some(0.041);
            m.commit(k as f64 * h);
            let (x, v) = m.eval((k + 1) as f64 * h);
            assert_eq!((x, v), (0.041, 0.0), "step {k}: {m:?}");
        }
        // a smooth signal is never taken for a jump
        let f = |t: f64| 0.04 + 0.002 * (4.0 * std::f64::consts::PI * t).cos();
        let mut m = InputTrack::new(0.0, f(0.0));
        m.commit(0.0);
        for k in 1..2000 {
            let t = k as f64 * h;
            m.pending_x = Some(f(t));
            m.commit(t);
            if k > 3 {
                assert!(m.history[3].is_some(), "false jump at step {k}");
                let (x, _) = m.eval(t + h);
                // third-order error: about h^3 x''' = 1e-9 * 0.002 (4 pi)^3 = 4e-9
                assert!((x - f(t + h)).abs() < 6e-9, "step {k}: {x} vs {}", f(t + h));
            }
        }
    }

    #[test]
    fn supplied_derivatives_get_one_estimated_order_more() {
        let mut m = InputTrack::new(0.0, 0.04);
        m.pending_v = Some(0.1);
        m.pending_a = Some(2.0);
        m.commit(0.0);
        assert_eq!(m.taylor, [0.04, 0.1, 2.0, 0.0]);
        m.pending_x = Some(0.05);
        m.pending_v = Some(0.2);
        m.pending_a = Some(2.5);
        m.commit(0.01);
        assert_eq!(m.taylor[..3], [0.05, 0.2, 2.5]);
        assert!((m.taylor[3] - 50.0).abs() < 1e-9);
        // order 1 only: acceleration from the two velocities
        m.pending_x = Some(0.06);
        m.pending_v = Some(0.3);
        m.commit(0.02);
        assert!((m.taylor[2] - 10.0).abs() < 1e-9 && m.taylor[3] == 0.0);
        // nothing new: M continues
        let before = m.clone();
        m.commit(0.03);
        assert_eq!(m, before);
        let (x, v) = m.eval(0.03);
        assert!((x - (0.06 + 0.3 * 0.01 + 5.0 * 1e-4)).abs() < 1e-15);
        assert!((v - 0.4).abs() < 1e-12);
    }
}

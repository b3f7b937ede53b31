//! Excitation-to-activation dynamics (eq. 2.9, Zajac 1989; spec section 2).
//!
//! ```text
//!   da/dt = ( u - a (beta + u (1 - beta)) ) / tau_act
//! ```
//!
//! `u` is the excitation in `[0, 1]` (already scaled by `u_max`), `beta` the ratio of the
//! activation to the deactivation time constant (deactivation time constant =
//! `tau_act / beta`). For constant `u` the equation is linear in `a` with the fixed point
//! `a_inf = u / (beta + u (1 - beta))`, so `a_inf(1) = 1` and `a_inf(0) = 0`.

/// Activation constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activation {
    /// Activation time constant `tau_act` (s).
    pub tau_act: f64,
    /// Ratio of activation to deactivation time constant, `beta` (-).
    pub beta: f64,
}

impl Activation {
    /// `da/dt` for excitation `u` and activation `a`.
    #[inline]
    pub fn rate(&self, u: f64, a: f64) -> f64 {
        (u - a * (self.beta + u * (1.0 - self.beta))) / self.tau_act
    }

    /// `d(da/dt)/da` (the only entry of the activation row of the Jacobian).
    #[inline]
    pub fn rate_da(&self, u: f64) -> f64 {
        -(self.beta + u * (1.0 - self.beta)) / self.tau_act
    }

    /// Steady activation under constant excitation `u`.
    pub fn steady(&self, u: f64) -> f64 {
        u / (self.beta + u * (1.0 - self.beta))
    }

    /// Exact solution after time `dt` at constant `u` (for tests).
    pub fn exact(&self, u: f64, a0: f64, dt: f64) -> f64 {
        let k = (self.beta + u * (1.0 - self.beta)) / self.tau_act;
        let ainf = self.steady(u);
        ainf + (a0 - ainf) * (-k * dt).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_points_and_time_constants() {
        let act = Activation {
            tau_act: 0.025,
            beta: 0.6,
        };
        assert_eq!(act.steady(1.0), 1.0);
        assert_eq!(act.steady(0.0), 0.0);
        assert_eq!(act.rate(1.0, 1.0), 0.0);
        // Rise with u = 1 has time constant tau_act, decay with u = 0 has tau_act / beta.
        assert!((act.rate_da(1.0) + 1.0 / 0.025).abs() < 1e-12);
        assert!((act.rate_da(0.0) + 0.6 / 0.025).abs() < 1e-12);
        let a = act.exact(0.0, 1.0, 0.025 / 0.6);
        assert!((a - (-1f64).exp()).abs() < 1e-12);
    }
}

//! The muscle + oscillator loop of the thesis experiments (Chapters 2, 3 and 6), built from
//! our FMUs by name only (so any FMU with the spec section 11 variable names works).

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::fmu::{Fmu, Value};
use crate::signal::Signal;
use crate::system::{Simulation, SystemSpec};

use super::values::ThesisData;

/// The muscle driving the damped oscillator (Chapters 2, 3 and 6): `mtu.mtu_length` follows
/// `osc.position`, `osc.force` is `mtu.force`, a square-wave excitation `u` drives
/// `mtu.excitation`. The oscillator uses its own scaling (`use_scaling`) with the muscle's
/// root-scale `l0` and `F0`, so `m, k, b ~ s` and `x0 = c3 l0 s` (spec section 4).
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleOscillator {
    /// Muscle preset (`fibre_bundle_fast`, `fibre_bundle_slow`, ...).
    pub preset: String,
    /// Point masses (0 = the massless root model).
    pub n_masses: i32,
    /// Length scale `s`.
    pub scale: f64,
    /// Excitation frequency (Hz).
    pub frequency: f64,
    /// Duty cycle.
    pub duty: f64,
    /// Excitation amplitude `u_max`.
    pub amplitude: f64,
    /// Excitation onset as a fraction of the cycle.
    pub phase: f64,
    /// Initial oscillator position as a multiple of the scaled `l0`.
    pub initial_length: f64,
    /// Further muscle parameters (name, value), e.g. `history_effects`.
    pub muscle_params: Vec<(String, Value)>,
}

impl MuscleOscillator {
    /// The Chapter 3 control condition: fast fibres, f = 1 Hz, u_max = 1, the duty of Table
    /// 2.3 (`table_2_3.duty` of `data/thesis.toml`).
    pub fn chapter3_control(thesis: &ThesisData, n_masses: i32, scale: f64) -> Result<Self> {
        let duty = thesis.get("table_2_3.duty").map_err(Error::Config)?.value;
        Ok(MuscleOscillator {
            preset: "fibre_bundle_fast".into(),
            n_masses,
            scale,
            frequency: 1.0,
            duty,
            amplitude: 1.0,
            phase: 0.0,
            initial_length: 1.2,
            muscle_params: Vec::new(),
        })
    }

    /// Build the system (instantiates the muscle once to read its `l0` and `F0`).
    pub fn build(&self, mtu: &Arc<Fmu>, osc: &Arc<Fmu>) -> Result<SystemSpec> {
        let mut s = SystemSpec::default();
        s.add_component("mtu", mtu.clone())?;
        s.set_parameter("mtu.preset", Value::String(self.preset.clone()))?;
        s.set_parameter("mtu.n_masses", Value::Integer(self.n_masses))?;
        s.set_parameter("mtu.scale", Value::Real(self.scale))?;
        for (k, v) in &self.muscle_params {
            s.set_parameter(&format!("mtu.{k}"), v.clone())?;
        }
        let real = |sim: &mut Simulation, name: &str| -> Result<f64> {
            match sim.read_variable(name)? {
                Value::Real(x) => Ok(x),
                v => Err(Error::Variable(format!("{name} is not a Real: {v:?}"))),
            }
        };
        let (l0, f0) = {
            let mut probe = Simulation::new(&s, &[])?;
            (
                real(&mut probe, "mtu.optimal_length")?,
                real(&mut probe, "mtu.max_isometric_force")?,
            )
        };
        let f0_root = f0 / (self.scale * self.scale);
        s.add_component("osc", osc.clone())?;
        for (k, v) in [
            ("use_scaling", Value::Boolean(true)),
            ("scale", Value::Real(self.scale)),
            ("optimal_length", Value::Real(l0)),
            ("max_isometric_force", Value::Real(f0_root)),
            (
                "initial_position",
                Value::Real(self.initial_length * l0 * self.scale),
            ),
        ] {
            s.set_parameter(&format!("osc.{k}"), v)?;
        }
        s.add_signal(
            "u",
            Signal::Square {
                frequency: self.frequency,
                duty: self.duty,
                amplitude: self.amplitude,
                phase: self.phase,
            },
        )?;
        s.connect("u", "mtu.excitation")?;
        s.connect("osc.position", "mtu.mtu_length")?;
        s.connect("mtu.force", "osc.force")?;
        Ok(s)
    }
}

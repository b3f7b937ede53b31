//! Validated parameter sets, presets (TOML data) and geometric scaling
//! (spec sections 3-5, Table 2.2).
//!
//! Geometry is given at the root scale `s = 1` and scaled by the length scale `s`:
//!
//! ```text
//!   l0 = s l0_root,   A = (pi / 4) (l0 / R)^2  (~ s^2),   F0 = sigma0 A  (~ s^2),
//!   m_m = rho l0 A  (~ s^3),   time not scaled.
//! ```
//!
//! With `R = l0 / diameter` fixed, `sigma0` and `rho` constant, this is exactly Table 2.2.

use crate::activation::Activation;
use crate::metabolics::FibreType;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Where added mass goes (Chapter 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AddedMassPlacement {
    /// All on point mass `index` (1-based from the fixed end; 9 of 16 = 56 % of the length).
    Lumped {
        /// 1-based point-mass index.
        index: usize,
    },
    /// Spread evenly over all `N` point masses.
    Distributed,
}

/// Every parameter of the 1D muscle(-tendon) model. Lengths are root-scale values
/// (multiplied by `scale`); `added_mass` is absolute (kg).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MuscleParams {
    /// Preset name (informational).
    pub name: String,
    /// Fibre type (selects the metabolic constants).
    pub fibre_type: FibreType,
    /// Optimal length `l0` at the root scale (m).
    pub optimal_length: f64,
    /// Maximum isometric stress `sigma0` (Pa).
    pub max_isometric_stress: f64,
    /// Density `rho` (kg/m^3).
    pub density: f64,
    /// Aspect ratio `R = l0 / diameter` (-).
    pub aspect_ratio: f64,
    /// Maximum strain rate `edot0` (1/s).
    pub max_strain_rate: f64,
    /// Activation time constant `tau_act` (s).
    pub tau_act: f64,
    /// Activation/deactivation time-constant ratio `beta` (-).
    pub beta: f64,
    /// Non-dimensional parallel damping `d` (-).
    pub damping: f64,
    /// Geometric length scale `s` (-).
    pub scale: f64,
    /// Number of point masses `N`; 0 = massless root model.
    pub n_masses: usize,
    /// Added mass (kg).
    pub added_mass: f64,
    /// 1-based index of the point mass that carries lumped added mass.
    pub added_mass_index: usize,
    /// Spread added mass over all point masses instead.
    pub added_mass_distributed: bool,
    /// Series tendon present (Chapter 6).
    pub tendon: bool,
    /// Tendon slack length at the root scale (m); scales with `s`.
    pub tendon_slack_length: f64,
    /// Tendon stiffness factor `k_t` (scales the strain axis).
    pub tendon_stiffness_factor: f64,
    /// History-dependent force enhancement / depression (Chapter 3).
    pub history_effects: bool,
}

impl Default for MuscleParams {
    fn default() -> Self {
        // The fast fibre bundle; kept in sync with presets/fibre_bundle_fast.toml by a test.
        MuscleParams {
            name: "fibre_bundle_fast".into(),
            fibre_type: FibreType::Fast,
            optimal_length: 0.02,
            max_isometric_stress: 225e3,
            density: 1060.0,
            aspect_ratio: 100.0,
            max_strain_rate: 10.0,
            tau_act: 0.025,
            beta: 0.6,
            damping: 0.0,
            scale: 1.0,
            n_masses: 0,
            added_mass: 0.0,
            added_mass_index: 9,
            added_mass_distributed: false,
            tendon: false,
            tendon_slack_length: 0.02,
            tendon_stiffness_factor: 1.0,
            history_effects: false,
        }
    }
}

/// Number of point masses of the mass-enhanced model when one is asked for without a
/// number (the thesis's N = 16; Chapter 4's mass 9 of 16 sits at 56 % of the length).
pub const DEFAULT_N_MASSES: usize = 16;

/// Names of the shipped presets.
pub const PRESETS: [&str; 3] = ["fibre_bundle_fast", "fibre_bundle_slow", "rat_plantaris"];

/// TOML text of a shipped preset.
pub fn preset_toml(name: &str) -> Option<&'static str> {
    match name {
        "fibre_bundle_fast" => Some(include_str!("../presets/fibre_bundle_fast.toml")),
        "fibre_bundle_slow" => Some(include_str!("../presets/fibre_bundle_slow.toml")),
        "rat_plantaris" => Some(include_str!("../presets/rat_plantaris.toml")),
        _ => None,
    }
}

/// Quantities derived from [`MuscleParams`] at its scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// Optimal length `l0` (m).
    pub l0: f64,
    /// Cross-sectional area `A` (m^2).
    pub area: f64,
    /// Maximum isometric force `F0` (N).
    pub f0: f64,
    /// Muscle mass `m_m` (kg).
    pub mass: f64,
    /// `F0` of the root-scale muscle (N) (the oscillator's `m = c2 F0_root s`).
    pub f0_root: f64,
    /// Tendon slack length (m), scaled.
    pub tendon_slack: f64,
}

fn check(field: &str, v: f64, ok: bool, allowed: &str) -> Result<()> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::param(field, v, allowed))
    }
}

impl MuscleParams {
    /// Parse TOML (fields not given keep the defaults) and validate.
    pub fn from_toml(text: &str) -> Result<Self> {
        let p: MuscleParams = toml::from_str(text).map_err(|e| Error::Parse {
            what: "muscle parameters".into(),
            message: e.to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// A shipped preset by name (see [`PRESETS`]).
    pub fn preset(name: &str) -> Result<Self> {
        let text = preset_toml(name).ok_or_else(|| {
            Error::param("preset", name, &format!("one of {}", PRESETS.join(", ")))
        })?;
        Self::from_toml(text).map_err(|e| match e {
            Error::Parse { message, .. } => Error::Parse {
                what: format!("preset `{name}`"),
                message,
            },
            other => other,
        })
    }

    /// Reject every value outside its allowed range, naming the field.
    pub fn validate(&self) -> Result<()> {
        check(
            "optimal_length",
            self.optimal_length,
            self.optimal_length > 0.0,
            "must be > 0 m",
        )?;
        check(
            "max_isometric_stress",
            self.max_isometric_stress,
            self.max_isometric_stress > 0.0,
            "must be > 0 Pa",
        )?;
        check(
            "density",
            self.density,
            self.density > 0.0,
            "must be > 0 kg/m^3",
        )?;
        check(
            "aspect_ratio",
            self.aspect_ratio,
            self.aspect_ratio > 0.0,
            "must be > 0",
        )?;
        check(
            "max_strain_rate",
            self.max_strain_rate,
            self.max_strain_rate > 0.0,
            "must be > 0 1/s",
        )?;
        check("tau_act", self.tau_act, self.tau_act > 0.0, "must be > 0 s")?;
        check(
            "beta",
            self.beta,
            self.beta > 0.0 && self.beta <= 1.0,
            "must be in (0, 1]",
        )?;
        check("damping", self.damping, self.damping >= 0.0, "must be >= 0")?;
        check("scale", self.scale, self.scale > 0.0, "must be > 0")?;
        if self.n_masses > 256 {
            return Err(Error::param(
                "n_masses",
                self.n_masses,
                "must be in 0..=256",
            ));
        }
        check(
            "added_mass",
            self.added_mass,
            self.added_mass >= 0.0,
            "must be >= 0 kg",
        )?;
        if self.added_mass > 0.0 && self.n_masses == 0 {
            return Err(Error::param(
                "n_masses",
                0,
                "must be >= 1 when added_mass > 0 (the massless model has no point mass to carry it)",
            ));
        }
        if self.added_mass > 0.0
            && !self.added_mass_distributed
            && (self.added_mass_index == 0 || self.added_mass_index > self.n_masses)
        {
            return Err(Error::param(
                "added_mass_index",
                self.added_mass_index,
                &format!(
                    "must be in 1..={} (1-based point-mass index)",
                    self.n_masses
                ),
            ));
        }
        check(
            "tendon_slack_length",
            self.tendon_slack_length,
            self.tendon_slack_length > 0.0,
            "must be > 0 m",
        )?;
        check(
            "tendon_stiffness_factor",
            self.tendon_stiffness_factor,
            self.tendon_stiffness_factor > 0.0,
            "must be > 0",
        )?;
        Ok(())
    }

    /// Geometry and masses at `scale`.
    pub fn derived(&self) -> Derived {
        let s = self.scale;
        let area_at = |l0: f64| std::f64::consts::FRAC_PI_4 * (l0 / self.aspect_ratio).powi(2);
        let l0 = s * self.optimal_length;
        let area = area_at(l0);
        Derived {
            l0,
            area,
            f0: self.max_isometric_stress * area,
            mass: self.density * l0 * area,
            f0_root: self.max_isometric_stress * area_at(self.optimal_length),
            tendon_slack: s * self.tendon_slack_length,
        }
    }

    /// Activation constants.
    pub fn activation(&self) -> Activation {
        Activation {
            tau_act: self.tau_act,
            beta: self.beta,
        }
    }

    /// Where the added mass goes.
    pub fn added_mass_placement(&self) -> AddedMassPlacement {
        if self.added_mass_distributed {
            AddedMassPlacement::Distributed
        } else {
            AddedMassPlacement::Lumped {
                index: self.added_mass_index,
            }
        }
    }
}

/// The damped harmonic oscillator load of spec section 4, in the thesis's parametrisation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OscillatorParams {
    /// Ratio of natural to driving angular frequency `c1` (-).
    pub c1: f64,
    /// Oscillator mass per root-scale `F0`, `c2` (kg/N).
    pub c2: f64,
    /// Spring rest length per `l0`, `c3` (-).
    pub c3: f64,
    /// Driving frequency `f_d` (Hz): tunes `k` and `b` only.
    pub f_d: f64,
}

impl Default for OscillatorParams {
    /// Table 2.3.
    fn default() -> Self {
        OscillatorParams {
            c1: 1.0941,
            c2: 0.789365,
            c3: 1.30615,
            f_d: 0.859938,
        }
    }
}

/// Duty cycle of Table 2.3 (optimised with the oscillator parameters).
pub const TABLE_2_3_DUTY: f64 = 0.528821;

/// Dimensional oscillator `m x'' = k (x0 - x) - b x' - F`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Load {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Stiffness `k` (N/m).
    pub stiffness: f64,
    /// Damping `b` (N s/m).
    pub damping: f64,
    /// Spring rest length `x0` (m): the muscle length at which the spring is unloaded.
    pub rest_length: f64,
}

impl OscillatorParams {
    /// Validate (all positive and finite).
    pub fn validate(&self) -> Result<()> {
        check("c1", self.c1, self.c1 > 0.0, "must be > 0")?;
        check("c2", self.c2, self.c2 > 0.0, "must be > 0 kg/N")?;
        check("c3", self.c3, self.c3 > 0.0, "must be > 0")?;
        check("f_d", self.f_d, self.f_d > 0.0, "must be > 0 Hz")?;
        Ok(())
    }

    /// The load for a muscle (spec section 4, Table 2.2 scaling):
    /// `m = c2 F0_root s`, `k = m (2 pi c1 f_d)^2`, `b = 4 pi m c1 f_d = 2 sqrt(m k)`,
    /// `x0 = c3 l0` — so `m, k, b ~ s` and `x0 ~ s`.
    pub fn load(&self, muscle: &MuscleParams) -> Load {
        let d = muscle.derived();
        let mass = self.c2 * d.f0_root * muscle.scale;
        let w = 2.0 * std::f64::consts::PI * self.c1 * self.f_d;
        Load {
            mass,
            stiffness: mass * w * w,
            damping: 2.0 * mass * w,
            rest_length: self.c3 * d.l0,
        }
    }
}

impl Load {
    /// Reject non-physical values.
    pub fn validate(&self) -> Result<()> {
        check("mass", self.mass, self.mass > 0.0, "must be > 0 kg")?;
        check(
            "stiffness",
            self.stiffness,
            self.stiffness >= 0.0,
            "must be >= 0 N/m",
        )?;
        check(
            "damping",
            self.damping,
            self.damping >= 0.0,
            "must be >= 0 N s/m",
        )?;
        check(
            "rest_length",
            self.rest_length,
            self.rest_length > 0.0,
            "must be > 0 m",
        )?;
        Ok(())
    }
}

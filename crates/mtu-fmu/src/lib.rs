//! FMI 2.0 Co-Simulation FMU of the muscle-tendon unit (MODEL_SPEC sections 5-8, 11).
//!
//! Wraps [`muscle::simulation::Simulation`] with a prescribed moving end
//! (`EndCondition::Prescribed(Motion::Polynomial)`): the master drives the MTU length and
//! the neural excitation and reads the force, the energy bookkeeping, the six metabolic cost
//! models and a probe point mass. Variable names are the public contract of spec section 11.
//!
//! # Inputs
//!
//! - `excitation` (0..1) is held constant over a step (zero-order hold). A change is a
//!   discontinuity of the right-hand side, so the stiff integrator restarts there; an
//!   unchanged value costs nothing.
//! - `mtu_length` (m) is interpolated (`canInterpolateInputs`, derivatives up to order 2),
//!   see [`input`]: the master's value and derivatives define a Taylor polynomial of its
//!   signal (one order more is estimated from the previous communication points), and each
//!   step follows the cubic Hermite polynomial from the current end position and velocity to
//!   that polynomial's value and slope at the end of the step. The prescribed motion is
//!   therefore always continuous in position and velocity and the integrator is not restarted
//!   at communication points (restarting at every 1 ms point costs about 7x in the Chapter 4
//!   condition). **Without derivatives** (value only) the velocity and acceleration are the
//!   slope and curvature of the parabola through the last three communication values
//!   (secant slope after two, at rest after one): a smooth signal sampled by a master that
//!   knows no derivatives is followed to second order. A jump of the input is recognised (the
//!   parabola through the previous values misses it by more than half the change) and held,
//!   so the end moves to the new value within one step, without overshoot, instead of jumping
//!   (an infinite end velocity). Setting nothing continues the previous polynomial.
//! - Outputs are the values at the FMU's current time, with the inputs that were in force
//!   during the last step: setting an input changes no output before the next `fmi2DoStep`
//!   (no direct feedthrough; the model description declares none).
//!
//! # Parameters
//!
//! All model options of [`muscle::params::MuscleParams`] are parameters (structural ones
//! fixed). `preset` selects `resources/presets/<name>.toml`; a parameter set by the master
//! overrides the preset (see [`params`] for the rule); `curves` names a TOML curve set in
//! `resources/curves/` (`""` = the thesis curves). Everything is validated at
//! `fmi2ExitInitializationMode` by the library (`MuscleParams::validate`, `Chain::new`), and
//! its message, naming the field, is logged with `fmi2Error`. `probe_index` (tunable) picks
//! the point mass the probe outputs follow, 1-based from the fixed end; 0 means mass `N`
//! (the muscle's moving end). Set `metabolics = false` to skip the six cost models (about a
//! third of the run time); the metabolic outputs are then NaN. `integrator` names the
//! integration method ([`muscle::integrate::Method`]: `auto`, the default, `radau5`, the
//! reference, `rodas4` or `dopri5`); an unknown name is rejected when set, naming the choices.
//!
//! # FMU state
//!
//! `fmi2GetFMUstate` clones the model (the library's `Simulation: Clone`); serialization
//! writes a versioned payload (see [`PAYLOAD_VERSION`] and `docs/fmi.md`): the parameter
//! layer, the input track, and the configuration and `Simulation::write_state` snapshot of a
//! running simulation, which is rebuilt from that configuration (not from this instance's
//! parameters or resources) on deserialization.

#![warn(missing_docs)]

pub mod input;
pub mod params;

use std::path::PathBuf;

use fmi2_slave::state::{ByteReader, ByteWriter, StateError};
use fmi2_slave::{
    fmt_num, Context, DefaultExperiment, InstanceInfo, Model, ModelError, ModelInfo, ModelResult,
    Variability, Variable,
};
use muscle::chain::{Chain, EndCondition, Motion, Observation};
use muscle::curves::MuscleCurves;
use muscle::integrate::{Method, Tolerances};
use muscle::metabolics::{CostModel, MetabolicOptions, Rates};
use muscle::params::MuscleParams;
use muscle::simulation::Simulation;

use input::InputTrack;
use params::{Field, Layer, Slot, FIELDS};

/// Value references (stable: they are part of the model description).
pub mod vr {
    pub use crate::params::field_vr::*;
    /// input `excitation` [1]
    pub const EXCITATION: u32 = 0;
    /// input `mtu_length` [m]
    pub const MTU_LENGTH: u32 = 1;
    /// output `force` [N]
    pub const FORCE: u32 = 10;
    /// output `muscle_length` [m]
    pub const MUSCLE_LENGTH: u32 = 11;
    /// output `muscle_velocity` [m/s]
    pub const MUSCLE_VELOCITY: u32 = 12;
    /// output `tendon_length` [m]
    pub const TENDON_LENGTH: u32 = 13;
    /// output `activation` [1]
    pub const ACTIVATION: u32 = 14;
    /// output `work` [J]
    pub const WORK: u32 = 15;
    /// output `kinetic_energy` [J]
    pub const KINETIC_ENERGY: u32 = 16;
    /// output `elastic_energy` [J]
    pub const ELASTIC_ENERGY: u32 = 17;
    /// output `dissipated_energy` [J]
    pub const DISSIPATED_ENERGY: u32 = 18;
    /// output `ce_work` [J]
    pub const CE_WORK: u32 = 19;
    /// output `probe_position` [m]
    pub const PROBE_POSITION: u32 = 20;
    /// output `probe_velocity` [m/s]
    pub const PROBE_VELOCITY: u32 = 21;
    /// output `probe_acceleration` [m/s2]
    pub const PROBE_ACCELERATION: u32 = 22;
    /// First metabolic output: `100 + 10 k + q` for cost model `k` of `CostModel::ALL` and
    /// quantity `q` of [`super::METABOLIC_QUANTITIES`].
    pub const METABOLIC_BASE: u32 = 100;
    /// parameter `preset` (String)
    pub const PRESET: u32 = 200;
    /// parameter `curves` (String)
    pub const CURVES: u32 = 201;
    /// parameter `integrator` (String)
    pub const INTEGRATOR: u32 = 203;
    /// parameter `probe_index` (Integer, tunable)
    pub const PROBE_INDEX: u32 = 230;
    /// parameter `initial_activation`
    pub const INITIAL_ACTIVATION: u32 = 231;
    /// parameter `metabolics` (Boolean)
    pub const METABOLICS: u32 = 232;
    /// parameter `metabolic_heat_floor` (Boolean)
    pub const METABOLIC_HEAT_FLOOR: u32 = 233;
    /// parameter `metabolic_no_negative_power` (Boolean)
    pub const METABOLIC_NO_NEGATIVE_POWER: u32 = 234;
    /// calculated parameter `muscle_mass` [kg]
    pub const MUSCLE_MASS: u32 = 300;
    /// calculated parameter `max_isometric_force` [N]
    pub const MAX_ISOMETRIC_FORCE: u32 = 301;
    /// calculated parameter `scaled_optimal_length` [m]
    pub const SCALED_OPTIMAL_LENGTH: u32 = 302;
    /// calculated parameter `scaled_tendon_slack_length` [m]
    pub const SCALED_TENDON_SLACK_LENGTH: u32 = 303;

    /// Value reference of metabolic quantity `q` (0..5) of cost model `k` (0..6).
    pub const fn metabolic(k: usize, q: usize) -> u32 {
        METABOLIC_BASE + 10 * k as u32 + q as u32
    }
}

/// The five metabolic quantities per cost model: name prefix, unit, description.
pub const METABOLIC_QUANTITIES: [(&str, &str, &str); 5] = [
    ("heat_rate", "W", "heat rate H"),
    ("metabolic_rate", "W", "metabolic rate E = H + Wdot"),
    (
        "metabolic_rate_abs",
        "W",
        "metabolic rate E_abs = H + |Wdot|",
    ),
    (
        "metabolic_energy",
        "J",
        "cumulative metabolic energy, integral of E",
    ),
    (
        "metabolic_energy_abs",
        "J",
        "cumulative metabolic energy, integral of E_abs",
    ),
];

/// Version of this crate's serialized payload (inside the glue's envelope). Version 3 writes
/// the parameter block in the order of the parameter table ([`params::FIELDS`]); a state of
/// an older version is rejected with a message naming both versions.
pub const PAYLOAD_VERSION: u8 = 3;

/// Longest communication step accepted (s); a longer one returns fmi2Discard before the
/// model changes (checked by the glue). The integrator needs at least `h / h_max` (`h_max` =
/// 0.05 s) internal steps, in practice about 1.3 per millisecond in the Chapter 4 condition.
pub const MAX_STEP: f64 = 3600.0;

/// Shortest communication step accepted (s): below it `t + h` loses the step in rounding
/// at the times of interest and the Hermite input polynomial divides by `h`; a shorter step
/// returns fmi2Discard before the model changes (checked by the glue).
pub const MIN_STEP: f64 = 1e-9;

/// Most integrator step attempts (accepted and rejected) one `fmi2DoStep` may take with at
/// most 16 point masses ([`muscle::integrate::Tolerances::max_steps`]); with more masses the
/// budget is scaled by `16 / n_masses` (the cost of a step grows about linearly with N), so
/// the work of one call stays about the same: see [`step_budget`]. Past it the step returns
/// fmi2Discard with the model restored to the start of the step. Far above what smooth
/// inputs need (a 1 s communication step of the Chapter 4 condition takes about 1 300), it
/// bounds the work of a step whatever the inputs.
pub const MAX_STEPS_PER_DO_STEP: u64 = 10_000;

/// The step budget of one `fmi2DoStep` for `n_masses` point masses:
/// `MAX_STEPS_PER_DO_STEP * 16 / max(16, N)` (625 at N = 256).
pub fn step_budget(n_masses: usize) -> u64 {
    MAX_STEPS_PER_DO_STEP * 16 / (n_masses.max(16) as u64)
}

/// The preset whose values are the declared start values.
pub const DEFAULT_PRESET: &str = "rat_plantaris";

/// The configuration a running simulation was built from (serialized with its snapshot).
#[derive(Clone, Debug, PartialEq)]
struct Config {
    params: MuscleParams,
    curves_text: Option<String>,
    metabolics: Option<MetabolicOptions>,
    tol: Tolerances,
    method: Method,
}

impl Config {
    fn build(&self, t0: f64, a0: f64, motion: Motion, u: f64) -> ModelResult<Simulation> {
        let lib = |e: muscle::Error| ModelError::error(e.to_string());
        let curves = match &self.curves_text {
            Some(t) => Some(MuscleCurves::from_toml(t).map_err(lib)?),
            None => None,
        };
        let mut chain = Chain::new(
            self.params.clone(),
            EndCondition::Prescribed(motion),
            curves,
        )
        .map_err(lib)?;
        if let Some(opts) = self.metabolics {
            chain.enable_metabolics(opts);
        }
        chain.set_excitation(u).map_err(lib)?;
        Ok(Simulation::with_method(
            chain,
            t0,
            a0,
            self.tol,
            self.method,
        ))
    }
}

/// Outputs computed lazily once per communication point.
#[derive(Clone, Debug, Default)]
struct Cache {
    obs: Option<Observation>,
    rates: Option<Option<[Rates; 6]>>,
    probe: Option<[f64; 3]>,
}

/// The muscle-tendon FMU model.
#[derive(Clone, Debug)]
pub struct MtuFmu {
    resource_dir: Option<PathBuf>,
    layer: Layer,
    /// The resolved preset (or why it does not resolve).
    preset: Result<MuscleParams, String>,
    curves: String,
    probe_index: i32,
    initial_activation: f64,
    metabolics: bool,
    metabolic_opts: MetabolicOptions,
    start_time: f64,
    tolerance: Option<f64>,
    integrator: Method,
    excitation: f64,
    input: InputTrack,
    config: Option<Config>,
    sim: Option<Simulation>,
    cache: Cache,
    /// Buffer of the start-of-step snapshot (reused; not part of the FMU state).
    step_snapshot: Vec<u8>,
}

fn lib_err(e: muscle::Error) -> ModelError {
    ModelError::error(e.to_string())
}

fn read_method(r: &mut ByteReader<'_>) -> ModelResult<Method> {
    let name = r.str().map_err(state_err)?;
    Method::from_name("integrator", name)
        .map_err(|e| ModelError::error(format!("mtu payload: {e}")))
}

fn state_err(e: StateError) -> ModelError {
    ModelError::error(format!("mtu payload: {e}"))
}

fn default_params() -> MuscleParams {
    params::load_preset(None, DEFAULT_PRESET).unwrap_or_default()
}

impl MtuFmu {
    /// A new instance with every variable at its start value; `resource_dir` is the FMU's
    /// `resources/` folder (presets and curves are looked up there).
    pub fn new(resource_dir: Option<PathBuf>) -> Self {
        let preset = params::load_preset(resource_dir.as_deref(), DEFAULT_PRESET);
        let l0 = default_params().derived().l0;
        MtuFmu {
            resource_dir,
            layer: Layer::new(DEFAULT_PRESET),
            preset,
            curves: String::new(),
            probe_index: 0,
            initial_activation: 0.0,
            metabolics: true,
            metabolic_opts: MetabolicOptions::default(),
            start_time: 0.0,
            tolerance: None,
            integrator: Method::Auto,
            excitation: 0.0,
            input: InputTrack::new(0.0, l0),
            config: None,
            sim: None,
            cache: Cache::default(),
            step_snapshot: Vec::new(),
        }
    }

    /// The parameters in effect: those of the running simulation, else the preset with the
    /// master's explicit values applied.
    pub fn effective_params(&self) -> Result<MuscleParams, String> {
        if let Some(c) = &self.config {
            return Ok(c.params.clone());
        }
        self.preset
            .as_ref()
            .map(|p| self.layer.apply(p))
            .map_err(Clone::clone)
    }

    /// Parameters for display before initialization: like [`MtuFmu::effective_params`], but
    /// an unresolvable preset falls back to the declared start values.
    fn shown_params(&self) -> MuscleParams {
        self.effective_params()
            .unwrap_or_else(|_| self.layer.apply(&default_params()))
    }

    /// The running simulation (after `fmi2ExitInitializationMode`).
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    fn config(&self) -> ModelResult<Config> {
        let params = self.effective_params().map_err(ModelError::error)?;
        params.validate().map_err(lib_err)?;
        let curves_text = match params::curves_path(self.resource_dir.as_deref(), &self.curves)
            .map_err(ModelError::error)?
        {
            Some(p) => Some(std::fs::read_to_string(&p).map_err(|e| {
                ModelError::error(format!(
                    "invalid parameter `curves` = \"{}\": cannot read {}: {e}",
                    self.curves,
                    p.display()
                ))
            })?),
            None => None,
        };
        let tol = match self.tolerance {
            Some(t) => Tolerances {
                rtol: t,
                atol: t,
                max_steps: step_budget(params.n_masses),
                ..Default::default()
            },
            None => Tolerances {
                max_steps: step_budget(params.n_masses),
                ..Default::default()
            },
        };
        Ok(Config {
            params,
            curves_text,
            metabolics: self.metabolics.then_some(self.metabolic_opts),
            tol,
            method: self.integrator,
        })
    }

    fn check_probe(&self, index: i32, params: &MuscleParams) -> ModelResult {
        let n = params.n_masses.max(1) as i32;
        if index < 0 || index > n {
            return Err(ModelError::error(format!(
                "invalid parameter `probe_index` = {index}: must be in 0..={n} (1-based point mass from the fixed end, 0 = mass N)"
            )));
        }
        Ok(())
    }

    /// The motion at the start: the master's polynomial at `t0`.
    fn start_motion(&self) -> Motion {
        let [x, v, a, j] = self.input.taylor;
        Motion::Polynomial {
            t0: self.input.t_k,
            c: [x, v, 0.5 * a, j / 6.0],
        }
    }

    /// A simulation at the start time for outputs read in initialization mode.
    fn preview(&self) -> ModelResult<Simulation> {
        let cfg = self.config()?;
        let mut input = self.input.clone();
        input.commit(self.start_time);
        let [x, v, a, j] = input.taylor;
        let motion = Motion::Polynomial {
            t0: input.t_k,
            c: [x, v, 0.5 * a, j / 6.0],
        };
        cfg.build(
            self.start_time,
            self.initial_activation,
            motion,
            self.excitation,
        )
    }

    fn observation(&mut self) -> ModelResult<Observation> {
        if let Some(o) = &self.cache.obs {
            return Ok(o.clone());
        }
        let o = match &self.sim {
            Some(s) => s.observe(),
            None => self.preview()?.observe(),
        };
        self.cache.obs = Some(o.clone());
        Ok(o)
    }

    fn rates(&mut self) -> ModelResult<Option<[Rates; 6]>> {
        if let Some(r) = self.cache.rates {
            return Ok(r);
        }
        let r = match &self.sim {
            Some(s) => s.metabolic_rates(),
            None => self.preview()?.metabolic_rates(),
        };
        self.cache.rates = Some(r);
        Ok(r)
    }

    fn probe(&mut self) -> ModelResult<[f64; 3]> {
        if let Some(p) = self.cache.probe {
            return Ok(p);
        }
        let preview;
        let sim = match &self.sim {
            Some(s) => s,
            None => {
                preview = self.preview()?;
                &preview
            }
        };
        let chain = sim.chain();
        let n = chain.n_segments();
        let j = match self.probe_index {
            0 => n,
            i => (i as usize).min(n),
        };
        let (x, v) = chain.node_kinematics(sim.t(), sim.y());
        let acc = chain.node_accelerations(sim.t(), sim.y());
        let p = [x[j], v[j], acc[j - 1]];
        self.cache.probe = Some(p);
        Ok(p)
    }

    fn metabolic_output(&mut self, r: u32) -> ModelResult<f64> {
        let off = (r - vr::METABOLIC_BASE) as usize;
        let (k, q) = (off / 10, off % 10);
        if !self.metabolics {
            return Ok(f64::NAN);
        }
        let energies = match &self.sim {
            Some(s) => s.metabolic_energies(),
            None => Some([(0.0, 0.0); 6]),
        };
        let rates = self.rates()?;
        let (Some(rates), Some(energies)) = (rates, energies) else {
            return Ok(f64::NAN);
        };
        Ok(match q {
            0 => rates[k].heat,
            1 => rates[k].e,
            2 => rates[k].e_abs,
            3 => energies[k].0,
            _ => energies[k].1,
        })
    }

    /// Advances the simulation by one communication step (see the crate documentation).
    /// Any failure (the step budget used up, an integration failure, an invalid
    /// extrapolated input, a non-finite output) returns fmi2Discard with the model restored
    /// to the start of the step.
    pub fn step(&mut self, t: f64, h: f64, ctx: &mut Context) -> ModelResult {
        if self.sim.is_none() {
            return Err(ModelError::error("the model is not initialized"));
        }
        // The start-of-step state: the library's snapshot into a reused buffer (a few
        // hundred bytes; cloning the simulation would copy its matrices every step).
        let mut snap = std::mem::take(&mut self.step_snapshot);
        snap.clear();
        if let Some(sim) = &self.sim {
            sim.write_state(&mut snap);
        }
        let saved_input = self.input.clone();
        self.cache = Cache::default();
        let r = self.try_step(t, h, ctx);
        let out = match r {
            Ok(()) => Ok(()),
            Err(e) => {
                // a first-step restart may have replaced the simulation: rebuild it from the
                // configuration, then restore the snapshot
                if let (Some(cfg), Some(sim)) = (&self.config, &mut self.sim) {
                    if sim.read_state(&snap).is_err() {
                        let mut fresh =
                            cfg.build(t, 0.0, Motion::Constant(cfg.params.derived().l0), 0.0)?;
                        fresh.read_state(&snap).map_err(|e2| {
                            ModelError::Fatal(format!(
                                "restoring the start of the step failed: {e2}"
                            ))
                        })?;
                        *sim = fresh;
                    }
                }
                self.input = saved_input;
                self.cache = Cache::default();
                Err(ModelError::Discard(format!(
                    "{e}; the model is left at t = {} (a smaller step, or restoring a saved FMU state, may help)",
                    fmt_num(t)
                )))
            }
        };
        self.step_snapshot = snap;
        out
    }

    /// The first-step input jump (see `docs/fmi.md`): a master that does not pass the
    /// connected initial values sets `mtu_length` for the first time at the first step.
    /// The input track is restarted from that value and the simulation re-initialized
    /// there, with a logged warning; without this the jump from the start value is an
    /// input with a single previous sample, which the extrapolation overshoots.
    fn restart_at_first_step(&mut self, t: f64, ctx: &mut Context) -> Result<(), String> {
        let Some(x) = self.input.pending_x else {
            return Ok(());
        };
        let x_init = self.input.eval(t).0;
        if (x - x_init).abs() <= 1e-12 * x_init.abs().max(x.abs()) {
            return Ok(());
        }
        let Some(cfg) = self.config.clone() else {
            return Ok(());
        };
        let mut track = InputTrack::new(t, x);
        track.pending_v = self.input.pending_v;
        track.pending_a = self.input.pending_a;
        track.commit(t);
        let [x0, v, a, j] = track.taylor;
        let motion = Motion::Polynomial {
            t0: t,
            c: [x0, v, 0.5 * a, j / 6.0],
        };
        let sim = cfg
            .build(t, self.initial_activation, motion, self.excitation)
            .map_err(|e| e.message().to_owned())?;
        ctx.warn(&format!(
            "fmi2DoStep: mtu_length is {} m at the first step but was {} m at initialization (the master did not pass the connected initial value): the input track restarts from {} m and the muscle is re-initialized there at t = {}; set the initial value in initialization mode to avoid this",
            fmt_num(x),
            fmt_num(x_init),
            fmt_num(x),
            fmt_num(t)
        ));
        self.input = track;
        self.sim = Some(sim);
        Ok(())
    }

    fn try_step(&mut self, t: f64, h: f64, ctx: &mut Context) -> Result<(), String> {
        let lib = |e: muscle::Error| e.to_string();
        if self.sim.as_ref().is_some_and(|s| s.t() == self.start_time) {
            self.restart_at_first_step(t, ctx)?;
        }
        let Some(sim) = self.sim.as_mut() else {
            return Err("the model is not initialized".into());
        };
        sim.set_excitation(self.excitation).map_err(lib)?;
        self.input.commit(t);
        let (x0, v0) = match sim.chain().end() {
            EndCondition::Prescribed(m) => {
                let (x, v, _) = m.eval(t);
                (x, v)
            }
            EndCondition::Load(_) => return Err("the end is not prescribed".into()),
        };
        let (x1, v1) = self.input.eval(t + h);
        if !(x1.is_finite() && v1.is_finite() && x1 > 0.0) {
            return Err(format!(
                "mtu_length extrapolated from the input and its derivatives to {} m (velocity {} m/s) at t = {}: must be finite and > 0",
                fmt_num(x1),
                fmt_num(v1),
                fmt_num(t + h)
            ));
        }
        let c = input::hermite(x0, v0, x1, v1, h);
        sim.set_motion(Motion::Polynomial { t0: t, c }, false)
            .map_err(lib)?;
        sim.advance_to(t + h).map_err(lib)?;
        let o = sim.observe();
        let checked = [
            ("force", o.force),
            ("muscle_length", o.muscle_length),
            ("muscle_velocity", o.muscle_velocity),
            ("tendon_length", o.tendon_length),
            ("activation", o.activation),
            ("work", o.work),
            ("kinetic_energy", o.kinetic),
            ("elastic_energy", o.elastic),
            ("dissipated_energy", o.dissipated),
            ("ce_work", o.ce_work),
        ];
        if let Some((name, x)) = checked.iter().find(|(_, x)| !x.is_finite()) {
            return Err(format!(
                "output `{name}` would be {x} at t = {}",
                fmt_num(t + h)
            ));
        }
        // the outputs at t + h, for the master's reads
        self.cache.obs = Some(o);
        Ok(())
    }

    /// The parameter block of the payload: the name, then every [`FIELDS`] entry in table
    /// order.
    fn write_params(w: &mut ByteWriter, p: &MuscleParams) {
        w.str(&p.name);
        let mut p = p.clone();
        for f in FIELDS {
            match f.slot(&mut p) {
                Slot::Real(x) => w.f64(*x),
                Slot::Index(x) => w.u64(*x as u64),
                Slot::Bool(x) => w.bool(*x),
                Slot::Fibre(x) => w.str(params::fibre_name(*x)),
            };
        }
    }

    fn read_params(r: &mut ByteReader) -> ModelResult<MuscleParams> {
        let mut p = MuscleParams {
            name: r.str().map_err(state_err)?.to_owned(),
            ..Default::default()
        };
        for f in FIELDS {
            match f.slot(&mut p) {
                Slot::Real(x) => *x = r.f64().map_err(state_err)?,
                Slot::Index(x) => {
                    *x = usize::try_from(r.u64().map_err(state_err)?)
                        .map_err(|_| ModelError::error("mtu payload: index out of range"))?
                }
                Slot::Bool(x) => *x = r.bool().map_err(state_err)?,
                Slot::Fibre(x) => {
                    *x = params::parse_fibre(r.str().map_err(state_err)?)
                        .map_err(ModelError::error)?
                }
            }
        }
        Ok(p)
    }
}

fn opt_f64(w: &mut ByteWriter, v: Option<f64>) {
    w.bool(v.is_some()).f64(v.unwrap_or(0.0));
}

fn read_opt_f64(r: &mut ByteReader) -> ModelResult<Option<f64>> {
    let some = r.bool().map_err(state_err)?;
    let v = r.f64().map_err(state_err)?;
    Ok(some.then_some(v))
}

impl Model for MtuFmu {
    fn info() -> ModelInfo {
        let mut i = ModelInfo::new("mtu", "mtu");
        i.description = "Mass-enhanced Hill-type muscle-tendon unit (Ross thesis, MODEL_SPEC sections 5-8) with a prescribed MTU length: N point masses and Hill segments, optional series tendon and history element, energy bookkeeping and six metabolic cost models; error-controlled integration (parameter integrator: auto, radau5, rodas4, dopri5)".into();
        i.author = "muscle-mass project".into();
        i.version = env!("CARGO_PKG_VERSION").into();
        i.license = "MIT OR Apache-2.0".into();
        i.max_input_derivative_order = 2;
        i.max_output_derivative_order = 0;
        i.min_step_size = MIN_STEP;
        i.max_step_size = MAX_STEP;
        i.default_experiment = Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 2.0,
            step_size: 1e-3,
        });
        i
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        use Variability::{Fixed, Tunable};
        let p = default_params();
        let d = p.derived();
        let out = |r: u32, name: &str, unit: &str, desc: &str| {
            Variable::real(r, name)
                .output()
                .unit(unit)
                .depends_on(&[])
                .description(desc)
        };
        let mut v = vec![
            Variable::real(EXCITATION, "excitation").input().start(0.0).unit("1").min(0.0).max(1.0)
                .description("Neural excitation u in [0, 1], held constant over a step (a change restarts the integrator)"),
            Variable::real(MTU_LENGTH, "mtu_length").input().start(d.l0).unit("m").min(0.0).max(100.0)
                .description("Position of the moving end = MTU length (the muscle length without a tendon); interpolated with input derivatives up to order 2, or from the last three values without them"),
            out(FORCE, "force", "N", "Tension at the moving end F_end (spec section 5; the tendon force with a tendon)"),
            out(MUSCLE_LENGTH, "muscle_length", "m", "Length of the muscle belly (position of mass N, sum of the segments)"),
            out(MUSCLE_VELOCITY, "muscle_velocity", "m/s", "Velocity of the muscle belly's end (negative when shortening)"),
            out(TENDON_LENGTH, "tendon_length", "m", "Tendon length (0 without a tendon)"),
            out(ACTIVATION, "activation", "1", "Activation a"),
            out(WORK, "work", "J", "Cumulative mechanical work done by the MTU on its end, integral of -F dl"),
            out(KINETIC_ENERGY, "kinetic_energy", "J", "Kinetic energy of the point masses"),
            out(ELASTIC_ENERGY, "elastic_energy", "J", "Elastic energy: passive elements plus the tendon"),
            out(DISSIPATED_ENERGY, "dissipated_energy", "J", "Cumulative energy dissipated by damping"),
            out(CE_WORK, "ce_work", "J", "Cumulative work of the contractile elements (W_CE = work + dK + dU + dissipated)"),
            out(PROBE_POSITION, "probe_position", "m", "Position of point mass probe_index from the fixed end"),
            out(PROBE_VELOCITY, "probe_velocity", "m/s", "Velocity of point mass probe_index"),
            out(PROBE_ACCELERATION, "probe_acceleration", "m/s2", "Acceleration of point mass probe_index"),
        ];
        for (k, m) in CostModel::ALL.iter().enumerate() {
            for (q, (prefix, unit, what)) in METABOLIC_QUANTITIES.iter().enumerate() {
                let desc = format!(
                    "{} of the whole muscle, cost model {} ({}); NaN when metabolics = false",
                    what,
                    m.name().to_uppercase(),
                    m.reference()
                );
                v.push(out(
                    metabolic(k, q),
                    &format!("{prefix}_{}", m.name()),
                    unit,
                    &desc,
                ));
            }
        }
        v.extend([
            Variable::string(PRESET, "preset").parameter(Fixed).start(DEFAULT_PRESET)
                .description("Name of a TOML preset in resources/presets/ (fibre_bundle_fast, fibre_bundle_slow, rat_plantaris); parameters set by the master override it"),
            Variable::string(CURVES, "curves").parameter(Fixed).start("")
                .description("TOML curve set: empty = the thesis curves; a file in resources/curves/ (e.g. thesis.toml); or an absolute path"),
            Variable::string(INTEGRATOR, "integrator").parameter(Fixed).start(Method::Auto.name())
                .description("Integration method: auto (the default; under the prescribed MTU length it is Radau IIA), radau5 (Radau IIA, the reference), rodas4 (Rosenbrock RODAS4, one LU per step) or dopri5 (explicit Dormand-Prince 5(4), for the massless model only: it crawls on a stiff chain)"),
            Variable::integer(PROBE_INDEX, "probe_index").parameter(Tunable).start(0).min(0.0).max(256.0)
                .description("Point mass followed by the probe outputs, 1-based from the fixed end; 0 = mass N (the muscle's moving end)"),
            Variable::real(INITIAL_ACTIVATION, "initial_activation").parameter(Fixed).start(0.0).unit("1").min(0.0).max(1.0)
                .description("Activation at the start time"),
            Variable::boolean(METABOLICS, "metabolics").parameter(Fixed).start(true)
                .description("Integrate the six metabolic cost models (false: faster, metabolic outputs NaN)"),
            Variable::boolean(METABOLIC_HEAT_FLOOR, "metabolic_heat_floor").parameter(Fixed).start(false)
                .description("OpenSim's 1 W/kg minimum heat rate (off = the thesis)"),
            Variable::boolean(METABOLIC_NO_NEGATIVE_POWER, "metabolic_no_negative_power").parameter(Fixed).start(false)
                .description("Raise the heat rate so that E >= 0 (OpenSim option; off = the thesis)"),
            Variable::real(MUSCLE_MASS, "muscle_mass").calculated_parameter(Fixed).unit("kg")
                .description("Muscle mass m_m at the scale (without added mass)"),
            Variable::real(MAX_ISOMETRIC_FORCE, "max_isometric_force").calculated_parameter(Fixed).unit("N")
                .description("Maximum isometric force F0 at the scale"),
            Variable::real(SCALED_OPTIMAL_LENGTH, "scaled_optimal_length").calculated_parameter(Fixed).unit("m")
                .description("Optimal length at the scale, s l0"),
            Variable::real(SCALED_TENDON_SLACK_LENGTH, "scaled_tendon_slack_length").calculated_parameter(Fixed).unit("m")
                .description("Tendon slack length at the scale"),
        ]);
        v.extend(FIELDS.iter().map(|f| f.variable(&p)));
        // value-reference order (the order of the model description)
        v.sort_by_key(|x| x.vr);
        v
    }

    fn instantiate(info: &InstanceInfo, _ctx: &mut Context) -> ModelResult<Self> {
        Ok(MtuFmu::new(info.resource_dir.clone()))
    }

    fn setup_experiment(
        &mut self,
        start_time: f64,
        _stop_time: Option<f64>,
        tolerance: Option<f64>,
        ctx: &mut Context,
    ) -> ModelResult {
        if let Some(t) = tolerance {
            if !(t > 0.0 && t < 1.0) {
                return Err(ModelError::error(format!(
                    "tolerance {t} must be in (0, 1)"
                )));
            }
            ctx.event(&format!("integrator rtol = atol = {t}"));
        }
        self.start_time = start_time;
        self.tolerance = tolerance;
        self.input.t_k = start_time;
        self.cache = Cache::default();
        Ok(())
    }

    fn exit_initialization_mode(&mut self, ctx: &mut Context) -> ModelResult {
        let cfg = self.config()?;
        self.check_probe(self.probe_index, &cfg.params)?;
        self.input.commit(self.start_time);
        let sim = cfg.build(
            self.start_time,
            self.initial_activation,
            self.start_motion(),
            self.excitation,
        )?;
        ctx.event(&format!(
            "mtu: preset {}, N = {}, s = {}, m_m = {:e} kg, F0 = {:e} N, {} states",
            self.layer.preset,
            cfg.params.n_masses,
            cfg.params.scale,
            cfg.params.derived().mass,
            cfg.params.derived().f0,
            sim.y().len()
        ));
        self.config = Some(cfg);
        self.sim = Some(sim);
        self.cache = Cache::default();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, ctx: &mut Context) -> ModelResult {
        self.step(t, h, ctx)
    }

    fn outputs_checked_by_model(&self) -> bool {
        // try_step checks the observation (force, lengths, energies); the probe and
        // metabolic outputs are computed only when read, and fmi2GetReal refuses a
        // non-finite one
        true
    }

    fn output_not_computed(&self, r: u32) -> bool {
        // documented: the metabolic outputs are NaN when metabolics = false
        !self.metabolics && (vr::METABOLIC_BASE..vr::METABOLIC_BASE + 60).contains(&r)
    }

    fn get_real(&mut self, r: u32) -> ModelResult<f64> {
        use vr::*;
        let t = self.sim.as_ref().map_or(self.start_time, |s| s.t());
        if let Some(f) = Field::from_vr(r) {
            return match f.slot(&mut self.shown_params()) {
                Slot::Real(x) => Ok(*x),
                _ => Err(ModelError::error(format!("no Real variable with vr {r}"))),
            };
        }
        Ok(match r {
            EXCITATION => self.excitation,
            MTU_LENGTH => self.input.value(t),
            FORCE => self.observation()?.force,
            MUSCLE_LENGTH => self.observation()?.muscle_length,
            MUSCLE_VELOCITY => self.observation()?.muscle_velocity,
            TENDON_LENGTH => self.observation()?.tendon_length,
            ACTIVATION => self.observation()?.activation,
            WORK => self.observation()?.work,
            KINETIC_ENERGY => self.observation()?.kinetic,
            ELASTIC_ENERGY => self.observation()?.elastic,
            DISSIPATED_ENERGY => self.observation()?.dissipated,
            CE_WORK => self.observation()?.ce_work,
            PROBE_POSITION => self.probe()?[0],
            PROBE_VELOCITY => self.probe()?[1],
            PROBE_ACCELERATION => self.probe()?[2],
            METABOLIC_BASE..=159 => self.metabolic_output(r)?,
            INITIAL_ACTIVATION => self.initial_activation,
            MUSCLE_MASS => self.shown_params().derived().mass,
            MAX_ISOMETRIC_FORCE => self.shown_params().derived().f0,
            SCALED_OPTIMAL_LENGTH => self.shown_params().derived().l0,
            SCALED_TENDON_SLACK_LENGTH => self.shown_params().derived().tendon_slack,
            _ => return Err(ModelError::error(format!("no Real variable with vr {r}"))),
        })
    }

    fn set_real(&mut self, r: u32, value: f64, _ctx: &mut Context) -> ModelResult {
        self.cache = Cache::default();
        if let Some(f) = Field::from_vr(r) {
            let Slot::Real(x) = f.slot(&mut self.layer.explicit) else {
                return Err(ModelError::error(format!("no Real variable with vr {r}")));
            };
            *x = value;
            self.layer.mark(f);
            return Ok(());
        }
        match r {
            vr::EXCITATION => self.excitation = value,
            vr::MTU_LENGTH => {
                // A new value at this communication point; derivatives set before it in the
                // same round stay (the order of SetReal and SetRealInputDerivatives is free).
                self.input.pending_x = Some(value);
            }
            vr::INITIAL_ACTIVATION => self.initial_activation = value,
            _ => return Err(ModelError::error(format!("vr {r} cannot be set"))),
        }
        Ok(())
    }

    fn get_integer(&mut self, r: u32) -> ModelResult<i32> {
        if let Some(f) = Field::from_vr(r) {
            return match f.slot(&mut self.shown_params()) {
                Slot::Index(x) => Ok(*x as i32),
                _ => Err(ModelError::error(format!(
                    "no Integer variable with vr {r}"
                ))),
            };
        }
        match r {
            vr::PROBE_INDEX => Ok(self.probe_index),
            _ => Err(ModelError::error(format!(
                "no Integer variable with vr {r}"
            ))),
        }
    }

    fn set_integer(&mut self, r: u32, value: i32, _ctx: &mut Context) -> ModelResult {
        self.cache = Cache::default();
        if let Some(f) = Field::from_vr(r) {
            let Slot::Index(x) = f.slot(&mut self.layer.explicit) else {
                return Err(ModelError::error(format!(
                    "no Integer variable with vr {r}"
                )));
            };
            // the declared minimum (checked by the glue) is not negative
            *x = usize::try_from(value).unwrap_or(0);
            self.layer.mark(f);
            return Ok(());
        }
        match r {
            vr::PROBE_INDEX => {
                if let Some(c) = &self.config {
                    self.check_probe(value, &c.params)?;
                }
                self.probe_index = value;
            }
            _ => {
                return Err(ModelError::error(format!(
                    "no Integer variable with vr {r}"
                )))
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, r: u32) -> ModelResult<bool> {
        if let Some(f) = Field::from_vr(r) {
            return match f.slot(&mut self.shown_params()) {
                Slot::Bool(x) => Ok(*x),
                _ => Err(ModelError::error(format!(
                    "no Boolean variable with vr {r}"
                ))),
            };
        }
        match r {
            vr::METABOLICS => Ok(self.metabolics),
            vr::METABOLIC_HEAT_FLOOR => Ok(self.metabolic_opts.heat_floor_1w_per_kg),
            vr::METABOLIC_NO_NEGATIVE_POWER => Ok(self.metabolic_opts.no_negative_power),
            _ => Err(ModelError::error(format!(
                "no Boolean variable with vr {r}"
            ))),
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool, _ctx: &mut Context) -> ModelResult {
        self.cache = Cache::default();
        if let Some(f) = Field::from_vr(r) {
            let Slot::Bool(x) = f.slot(&mut self.layer.explicit) else {
                return Err(ModelError::error(format!(
                    "no Boolean variable with vr {r}"
                )));
            };
            *x = value;
            self.layer.mark(f);
            return Ok(());
        }
        match r {
            vr::METABOLICS => self.metabolics = value,
            vr::METABOLIC_HEAT_FLOOR => self.metabolic_opts.heat_floor_1w_per_kg = value,
            vr::METABOLIC_NO_NEGATIVE_POWER => self.metabolic_opts.no_negative_power = value,
            _ => {
                return Err(ModelError::error(format!(
                    "no Boolean variable with vr {r}"
                )))
            }
        }
        Ok(())
    }

    fn get_string(&mut self, r: u32) -> ModelResult<String> {
        if let Some(f) = Field::from_vr(r) {
            return match f.slot(&mut self.shown_params()) {
                Slot::Fibre(x) => Ok(params::fibre_name(*x).to_owned()),
                _ => Err(ModelError::error(format!("no String variable with vr {r}"))),
            };
        }
        match r {
            vr::PRESET => Ok(self.layer.preset.clone()),
            vr::CURVES => Ok(self.curves.clone()),
            vr::INTEGRATOR => Ok(self.integrator.name().to_owned()),
            _ => Err(ModelError::error(format!("no String variable with vr {r}"))),
        }
    }

    fn set_string(&mut self, r: u32, value: &str, _ctx: &mut Context) -> ModelResult {
        self.cache = Cache::default();
        if let Some(f) = Field::from_vr(r) {
            let Slot::Fibre(x) = f.slot(&mut self.layer.explicit) else {
                return Err(ModelError::error(format!("no String variable with vr {r}")));
            };
            *x = params::parse_fibre(value).map_err(ModelError::error)?;
            self.layer.mark(f);
            return Ok(());
        }
        match r {
            vr::PRESET => {
                self.layer.preset = value.to_owned();
                // Resolved now for the getters; an invalid name is reported at
                // fmi2ExitInitializationMode.
                self.preset = params::load_preset(self.resource_dir.as_deref(), value);
            }
            vr::CURVES => self.curves = value.to_owned(),
            vr::INTEGRATOR => {
                self.integrator = Method::from_name("integrator", value).map_err(lib_err)?;
            }
            _ => return Err(ModelError::error(format!("no String variable with vr {r}"))),
        }
        Ok(())
    }

    fn set_real_input_derivative(
        &mut self,
        r: u32,
        order: u32,
        value: f64,
        _ctx: &mut Context,
    ) -> ModelResult {
        match (r, order) {
            (vr::MTU_LENGTH, 1) => self.input.pending_v = Some(value),
            (vr::MTU_LENGTH, 2) => self.input.pending_a = Some(value),
            (vr::EXCITATION, _) => {
                return Err(ModelError::error(
                    "excitation is held constant over a step (zero-order hold): only mtu_length takes input derivatives",
                ))
            }
            _ => {
                return Err(ModelError::error(format!(
                    "no input derivative of order {order} for vr {r}"
                )))
            }
        }
        Ok(())
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut w = ByteWriter::new(out);
        w.u8(PAYLOAD_VERSION);
        // parameter layer
        w.str(&self.layer.preset).u32(self.layer.set);
        Self::write_params(&mut w, &self.layer.explicit);
        w.str(&self.curves)
            .i32(self.probe_index)
            .f64(self.initial_activation);
        w.bool(self.metabolics)
            .bool(self.metabolic_opts.heat_floor_1w_per_kg)
            .bool(self.metabolic_opts.no_negative_power);
        w.f64(self.start_time);
        opt_f64(&mut w, self.tolerance);
        w.str(self.integrator.name());
        w.f64(self.excitation);
        // input track
        let i = &self.input;
        w.f64(i.t_k).f64s(&i.taylor);
        opt_f64(&mut w, i.pending_x);
        opt_f64(&mut w, i.pending_v);
        opt_f64(&mut w, i.pending_a);
        for s in &i.history {
            w.bool(s.is_some());
            let s = s.unwrap_or(input::Sample {
                t: 0.0,
                x: 0.0,
                v: 0.0,
                a: 0.0,
            });
            w.f64(s.t).f64(s.x).f64(s.v).f64(s.a);
        }
        // running simulation: its configuration and snapshot
        match (&self.config, &self.sim) {
            (Some(c), Some(s)) => {
                w.bool(true);
                Self::write_params(&mut w, &c.params);
                w.bool(c.curves_text.is_some())
                    .str(c.curves_text.as_deref().unwrap_or(""));
                w.bool(c.metabolics.is_some());
                let m = c.metabolics.unwrap_or_default();
                w.bool(m.heat_floor_1w_per_kg).bool(m.no_negative_power);
                w.f64(c.tol.rtol)
                    .f64(c.tol.atol)
                    .f64(c.tol.h_max)
                    .f64(c.tol.h_init);
                w.str(c.method.name());
                let mut snap = Vec::new();
                s.write_state(&mut snap);
                w.bytes(&snap);
            }
            _ => {
                w.bool(false);
            }
        }
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult {
        let mut r = ByteReader::new(bytes);
        let version = r.u8().map_err(state_err)?;
        if version != PAYLOAD_VERSION {
            return Err(ModelError::error(format!(
                "mtu payload version {version} is not supported (expected {PAYLOAD_VERSION})"
            )));
        }
        let mut s = MtuFmu::new(self.resource_dir.clone());
        s.layer.preset = r.str().map_err(state_err)?.to_owned();
        s.layer.set = r.u32().map_err(state_err)?;
        s.layer.explicit = Self::read_params(&mut r)?;
        s.preset = params::load_preset(s.resource_dir.as_deref(), &s.layer.preset);
        s.curves = r.str().map_err(state_err)?.to_owned();
        s.probe_index = r.i32().map_err(state_err)?;
        s.initial_activation = r.f64().map_err(state_err)?;
        s.metabolics = r.bool().map_err(state_err)?;
        s.metabolic_opts.heat_floor_1w_per_kg = r.bool().map_err(state_err)?;
        s.metabolic_opts.no_negative_power = r.bool().map_err(state_err)?;
        s.start_time = r.f64().map_err(state_err)?;
        s.tolerance = read_opt_f64(&mut r)?;
        s.integrator = read_method(&mut r)?;
        s.excitation = r.f64().map_err(state_err)?;
        s.input.t_k = r.f64().map_err(state_err)?;
        let taylor = r.f64s().map_err(state_err)?;
        s.input.taylor = taylor.try_into().map_err(|_| {
            ModelError::error("mtu payload: the input polynomial needs 4 coefficients")
        })?;
        s.input.pending_x = read_opt_f64(&mut r)?;
        s.input.pending_v = read_opt_f64(&mut r)?;
        s.input.pending_a = read_opt_f64(&mut r)?;
        for k in 0..4 {
            let some = r.bool().map_err(state_err)?;
            let mut v = [0.0; 4];
            for x in v.iter_mut() {
                *x = r.f64().map_err(state_err)?;
            }
            s.input.history[k] = some.then_some(input::Sample {
                t: v[0],
                x: v[1],
                v: v[2],
                a: v[3],
            });
        }
        if r.bool().map_err(state_err)? {
            let params = Self::read_params(&mut r)?;
            let has_curves = r.bool().map_err(state_err)?;
            let text = r.str().map_err(state_err)?.to_owned();
            let has_met = r.bool().map_err(state_err)?;
            let opts = MetabolicOptions {
                heat_floor_1w_per_kg: r.bool().map_err(state_err)?,
                no_negative_power: r.bool().map_err(state_err)?,
            };
            let tol = Tolerances {
                rtol: r.f64().map_err(state_err)?,
                atol: r.f64().map_err(state_err)?,
                h_max: r.f64().map_err(state_err)?,
                h_init: r.f64().map_err(state_err)?,
                max_steps: step_budget(params.n_masses),
            };
            let method = read_method(&mut r)?;
            let snap = r.bytes().map_err(state_err)?;
            let cfg = Config {
                params,
                curves_text: has_curves.then_some(text),
                metabolics: has_met.then_some(opts),
                tol,
                method,
            };
            let tol_ok = [tol.rtol, tol.atol, tol.h_max, tol.h_init]
                .iter()
                .all(|x| x.is_finite() && *x > 0.0);
            if !tol_ok {
                return Err(ModelError::error(
                    "mtu payload: invalid integrator tolerances",
                ));
            }
            // The chain is rebuilt from the stored configuration (validated again by the
            // library); the snapshot then restores time, state, motion and excitation.
            let mut sim = cfg.build(
                s.start_time,
                0.0,
                Motion::Constant(cfg.params.derived().l0),
                0.0,
            )?;
            sim.read_state(snap)
                .map_err(|e| ModelError::error(format!("mtu payload: {e}")))?;
            s.check_probe(s.probe_index, &cfg.params)?;
            s.config = Some(cfg);
            s.sim = Some(sim);
        }
        r.finish().map_err(state_err)?;
        let finite = s.input.taylor.iter().all(|x| x.is_finite())
            && [
                s.input.t_k,
                s.start_time,
                s.excitation,
                s.initial_activation,
            ]
            .iter()
            .all(|x| x.is_finite());
        if !finite {
            return Err(ModelError::error("mtu payload contains non-finite values"));
        }
        *self = s;
        Ok(())
    }
}

fmi2_slave::export_fmi2!(MtuFmu);
fmi3_slave::export_fmi3!(MtuFmu);

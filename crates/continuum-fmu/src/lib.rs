//! FMI 2.0 Co-Simulation FMU of the 3D continuum muscle model of Chapter 5
//! (`crates/continuum`, spec section 10; `docs/continuum.md`).
//!
//! Inputs are those of the 1D `mtu` FMU where the quantity is the same (spec section 11):
//! `excitation` (held over the communication step) and `mtu_length`, the x position of the
//! moving (`+x`) face of the bottom aponeurosis measured from the fixed face (= the muscle
//! length `l`; there is no tendon). Outputs: `force` (`F_x` on the moving face, tension
//! positive), `muscle_length`, `muscle_velocity`, `activation`, `work` (cumulative
//! `\int -F dl`), `kinetic_energy`, `elastic_energy`, `dissipated_energy` (the scheme's
//! numerical dissipation, reported, never hidden), `ce_work` (work of the active fibre
//! stress), the six energy densities of Chapter 5 over the total volume, the mean fibre
//! stretch and pennation angle, and the mid-muscle probe (`probe_position`,
//! `probe_velocity`, `probe_acceleration`) and the moving end's `end_acceleration`.
//!
//! # Stepping
//!
//! `fmi2DoStep(t, h)` takes `n = ceil(h / internal_step)` equal implicit steps of the
//! continuum model ([`continuum::sim::Simulation::step_driven`]). The moving face is at the
//! input polynomial's value at the end of each internal step:
//! - the master's value and derivatives (`fmi2SetRealInputDerivatives`, orders 1 and 2,
//!   anchored at the communication point) define `l(t + tau) = l + l' tau + l'' tau^2 / 2`;
//! - a value without derivatives gets the secant slope from the previous communication
//!   point (no curvature); the first value is held;
//! - nothing set: the previous polynomial continues.
//!
//! A master that wants the model's own accuracy supplies both derivatives and uses
//! communication steps that are multiples of `internal_step`.
//!
//! If a Newton solve fails, the model is rolled back to the start of the communication
//! step and the call returns `fmi2Discard` (a smaller step may converge).
//!
//! # Before initialization
//!
//! The mesh, the discretisation and the initial static passive equilibrium are built at
//! `fmi2ExitInitializationMode` (under a second at refinement 1, a few seconds at the default
//! mesh). Until then the outputs report the undeformed rest state with zero force.

use continuum::fem::Model as FeModel;
use continuum::material::Materials;
use continuum::mesh::{Geometry, Mesh, Resolution};
use continuum::sim::{Protocol, Record, Scheme, SimState, Simulation};
use fmi2_slave::state::{ByteReader, ByteWriter};
use fmi2_slave::{
    fmt_num, Context, DefaultExperiment, InstanceInfo, Model, ModelError, ModelInfo, ModelResult,
    Variability, Variable,
};

/// Value references (stable: they are part of the model description).
pub mod vr {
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
    /// output `activation` [1]
    pub const ACTIVATION: u32 = 13;
    /// output `work` [J]
    pub const WORK: u32 = 14;
    /// output `kinetic_energy` [J]
    pub const KINETIC_ENERGY: u32 = 15;
    /// output `elastic_energy` [J]
    pub const ELASTIC_ENERGY: u32 = 16;
    /// output `dissipated_energy` [J]
    pub const DISSIPATED_ENERGY: u32 = 17;
    /// output `ce_work` [J]
    pub const CE_WORK: u32 = 18;
    /// output `tendon_length` [m] (always 0: no tendon)
    pub const TENDON_LENGTH: u32 = 19;
    /// output `energy_density_aponeurosis` [J/m3]
    pub const ED_APONEUROSIS: u32 = 20;
    /// output `energy_density_muscle_base` [J/m3]
    pub const ED_MUSCLE_BASE: u32 = 21;
    /// output `energy_density_muscle_active` [J/m3]
    pub const ED_MUSCLE_ACTIVE: u32 = 22;
    /// output `energy_density_muscle_passive` [J/m3]
    pub const ED_MUSCLE_PASSIVE: u32 = 23;
    /// output `energy_density_muscle_volumetric` [J/m3]
    pub const ED_MUSCLE_VOLUMETRIC: u32 = 24;
    /// output `energy_density_kinetic` [J/m3]
    pub const ED_KINETIC: u32 = 25;
    /// output `fibre_stretch` [1]
    pub const FIBRE_STRETCH: u32 = 26;
    /// output `pennation_angle` [deg]
    pub const PENNATION_ANGLE: u32 = 27;
    /// output `probe_position` [m]
    pub const PROBE_POSITION: u32 = 28;
    /// output `probe_velocity` [m/s]
    pub const PROBE_VELOCITY: u32 = 29;
    /// output `probe_acceleration` [m/s2]
    pub const PROBE_ACCELERATION: u32 = 30;
    /// output `end_acceleration` [m/s2]
    pub const END_ACCELERATION: u32 = 31;
    /// output `newton_iterations` (Integer, cumulative)
    pub const NEWTON_ITERATIONS: u32 = 33;
    /// parameter `scale` [1]
    pub const SCALE: u32 = 40;
    /// parameter `alpha0` [deg]
    pub const ALPHA0: u32 = 41;
    /// parameter `refinement` (Integer)
    pub const REFINEMENT: u32 = 42;
    /// calculated parameter `probe_rest_position` [m]
    pub const PROBE_REST_POSITION: u32 = 43;
    /// parameter `element_order` (Integer)
    pub const ELEMENT_ORDER: u32 = 44;
    /// parameter `time_scheme` (String)
    pub const TIME_SCHEME: u32 = 45;
    /// parameter `internal_step` [s]
    pub const INTERNAL_STEP: u32 = 46;
    /// parameter `tau_act` [s]
    pub const TAU_ACT: u32 = 47;
    /// parameter `beta` [1]
    pub const BETA: u32 = 48;
    /// parameter `density` [kg/m3]
    pub const DENSITY: u32 = 49;
    /// parameter `max_isometric_stress` [Pa]
    pub const MAX_ISOMETRIC_STRESS: u32 = 50;
    /// parameter `max_strain_rate` [1/s]
    pub const MAX_STRAIN_RATE: u32 = 51;
    /// parameter `bulk_modulus` [Pa]
    pub const BULK_MODULUS: u32 = 52;
    /// calculated parameter `rest_length` [m]
    pub const REST_LENGTH: u32 = 60;
    /// calculated parameter `mass` [kg]
    pub const MASS: u32 = 61;
    /// calculated parameter `volume` [m3]
    pub const VOLUME: u32 = 62;
    /// calculated parameter `displacement_unknowns` (Integer)
    pub const DISPLACEMENT_UNKNOWNS: u32 = 63;
}

/// Most internal steps one `fmi2DoStep` takes (each a Newton solve of at most
/// `NewtonOptions::max_iter` = 25 iterations): a communication step that needs more returns
/// fmi2Discard before the model changes.
pub const MAX_INTERNAL_STEPS: usize = 1000;
/// Shortest communication step accepted (s; the glue discards a shorter one): the implicit
/// schemes divide by the step squared.
pub const MIN_STEP: f64 = 1e-6;
/// Longest communication step accepted (s; the glue discards a longer one).
pub const MAX_STEP: f64 = 3600.0;

/// Names accepted by the `time_scheme` parameter.
pub const SCHEMES: [&str; 4] = ["backward_euler", "newmark", "bdf2", "quasi_static"];

/// The parameters of one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Geometric scale `s`.
    pub scale: f64,
    /// Pennation angle to the aponeurosis `alpha0` (deg).
    pub alpha0: f64,
    /// Mesh: 0 = the default Q2 mesh (16 x 4 x 1 x 3 elements), r >= 1 = `Resolution::level(r)`.
    pub refinement: i32,
    /// 1 = Q1-P0, 2 = Q2-P1.
    pub element_order: i32,
    /// One of [`SCHEMES`].
    pub time_scheme: String,
    /// Internal time step (s).
    pub internal_step: f64,
    /// Activation time constant (s).
    pub tau_act: f64,
    /// Activation/deactivation ratio.
    pub beta: f64,
    /// Density (kg/m3).
    pub density: f64,
    /// `sigma0` (Pa).
    pub sigma0: f64,
    /// `edot0` (1/s).
    pub edot0: f64,
    /// Bulk modulus (Pa).
    pub kappa: f64,
}

impl Default for Params {
    fn default() -> Self {
        let m = Materials::default();
        Params {
            scale: 1.0,
            alpha0: 20.0,
            refinement: 1,
            element_order: 2,
            time_scheme: SCHEMES[0].into(),
            internal_step: 0.01,
            tau_act: 0.045,
            beta: 0.6,
            density: m.density,
            sigma0: m.sigma0,
            edot0: m.edot0,
            kappa: m.kappa,
        }
    }
}

impl Params {
    fn geometry(&self) -> Geometry {
        Geometry::table_5_2(self.alpha0, self.scale)
    }

    fn scheme(&self) -> ModelResult<Scheme> {
        match self.time_scheme.as_str() {
            "backward_euler" => Ok(Scheme::BackwardEuler),
            "newmark" => Ok(Scheme::AVERAGE_ACCELERATION),
            "bdf2" => Ok(Scheme::Bdf2),
            "quasi_static" => Ok(Scheme::QuasiStatic),
            other => Err(ModelError::error(format!(
                "time_scheme '{other}' is not one of {}",
                SCHEMES.join(", ")
            ))),
        }
    }

    fn resolution(&self) -> ModelResult<Resolution> {
        match self.refinement {
            0 => Ok(Resolution::default_q2()),
            r @ 1..=6 => Ok(Resolution::level(r as usize)),
            r => Err(ModelError::error(format!(
                "refinement must be 0 (default mesh) or 1..6 (is {r})"
            ))),
        }
    }

    fn mesh(&self) -> ModelResult<Mesh> {
        if !matches!(self.element_order, 1 | 2) {
            return Err(ModelError::error(format!(
                "element_order must be 1 (Q1-P0) or 2 (Q2-P1) (is {})",
                self.element_order
            )));
        }
        Mesh::muscle(
            &self.geometry(),
            self.resolution()?,
            self.element_order as usize,
        )
        .map_err(|e| ModelError::error(e.to_string()))
    }

    fn check(&self) -> ModelResult {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ModelError::error(format!("{name} must be > 0 (is {v})")))
            }
        };
        pos("scale", self.scale)?;
        pos("internal_step", self.internal_step)?;
        pos("tau_act", self.tau_act)?;
        pos("density", self.density)?;
        pos("max_isometric_stress", self.sigma0)?;
        pos("max_strain_rate", self.edot0)?;
        pos("bulk_modulus", self.kappa)?;
        if !(self.beta > 0.0 && self.beta <= 1.0) {
            return Err(ModelError::error(format!(
                "beta must be in (0, 1] (is {})",
                self.beta
            )));
        }
        self.scheme()?;
        self.resolution()?;
        self.geometry()
            .validate()
            .map_err(|e| ModelError::error(e.to_string()))
    }

    /// Build the simulation (mesh, discretisation, static passive equilibrium).
    pub fn build(&self) -> ModelResult<Simulation> {
        self.check()?;
        let mesh = self.mesh()?;
        let mat = Materials {
            density: self.density,
            sigma0: self.sigma0,
            edot0: self.edot0,
            kappa: self.kappa,
            ..Materials::default()
        };
        let model = FeModel::new(mesh, mat).map_err(|e| ModelError::error(e.to_string()))?;
        let mut p = Protocol::chapter5(0.0, 0.0);
        p.activation.tau_act = self.tau_act;
        p.activation.beta = self.beta;
        p.steps_per_cycle = ((1.0 / (p.frequency * self.internal_step)).round() as usize).max(1);
        Simulation::new(model, self.scheme()?, p)
            .map_err(|e| ModelError::error(format!("initial equilibrium: {e}")))
    }
}

/// The continuum FMU instance.
#[derive(Clone)]
pub struct ContinuumFmu {
    /// Parameters.
    pub params: Params,
    /// The running simulation (after initialization).
    pub sim: Option<Simulation>,
    /// Excitation (held).
    pub excitation: f64,
    /// End-position polynomial at the current communication point: l, l', l''.
    pub length: [f64; 3],
    length_set: bool,
    length_deriv_set: bool,
    length_ever_set: bool,
    prev_point: Option<(f64, f64)>,
    rec: Option<Record>,
    elastic0: f64,
    probe: [f64; 3],
}

/// Version 2 added the BDF2 history (`u_prev`, `v_prev`; its `dt_{n-1}` is `dt_last`).
const PAYLOAD_VERSION: u8 = 2;

impl ContinuumFmu {
    /// A new instance at the start values.
    pub fn new() -> Self {
        let params = Params::default();
        let l0 = params.geometry().muscle_length();
        ContinuumFmu {
            params,
            sim: None,
            excitation: 0.0,
            length: [l0, 0.0, 0.0],
            length_set: false,
            length_deriv_set: false,
            length_ever_set: false,
            prev_point: None,
            rec: None,
            elastic0: 0.0,
            probe: [0.0; 3],
        }
    }

    fn rest_length(&self) -> f64 {
        self.params.geometry().muscle_length()
    }

    fn after_state_change(&mut self) -> ModelResult {
        let sim = self
            .sim
            .as_ref()
            .ok_or_else(|| ModelError::error("not initialized"))?;
        self.rec = Some(
            sim.current_record()
                .map_err(|e| ModelError::error(e.to_string()))?,
        );
        Ok(())
    }

    /// Output value of a Real variable.
    fn output(&self, r: u32) -> f64 {
        use vr::*;
        let vol = self.params.geometry().volume();
        let Some(rec) = &self.rec else {
            return match r {
                MUSCLE_LENGTH => self.rest_length(),
                FIBRE_STRETCH => 1.0,
                PENNATION_ANGLE => self.params.geometry().beta0().to_degrees(),
                PROBE_POSITION => self.probe_rest(),
                _ => 0.0,
            };
        };
        let sim = self.sim.as_ref();
        let end_dof = sim.and_then(|s| s.model.mesh.force_dofs.first().copied());
        let e = &rec.energy;
        match r {
            FORCE => rec.force,
            MUSCLE_LENGTH => rec.length,
            MUSCLE_VELOCITY => sim.zip(end_dof).map_or(0.0, |(s, d)| s.v[d]),
            ACTIVATION => rec.activation,
            WORK => -rec.account.external_work,
            KINETIC_ENERGY => e.kinetic,
            ELASTIC_ENERGY => e.elastic(),
            DISSIPATED_ENERGY => {
                rec.account.external_work
                    - (e.elastic() - self.elastic0 + e.kinetic + e.muscle_active)
            }
            CE_WORK => -e.muscle_active,
            TENDON_LENGTH => 0.0,
            ED_APONEUROSIS => e.aponeurosis / vol,
            ED_MUSCLE_BASE => e.muscle_base / vol,
            ED_MUSCLE_ACTIVE => e.muscle_active / vol,
            ED_MUSCLE_PASSIVE => e.muscle_passive / vol,
            ED_MUSCLE_VOLUMETRIC => e.muscle_volumetric / vol,
            ED_KINETIC => e.kinetic / vol,
            FIBRE_STRETCH => rec.fibre_stretch,
            PENNATION_ANGLE => rec.pennation_deg,
            PROBE_POSITION => rec.probe_x,
            PROBE_VELOCITY => self.probe[1],
            PROBE_ACCELERATION => self.probe[2],
            END_ACCELERATION => sim.zip(end_dof).map_or(0.0, |(s, d)| s.a[d]),
            _ => 0.0,
        }
    }

    fn probe_rest(&self) -> f64 {
        match &self.sim {
            Some(s) => {
                let (e, q) = s.model.probe;
                s.model.qp_position(e, q)[0]
            }
            None => self.params.mesh().map_or(0.0, |m| m.centre[0]),
        }
    }

    /// The end-position polynomial for the step from the communication point `t`.
    fn length_polynomial(&mut self, t: f64) -> [f64; 3] {
        if self.length_set && !self.length_deriv_set {
            let slope = match self.prev_point {
                Some((tp, lp)) if t > tp => (self.length[0] - lp) / (t - tp),
                _ => 0.0,
            };
            self.length[1] = slope;
            self.length[2] = 0.0;
        }
        self.length
    }

    fn step(&mut self, t: f64, h: f64) -> ModelResult {
        let dt_max = self.params.internal_step;
        let steps = ((h / dt_max) - 1e-9).ceil().max(1.0);
        if steps.is_nan() || steps > MAX_INTERNAL_STEPS as f64 {
            // Checked before anything changes: the model is still at t.
            return Err(ModelError::Discard(format!(
                "a communication step of {} s needs {} internal steps of at most internal_step = {} s; one fmi2DoStep takes at most {MAX_INTERNAL_STEPS} (use a smaller communication step or a larger internal_step)",
                fmt_num(h),
                fmt_num(steps),
                fmt_num(dt_max)
            )));
        }
        let poly = self.length_polynomial(t);
        let n = steps as usize;
        let dt = h / n as f64;
        let l0 = self.rest_length();
        let u = self.excitation;
        let sim = self
            .sim
            .as_mut()
            .ok_or_else(|| ModelError::error("not initialized"))?;
        let saved: SimState = sim.state();
        let saved_probe = self.probe;
        let saved_rec = self.rec;
        let mut failure = None;
        for k in 1..=n {
            let tau = k as f64 * dt;
            let l = poly[0] + poly[1] * tau + 0.5 * poly[2] * tau * tau;
            if !(l.is_finite() && l > 0.0) {
                failure = Some(format!(
                    "the end position {} m at t = {} s is not a positive length",
                    fmt_num(l),
                    fmt_num(t + tau)
                ));
                break;
            }
            if let Err(e) = sim.step_driven(dt, u, l - l0) {
                failure = Some(format!("failed at t = {} s: {e}", fmt_num(t + tau)));
                break;
            }
            let x = sim.records.last().map_or(0.0, |r| r.probe_x);
            let v = (x - self.probe[0]) / dt;
            self.probe = [x, v, (v - self.probe[1]) / dt];
            let len = sim.records.len();
            if len > 2 {
                sim.records.drain(..len - 2);
            }
        }
        if failure.is_none() {
            self.rec = sim.records.last().copied();
            if let Some(r) =
                (vr::FORCE..=vr::END_ACCELERATION).find(|&r| !self.output(r).is_finite())
            {
                failure = Some(format!(
                    "output vr {r} would be {} at t = {} s",
                    self.output(r),
                    fmt_num(t + h)
                ));
            }
        }
        if let Some(why) = failure {
            let sim = self
                .sim
                .as_mut()
                .ok_or_else(|| ModelError::error("not initialized"))?;
            sim.set_state(&saved)
                .map_err(|e2| ModelError::Fatal(format!("rollback failed: {e2}")))?;
            if let Some(last) = sim.records.last_mut() {
                last.t = saved.t;
            }
            self.probe = saved_probe;
            self.rec = saved_rec;
            return Err(ModelError::Discard(format!(
                "step from t = {} s (h = {} s) {why}; state rolled back to t = {} s",
                fmt_num(t),
                fmt_num(h),
                fmt_num(t)
            )));
        }
        // Continue the same polynomial from t + h.
        self.prev_point = Some((t, poly[0]));
        self.length = [
            poly[0] + poly[1] * h + 0.5 * poly[2] * h * h,
            poly[1] + poly[2] * h,
            poly[2],
        ];
        if !self.length_deriv_set {
            // A value-only master: the next value gets a fresh secant.
            self.length[2] = 0.0;
        }
        self.length_set = false;
        self.length_deriv_set = false;
        Ok(())
    }
}

impl Default for ContinuumFmu {
    fn default() -> Self {
        Self::new()
    }
}

impl Model for ContinuumFmu {
    fn info() -> ModelInfo {
        let mut i = ModelInfo::new("continuum", "continuum");
        i.description = "3D dynamic finite-strain continuum muscle model of thesis Chapter 5 (u-p-J Q2-P1/Q1-P0, Yeoh base, Hill fibres, aponeuroses, implicit dynamics): prescribed end position and excitation in, end force, energies and probe accelerations out".into();
        i.author = "muscle-mass project".into();
        i.version = env!("CARGO_PKG_VERSION").into();
        i.license = "MIT OR Apache-2.0".into();
        i.max_input_derivative_order = 2;
        i.max_output_derivative_order = 0;
        i.min_step_size = MIN_STEP;
        i.max_step_size = MAX_STEP;
        i.default_experiment = Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
        });
        i
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        use Variability::Fixed;
        let p = Params::default();
        let g = p.geometry();
        let out = |r: u32, name: &str, unit: &str, d: &str| {
            Variable::real(r, name)
                .output()
                .unit(unit)
                .depends_on(&[])
                .description(d)
        };
        vec![
            Variable::real(EXCITATION, "excitation").input().start(0.0).unit("1").min(0.0).max(1.0)
                .description("Neural excitation (held over the communication step)"),
            Variable::real(MTU_LENGTH, "mtu_length").input().start(g.muscle_length()).unit("m").min(0.0).max(100.0)
                .description("x position of the moving face of the bottom aponeurosis from the fixed face (the muscle length l; no tendon). Until the master sets it, the rest length of the chosen scale is used"),
            out(FORCE, "force", "N", "F_x on the moving face (tension positive), inertia of the face nodes included"),
            out(MUSCLE_LENGTH, "muscle_length", "m", "Muscle length l (fixed face to moving face in x)"),
            out(MUSCLE_VELOCITY, "muscle_velocity", "m/s", "Velocity of the moving face (the time scheme's velocity)"),
            out(ACTIVATION, "activation", "1", "Activation a"),
            out(WORK, "work", "J", "Cumulative mechanical work done by the muscle on its end, integral of -F dl (the scheme's quadrature)"),
            out(KINETIC_ENERGY, "kinetic_energy", "J", "Kinetic energy of muscle and aponeuroses"),
            out(ELASTIC_ENERGY, "elastic_energy", "J", "Stored elastic energy: aponeurosis + muscle base + passive fibre + volumetric"),
            out(DISSIPATED_ENERGY, "dissipated_energy", "J", "Numerical dissipation of the time scheme since the start: work done on the body - (rise in elastic + kinetic + active energy)"),
            out(CE_WORK, "ce_work", "J", "Cumulative work done by the active fibre stress (= -active fibre energy)"),
            out(TENDON_LENGTH, "tendon_length", "m", "Tendon length (always 0: no tendon)"),
            out(ED_APONEUROSIS, "energy_density_aponeurosis", "J/m3", "Aponeurosis energy (base + collagen + volumetric) per total volume"),
            out(ED_MUSCLE_BASE, "energy_density_muscle_base", "J/m3", "Muscle base-material energy per total volume"),
            out(ED_MUSCLE_ACTIVE, "energy_density_muscle_active", "J/m3", "Active fibre energy per total volume"),
            out(ED_MUSCLE_PASSIVE, "energy_density_muscle_passive", "J/m3", "Passive fibre energy per total volume"),
            out(ED_MUSCLE_VOLUMETRIC, "energy_density_muscle_volumetric", "J/m3", "Muscle volumetric energy per total volume"),
            out(ED_KINETIC, "energy_density_kinetic", "J/m3", "Kinetic energy per total volume"),
            out(FIBRE_STRETCH, "fibre_stretch", "1", "Volume-weighted mean isochoric fibre stretch"),
            out(PENNATION_ANGLE, "pennation_angle", "deg", "Volume-weighted mean fibre angle to the x axis"),
            out(PROBE_POSITION, "probe_position", "m", "x of the quadrature point nearest the centre of the muscle"),
            out(PROBE_VELOCITY, "probe_velocity", "m/s", "Backward difference of probe_position over the internal step"),
            out(PROBE_ACCELERATION, "probe_acceleration", "m/s2", "Backward difference of probe_velocity over the internal step"),
            out(END_ACCELERATION, "end_acceleration", "m/s2", "x acceleration of the moving face (the time scheme's acceleration)"),
            Variable::integer(NEWTON_ITERATIONS, "newton_iterations").output().depends_on(&[])
                .description("Cumulative Newton iterations"),
            Variable::real(SCALE, "scale").parameter(Fixed).start(p.scale).unit("1").min(1e-3).max(1e3)
                .description("Geometric length scale s (Table 5.2 lengths times s)"),
            Variable::real(ALPHA0, "alpha0").parameter(Fixed).start(p.alpha0).unit("deg").min(1.0).max(60.0)
                .description("Fibre angle to the aponeurosis alpha0 (15, 20, 25, 30 deg in Chapter 5)"),
            Variable::integer(REFINEMENT, "refinement").parameter(Fixed).start(p.refinement).min(0.0).max(6.0)
                .description("Mesh: 0 = the default Q2 mesh (16 x 4 x 1 x 3 elements, 9009 unknowns), r >= 1 = 4r x 2r x 1 x r elements"),
            Variable::integer(ELEMENT_ORDER, "element_order").parameter(Fixed).start(p.element_order).min(1.0).max(2.0)
                .description("1 = Q1-P0 (mean dilatation), 2 = Q2-P1 (step-44)"),
            Variable::string(TIME_SCHEME, "time_scheme").parameter(Fixed).start(p.time_scheme.as_str())
                .description("backward_euler (the lab's scheme), newmark (average acceleration), bdf2 (second order, damps unresolved modes) or quasi_static (no inertia)"),
            Variable::real(INTERNAL_STEP, "internal_step").parameter(Fixed).start(p.internal_step).unit("s").min(1e-6).max(1.0)
                .description("Largest internal time step; a communication step is split into equal steps no longer than this"),
            Variable::real(TAU_ACT, "tau_act").parameter(Fixed).start(p.tau_act).unit("s").min(1e-4).max(10.0)
                .description("Activation time constant (Chapter 5 gives none; 0.045 s = slow fibres)"),
            Variable::real(BETA, "beta").parameter(Fixed).start(p.beta).unit("1").min(1e-3).max(1.0)
                .description("Deactivation/activation time-constant ratio"),
            Variable::real(DENSITY, "density").parameter(Fixed).start(p.density).unit("kg/m3").min(100.0).max(1e5)
                .description("Tissue density"),
            Variable::real(MAX_ISOMETRIC_STRESS, "max_isometric_stress").parameter(Fixed).start(p.sigma0).unit("Pa").min(1e3).max(1e7)
                .description("sigma0 of fibres and base materials"),
            Variable::real(MAX_STRAIN_RATE, "max_strain_rate").parameter(Fixed).start(p.edot0).unit("1/s").min(0.01).max(1e3)
                .description("edot0 of the fibre force-velocity relation"),
            Variable::real(BULK_MODULUS, "bulk_modulus").parameter(Fixed).start(p.kappa).unit("Pa").min(1e5).max(1e10)
                .description("kappa of the volumetric energy"),
            Variable::real(REST_LENGTH, "rest_length").calculated_parameter(Fixed).unit("m")
                .description("Muscle length at rest, 0.27 s m"),
            Variable::real(MASS, "mass").calculated_parameter(Fixed).unit("kg")
                .description("Mass of muscle + aponeuroses (W* = work / mass)"),
            Variable::real(VOLUME, "volume").calculated_parameter(Fixed).unit("m3")
                .description("Reference volume of muscle + aponeuroses"),
            Variable::real(PROBE_REST_POSITION, "probe_rest_position").calculated_parameter(Fixed).unit("m")
                .description("x of the probe point at rest (distance from the fixed end)"),
            Variable::integer(DISPLACEMENT_UNKNOWNS, "displacement_unknowns").calculated_parameter(Fixed)
                .description("Displacement unknowns of the mesh (3 x nodes)"),
        ]
    }

    fn instantiate(_info: &InstanceInfo, _ctx: &mut Context) -> ModelResult<Self> {
        Ok(ContinuumFmu::new())
    }

    fn exit_initialization_mode(&mut self, ctx: &mut Context) -> ModelResult {
        let sim = self.params.build()?;
        ctx.event(&format!(
            "continuum: {} displacement unknowns, {} free",
            sim.model.mesh.n_dofs(),
            sim.model.n_free()
        ));
        if !self.length_ever_set {
            self.length = [self.rest_length(), 0.0, 0.0];
        }
        self.elastic0 = sim.records.first().map_or(0.0, |r| r.energy.elastic());
        let x = sim.records.first().map_or(0.0, |r| r.probe_x);
        self.probe = [x, 0.0, 0.0];
        self.sim = Some(sim);
        self.after_state_change()
    }

    fn do_step(&mut self, t: f64, h: f64, _ctx: &mut Context) -> ModelResult {
        self.step(t, h)
    }

    fn get_real(&mut self, r: u32) -> ModelResult<f64> {
        use vr::*;
        let p = &self.params;
        Ok(match r {
            EXCITATION => self.excitation,
            MTU_LENGTH => self.length[0],
            SCALE => p.scale,
            ALPHA0 => p.alpha0,
            INTERNAL_STEP => p.internal_step,
            TAU_ACT => p.tau_act,
            BETA => p.beta,
            DENSITY => p.density,
            MAX_ISOMETRIC_STRESS => p.sigma0,
            MAX_STRAIN_RATE => p.edot0,
            BULK_MODULUS => p.kappa,
            REST_LENGTH => self.rest_length(),
            VOLUME => p.geometry().volume(),
            MASS => p.density * p.geometry().volume(),
            PROBE_REST_POSITION => self.probe_rest(),
            FORCE..=END_ACCELERATION => self.output(r),
            _ => return Err(ModelError::error(format!("no Real variable with vr {r}"))),
        })
    }

    fn set_real(&mut self, r: u32, value: f64, _ctx: &mut Context) -> ModelResult {
        use vr::*;
        let p = &mut self.params;
        match r {
            EXCITATION => self.excitation = value,
            MTU_LENGTH => {
                self.length = [value, 0.0, 0.0];
                self.length_set = true;
                self.length_ever_set = true;
            }
            SCALE => p.scale = value,
            ALPHA0 => p.alpha0 = value,
            INTERNAL_STEP => p.internal_step = value,
            TAU_ACT => p.tau_act = value,
            BETA => p.beta = value,
            DENSITY => p.density = value,
            MAX_ISOMETRIC_STRESS => p.sigma0 = value,
            MAX_STRAIN_RATE => p.edot0 = value,
            BULK_MODULUS => p.kappa = value,
            _ => return Err(ModelError::error(format!("vr {r} cannot be set"))),
        }
        Ok(())
    }

    fn get_integer(&mut self, r: u32) -> ModelResult<i32> {
        match r {
            vr::REFINEMENT => Ok(self.params.refinement),
            vr::ELEMENT_ORDER => Ok(self.params.element_order),
            vr::NEWTON_ITERATIONS => Ok(self
                .sim
                .as_ref()
                .map_or(0, |s| i32::try_from(s.newton_total).unwrap_or(i32::MAX))),
            vr::DISPLACEMENT_UNKNOWNS => Ok(match &self.sim {
                Some(s) => i32::try_from(s.model.mesh.n_dofs()).unwrap_or(i32::MAX),
                None => self
                    .params
                    .mesh()
                    .map_or(0, |m| i32::try_from(m.n_dofs()).unwrap_or(i32::MAX)),
            }),
            _ => Err(ModelError::error(format!(
                "no Integer variable with vr {r}"
            ))),
        }
    }

    fn set_integer(&mut self, r: u32, value: i32, _ctx: &mut Context) -> ModelResult {
        match r {
            vr::REFINEMENT => self.params.refinement = value,
            vr::ELEMENT_ORDER => self.params.element_order = value,
            _ => return Err(ModelError::error(format!("vr {r} cannot be set"))),
        }
        Ok(())
    }

    fn get_string(&mut self, r: u32) -> ModelResult<String> {
        match r {
            vr::TIME_SCHEME => Ok(self.params.time_scheme.clone()),
            _ => Err(ModelError::error(format!("no String variable with vr {r}"))),
        }
    }

    fn set_string(&mut self, r: u32, value: &str, _ctx: &mut Context) -> ModelResult {
        match r {
            vr::TIME_SCHEME => {
                if !SCHEMES.contains(&value) {
                    return Err(ModelError::error(format!(
                        "time_scheme '{value}' is not one of {}",
                        SCHEMES.join(", ")
                    )));
                }
                self.params.time_scheme = value.to_owned();
                Ok(())
            }
            _ => Err(ModelError::error(format!("vr {r} cannot be set"))),
        }
    }

    fn set_real_input_derivative(
        &mut self,
        r: u32,
        order: u32,
        value: f64,
        _ctx: &mut Context,
    ) -> ModelResult {
        match (r, order) {
            (vr::MTU_LENGTH, 1 | 2) => {
                self.length[order as usize] = value;
                self.length_deriv_set = true;
                Ok(())
            }
            (vr::EXCITATION, _) => Err(ModelError::error(
                "excitation is held over the step; its derivatives are not used",
            )),
            _ => Err(ModelError::error(format!(
                "no input derivative of order {order} for vr {r}"
            ))),
        }
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut w = ByteWriter::new(out);
        w.u8(PAYLOAD_VERSION);
        let p = &self.params;
        for x in [
            p.scale,
            p.alpha0,
            p.internal_step,
            p.tau_act,
            p.beta,
            p.density,
            p.sigma0,
            p.edot0,
            p.kappa,
        ] {
            w.f64(x);
        }
        w.i32(p.refinement).i32(p.element_order).str(&p.time_scheme);
        w.f64(self.excitation).f64s(&self.length);
        w.bool(self.length_set)
            .bool(self.length_deriv_set)
            .bool(self.length_ever_set);
        match self.prev_point {
            Some((t, l)) => w.bool(true).f64(t).f64(l),
            None => w.bool(false),
        };
        w.f64(self.elastic0).f64s(&self.probe);
        match &self.sim {
            None => {
                w.bool(false);
            }
            Some(sim) => {
                let st = sim.state();
                w.bool(true);
                w.f64(st.t).f64(st.activation).f64(st.external_work);
                w.f64(st.be_kinetic_dissipation).f64(st.dt_last);
                w.u64(sim.newton_total as u64);
                for v in [
                    &st.u,
                    &st.v,
                    &st.a,
                    &st.lambda,
                    &st.psi_act,
                    &st.s_act,
                    &st.reaction,
                    &st.u_prev,
                    &st.v_prev,
                ] {
                    w.f64s(v);
                }
                let exc = sim.records.last().map_or(0.0, |r| r.excitation);
                w.f64(exc);
            }
        }
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult {
        let err = |e: fmi2_slave::state::StateError| ModelError::error(e.to_string());
        let mut r = ByteReader::new(bytes);
        let version = r.u8().map_err(err)?;
        if version != PAYLOAD_VERSION {
            return Err(ModelError::error(format!(
                "continuum payload version {version} is not supported (expected {PAYLOAD_VERSION})"
            )));
        }
        let mut f = || r.f64().map_err(err);
        let mut p = Params {
            scale: f()?,
            alpha0: f()?,
            internal_step: f()?,
            tau_act: f()?,
            beta: f()?,
            density: f()?,
            sigma0: f()?,
            edot0: f()?,
            kappa: f()?,
            ..Params::default()
        };
        p.refinement = r.i32().map_err(err)?;
        p.element_order = r.i32().map_err(err)?;
        p.time_scheme = r.str().map_err(err)?.to_owned();
        p.check()?;
        let excitation = r.f64().map_err(err)?;
        let length = read_array3(&mut r).map_err(err)?;
        let length_set = r.bool().map_err(err)?;
        let length_deriv_set = r.bool().map_err(err)?;
        let length_ever_set = r.bool().map_err(err)?;
        let prev_point = if r.bool().map_err(err)? {
            Some((r.f64().map_err(err)?, r.f64().map_err(err)?))
        } else {
            None
        };
        let elastic0 = r.f64().map_err(err)?;
        let probe = read_array3(&mut r).map_err(err)?;
        let has_sim = r.bool().map_err(err)?;
        let mut next = ContinuumFmu {
            params: p,
            sim: None,
            excitation,
            length,
            length_set,
            length_deriv_set,
            length_ever_set,
            prev_point,
            rec: None,
            elastic0,
            probe,
        };
        if has_sim {
            let t = r.f64().map_err(err)?;
            let activation = r.f64().map_err(err)?;
            let external_work = r.f64().map_err(err)?;
            let be_kinetic_dissipation = r.f64().map_err(err)?;
            let dt_last = r.f64().map_err(err)?;
            let newton_total = r.u64().map_err(err)?;
            let mut vecs = Vec::with_capacity(9);
            for _ in 0..9 {
                vecs.push(r.f64s().map_err(err)?);
            }
            let exc = r.f64().map_err(err)?;
            r.finish().map_err(err)?;
            let mut it = vecs.into_iter();
            let mut take = || it.next().unwrap_or_default();
            let st = SimState {
                t,
                u: take(),
                v: take(),
                a: take(),
                activation,
                lambda: take(),
                psi_act: take(),
                s_act: take(),
                reaction: take(),
                external_work,
                be_kinetic_dissipation,
                dt_last,
                u_prev: take(),
                v_prev: take(),
            };
            // Reuse the current discretisation when the parameters match (the mesh build
            // and the initial equilibrium are the expensive part).
            let mut sim = match &self.sim {
                Some(s) if self.params == next.params => s.clone(),
                _ => next.params.build()?,
            };
            sim.set_state(&st)
                .map_err(|e| ModelError::error(e.to_string()))?;
            sim.newton_total = usize::try_from(newton_total).unwrap_or(usize::MAX);
            sim.records.truncate(1);
            if let Some(rec) = sim.records.first_mut() {
                rec.excitation = exc;
            }
            next.sim = Some(sim);
            next.after_state_change()?;
        } else {
            r.finish().map_err(err)?;
        }
        let finite = [excitation, elastic0]
            .iter()
            .chain(&length)
            .chain(&probe)
            .all(|x| x.is_finite());
        if !finite {
            return Err(ModelError::error(
                "continuum payload contains non-finite values",
            ));
        }
        *self = next;
        Ok(())
    }
}

fn read_array3(r: &mut ByteReader<'_>) -> Result<[f64; 3], fmi2_slave::state::StateError> {
    let v = r.f64s()?;
    if v.len() != 3 {
        return Err(fmi2_slave::state::StateError::Invalid("3-vector"));
    }
    Ok([v[0], v[1], v[2]])
}

fmi2_slave::export_fmi2!(ContinuumFmu);
fmi3_slave::export_fmi3!(ContinuumFmu);

//! FMI 2.0 Co-Simulation FMU of the damped harmonic oscillator load (MODEL_SPEC section 4).
//!
//! ```text
//! m x'' = k (x0 - x) - b x' - F          (x: position = the muscle length it imposes)
//! ```
//!
//! Input `force` F [N] (muscle tension, positive pulls towards smaller x); outputs
//! `position`, `velocity`, `acceleration`.
//!
//! # Integration: exact
//!
//! Over one communication step the force is a polynomial of degree <= 2 in the local time
//! `tau` (constant unless input derivatives were supplied):
//! `F(tau) = F0 + F1 tau + F2 tau^2 / 2`. With `u = k x0 - F` the system
//! `z = [x, v, u, u', u'']`, `z' = M z` is linear with constant coefficients, so the step is
//! `z(h) = exp(M h) z(0)`: the exact solution, evaluated to rounding error by the matrix
//! exponential of the 5x5 augmented matrix ([`expm`]). This is valid for any damping
//! (under-, critically, over-damped), for `k = 0`, and for any step size, so the FMU handles
//! variable communication step sizes with no accuracy loss. The exponential is cached per
//! (h, m, k, b).
//!
//! # Inputs, derivatives and the documented hold behaviour
//!
//! - `fmi2SetReal(force)` sets F0 and resets the force derivatives to zero (zero-order hold).
//! - `fmi2SetRealInputDerivatives(force, order 1|2)` sets F1 / F2, anchored at the current
//!   communication point.
//! - `fmi2DoStep` advances the polynomial with the state: afterwards F0 = F(h),
//!   F1 = F1 + F2 h, F2 unchanged; without new input the force keeps following the same
//!   polynomial.
//! - `fmi2GetRealOutputDerivatives` (orders 1, 2) returns the exact time derivatives of the
//!   outputs implied by the ODE and the current force polynomial.
//!
//! # Parameters
//!
//! `mass`, `stiffness`, `damping`, `rest_length` (tunable) are used directly unless
//! `use_scaling` is true; then (spec section 4, Table 2.2/2.3) with scale `s`:
//! `m = c2 F0_root s`, `k = m (2 pi c1 f_d)^2`, `b = 4 pi m c1 f_d` (critical damping,
//! `b = 2 sqrt(m k)`), `x0 = c3 l0_root s`, where `F0_root = max_isometric_force` and
//! `l0_root = optimal_length` are the root-scale muscle values. The values in use are reported
//! by the calculated parameters `effective_mass`, `effective_stiffness`, `effective_damping`,
//! `effective_rest_length`. The defaults of `mass` etc. are the root-scale values of that same
//! formula, so both settings agree at `s = 1`.

//!
//! # Bounds and step limits
//!
//! Every Real parameter and input declares the range it accepts (`min`/`max` in the model
//! description; subnormal values are refused by the glue). The parameters in use
//! ([`Oscillator::effective`]) are checked again at `fmi2ExitInitializationMode`, after a
//! tunable change and after `fmi2DeSerializeFMUstate`: mass positive, stiffness and
//! damping non-negative, all finite and normal. A communication step must lie between
//! [`MIN_STEP`] and [`MAX_STEP`] (else `fmi2Discard`, the model unchanged); one step costs
//! one 5x5 matrix exponential (at most [`expm::MAX_SQUARINGS`] products) and a step whose
//! result would not be finite is discarded with the state left at the start of the step.

pub mod expm;

use std::f64::consts::PI;

use fmi2_slave::{
    Context, DefaultExperiment, InstanceInfo, Model, ModelError, ModelInfo, ModelResult,
    Variability, Variable,
};

/// Value references (stable: they are part of the model description).
pub mod vr {
    /// input `force` [N]
    pub const FORCE: u32 = 0;
    /// output `position` [m]
    pub const POSITION: u32 = 1;
    /// output `velocity` [m/s]
    pub const VELOCITY: u32 = 2;
    /// output `acceleration` [m/s2]
    pub const ACCELERATION: u32 = 3;
    /// parameter `mass` [kg]
    pub const MASS: u32 = 10;
    /// parameter `stiffness` [N/m]
    pub const STIFFNESS: u32 = 11;
    /// parameter `damping` [N.s/m]
    pub const DAMPING: u32 = 12;
    /// parameter `rest_length` [m]
    pub const REST_LENGTH: u32 = 13;
    /// parameter `initial_position` [m]
    pub const INITIAL_POSITION: u32 = 14;
    /// parameter `initial_velocity` [m/s]
    pub const INITIAL_VELOCITY: u32 = 15;
    /// parameter `use_scaling` (Boolean)
    pub const USE_SCALING: u32 = 20;
    /// parameter `scale` [1]
    pub const SCALE: u32 = 21;
    /// parameter `c1` [1]
    pub const C1: u32 = 22;
    /// parameter `c2` [kg/N]
    pub const C2: u32 = 23;
    /// parameter `c3` [1]
    pub const C3: u32 = 24;
    /// parameter `f_d` [Hz]
    pub const F_D: u32 = 25;
    /// parameter `optimal_length` [m] (root l0)
    pub const OPTIMAL_LENGTH: u32 = 26;
    /// parameter `max_isometric_force` [N] (root F0)
    pub const MAX_ISOMETRIC_FORCE: u32 = 27;
    /// calculated parameter `effective_mass` [kg]
    pub const EFFECTIVE_MASS: u32 = 30;
    /// calculated parameter `effective_stiffness` [N/m]
    pub const EFFECTIVE_STIFFNESS: u32 = 31;
    /// calculated parameter `effective_damping` [N.s/m]
    pub const EFFECTIVE_DAMPING: u32 = 32;
    /// calculated parameter `effective_rest_length` [m]
    pub const EFFECTIVE_REST_LENGTH: u32 = 33;
}

/// Shortest communication step accepted (s).
pub const MIN_STEP: f64 = 1e-9;
/// Longest communication step accepted (s).
pub const MAX_STEP: f64 = 3600.0;

/// Table 2.3 root values and Table 2.1 root geometry.
pub mod defaults {
    use std::f64::consts::PI;
    /// c1
    pub const C1: f64 = 1.0941;
    /// c2 [kg/N]
    pub const C2: f64 = 0.789365;
    /// c3
    pub const C3: f64 = 1.30615;
    /// f_d [Hz]
    pub const F_D: f64 = 0.859938;
    /// root optimal length l0 [m]
    pub const L0: f64 = 0.02;
    /// root F0 = sigma0 A = 225 kPa * (pi/4) (l0/100)^2 [N]
    pub fn f0() -> f64 {
        225e3 * PI / 4.0 * (L0 / 100.0) * (L0 / 100.0)
    }
}

/// Oscillator parameters derived from the convenience parameters (spec section 4).
pub fn scaled_parameters(
    scale: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    f_d: f64,
    l0: f64,
    f0: f64,
) -> [f64; 4] {
    let m = c2 * f0 * scale;
    let w = 2.0 * PI * c1 * f_d;
    [m, m * w * w, 4.0 * PI * m * c1 * f_d, c3 * l0 * scale]
}

fn root_parameters() -> [f64; 4] {
    use defaults::*;
    scaled_parameters(1.0, C1, C2, C3, F_D, L0, f0())
}

/// The oscillator model (also usable directly from Rust). Its FMU state is this struct
/// (serde, see `fmi2_slave::payload`), the matrix-exponential cache excepted.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Oscillator {
    /// `mass`, `stiffness`, `damping`, `rest_length`
    pub mkbx: [f64; 4],
    /// `initial_position`
    pub initial_position: f64,
    /// `initial_velocity`
    pub initial_velocity: f64,
    /// `use_scaling`
    pub use_scaling: bool,
    /// `scale`, `c1`, `c2`, `c3`, `f_d`, `optimal_length`, `max_isometric_force`
    pub convenience: [f64; 7],
    /// Force polynomial at the current communication point: F, F', F''.
    pub force: [f64; 3],
    /// Position.
    pub x: f64,
    /// Velocity.
    pub v: f64,
    /// Set by `fmi2ExitInitializationMode`.
    pub initialized: bool,
    #[serde(skip)]
    cache: Option<([f64; 4], expm::Mat)>,
}

/// Version of the serialized payload (serde/postcard since version 2; a state of another
/// version is rejected naming both).
const PAYLOAD_VERSION: u8 = 2;

impl Oscillator {
    /// A new oscillator with all start values.
    pub fn new() -> Self {
        use defaults::*;
        Oscillator {
            mkbx: root_parameters(),
            initial_position: L0,
            initial_velocity: 0.0,
            use_scaling: false,
            convenience: [1.0, C1, C2, C3, F_D, L0, f0()],
            force: [0.0; 3],
            x: L0,
            v: 0.0,
            initialized: false,
            cache: None,
        }
    }

    /// The (m, k, b, x0) in use.
    pub fn effective(&self) -> [f64; 4] {
        if self.use_scaling {
            let [s, c1, c2, c3, fd, l0, f0] = self.convenience;
            scaled_parameters(s, c1, c2, c3, fd, l0, f0)
        } else {
            self.mkbx
        }
    }

    fn check(&self) -> ModelResult {
        use fmi2_slave::fmt_num;
        let [m, k, b, x0] = self.effective();
        let how = if self.use_scaling {
            " (from scale, c1, c2, f_d, optimal_length and max_isometric_force, use_scaling = true)"
        } else {
            ""
        };
        if !(m.is_normal() && m > 0.0) {
            return Err(ModelError::error(format!(
                "the mass in use must be finite and > 0 (is {}{how})",
                fmt_num(m)
            )));
        }
        for (name, x) in [("stiffness", k), ("damping", b)] {
            if !(x.is_finite() && x >= 0.0 && (x == 0.0 || x.is_normal())) {
                return Err(ModelError::error(format!(
                    "the {name} in use must be finite, normal and >= 0 (is {}{how})",
                    fmt_num(x)
                )));
            }
        }
        if !x0.is_finite() {
            return Err(ModelError::error(format!(
                "the rest length in use must be finite (is {}{how})",
                fmt_num(x0)
            )));
        }
        Ok(())
    }

    fn position(&self) -> f64 {
        if self.initialized {
            self.x
        } else {
            self.initial_position
        }
    }

    fn velocity(&self) -> f64 {
        if self.initialized {
            self.v
        } else {
            self.initial_velocity
        }
    }

    /// Time derivatives of x: [x, x', x'', x''', x''''] at the current point.
    fn x_derivatives(&self) -> ModelResult<[f64; 5]> {
        self.check()?;
        let [m, k, b, x0] = self.effective();
        let x = self.position();
        let v = self.velocity();
        let [f, f1, f2] = self.force;
        let a = (k * (x0 - x) - b * v - f) / m;
        let j = (-k * v - b * a - f1) / m;
        let s = (-k * a - b * j - f2) / m;
        Ok([x, v, a, j, s])
    }

    /// Advances the state exactly by `h` (see the crate documentation). On failure (a
    /// non-finite matrix exponential or result) the state is unchanged and the reason is
    /// returned.
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        let p = self.effective();
        let [m, k, b, x0] = p;
        let key = [h, m, k, b];
        let e = match &self.cache {
            Some((kk, e)) if *kk == key => *e,
            _ => {
                let mut a = [[0.0; expm::N]; expm::N];
                a[0][1] = h;
                a[1][0] = -k / m * h;
                a[1][1] = -b / m * h;
                a[1][2] = h / m;
                a[2][3] = h;
                a[3][4] = h;
                let e = expm::expm(&a).ok_or_else(|| {
                    format!(
                        "the step matrix is not finite (h = {} s, m = {} kg, k = {} N/m, b = {} N.s/m)",
                        fmi2_slave::fmt_num(h),
                        fmi2_slave::fmt_num(m),
                        fmi2_slave::fmt_num(k),
                        fmi2_slave::fmt_num(b)
                    )
                })?;
                self.cache = Some((key, e));
                e
            }
        };
        let [f, f1, f2] = self.force;
        let z = [self.x, self.v, k * x0 - f, -f1, -f2];
        let mut out = [0.0; expm::N];
        for (i, o) in out.iter_mut().enumerate() {
            *o = (0..expm::N).map(|j| e[i][j] * z[j]).sum();
        }
        let force = [f + f1 * h + 0.5 * f2 * h * h, f1 + f2 * h, f2];
        if !(out[0].is_finite() && out[1].is_finite() && force.iter().all(|x| x.is_finite())) {
            return Err(format!(
                "the state after a step of {} s would not be finite (position {}, velocity {})",
                fmi2_slave::fmt_num(h),
                fmi2_slave::fmt_num(out[0]),
                fmi2_slave::fmt_num(out[1])
            ));
        }
        self.x = out[0];
        self.v = out[1];
        self.force = force;
        Ok(())
    }
}

impl Default for Oscillator {
    fn default() -> Self {
        Self::new()
    }
}

impl Model for Oscillator {
    fn info() -> ModelInfo {
        let mut i = ModelInfo::new("oscillator", "oscillator");
        i.description = "Damped harmonic oscillator load: m x'' = k (x0 - x) - b x' - F, integrated exactly (matrix exponential) over each communication step".into();
        i.author = "muscle-mass project".into();
        i.version = env!("CARGO_PKG_VERSION").into();
        i.license = "MIT OR Apache-2.0".into();
        i.max_input_derivative_order = 2;
        i.max_output_derivative_order = 2;
        i.min_step_size = MIN_STEP;
        i.max_step_size = MAX_STEP;
        i.default_experiment = Some(DefaultExperiment {
            start_time: 0.0,
            stop_time: 5.0,
            step_size: 1e-3,
        });
        i
    }

    fn variables() -> Vec<Variable> {
        use defaults::{f0, L0};
        use vr::*;
        use Variability::{Fixed, Tunable};
        let [m, k, b, x0] = root_parameters();
        vec![
            Variable::real(FORCE, "force").input().start(0.0).unit("N").min(-1e9).max(1e9)
                .description("Force applied to the mass by the muscle (tension positive, pulls towards smaller position)"),
            Variable::real(POSITION, "position").output().unit("m").depends_on(&[])
                .description("Position of the mass = the muscle length it imposes"),
            Variable::real(VELOCITY, "velocity").output().unit("m/s").depends_on(&[])
                .description("Velocity of the mass"),
            Variable::real(ACCELERATION, "acceleration").output().unit("m/s2").depends_on(&[FORCE])
                .description("Acceleration (k (x0 - x) - b v - F) / m (direct feedthrough of force)"),
            Variable::real(MASS, "mass").parameter(Tunable).start(m).unit("kg").min(1e-9).max(1e6)
                .description("Oscillator mass m; used unless use_scaling"),
            Variable::real(STIFFNESS, "stiffness").parameter(Tunable).start(k).unit("N/m").min(0.0).max(1e12)
                .description("Spring stiffness k; used unless use_scaling"),
            Variable::real(DAMPING, "damping").parameter(Tunable).start(b).unit("N.s/m").min(0.0).max(1e9)
                .description("Damping coefficient b; used unless use_scaling"),
            Variable::real(REST_LENGTH, "rest_length").parameter(Tunable).start(x0).unit("m").min(-1e3).max(1e3)
                .description("Position x0 at which the spring is unloaded; used unless use_scaling"),
            Variable::real(INITIAL_POSITION, "initial_position").parameter(Fixed).start(L0).unit("m").min(-1e3).max(1e3)
                .description("Position at the start time (absolute, not scaled)"),
            Variable::real(INITIAL_VELOCITY, "initial_velocity").parameter(Fixed).start(0.0).unit("m/s").min(-1e3).max(1e3)
                .description("Velocity at the start time"),
            Variable::boolean(USE_SCALING, "use_scaling").parameter(Fixed).start(false)
                .description("If true, m, k, b and x0 are computed from scale, c1, c2, c3, f_d, optimal_length and max_isometric_force (spec section 4) and mass/stiffness/damping/rest_length are ignored"),
            Variable::real(SCALE, "scale").parameter(Fixed).start(1.0).unit("1").min(1e-3).max(1e3)
                .description("Geometric length scale s: m, k, b and x0 scale with s"),
            Variable::real(C1, "c1").parameter(Fixed).start(defaults::C1).unit("1").min(0.0).max(1e3)
                .description("Frequency factor c1 (Table 2.3): k = m (2 pi c1 f_d)^2, b = 4 pi m c1 f_d"),
            Variable::real(C2, "c2").parameter(Fixed).start(defaults::C2).unit("kg/N").min(1e-6).max(1e6)
                .description("Mass factor c2 (Table 2.3): m = c2 F0_root s"),
            Variable::real(C3, "c3").parameter(Fixed).start(defaults::C3).unit("1").min(-1e3).max(1e3)
                .description("Rest-length factor c3 (Table 2.3): x0 = c3 l0_root s"),
            Variable::real(F_D, "f_d").parameter(Fixed).start(defaults::F_D).unit("Hz").min(0.0).max(1e6)
                .description("Design frequency f_d (Table 2.3); tunes k and b only"),
            Variable::real(OPTIMAL_LENGTH, "optimal_length").parameter(Fixed).start(L0).unit("m").min(1e-6).max(10.0)
                .description("Root-scale muscle optimal length l0 used by use_scaling"),
            Variable::real(MAX_ISOMETRIC_FORCE, "max_isometric_force").parameter(Fixed).start(f0()).unit("N").min(1e-6).max(1e9)
                .description("Root-scale maximum isometric force F0 used by use_scaling"),
            Variable::real(EFFECTIVE_MASS, "effective_mass").calculated_parameter(Tunable).unit("kg")
                .description("Mass in use"),
            Variable::real(EFFECTIVE_STIFFNESS, "effective_stiffness").calculated_parameter(Tunable).unit("N/m")
                .description("Stiffness in use"),
            Variable::real(EFFECTIVE_DAMPING, "effective_damping").calculated_parameter(Tunable).unit("N.s/m")
                .description("Damping in use"),
            Variable::real(EFFECTIVE_REST_LENGTH, "effective_rest_length").calculated_parameter(Tunable).unit("m")
                .description("Rest length in use"),
        ]
    }

    fn instantiate(_info: &InstanceInfo, _ctx: &mut Context) -> ModelResult<Self> {
        Ok(Oscillator::new())
    }

    fn exit_initialization_mode(&mut self, _ctx: &mut Context) -> ModelResult {
        self.check()?;
        self.x = self.initial_position;
        self.v = self.initial_velocity;
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _ctx: &mut Context) -> ModelResult {
        self.check()?;
        self.advance(h).map_err(|e| {
            ModelError::Discard(format!("{e}; the state is left at the start of the step"))
        })?;
        // acceleration (direct feedthrough of the force polynomial) must be finite too
        let a = self.x_derivatives()?[2];
        if !a.is_finite() {
            return Err(ModelError::error(format!(
                "the acceleration after the step is {a}"
            )));
        }
        Ok(())
    }

    fn get_real(&mut self, r: u32) -> ModelResult<f64> {
        use vr::*;
        let [m, k, b, x0] = self.effective();
        Ok(match r {
            FORCE => self.force[0],
            POSITION => self.position(),
            VELOCITY => self.velocity(),
            ACCELERATION => self.x_derivatives()?[2],
            MASS => self.mkbx[0],
            STIFFNESS => self.mkbx[1],
            DAMPING => self.mkbx[2],
            REST_LENGTH => self.mkbx[3],
            INITIAL_POSITION => self.initial_position,
            INITIAL_VELOCITY => self.initial_velocity,
            SCALE..=MAX_ISOMETRIC_FORCE => self.convenience[(r - SCALE) as usize],
            EFFECTIVE_MASS => m,
            EFFECTIVE_STIFFNESS => k,
            EFFECTIVE_DAMPING => b,
            EFFECTIVE_REST_LENGTH => x0,
            _ => return Err(ModelError::error(format!("no Real variable with vr {r}"))),
        })
    }

    fn set_real(&mut self, r: u32, value: f64, _ctx: &mut Context) -> ModelResult {
        use vr::*;
        match r {
            FORCE => self.force = [value, 0.0, 0.0],
            MASS..=REST_LENGTH => {
                let old = self.mkbx;
                self.mkbx[(r - MASS) as usize] = value;
                if self.initialized {
                    if let Err(e) = self.check() {
                        self.mkbx = old;
                        return Err(e);
                    }
                }
            }
            INITIAL_POSITION => self.initial_position = value,
            INITIAL_VELOCITY => self.initial_velocity = value,
            SCALE..=MAX_ISOMETRIC_FORCE => self.convenience[(r - SCALE) as usize] = value,
            _ => return Err(ModelError::error(format!("vr {r} cannot be set"))),
        }
        Ok(())
    }

    fn get_boolean(&mut self, r: u32) -> ModelResult<bool> {
        match r {
            vr::USE_SCALING => Ok(self.use_scaling),
            _ => Err(ModelError::error(format!(
                "no Boolean variable with vr {r}"
            ))),
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool, _ctx: &mut Context) -> ModelResult {
        match r {
            vr::USE_SCALING => {
                self.use_scaling = value;
                Ok(())
            }
            _ => Err(ModelError::error(format!(
                "no Boolean variable with vr {r}"
            ))),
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
            (vr::FORCE, 1) => self.force[1] = value,
            (vr::FORCE, 2) => self.force[2] = value,
            _ => {
                return Err(ModelError::error(format!(
                    "no input derivative of order {order} for vr {r}"
                )))
            }
        }
        Ok(())
    }

    fn get_real_output_derivative(&mut self, r: u32, order: u32) -> ModelResult<f64> {
        let d = self.x_derivatives()?;
        let base = match r {
            vr::POSITION => 0,
            vr::VELOCITY => 1,
            vr::ACCELERATION => 2,
            _ => return Err(ModelError::error(format!("vr {r} is not an output"))),
        };
        match order {
            1 | 2 => Ok(d[base + order as usize]),
            _ => Err(ModelError::error(format!("order {order} not supported"))),
        }
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        fmi2_slave::payload::write(PAYLOAD_VERSION, self, out);
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult {
        let s: Oscillator = fmi2_slave::payload::read("oscillator", PAYLOAD_VERSION, bytes)?;
        let finite = s
            .mkbx
            .iter()
            .chain(&s.convenience)
            .chain(&s.force)
            .all(|x| x.is_finite())
            && [s.initial_position, s.initial_velocity, s.x, s.v]
                .iter()
                .all(|x| x.is_finite());
        if !finite {
            return Err(ModelError::error(
                "oscillator payload contains non-finite values",
            ));
        }
        if s.initialized {
            s.check()
                .map_err(|e| ModelError::error(format!("oscillator payload: {}", e.message())))?;
        }
        *self = s;
        Ok(())
    }
}

fmi2_slave::export_fmi2!(Oscillator);
fmi3_slave::export_fmi3!(Oscillator);

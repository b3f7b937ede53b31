//! Time integration of `M a + f_int(u, lambda_dot) = f_ext` with prescribed end motion,
//! Newton-Raphson with the consistent tangent and a backtracking line search, energy
//! bookkeeping and the per-step record.
//!
//! Schemes (all implicit in the displacement):
//! - [`Scheme::BackwardEuler`]: `v_{n+1} = (u_{n+1} - u_n)/dt`, `a_{n+1} = (v_{n+1} - v_n)/dt`.
//!   This is what the thesis's lab code does ("the velocity is post-processed from the
//!   implicit displacement", section 5.6). First order; it dissipates kinetic energy at the
//!   exact rate `1/2 (v_{n+1} - v_n)^T M (v_{n+1} - v_n)` per step, which we report.
//! - [`Scheme::Newmark`] with `beta = 1/4, gamma = 1/2` (average acceleration, trapezoidal):
//!   second order, no numerical dissipation for linear problems; the energy residual it
//!   leaves is the quadrature error of the internal work (reported as dissipation).
//! - [`Scheme::Bdf2`]: the second-order backward differentiation formula applied twice,
//!   `v_{n+1} = D(u)`, `a_{n+1} = D(v)` with
//!   `D(x) = [(1 + 2w)/(1 + w) (x_{n+1} - x_n) + w^2/(1 + w) (x_{n-1} - x_n)] / dt`,
//!   `w = dt / dt_{n-1}` (variable step; the first step, which has no `x_{n-1}`, is a
//!   backward-Euler step). Second order like Newmark, but it damps the mesh's
//!   high-frequency modes (amplification -> 0 as `omega dt -> infinity`) while its damping of
//!   the resolved motion falls as `(omega dt)^3` per step. Work and active energy use the
//!   trapezoidal rule. (W* itself converges at first order in `dt` for every scheme: the
//!   fibre rate is the backward difference over the step.)
//! - [`Scheme::QuasiStatic`]: no inertia (for the scale-invariance check).

use crate::analysis::{work, Fourier3};
use crate::fem::{Model, StepData};
use crate::mesh::Region;
use crate::{Error, Result};
use muscle::activation::Activation;
use muscle::excitation::SquareWave;

/// A Newton trial state: displacement, free residual, tangent, full force, residual norm.
type Trial = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, f64);

/// A residual-only trial state: displacement, free residual, full force, residual norm.
type ResidualTrial = (Vec<f64>, Vec<f64>, Vec<f64>, f64);

/// Time integration scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// Backward Euler in velocity and acceleration (the lab code's scheme).
    BackwardEuler,
    /// Newmark-beta.
    Newmark {
        /// `beta` (1/4 = average acceleration).
        beta: f64,
        /// `gamma` (1/2 = no numerical damping).
        gamma: f64,
    },
    /// Second-order backward differentiation (BDF2) in velocity and acceleration.
    Bdf2,
    /// No inertia.
    QuasiStatic,
}

impl Scheme {
    /// Average-acceleration Newmark.
    pub const AVERAGE_ACCELERATION: Scheme = Scheme::Newmark {
        beta: 0.25,
        gamma: 0.5,
    };
}

/// The work-loop protocol of Chapter 5 (spec section 10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    /// Cycle frequency (Hz).
    pub frequency: f64,
    /// Strain amplitude `eps_max` of the sinusoidal length change (fraction of rest length).
    pub strain: f64,
    /// Excitation square wave (amplitude = `e_max`).
    pub excitation: SquareWave,
    /// Activation dynamics.
    pub activation: Activation,
    /// Number of cycles to simulate.
    pub cycles: usize,
    /// Time steps per cycle.
    pub steps_per_cycle: usize,
}

impl Protocol {
    /// Chapter 5: 2 Hz, `l(t) = L (1 + eps sin(2 pi f t))` (longest at T/4, shortest at 3T/4),
    /// excitation of duty 0.3 starting 5 % of the cycle before the start of shortening
    /// (onset at t = 0.1 s), activation `tau_act = 0.045 s, beta = 0.6` (the slow-fibre
    /// constants that go with `edot0 = 5 1/s`), dt = 0.01 s (the lab's step).
    pub fn chapter5(strain: f64, e_max: f64) -> Self {
        Protocol {
            frequency: 2.0,
            strain,
            excitation: SquareWave {
                frequency: 2.0,
                duty: 0.3,
                amplitude: e_max,
                phase: 0.25 - 0.05,
            },
            activation: Activation {
                tau_act: 0.045,
                beta: 0.6,
            },
            cycles: 2,
            steps_per_cycle: 50,
        }
    }

    /// Prescribed end displacement `m(t)` (m) for rest length `l0`.
    pub fn motion(&self, l0: f64, t: f64) -> f64 {
        l0 * self.strain * (2.0 * std::f64::consts::PI * self.frequency * t).sin()
    }
}

/// How the Newton iteration treats the tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NewtonMethod {
    /// Full Newton-Raphson: the consistent tangent is assembled and factorised at every
    /// iterate (also at the line-search trials, whose tangent the next iteration reuses).
    Full,
    /// Modified Newton: the tangent is assembled and factorised once per step (at the
    /// predictor) and reused while the residual norm contracts by at least `contraction` per
    /// iteration (`|r_{k+1}| <= contraction |r_k|`); otherwise the tangent is refreshed at
    /// the current iterate and the iteration continues as full Newton with the line search.
    /// Trial states need only the residual, which costs a fraction of the tangent. The
    /// factorisation never outlives the step, so restoring a state gives the same answer.
    Modified {
        /// Required residual contraction per reused-tangent iteration (0 < c < 1).
        contraction: f64,
    },
}

/// Newton controls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Residual tolerance relative to the force scale `sigma0 V^(2/3)`.
    pub rtol: f64,
    /// Maximum iterations per step.
    pub max_iter: usize,
    /// Maximum line-search halvings.
    pub max_halvings: usize,
    /// Full or modified Newton.
    pub method: NewtonMethod,
}

impl NewtonOptions {
    /// Modified Newton with the default contraction (`docs/performance.md` measures it).
    pub const MODIFIED: NewtonMethod = NewtonMethod::Modified { contraction: 0.5 };
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            rtol: 1e-8,
            max_iter: 25,
            max_halvings: 8,
            method: NewtonOptions::MODIFIED,
        }
    }
}

/// Cumulative energy account (J) since the start of the dynamic run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyAccount {
    /// Work done on the body by the prescribed end (= -work done by the muscle).
    pub external_work: f64,
    /// Kinetic energy dissipated by backward Euler (exact per-step formula; 0 otherwise).
    pub be_kinetic_dissipation: f64,
}

/// Energies (J, totals over the body) at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energies {
    /// Aponeurosis: base + collagen fibre + volumetric.
    pub aponeurosis: f64,
    /// Muscle base material (isochoric Yeoh).
    pub muscle_base: f64,
    /// Muscle active fibre (path integral of the active stress power).
    pub muscle_active: f64,
    /// Muscle passive fibre (`sigma0 \int_1 F_P`).
    pub muscle_passive: f64,
    /// Muscle volumetric.
    pub muscle_volumetric: f64,
    /// Kinetic energy of muscle and aponeuroses.
    pub kinetic: f64,
}

impl Energies {
    /// Sum of the stored (non-kinetic, non-active) potentials.
    pub fn elastic(&self) -> f64 {
        self.aponeurosis + self.muscle_base + self.muscle_passive + self.muscle_volumetric
    }

    /// Divide every entry by `v` (densities in J/m^3).
    pub fn per_volume(&self, v: f64) -> Energies {
        Energies {
            aponeurosis: self.aponeurosis / v,
            muscle_base: self.muscle_base / v,
            muscle_active: self.muscle_active / v,
            muscle_passive: self.muscle_passive / v,
            muscle_volumetric: self.muscle_volumetric / v,
            kinetic: self.kinetic / v,
        }
    }
}

/// One recorded step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Time (s).
    pub t: f64,
    /// Muscle length `l` (m).
    pub length: f64,
    /// End force `F_x` (N, tension positive).
    pub force: f64,
    /// Excitation.
    pub excitation: f64,
    /// Activation.
    pub activation: f64,
    /// Energies (J).
    pub energy: Energies,
    /// Energy account (J).
    pub account: EnergyAccount,
    /// Volume-weighted mean isochoric fibre stretch in the muscle.
    pub fibre_stretch: f64,
    /// Volume-weighted mean fibre angle to the x axis (degrees).
    pub pennation_deg: f64,
    /// x of the mid-muscle probe point (m).
    pub probe_x: f64,
    /// x of the moving end (m).
    pub end_x: f64,
    /// Newton iterations of this step.
    pub newton: usize,
}

/// A running simulation.
#[derive(Clone)]
pub struct Simulation {
    /// The discretised model.
    pub model: Model,
    /// Scheme.
    pub scheme: Scheme,
    /// Protocol.
    pub protocol: Protocol,
    /// Newton controls.
    pub newton: NewtonOptions,
    /// Time (s).
    pub t: f64,
    /// Displacement (all dofs).
    pub u: Vec<f64>,
    /// Velocity.
    pub v: Vec<f64>,
    /// Acceleration.
    pub a: Vec<f64>,
    /// Activation.
    pub activation: f64,
    lambda: Vec<f64>,
    psi_act: Vec<f64>,
    s_act: Vec<f64>,
    reaction: Vec<f64>,
    qp_weight: Vec<f64>,
    account: EnergyAccount,
    /// Records, one per step (plus the initial state).
    pub records: Vec<Record>,
    /// Total Newton iterations (linear solves).
    pub newton_total: usize,
    /// Total tangent assemblies with factorisation.
    pub factorizations: usize,
    force_scale: f64,
    /// Length of the last step (for BDF2 the `dt_{n-1}` of the next one).
    dt_last: f64,
    /// `u_{n-1}`, `v_{n-1}` (the start of the last step), for [`Scheme::Bdf2`]; empty before
    /// the first step.
    u_prev: Vec<f64>,
    v_prev: Vec<f64>,
}

impl Simulation {
    /// Set up, and solve the passive static equilibrium at rest length (the reference state
    /// carries the small fibre prestresses `sigma0 F_P(1)` and `sigma0 g(1)`; the run starts
    /// from the equilibrium they produce, at rest).
    pub fn new(model: Model, scheme: Scheme, protocol: Protocol) -> Result<Self> {
        Self::with_newton(model, scheme, protocol, NewtonOptions::default())
    }

    /// [`Simulation::new`] with the Newton controls `newton` (also for the pre-equilibrium).
    pub fn with_newton(
        model: Model,
        scheme: Scheme,
        protocol: Protocol,
        newton: NewtonOptions,
    ) -> Result<Self> {
        let ndof = model.mesh.n_dofs();
        let nqt = model.nq * model.mesh.elements.len();
        let force_scale = model.mat.sigma0 * model.volume().powf(2.0 / 3.0);
        let mut sim = Simulation {
            model,
            scheme,
            protocol,
            newton,
            t: 0.0,
            u: vec![0.0; ndof],
            v: vec![0.0; ndof],
            a: vec![0.0; ndof],
            activation: 0.0,
            lambda: vec![1.0; nqt],
            psi_act: vec![0.0; nqt],
            s_act: vec![0.0; nqt],
            reaction: vec![0.0; ndof],
            qp_weight: Vec::new(),
            account: EnergyAccount::default(),
            records: Vec::new(),
            newton_total: 0,
            factorizations: 0,
            force_scale,
            dt_last: 1.0 / (protocol.frequency * protocol.steps_per_cycle as f64),
            u_prev: Vec::new(),
            v_prev: Vec::new(),
        };
        sim.static_solve(0.0, 0.0, 1)?;
        sim.qp_weight = sim.model.qp_weights();
        let (rec, lam, s) = sim.observe(0)?;
        sim.lambda = lam;
        sim.s_act = s;
        sim.records.push(rec);
        Ok(sim)
    }

    /// Static equilibrium at activation `a`, end motion `m` (zero fibre velocity), reached
    /// in `increments` load steps in `a` from the current state.
    pub fn static_solve(&mut self, a: f64, m: f64, increments: usize) -> Result<usize> {
        let a0 = self.activation;
        let mut its = 0;
        for k in 1..=increments.max(1) {
            let ak = a0 + (a - a0) * k as f64 / increments.max(1) as f64;
            self.activation = ak;
            self.apply_constraints(m);
            let u_n = self.u.clone();
            its += self.newton_solve(&u_n, 0.0, 0.0, None)?;
        }
        Ok(its)
    }

    fn apply_constraints(&mut self, m: f64) {
        for c in &self.model.mesh.constraints {
            self.u[c.dof] = c.base + c.motion * m;
        }
    }

    /// Kinematic coefficients: `acc = ca (u - u_n) + acc0`, `vel = cv (u - u_n) + vel0`
    /// (called before `dt_last` takes the new step's length).
    fn kinematics(&self, dt: f64) -> (f64, f64, Vec<f64>, Vec<f64>) {
        let n = self.u.len();
        match self.scheme {
            Scheme::Bdf2 if self.u_prev.len() == n => {
                // D(x) = c0 (x_{n+1} - x_n) + c2 (x_{n-1} - x_n), w = dt / dt_{n-1}.
                let w = dt / self.dt_last;
                let c0 = (1.0 + 2.0 * w) / ((1.0 + w) * dt);
                let c2 = w * w / ((1.0 + w) * dt);
                let vel0: Vec<f64> = (0..n).map(|i| c2 * (self.u_prev[i] - self.u[i])).collect();
                let acc0 = (0..n)
                    .map(|i| c0 * (vel0[i] - self.v[i]) + c2 * (self.v_prev[i] - self.v[i]))
                    .collect();
                (c0 * c0, c0, acc0, vel0)
            }
            // Also BDF2's start (no x_{n-1} yet).
            Scheme::BackwardEuler | Scheme::Bdf2 => {
                let acc0 = self.v.iter().map(|v| -v / dt).collect();
                (1.0 / (dt * dt), 1.0 / dt, acc0, vec![0.0; n])
            }
            Scheme::Newmark { beta, gamma } => {
                let ca = 1.0 / (beta * dt * dt);
                let acc0: Vec<f64> = (0..n)
                    .map(|i| -ca * (dt * self.v[i] + dt * dt * (0.5 - beta) * self.a[i]))
                    .collect();
                let vel0 = (0..n)
                    .map(|i| self.v[i] + dt * ((1.0 - gamma) * self.a[i] + gamma * acc0[i]))
                    .collect();
                (ca, gamma * dt * ca, acc0, vel0)
            }
            Scheme::QuasiStatic => (0.0, 1.0 / dt, vec![0.0; n], vec![0.0; n]),
        }
    }

    /// Newton-Raphson for `f_int(u) + M (ca (u - u_n) + acc0) = 0` on the free dofs.
    fn newton_solve(
        &mut self,
        u_n: &[f64],
        inv_dt: f64,
        ca: f64,
        acc0: Option<&[f64]>,
    ) -> Result<usize> {
        let lam = std::mem::take(&mut self.lambda);
        let result = match self.newton.method {
            NewtonMethod::Full => self.newton_inner(u_n, inv_dt, ca, acc0, &lam),
            NewtonMethod::Modified { contraction } => {
                let u_start = self.u.clone();
                match self.newton_modified(u_n, inv_dt, ca, acc0, &lam, contraction) {
                    // Modified Newton can stall where full Newton still converges (Newmark,
                    // whose undamped iterates contract slowly): the step is solved again with
                    // full Newton from the same start, so the answer does not depend on it.
                    Err(Error::NoConvergence { .. }) => {
                        self.u = u_start;
                        self.newton_inner(u_n, inv_dt, ca, acc0, &lam)
                    }
                    other => other,
                }
            }
        };
        self.lambda = lam;
        result
    }

    fn residual(
        &self,
        u: &[f64],
        u_n: &[f64],
        step: &StepData<'_>,
        ca: f64,
        acc0: Option<&[f64]>,
        tangent: bool,
    ) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let asm = self.model.assemble(u, step, tangent)?;
        let mut full = asm.f_int;
        if let Some(acc0) = acc0 {
            let acc: Vec<f64> = (0..u.len())
                .map(|i| ca * (u[i] - u_n[i]) + acc0[i])
                .collect();
            let mut ma = vec![0.0; u.len()];
            self.model.mass_mul(&acc, &mut ma);
            for i in 0..u.len() {
                full[i] += ma[i];
            }
        }
        let r: Vec<f64> = self.model.free.iter().map(|&d| full[d]).collect();
        let mut k = asm.k;
        if tangent && ca != 0.0 {
            for (kv, mv) in k.iter_mut().zip(self.model.mass_free()) {
                *kv += ca * mv;
            }
        }
        Ok((r, k, full))
    }

    fn newton_inner(
        &mut self,
        u_n: &[f64],
        inv_dt: f64,
        ca: f64,
        acc0: Option<&[f64]>,
        lam: &[f64],
    ) -> Result<usize> {
        let step = StepData {
            activation: self.activation,
            inv_dt,
            lambda_prev: lam,
        };
        let tol = self.newton.rtol * self.force_scale;
        let norm = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>().sqrt();
        let (mut r, mut k, mut full) = self.residual(&self.u, u_n, &step, ca, acc0, true)?;
        self.factorizations += 1;
        let mut rn = norm(&r);
        let mut it = 0;
        while rn > tol {
            if it >= self.newton.max_iter {
                return Err(Error::NoConvergence {
                    t: self.t,
                    iterations: it,
                    residual: rn,
                });
            }
            it += 1;
            let mut du = self.model.solve(&k, &r)?;
            for x in du.iter_mut() {
                *x = -*x;
            }
            let mut alpha = 1.0;
            let mut accepted = None;
            // Best trial so far, taken if no step length satisfies the Armijo condition
            // (a non-monotone step; the iteration limit still bounds the loop).
            let mut best: Option<Trial> = None;
            // Why the last trial failed when every step length inverted an element (then
            // that, not "no convergence", is the reason to report).
            let mut inverted = None;
            for _ in 0..=self.newton.max_halvings {
                let mut ut = self.u.clone();
                for (fi, &d) in self.model.free.iter().enumerate() {
                    ut[d] += alpha * du[fi];
                }
                match self.residual(&ut, u_n, &step, ca, acc0, true) {
                    Ok((rt, kt, ft)) => {
                        self.factorizations += 1;
                        let rtn = norm(&rt);
                        if rtn <= (1.0 - 1e-4 * alpha) * rn || rtn <= tol {
                            accepted = Some((ut, rt, kt, ft, rtn));
                            break;
                        }
                        if rtn.is_finite() && best.as_ref().map_or(true, |b| rtn < b.4) {
                            best = Some((ut, rt, kt, ft, rtn));
                        }
                    }
                    Err(e @ Error::Inverted { .. }) => inverted = Some(e),
                    Err(e) => return Err(e),
                }
                alpha *= 0.5;
            }
            match accepted.or(best) {
                Some((ut, rt, kt, ft, rtn)) => {
                    self.u = ut;
                    r = rt;
                    k = kt;
                    full = ft;
                    rn = rtn;
                }
                None => {
                    return Err(inverted.unwrap_or(Error::NoConvergence {
                        t: self.t,
                        iterations: it,
                        residual: rn,
                    }))
                }
            }
        }
        self.reaction = full;
        self.newton_total += it;
        Ok(it)
    }

    /// Modified Newton ([`NewtonMethod::Modified`]): one tangent per step, refreshed when the
    /// residual stops contracting by `contraction`; a refreshed tangent gets the Armijo line
    /// search of the full method (residual-only trials).
    fn newton_modified(
        &mut self,
        u_n: &[f64],
        inv_dt: f64,
        ca: f64,
        acc0: Option<&[f64]>,
        lam: &[f64],
        contraction: f64,
    ) -> Result<usize> {
        let step = StepData {
            activation: self.activation,
            inv_dt,
            lambda_prev: lam,
        };
        let tol = self.newton.rtol * self.force_scale;
        let norm = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>().sqrt();
        let (mut r, k, mut full) = self.residual(&self.u, u_n, &step, ca, acc0, true)?;
        let mut rn = norm(&r);
        let mut it = 0;
        // Whether the factorisation belongs to the current iterate (else it is reused).
        let mut fresh = false;
        let mut factored = false;
        if rn > tol {
            self.refactor(&k)?;
            fresh = true;
            factored = true;
        }
        while rn > tol {
            if it >= self.newton.max_iter {
                return Err(Error::NoConvergence {
                    t: self.t,
                    iterations: it,
                    residual: rn,
                });
            }
            if !factored {
                let (_, k, _) = self.residual(&self.u, u_n, &step, ca, acc0, true)?;
                self.refactor(&k)?;
                fresh = true;
            }
            it += 1;
            let mut du = match self.model.solve_factored(&r) {
                Ok(x) => x,
                Err(_) => {
                    // LDL^T gave a non-finite solve: LU of the tangent here.
                    let (_, k, _) = self.residual(&self.u, u_n, &step, ca, acc0, true)?;
                    self.factorizations += 1;
                    self.model.factorize(&k, true)?;
                    fresh = true;
                    self.model.solve_factored(&r)?
                }
            };
            for x in du.iter_mut() {
                *x = -*x;
            }
            let halvings = if fresh { self.newton.max_halvings } else { 0 };
            let mut alpha = 1.0;
            let mut accepted = None;
            let mut best: Option<ResidualTrial> = None;
            let mut inverted = None;
            for _ in 0..=halvings {
                let mut ut = self.u.clone();
                for (fi, &d) in self.model.free.iter().enumerate() {
                    ut[d] += alpha * du[fi];
                }
                match self.residual(&ut, u_n, &step, ca, acc0, false) {
                    Ok((rt, _, ft)) => {
                        let rtn = norm(&rt);
                        let enough = if fresh {
                            rtn <= (1.0 - 1e-4 * alpha) * rn
                        } else {
                            rtn <= contraction * rn
                        };
                        if enough || rtn <= tol {
                            accepted = Some((ut, rt, ft, rtn));
                            break;
                        }
                        if fresh && rtn.is_finite() && best.as_ref().map_or(true, |b| rtn < b.3) {
                            best = Some((ut, rt, ft, rtn));
                        }
                    }
                    Err(e @ Error::Inverted { .. }) => inverted = Some(e),
                    Err(e) => return Err(e),
                }
                alpha *= 0.5;
            }
            match accepted.or(best) {
                Some((ut, rt, ft, rtn)) => {
                    // A slow contraction with a fresh tangent: refresh it at the new iterate.
                    factored = rtn <= contraction * rn;
                    self.u = ut;
                    r = rt;
                    full = ft;
                    rn = rtn;
                    fresh = false;
                }
                None if !fresh => {
                    // The reused tangent failed: refresh it here and retry this iterate (not
                    // counted: the refreshed iteration that follows is).
                    factored = false;
                    it -= 1;
                }
                None => {
                    return Err(inverted.unwrap_or(Error::NoConvergence {
                        t: self.t,
                        iterations: it,
                        residual: rn,
                    }))
                }
            }
        }
        self.reaction = full;
        self.newton_total += it;
        Ok(it)
    }

    /// Factorise the tangent for [`Model::solve_factored`] (LU if LDL^T breaks down).
    fn refactor(&mut self, k: &[f64]) -> Result<()> {
        self.factorizations += 1;
        self.model.factorize(k, false)
    }

    /// Energies, means and probes of the current state; returns the record and the new
    /// per-point fibre stretch and active stress.
    fn observe(&self, newton: usize) -> Result<(Record, Vec<f64>, Vec<f64>)> {
        let step = StepData {
            activation: self.activation,
            inv_dt: 0.0,
            lambda_prev: &self.lambda,
        };
        // The active stress must be evaluated with the step's fibre velocity.
        let dt = self.dt_last;
        let step_v = StepData {
            inv_dt: if self.records.is_empty() {
                0.0
            } else {
                1.0 / dt
            },
            ..step
        };
        let qps = self.model.qp_outputs(&self.u, &step_v)?;
        let mut e = Energies::default();
        let (mut lam_w, mut ang_w, mut wm) = (0.0, 0.0, 0.0);
        let mut lam = Vec::with_capacity(qps.len());
        let mut s = Vec::with_capacity(qps.len());
        for (k, q) in qps.iter().enumerate() {
            let p = &q.point;
            match q.region {
                Region::Aponeurosis => {
                    e.aponeurosis += q.w * (p.psi_base + p.psi_fibre_passive + q.psi_vol);
                }
                Region::Muscle => {
                    e.muscle_base += q.w * p.psi_base;
                    e.muscle_passive += q.w * p.psi_fibre_passive;
                    e.muscle_volumetric += q.w * q.psi_vol;
                    e.muscle_active += q.w * self.psi_act[k];
                    lam_w += q.w * p.lambda;
                    ang_w += q.w * p.dir[0].abs().min(1.0).acos().to_degrees();
                    wm += q.w;
                }
            }
            lam.push(p.lambda);
            s.push(p.s_active);
        }
        let mut mv = vec![0.0; self.v.len()];
        self.model.mass_mul(&self.v, &mut mv);
        e.kinetic = if matches!(self.scheme, Scheme::QuasiStatic) {
            0.0
        } else {
            0.5 * self.v.iter().zip(&mv).map(|(a, b)| a * b).sum::<f64>()
        };
        let mesh = &self.model.mesh;
        let force: f64 = mesh.force_dofs.iter().map(|&d| self.reaction[d]).sum();
        let end_x = mesh.rest_length + mesh.force_dofs.first().map_or(0.0, |&d| self.u[d]);
        let (pe, pq) = self.model.probe;
        let probe = &qps[pe * self.model.nq + pq];
        let probe_x = self.model.qp_position(pe, pq)[0] + probe.u[0];
        Ok((
            Record {
                t: self.t,
                length: end_x - mesh.fixed_x,
                force,
                excitation: self.protocol.excitation.value(self.t),
                activation: self.activation,
                energy: e,
                account: self.account,
                fibre_stretch: if wm > 0.0 { lam_w / wm } else { 1.0 },
                pennation_deg: if wm > 0.0 { ang_w / wm } else { 0.0 },
                probe_x,
                end_x,
                newton,
            },
            lam,
            s,
        ))
    }

    /// Advance one time step of the protocol (its excitation at the step midpoint, its end
    /// motion at the step end).
    pub fn step(&mut self) -> Result<()> {
        let p = self.protocol;
        let dt = 1.0 / (p.frequency * p.steps_per_cycle as f64);
        let u_exc = p.excitation.value(self.t + 0.5 * dt);
        let m = p.motion(self.model.mesh.rest_length, self.t + dt);
        self.step_driven(dt, u_exc, m)
    }

    /// Advance one time step of length `dt` with excitation `u_exc` (held over the step;
    /// the activation ODE is integrated exactly) and the moving end displaced by `motion`
    /// (m, from its rest position) at the end of the step. This is what an external driver
    /// (the FMU) calls; [`Simulation::step`] calls it with the protocol's signals. On error
    /// the state is partly advanced: keep a [`SimState`] to roll back.
    pub fn step_driven(&mut self, dt: f64, u_exc: f64, motion: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0 && u_exc.is_finite() && motion.is_finite()) {
            return Err(Error::Param {
                name: "step",
                value: dt,
                reason: "dt must be > 0 and the excitation and motion finite",
            });
        }
        let p = self.protocol;
        let t1 = self.t + dt;
        self.activation = p.activation.exact(u_exc, self.activation, dt);
        let u_n = self.u.clone();
        let reaction_n = self.reaction.clone();
        let (ca, cv, acc0, vel0) = self.kinematics(dt);
        self.dt_last = dt;
        // Predictor, then the prescribed end: `u_n + dt v_n + c dt^2 a_n`, i.e. constant
        // acceleration in the scheme's own update: backward Euler has
        // `u_{n+1} = u_n + dt v_n + dt^2 a_{n+1}` (c = 1), BDF2 the Taylor value (c = 1/2).
        // Measured on the Q2 level-2 cycle: 257 -> 192 (BE) and 232 -> 191 (BDF2) Newton
        // iterations against constant velocity (c = 0); c = 1/2 for BE or 1 for BDF2 is worse.
        // Newmark keeps c = 0: its accelerations carry the undamped mesh modes, and
        // extrapolating them makes Newton diverge.
        let c_acc = match self.scheme {
            Scheme::BackwardEuler => 1.0,
            Scheme::Bdf2 => 0.5,
            Scheme::Newmark { .. } | Scheme::QuasiStatic => 0.0,
        };
        for &d in &self.model.free {
            self.u[d] += dt * self.v[d] + c_acc * dt * dt * self.a[d];
        }
        self.apply_constraints(motion);
        self.t = t1;
        let inertia = !matches!(self.scheme, Scheme::QuasiStatic);
        let it = self.newton_solve(&u_n, 1.0 / dt, ca, if inertia { Some(&acc0) } else { None })?;
        // Update kinematics.
        let n = self.u.len();
        let v_old = self.v.clone();
        if matches!(self.scheme, Scheme::Bdf2) {
            // The step's start becomes BDF2's x_{n-1} (the first step had none).
            self.u_prev.clone_from(&u_n);
            self.v_prev.clone_from(&v_old);
        }
        for i in 0..n {
            let du = self.u[i] - u_n[i];
            self.a[i] = if inertia { ca * du + acc0[i] } else { 0.0 };
            self.v[i] = cv * du + vel0[i];
        }
        // Energy account.
        let theta = match self.scheme {
            Scheme::BackwardEuler | Scheme::QuasiStatic => 1.0,
            Scheme::Newmark { .. } | Scheme::Bdf2 => 0.5,
        };
        let mut w = 0.0;
        for c in &self.model.mesh.constraints {
            let d = c.dof;
            w += (theta * self.reaction[d] + (1.0 - theta) * reaction_n[d]) * (self.u[d] - u_n[d]);
        }
        self.account.external_work += w;
        if matches!(self.scheme, Scheme::BackwardEuler) {
            let dv: Vec<f64> = (0..n).map(|i| self.v[i] - v_old[i]).collect();
            let mut mdv = vec![0.0; n];
            self.model.mass_mul(&dv, &mut mdv);
            self.account.be_kinetic_dissipation +=
                0.5 * dv.iter().zip(&mdv).map(|(a, b)| a * b).sum::<f64>();
        }
        let (mut rec, lam, s) = self.observe(it)?;
        rec.excitation = u_exc;
        let mut act = 0.0;
        for k in 0..lam.len() {
            self.psi_act[k] +=
                (theta * s[k] + (1.0 - theta) * self.s_act[k]) * (lam[k] - self.lambda[k]);
            act += self.psi_act[k] * self.qp_weight[k];
        }
        rec.energy.muscle_active = act;
        rec.account = self.account;
        self.lambda = lam;
        self.s_act = s;
        self.records.push(rec);
        Ok(())
    }

    /// The dynamic state (everything later steps depend on, except the records).
    pub fn state(&self) -> SimState {
        SimState {
            t: self.t,
            u: self.u.clone(),
            v: self.v.clone(),
            a: self.a.clone(),
            activation: self.activation,
            lambda: self.lambda.clone(),
            psi_act: self.psi_act.clone(),
            s_act: self.s_act.clone(),
            reaction: self.reaction.clone(),
            external_work: self.account.external_work,
            be_kinetic_dissipation: self.account.be_kinetic_dissipation,
            dt_last: self.dt_last,
            u_prev: self.u_prev.clone(),
            v_prev: self.v_prev.clone(),
        }
    }

    /// Restore a state taken by [`Simulation::state`] from a simulation of the same model
    /// (checked: every vector must have its length and every value be finite).
    pub fn set_state(&mut self, st: &SimState) -> Result<()> {
        let ndof = self.u.len();
        let nqt = self.lambda.len();
        let ok_len = st.u.len() == ndof
            && st.v.len() == ndof
            && st.a.len() == ndof
            && st.reaction.len() == ndof
            && st.lambda.len() == nqt
            && st.psi_act.len() == nqt
            && st.s_act.len() == nqt
            && st.u_prev.len() == st.v_prev.len()
            && (st.u_prev.is_empty() || st.u_prev.len() == ndof);
        if !ok_len {
            return Err(Error::Solver(
                "state does not match the model's dimensions".into(),
            ));
        }
        let finite = [
            st.t,
            st.activation,
            st.external_work,
            st.be_kinetic_dissipation,
            st.dt_last,
        ]
        .iter()
        .chain(&st.u)
        .chain(&st.v)
        .chain(&st.a)
        .chain(&st.lambda)
        .chain(&st.psi_act)
        .chain(&st.s_act)
        .chain(&st.reaction)
        .chain(&st.u_prev)
        .chain(&st.v_prev)
        .all(|x| x.is_finite());
        if !finite || st.dt_last <= 0.0 {
            return Err(Error::Solver("state contains non-finite values".into()));
        }
        self.t = st.t;
        self.u.clone_from(&st.u);
        self.v.clone_from(&st.v);
        self.a.clone_from(&st.a);
        self.activation = st.activation;
        self.lambda.clone_from(&st.lambda);
        self.psi_act.clone_from(&st.psi_act);
        self.s_act.clone_from(&st.s_act);
        self.reaction.clone_from(&st.reaction);
        self.account = EnergyAccount {
            external_work: st.external_work,
            be_kinetic_dissipation: st.be_kinetic_dissipation,
        };
        self.dt_last = st.dt_last;
        self.u_prev.clone_from(&st.u_prev);
        self.v_prev.clone_from(&st.v_prev);
        Ok(())
    }

    /// The record of the current state (energies, force, probes) without stepping.
    pub fn current_record(&self) -> Result<Record> {
        let (mut rec, _, _) = self.observe(0)?;
        if let Some(last) = self.records.last() {
            rec.excitation = last.excitation;
        }
        Ok(rec)
    }

    /// Run the protocol's cycles.
    pub fn run(&mut self) -> Result<()> {
        let n = self.protocol.cycles * self.protocol.steps_per_cycle;
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Current end force: the sum of the reactions at the mesh's force dofs (N).
    pub fn reaction_force(&self) -> f64 {
        self.model
            .mesh
            .force_dofs
            .iter()
            .map(|&d| self.reaction[d])
            .sum()
    }

    /// Muscle + aponeurosis mass (kg).
    pub fn mass(&self) -> f64 {
        self.model.mat.density * self.model.volume()
    }

    /// Analyse cycle `c` (0-based) of the records.
    pub fn cycle(&self, c: usize) -> Option<CycleResult> {
        let spc = self.protocol.steps_per_cycle;
        let r = self.records.get(c * spc..=(c + 1) * spc)?;
        let l: Vec<f64> = r.iter().map(|x| x.length).collect();
        let f: Vec<f64> = r.iter().map(|x| x.force).collect();
        let w = work(&l, &f);
        let vol = self.model.volume();
        let omega = 2.0 * std::f64::consts::PI * self.protocol.frequency;
        let ts: Vec<f64> = r[..spc].iter().map(|x| x.t).collect();
        let mesh = &self.model.mesh;
        let (pe, pq) = self.model.probe;
        let mid_rest = self.model.qp_position(pe, pq)[0] - mesh.fixed_x;
        let px: Vec<f64> = r[..spc]
            .iter()
            .map(|x| (x.probe_x - mesh.fixed_x) / mid_rest)
            .collect();
        let ex: Vec<f64> = r[..spc]
            .iter()
            .map(|x| (x.end_x - mesh.fixed_x) / mesh.rest_length)
            .collect();
        let fm = Fourier3::fit(omega, &ts, &px)?;
        let fe = Fourier3::fit(omega, &ts, &ex)?;
        let (amax_mid, amin_mid) = fm.acceleration_extrema(ts[0], 1000);
        let (amax_end, amin_end) = fe.acceleration_extrema(ts[0], 1000);
        let first = &r[0];
        let last = &r[spc];
        let mean = |g: &dyn Fn(&Record) -> f64| r[1..].iter().map(g).sum::<f64>() / spc as f64;
        let de = Energies {
            aponeurosis: last.energy.aponeurosis - first.energy.aponeurosis,
            muscle_base: last.energy.muscle_base - first.energy.muscle_base,
            muscle_active: last.energy.muscle_active - first.energy.muscle_active,
            muscle_passive: last.energy.muscle_passive - first.energy.muscle_passive,
            muscle_volumetric: last.energy.muscle_volumetric - first.energy.muscle_volumetric,
            kinetic: last.energy.kinetic - first.energy.kinetic,
        };
        let ext = last.account.external_work - first.account.external_work;
        let stored = de.elastic() + de.kinetic + de.muscle_active;
        Some(CycleResult {
            work: w,
            work_specific: w / (self.model.mat.density * vol),
            mean_energy_density: Energies {
                aponeurosis: mean(&|x| x.energy.aponeurosis) / vol,
                muscle_base: mean(&|x| x.energy.muscle_base) / vol,
                muscle_active: mean(&|x| x.energy.muscle_active) / vol,
                muscle_passive: mean(&|x| x.energy.muscle_passive) / vol,
                muscle_volumetric: mean(&|x| x.energy.muscle_volumetric) / vol,
                kinetic: mean(&|x| x.energy.kinetic) / vol,
            },
            peak_kinetic_density: r.iter().map(|x| x.energy.kinetic).fold(0.0, f64::max) / vol,
            energy_change: de,
            external_work: ext,
            dissipation: ext - stored,
            be_kinetic_dissipation: last.account.be_kinetic_dissipation
                - first.account.be_kinetic_dissipation,
            amax_mid,
            amin_mid,
            amax_end,
            amin_end,
            stretch_range: minmax(r.iter().map(|x| x.fibre_stretch)),
            pennation_range: minmax(r.iter().map(|x| x.pennation_deg)),
        })
    }
}

fn minmax(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// A snapshot of a simulation's dynamic state ([`Simulation::state`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SimState {
    /// Time (s).
    pub t: f64,
    /// Displacement (all dofs).
    pub u: Vec<f64>,
    /// Velocity.
    pub v: Vec<f64>,
    /// Acceleration.
    pub a: Vec<f64>,
    /// Activation.
    pub activation: f64,
    /// Fibre stretch per quadrature point at the end of the last step.
    pub lambda: Vec<f64>,
    /// Active fibre energy density per quadrature point (J/m^3).
    pub psi_act: Vec<f64>,
    /// Active fibre stress per quadrature point (Pa).
    pub s_act: Vec<f64>,
    /// Full force vector (reactions at the constrained dofs) of the last step (N).
    pub reaction: Vec<f64>,
    /// Cumulative work done on the body by the prescribed end (J).
    pub external_work: f64,
    /// Cumulative backward-Euler kinetic dissipation (J).
    pub be_kinetic_dissipation: f64,
    /// Length of the last step (s).
    pub dt_last: f64,
    /// [`Scheme::Bdf2`] history: displacement at the start of the last step (empty before
    /// the first step and for the other schemes, which do not keep it).
    pub u_prev: Vec<f64>,
    /// Velocity at the start of the last step (same length as `u_prev`).
    pub v_prev: Vec<f64>,
}

/// Results of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleResult {
    /// Net work done by the muscle on its end, `-\oint F_x dl` (J).
    pub work: f64,
    /// `W* = W / (rho V)` (J/kg).
    pub work_specific: f64,
    /// Cycle-mean energy densities over the total volume (J/m^3).
    pub mean_energy_density: Energies,
    /// Peak kinetic energy density (J/m^3).
    pub peak_kinetic_density: f64,
    /// Change of every energy over the cycle (J).
    pub energy_change: Energies,
    /// Work done on the body by the prescribed end over the cycle (J) (= -work).
    pub external_work: f64,
    /// `external work - (d elastic + d kinetic + d active)`: numerical dissipation (J).
    pub dissipation: f64,
    /// The part of it that backward Euler removes from the kinetic energy (J).
    pub be_kinetic_dissipation: f64,
    /// Max normalised x acceleration of the mid point (1/s^2).
    pub amax_mid: f64,
    /// Min normalised x acceleration of the mid point (1/s^2).
    pub amin_mid: f64,
    /// Max normalised x acceleration of the moving end (1/s^2).
    pub amax_end: f64,
    /// Min normalised x acceleration of the moving end (1/s^2).
    pub amin_end: f64,
    /// (min, max) of the mean fibre stretch.
    pub stretch_range: (f64, f64),
    /// (min, max) of the mean pennation angle (degrees).
    pub pennation_range: (f64, f64),
}

//! Time integration of the models: the trait a model implements ([`StiffSystem`]), the
//! tolerances and counters shared by all methods, and [`Solver`], which runs the method a
//! caller chose ([`Method`]) or picks one per system ([`Method::Auto`]).
//!
//! Three methods, one error norm (`err^2 = (1/(n + n_q)) sum_i (err_i / sc_i)^2`,
//! `sc_i = atol scale_i + rtol max(|y_n,i|, |y_{n+1},i|)`):
//!
//! - [`Radau5`]: 3-stage Radau IIA (order 5, L-stable), simplified Newton. The reference.
//! - [`Rodas4`]: linearly implicit Rosenbrock method (order 4, L-stable): one Jacobian and
//!   one LU per step, no Newton iteration. For the stiff mass chain.
//! - [`Dopri5`]: explicit Dormand-Prince 5(4) with dense output and a stiffness check. For
//!   the non-stiff massless model.
//!
//! **`Method::Auto`** picks per system ([`auto_method`]), by measurement (see
//! `docs/performance.md` and `docs/model.md` section 8.7): for an autonomous system
//! ([`StiffSystem::is_autonomous`]: the model on the oscillator load) [`Dopri5`] if it is not
//! stiff ([`StiffSystem::is_stiff`]: the massless model), [`Rodas4`] if it is; for a system
//! driven by a prescribed motion (the Chapter 4 work loop, the mtu FMU) [`Radau5`]. Under a
//! prescribed motion the length crosses `v = 0` with the muscle active, where `F_V` is only C1,
//! and the embedded estimates of DOPRI5 and RODAS4 under-resolve the step across it: their
//! `W` was 5-10 times less accurate than Radau IIA's at the same tolerance (massless, constant
//! excitation 0.8, one 0.5 s cycle: DOPRI5 4.8e-5, Radau IIA below 1e-5; 16 masses: RODAS4
//! 1.7e-5, Radau IIA 1.6e-6). When the explicit method's stiffness check fires, the system is
//! handed to [`Rodas4`] at that step (with the step size and counters) for the rest of the run.

mod dopri5;
mod radau;
mod rodas4;

pub use dopri5::Dopri5;
pub use radau::Radau5;
pub use rodas4::Rodas4;

use crate::banded::Jacobian;

/// A stiff ODE system `y' = f(t, y)` with quadratures `q' = g(t, y)`.
///
/// The state is `y = (head, body)`: head components have Newton rows that depend only on
/// themselves, the body Jacobian is banded (see [`crate::banded`]).
pub trait StiffSystem {
    /// Number of head states.
    fn n_head(&self) -> usize;
    /// Number of body states.
    fn n_body(&self) -> usize;
    /// Lower and upper bandwidth of the body Jacobian.
    fn bandwidths(&self) -> (usize, usize);
    /// Number of quadrature components.
    fn n_quad(&self) -> usize;
    /// Right-hand side `f(t, y)`; if `g` is given, also the quadrature integrands.
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], g: Option<&mut [f64]>);
    /// Analytic Jacobian `df/dy` at `(t, y)`.
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut Jacobian);
    /// Typical magnitude of each component of `y` then `q` (the absolute tolerance of
    /// component `i` is `atol * scale_i`).
    fn scales(&self, s: &mut [f64]);
    /// Whether `f` does not depend on `t` (between input changes). A Rosenbrock method then
    /// needs no `df/dt`. Default: `false` (safe).
    fn is_autonomous(&self) -> bool {
        false
    }
    /// Whether the system is expected to be stiff: [`Method::Auto`] then starts with an
    /// implicit method, otherwise with the explicit pair and its stiffness check.
    /// Default: `true` (safe).
    fn is_stiff(&self) -> bool {
        true
    }
}

/// Tolerances and step limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, relative to each component's scale.
    pub atol: f64,
    /// Largest step (s).
    pub h_max: f64,
    /// Step used after a (re)start (s).
    pub h_init: f64,
    /// Most step attempts (accepted and rejected) one `advance_to` call may make; past it the
    /// call fails with [`crate::Error::StepBudget`], the integrator left at its last accepted
    /// step. Bounds the work of one call whatever the inputs. A limit of the caller, not
    /// part of the integrator's state: snapshots do not store it.
    pub max_steps: u64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-6,
            atol: 1e-6,
            h_max: 0.05,
            h_init: 1e-5,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

/// Default of [`Tolerances::max_steps`]: far above what any smooth interval of this
/// project's models needs (a 0.5 s cycle of the 64-mass chain takes a few thousand steps).
pub const DEFAULT_MAX_STEPS: u64 = 200_000;

/// Counters, for benchmarks and diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (error too large).
    pub rejected: u64,
    /// Right-hand side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// Newton iterations that failed to converge (step halved).
    pub newton_failures: u64,
    /// LU factorisations (of both Newton matrices).
    pub factorizations: u64,
    /// Newton iterations (each costs three right-hand sides).
    pub newton_iters: u64,
}

/// Receiver of sampled states `(t, y, q)` (see [`Solver::advance_sampled`]).
pub type Samples<'a> = dyn FnMut(f64, &[f64], &[f64]) + 'a;

/// How an explicit integration call ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// At the requested end time.
    Reached,
    /// Stopped early at an accepted step: the stiffness check fired.
    Stiff,
}

/// `sum_i (v_i / sc_i)^2` with `sc_i = atol scale_{offset+i} + rtol max(|ya_i|, |yb_i|)`.
pub(crate) fn weighted_sq(
    tol: &Tolerances,
    scale: &[f64],
    v: &[f64],
    ya: &[f64],
    yb: &[f64],
    offset: usize,
) -> f64 {
    let mut s = 0.0;
    for (i, vi) in v.iter().enumerate() {
        let sc = tol.atol * scale[i + offset] + tol.rtol * ya[i].abs().max(yb[i].abs());
        let r = vi / sc;
        s += r * r;
    }
    s
}

pub(crate) fn write_stats(w: &mut crate::snapshot::Writer<'_>, s: &Stats) {
    for c in [
        s.accepted,
        s.rejected,
        s.rhs_evals,
        s.jac_evals,
        s.newton_failures,
        s.factorizations,
        s.newton_iters,
    ] {
        w.u64(c);
    }
}

pub(crate) fn read_stats(r: &mut crate::snapshot::Reader<'_>) -> crate::Result<Stats> {
    Ok(Stats {
        accepted: r.u64("stats")?,
        rejected: r.u64("stats")?,
        rhs_evals: r.u64("stats")?,
        jac_evals: r.u64("stats")?,
        newton_failures: r.u64("stats")?,
        factorizations: r.u64("stats")?,
        newton_iters: r.u64("stats")?,
    })
}

pub(crate) fn read_tolerances(
    r: &mut crate::snapshot::Reader<'_>,
    max_steps: u64,
) -> crate::Result<Tolerances> {
    Ok(Tolerances {
        rtol: r.f64("rtol")?,
        atol: r.f64("atol")?,
        h_max: r.f64("h_max")?,
        h_init: r.f64("h_init")?,
        max_steps,
    })
}

/// The common plausibility check of a restored integrator.
pub(crate) fn check_restored(
    scalars: &[f64],
    y: &[f64],
    q: &[f64],
    positive: &[f64],
) -> crate::Result<()> {
    let finite = scalars
        .iter()
        .chain(y.iter())
        .chain(q.iter())
        .all(|v| v.is_finite());
    if !finite || !positive.iter().all(|&v| v > 0.0) {
        return Err(crate::snapshot::corrupt(
            "non-finite or non-positive integrator values".into(),
        ));
    }
    Ok(())
}

/// An integration method, chosen by name or per system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Per system, see [`auto_method`].
    #[default]
    Auto,
    /// 3-stage Radau IIA ([`Radau5`]), the reference.
    Radau5,
    /// The Rosenbrock method RODAS4 ([`Rodas4`]).
    Rodas4,
    /// Dormand-Prince 5(4) ([`Dopri5`]) without stiffness hand-over.
    Dopri5,
}

/// The method [`Method::Auto`] runs a system with: [`Method::Radau5`] unless the system is
/// autonomous, then [`Method::Rodas4`] if it is stiff, else [`Method::Dopri5`] (with its
/// stiffness check handing over to RODAS4).
pub fn auto_method<S: StiffSystem>(sys: &S) -> Method {
    if !sys.is_autonomous() {
        Method::Radau5
    } else if sys.is_stiff() {
        Method::Rodas4
    } else {
        Method::Dopri5
    }
}

impl Method {
    /// Every method, in the order of their tags.
    pub const ALL: [Method; 4] = [Method::Auto, Method::Radau5, Method::Rodas4, Method::Dopri5];

    /// The name used in parameters and scripts: `auto`, `radau5`, `rodas4`, `dopri5`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Radau5 => "radau5",
            Method::Rodas4 => "rodas4",
            Method::Dopri5 => "dopri5",
        }
    }

    /// The method of a name (see [`Method::name`]); an unknown name is an
    /// [`crate::Error::InvalidParameter`] of `field` listing the names.
    pub fn from_name(field: &str, name: &str) -> crate::Result<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                crate::Error::param(
                    field,
                    format!("\"{name}\""),
                    &format!(
                        "one of {}",
                        Method::ALL
                            .iter()
                            .map(|m| format!("\"{}\"", m.name()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    }

    fn tag(self) -> u8 {
        match self {
            Method::Auto => 0,
            Method::Radau5 => 1,
            Method::Rodas4 => 2,
            Method::Dopri5 => 3,
        }
    }

    fn from_tag(tag: u8) -> crate::Result<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.tag() == tag)
            .ok_or_else(|| crate::snapshot::corrupt(format!("unknown method tag {tag}")))
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The integrator that is running (one per simulation, so the variants stay unboxed).
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
enum Active {
    Radau5(Radau5),
    Rodas4(Rodas4),
    Dopri5(Dopri5),
}

/// An integrator of the chosen [`Method`] and its complete state (`Clone`; the FMU saves
/// and restores it).
#[derive(Debug, Clone, PartialEq)]
pub struct Solver {
    method: Method,
    active: Active,
}

macro_rules! each {
    ($self:expr, $i:ident => $e:expr) => {
        match $self {
            Active::Radau5($i) => $e,
            Active::Rodas4($i) => $e,
            Active::Dopri5($i) => $e,
        }
    };
}

impl Solver {
    /// An integrator of `method` for `sys` starting at `(t0, y0)` with quadratures `q0`.
    pub fn new<S: StiffSystem>(
        sys: &S,
        method: Method,
        t0: f64,
        y0: Vec<f64>,
        q0: Vec<f64>,
        tol: Tolerances,
    ) -> Self {
        let concrete = match method {
            Method::Auto => auto_method(sys),
            m => m,
        };
        let active = Self::build(sys, concrete, method == Method::Auto, t0, y0, q0, tol);
        Solver { method, active }
    }

    fn build<S: StiffSystem>(
        sys: &S,
        m: Method,
        auto: bool,
        t0: f64,
        y0: Vec<f64>,
        q0: Vec<f64>,
        tol: Tolerances,
    ) -> Active {
        match m {
            Method::Radau5 => Active::Radau5(Radau5::new(sys, t0, y0, q0, tol)),
            Method::Rodas4 => Active::Rodas4(Rodas4::new(sys, t0, y0, q0, tol)),
            Method::Dopri5 | Method::Auto => {
                Active::Dopri5(Dopri5::new(sys, t0, y0, q0, tol, auto))
            }
        }
    }

    /// The method asked for.
    pub fn method(&self) -> Method {
        self.method
    }
    /// The method running now (never [`Method::Auto`]).
    pub fn active_method(&self) -> Method {
        match self.active {
            Active::Radau5(_) => Method::Radau5,
            Active::Rodas4(_) => Method::Rodas4,
            Active::Dopri5(_) => Method::Dopri5,
        }
    }
    /// Current time.
    pub fn t(&self) -> f64 {
        each!(&self.active, i => i.t())
    }
    /// Current state.
    pub fn y(&self) -> &[f64] {
        each!(&self.active, i => i.y())
    }
    /// Current quadratures.
    pub fn q(&self) -> &[f64] {
        each!(&self.active, i => i.q())
    }
    /// Counters (carried over a hand-over).
    pub fn stats(&self) -> Stats {
        each!(&self.active, i => i.stats())
    }
    /// Tolerances in force.
    pub fn tolerances(&self) -> Tolerances {
        each!(&self.active, i => i.tol)
    }
    /// Forget the step history at a discontinuity of the right-hand side.
    pub fn restart(&mut self) {
        each!(&mut self.active, i => i.restart())
    }
    /// Overwrite the state (e.g. after an event); implies a restart.
    pub fn set_state(&mut self, t: f64, y: &[f64], q: &[f64]) {
        each!(&mut self.active, i => i.set_state(t, y, q))
    }

    /// Advance to exactly `t_end`. The system's inputs must be smooth on `(t, t_end)`; put
    /// discontinuities at interval ends and call [`Solver::restart`] there.
    pub fn advance_to<S: StiffSystem>(&mut self, sys: &S, t_end: f64) -> crate::Result<()> {
        self.advance_sampled(sys, t_end, &[], &mut |_, _, _| {})
    }

    /// Advance to exactly `t_end`, calling `out(t, y, q)` at every time of `samples`
    /// (ascending, in `(t, t_end]`). [`Dopri5`] and [`Rodas4`] step over the samples and
    /// evaluate their dense output; [`Radau5`] lands on each. One call makes at most
    /// `max_steps` step attempts in all (Radau IIA: per sample interval).
    pub fn advance_sampled<S: StiffSystem>(
        &mut self,
        sys: &S,
        t_end: f64,
        samples: &[f64],
        out: &mut Samples<'_>,
    ) -> crate::Result<()> {
        match &mut self.active {
            Active::Radau5(r) => {
                let t0 = r.t();
                for &s in samples.iter().filter(|&&s| s > t0 && s < t_end) {
                    r.advance_to(sys, s)?;
                    out(s, r.y(), r.q());
                }
                r.advance_to(sys, t_end)?;
                if samples.last().is_some_and(|&s| s >= t_end) {
                    out(t_end, r.y(), r.q());
                }
                Ok(())
            }
            Active::Rodas4(r) => r.advance_to(sys, t_end, samples, out),
            Active::Dopri5(d) => {
                let before = d.stats();
                match d.advance_to(sys, t_end, samples, out)? {
                    Progress::Reached => Ok(()),
                    Progress::Stiff => {
                        // Hand over to the implicit method, with the step size, the
                        // counters and what is left of this call's budget.
                        let after = d.stats();
                        let used =
                            (after.accepted + after.rejected) - (before.accepted + before.rejected);
                        let mut tol = d.tol;
                        let budget = tol.max_steps;
                        let (t, h) = (d.t(), d.h());
                        let (y, q) = (d.y().to_vec(), d.q().to_vec());
                        tol.max_steps = tol.max_steps.saturating_sub(used).max(1);
                        let mut next = Self::build(sys, Method::Rodas4, false, t, y, q, tol);
                        if let Active::Rodas4(r) = &mut next {
                            r.set_step(h);
                            r.set_stats(after);
                        } else if let Active::Radau5(r) = &mut next {
                            r.set_step(h);
                            r.set_stats(after);
                        }
                        self.active = next;
                        let result = self.advance_sampled(sys, t_end, samples, out);
                        each!(&mut self.active, i => i.tol.max_steps = budget);
                        result
                    }
                }
            }
        }
    }

    /// Appends the method, the running integrator's kind and its dynamic state.
    pub fn write_state(&self, w: &mut crate::snapshot::Writer<'_>) {
        w.u8(self.method.tag());
        w.u8(self.active_method().tag());
        each!(&self.active, i => i.write_state(w))
    }

    /// Restores a state written by [`Solver::write_state`] of the same system. On error
    /// `self` may be partly overwritten: restore into a scratch copy.
    pub fn read_state<S: StiffSystem>(
        &mut self,
        sys: &S,
        r: &mut crate::snapshot::Reader<'_>,
    ) -> crate::Result<()> {
        let method = Method::from_tag(r.u8("method")?)?;
        let active = Method::from_tag(r.u8("running method")?)?;
        if active == Method::Auto {
            return Err(crate::snapshot::corrupt("running method is `auto`".into()));
        }
        if active != self.active_method() {
            let tol = self.tolerances();
            let (t, y, q) = (self.t(), self.y().to_vec(), self.q().to_vec());
            self.active = Self::build(sys, active, method == Method::Auto, t, y, q, tol);
        }
        self.method = method;
        each!(&mut self.active, i => i.read_state(r))
    }
}

/// Small test problems shared by the methods' unit tests.
/// The end time of one integration call: not NaN and not behind the current time `t`
/// (every method's `advance_to` starts with this check).
fn check_forward(t: f64, t_end: f64) -> crate::Result<()> {
    if t_end.is_nan() || t_end < t {
        return Err(crate::Error::Integration {
            t,
            message: format!("cannot integrate backwards to t = {t_end}"),
        });
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod test_systems {
    use super::{Jacobian, StiffSystem};

    /// Prothero-Robinson `y' = -lambda (y - sin t) + cos t` (solution `sin t`), a
    /// non-stiff second component `y_1' = y_0` and a quadrature `q' = y_0`; declared
    /// non-stiff so that `auto` starts explicitly.
    pub(crate) struct Pr {
        pub(crate) lambda: f64,
    }
    impl StiffSystem for Pr {
        fn n_head(&self) -> usize {
            0
        }
        fn n_body(&self) -> usize {
            2
        }
        fn bandwidths(&self) -> (usize, usize) {
            (1, 1)
        }
        fn n_quad(&self) -> usize {
            1
        }
        fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], g: Option<&mut [f64]>) {
            dy[0] = -self.lambda * (y[0] - t.sin()) + t.cos();
            dy[1] = y[0];
            if let Some(g) = g {
                g[0] = y[0];
            }
        }
        fn jacobian(&self, _t: f64, _y: &[f64], jac: &mut Jacobian) {
            jac.clear();
            jac.body.set(0, 0, -self.lambda);
            jac.body.set(1, 0, 1.0);
        }
        fn scales(&self, s: &mut [f64]) {
            s.iter_mut().for_each(|v| *v = 1.0);
        }
        fn is_stiff(&self) -> bool {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_systems::Pr;
    use super::*;

    fn tol() -> Tolerances {
        Tolerances {
            rtol: 1e-8,
            atol: 1e-8,
            h_max: 1.0,
            h_init: 1e-4,
            ..Default::default()
        }
    }

    /// Every method follows the exact solution, in the state, the quadrature and the
    /// dense output at samples between the steps.
    #[test]
    fn every_method_on_prothero_robinson_with_samples() {
        for lambda in [1.0, 1e3] {
            for m in [Method::Radau5, Method::Rodas4, Method::Dopri5] {
                let sys = Pr { lambda };
                let mut s = Solver::new(&sys, m, 0.0, vec![0.0, 0.0], vec![0.0], tol());
                let times: Vec<f64> = (1..=37).map(|i| i as f64 * 0.27).collect();
                let mut worst = 0.0f64;
                s.advance_sampled(&sys, 10.0, &times, &mut |t, y, q| {
                    let e = (y[0] - t.sin())
                        .abs()
                        .max((y[1] - (1.0 - t.cos())).abs())
                        .max((q[0] - (1.0 - t.cos())).abs());
                    worst = worst.max(e);
                })
                .unwrap();
                let t: f64 = 10.0;
                assert!((s.y()[0] - t.sin()).abs() < 1e-6, "{m} lambda {lambda}");
                assert!(
                    (s.q()[0] - (1.0 - t.cos())).abs() < 1e-6,
                    "{m} lambda {lambda}"
                );
                assert!(
                    worst < 1e-6,
                    "{m} lambda {lambda}: dense output error {worst:e}"
                );
            }
        }
    }

    /// An autonomous stiff system declared non-stiff: `y_0' = -lambda (y_0 - y_1)` relaxes
    /// onto the harmonic oscillator `y_1 = sin t`, `y_2 = cos t`; `q' = y_1`.
    struct Relax {
        lambda: f64,
    }
    impl StiffSystem for Relax {
        fn n_head(&self) -> usize {
            0
        }
        fn n_body(&self) -> usize {
            3
        }
        fn bandwidths(&self) -> (usize, usize) {
            (2, 2)
        }
        fn n_quad(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64], g: Option<&mut [f64]>) {
            dy[0] = -self.lambda * (y[0] - y[1]);
            dy[1] = y[2];
            dy[2] = -y[1];
            if let Some(g) = g {
                g[0] = y[1];
            }
        }
        fn jacobian(&self, _t: f64, _y: &[f64], jac: &mut Jacobian) {
            jac.clear();
            jac.body.set(0, 0, -self.lambda);
            jac.body.set(0, 1, self.lambda);
            jac.body.set(1, 2, 1.0);
            jac.body.set(2, 1, -1.0);
        }
        fn scales(&self, s: &mut [f64]) {
            s.iter_mut().for_each(|v| *v = 1.0);
        }
        fn is_autonomous(&self) -> bool {
            true
        }
        fn is_stiff(&self) -> bool {
            false
        }
    }

    /// `auto` starts with the explicit pair; on a stiff system its stiffness check hands
    /// over to RODAS4, which then takes few steps. A snapshot taken after the hand-over
    /// restores into a solver that is still explicit and continues identically. A system
    /// that is not autonomous runs Radau IIA.
    #[test]
    fn auto_hands_a_stiff_system_to_the_implicit_method() {
        let sys = Relax { lambda: 1e6 };
        let y0 = vec![0.0, 0.0, 1.0];
        let mut s = Solver::new(&sys, Method::Auto, 0.0, y0.clone(), vec![0.0], tol());
        assert_eq!(s.active_method(), Method::Dopri5);
        s.advance_to(&sys, 1.0).unwrap();
        assert_eq!(s.active_method(), Method::Rodas4);
        assert_eq!(s.method(), Method::Auto);
        assert!((s.y()[1] - 1f64.sin()).abs() < 1e-6);
        assert!((s.y()[0] - 1f64.sin()).abs() < 1e-5);
        assert!((s.q()[0] - (1.0 - 1f64.cos())).abs() < 1e-6);
        // The explicit method alone would need h ~ 3.3e-6: ~3e5 steps per second.
        assert!(s.stats().accepted < 5_000, "{:?}", s.stats());

        let mut bytes = Vec::new();
        s.write_state(&mut crate::snapshot::Writer::new(&mut bytes));
        let mut r = Solver::new(&sys, Method::Auto, 0.0, y0, vec![0.0], tol());
        r.read_state(&sys, &mut crate::snapshot::Reader::new(&bytes))
            .unwrap();
        assert_eq!(r.active_method(), Method::Rodas4);
        s.advance_to(&sys, 2.0).unwrap();
        r.advance_to(&sys, 2.0).unwrap();
        assert_eq!(s.y(), r.y());
        assert_eq!(s.q(), r.q());

        let pr = Pr { lambda: 1e6 };
        let p = Solver::new(&pr, Method::Auto, 0.0, vec![0.0, 0.0], vec![0.0], tol());
        assert_eq!(p.active_method(), Method::Radau5);
    }

    /// The explicit method chosen by name does not hand over: on the stiff system it runs
    /// into the step budget, which bounds the call.
    #[test]
    fn explicit_by_name_honours_the_step_budget() {
        let sys = Pr { lambda: 1e6 };
        let tol = Tolerances {
            max_steps: 1000,
            ..tol()
        };
        for m in [Method::Dopri5, Method::Rodas4, Method::Radau5] {
            let mut s = Solver::new(&sys, m, 0.0, vec![0.0, 0.0], vec![0.0], tol);
            let tol_tight = Tolerances {
                max_steps: 20,
                h_max: 1e-3,
                ..tol
            };
            if m == Method::Dopri5 {
                match s.advance_to(&sys, 1.0) {
                    Err(crate::Error::StepBudget { steps, .. }) => assert_eq!(steps, 1000),
                    other => panic!("{m}: expected a step-budget error, got {other:?}"),
                }
            } else {
                let mut s = Solver::new(&sys, m, 0.0, vec![0.0, 0.0], vec![0.0], tol_tight);
                match s.advance_to(&sys, 1.0) {
                    Err(crate::Error::StepBudget { steps, t, .. }) => {
                        assert_eq!(steps, 20);
                        assert!(t < 0.021, "{m}: {t}");
                    }
                    other => panic!("{m}: expected a step-budget error, got {other:?}"),
                }
            }
        }
    }
}

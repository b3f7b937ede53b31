//! A running simulation: the model, its integrator state, and drivers that step through
//! excitation switches. The whole value is `Clone` (save/restore of the FMU).

use crate::chain::{quad, Chain, Motion, Observation};
use crate::excitation::SquareWave;
use crate::integrate::{Method, Solver, Stats, StiffSystem, Tolerances};
use crate::metabolics::Rates;
use crate::snapshot;
use crate::Result;

/// Longest integration chunk between checks for history events (s).
pub const HISTORY_CHUNK: f64 = 2e-3;
/// Width to which history events are located (s).
pub const HISTORY_EVENT_TOL: f64 = 1e-9;

/// Model + integrator.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    chain: Chain,
    integ: Solver,
}

impl Simulation {
    /// Start at `t0` with activation `a0` (state from [`Chain::initial_state`]), integrated
    /// by the default method ([`Method::Auto`]).
    pub fn new(chain: Chain, t0: f64, a0: f64, tol: Tolerances) -> Self {
        Self::with_method(chain, t0, a0, tol, Method::default())
    }

    /// Like [`Simulation::new`], integrated by `method`.
    pub fn with_method(
        mut chain: Chain,
        t0: f64,
        a0: f64,
        tol: Tolerances,
        method: Method,
    ) -> Self {
        chain.mark_excitation(t0);
        let y0 = chain.initial_state(t0, a0);
        let q0 = vec![0.0; chain.n_quad()];
        let integ = Solver::new(&chain, method, t0, y0, q0, tol);
        Simulation { chain, integ }
    }

    /// The integration method asked for.
    pub fn method(&self) -> Method {
        self.integ.method()
    }
    /// The integration method running now (after a stiffness hand-over of
    /// [`Method::Auto`], the implicit one).
    pub fn active_method(&self) -> Method {
        self.integ.active_method()
    }

    /// The model.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// Current time.
    pub fn t(&self) -> f64 {
        self.integ.t()
    }
    /// Current state vector.
    pub fn y(&self) -> &[f64] {
        self.integ.y()
    }
    /// Current quadratures (see [`crate::chain::quad`]).
    pub fn q(&self) -> &[f64] {
        self.integ.q()
    }
    /// Integrator counters.
    pub fn stats(&self) -> Stats {
        self.integ.stats()
    }
    /// Observe the current state.
    pub fn observe(&self) -> Observation {
        self.chain
            .observe(self.integ.t(), self.integ.y(), self.integ.q())
    }

    /// Metabolic rates (W, whole muscle) of the six cost models at the current state, in
    /// [`crate::metabolics::CostModel::ALL`] order; `None` unless [`Chain::enable_metabolics`] was called.
    pub fn metabolic_rates(&self) -> Option<[Rates; 6]> {
        self.chain.metabolic_rates(self.t(), self.y())
    }

    /// Cumulative metabolic energies `(E, E_abs)` (J) since the start, in
    /// [`crate::metabolics::CostModel::ALL`] order; `None` unless metabolics are enabled.
    pub fn metabolic_energies(&self) -> Option<[(f64, f64); 6]> {
        self.chain.metabolics()?;
        let q = self.q();
        Some(std::array::from_fn(|k| {
            (
                q[quad::metabolic_energy(k)],
                q[quad::metabolic_energy_abs(k)],
            )
        }))
    }

    /// Appends the complete dynamic state (time, state vector, quadratures, integrator
    /// controller, and the chain's discrete state: excitation, motion, history element,
    /// onset clocks) to `out`, in the versioned format of [`crate::snapshot`].
    pub fn write_state(&self, out: &mut Vec<u8>) {
        let mut w = snapshot::Writer::new(out);
        w.bytes(snapshot::MAGIC);
        w.u8(snapshot::VERSION);
        w.u64(self.integ.y().len() as u64);
        w.u64(self.integ.q().len() as u64);
        self.integ.write_state(&mut w);
        self.chain.write_state(&mut w);
    }

    /// Restores a state written by [`Simulation::write_state`] of a simulation with the same
    /// configuration. A truncated, foreign or mismatched buffer is an error naming the
    /// problem, and `self` is left unchanged.
    pub fn read_state(&mut self, bytes: &[u8]) -> Result<()> {
        let mut r = snapshot::Reader::new(bytes);
        r.header()?;
        let (n, nq) = (r.u64("state length")?, r.u64("quadrature count")?);
        if n != self.integ.y().len() as u64 || nq != self.integ.q().len() as u64 {
            return Err(snapshot::corrupt(format!(
                "snapshot of a model with {n} states and {nq} quadratures, this one has {} and {}",
                self.integ.y().len(),
                self.integ.q().len()
            )));
        }
        let mut next = self.clone();
        next.integ.read_state(&self.chain, &mut r)?;
        next.chain.read_state(&mut r)?;
        r.finish()?;
        *self = next;
        Ok(())
    }

    /// Set the excitation; a change is a discontinuity, so the integrator restarts.
    pub fn set_excitation(&mut self, u: f64) -> Result<()> {
        if u != self.chain.excitation() {
            self.chain.set_excitation(u)?;
            self.chain.mark_excitation(self.t());
            self.integ.restart();
        }
        Ok(())
    }

    /// Replace the prescribed end motion (restarts the integrator if `restart`).
    ///
    /// Without `restart` the step size, the predictor and the cached right-hand side at the
    /// current point are kept: that is only right for a motion that continues the old one
    /// smoothly (same position, velocity and acceleration at the current time, as the mtu
    /// FMU's C1 Hermite input steps nearly do). A motion that jumps at the current time
    /// needs `restart = true`; otherwise the stale cached right-hand side spoils the next
    /// error estimates (measured: thousands of rejected steps).
    pub fn set_motion(&mut self, motion: Motion, restart: bool) -> Result<()> {
        self.chain.set_motion(motion)?;
        if restart {
            self.integ.restart();
        }
        Ok(())
    }

    /// Advance to `t_end` with the current inputs.
    ///
    /// With the history-dependent element, the interval is covered in chunks of at most
    /// [`HISTORY_CHUNK`]; a chunk whose end shows an event (threshold crossing of `a`,
    /// `l < l_e`, see [`crate::chain::HistoryEvent`]) is bisected from a saved copy of the
    /// integrator down to [`HISTORY_EVENT_TOL`], the event is applied at its end and the
    /// integrator restarts there.
    pub fn advance_to(&mut self, t_end: f64) -> Result<()> {
        self.advance_sampled(t_end, &[], &mut |_| {})
    }

    /// Like [`Simulation::advance_to`], observing the state at every time of `samples`
    /// (ascending, in `(t, t_end]`): from the dense output of the methods that have one
    /// (no step is shortened to hit a sample), else by landing on each.
    pub fn advance_sampled(
        &mut self,
        t_end: f64,
        samples: &[f64],
        out: &mut dyn FnMut(Observation),
    ) -> Result<()> {
        if !self.chain.has_history() {
            let chain = &self.chain;
            return self
                .integ
                .advance_sampled(chain, t_end, samples, &mut |t, y, q| {
                    out(chain.observe(t, y, q))
                });
        }
        let t0 = self.t();
        for &s in samples.iter().filter(|&&s| s > t0 && s <= t_end) {
            self.advance_history(s)?;
            out(self.observe());
        }
        self.advance_history(t_end)
    }

    fn advance_history(&mut self, t_end: f64) -> Result<()> {
        while self.t() < t_end {
            let t0 = self.t();
            let t1 = (t0 + HISTORY_CHUNK).min(t_end);
            let start = self.integ.clone();
            let g0 = self.chain.history_event_values(t0, start.y());
            self.integ.advance_to(&self.chain, t1)?;
            let g1 = self.chain.history_event_values(t1, self.integ.y());
            let Some(mut ev) = self.chain.history_event(g0, g1) else {
                self.chain.note_activation(self.integ.y()[0]);
                continue;
            };
            // Bisect: `lo` has no event since t0, `hi` (= self.integ) has one.
            let mut lo = start;
            while self.integ.t() - lo.t() > HISTORY_EVENT_TOL {
                let mid = 0.5 * (lo.t() + self.integ.t());
                let mut trial = lo.clone();
                trial.advance_to(&self.chain, mid)?;
                let gm = self.chain.history_event_values(mid, trial.y());
                match self.chain.history_event(g0, gm) {
                    Some(e) => {
                        ev = e;
                        self.integ = trial;
                    }
                    None => lo = trial,
                }
            }
            let t = self.integ.t();
            let mut y = self.integ.y().to_vec();
            let q = self.integ.q().to_vec();
            self.chain.note_activation(y[0]);
            self.chain.apply_history_event(ev, t, &mut y);
            self.integ.set_state(t, &y, &q);
        }
        Ok(())
    }

    /// Advance to `t_end` under a square-wave excitation, stopping at every switch.
    pub fn advance_with(&mut self, exc: &SquareWave, t_end: f64) -> Result<()> {
        self.advance_with_sampled(exc, t_end, &[], &mut |_| {})
    }

    /// Like [`Simulation::advance_with`], observing the state at every time of `samples`
    /// (ascending, in `(t, t_end]`) as [`Simulation::advance_sampled`] does.
    pub fn advance_with_sampled(
        &mut self,
        exc: &SquareWave,
        t_end: f64,
        samples: &[f64],
        out: &mut dyn FnMut(Observation),
    ) -> Result<()> {
        while self.t() < t_end {
            let t0 = self.t();
            let t1 = exc.next_switch(t0).min(t_end);
            self.set_excitation(exc.value_between(t0, t1))?;
            let lo = samples.partition_point(|&s| s <= t0);
            let hi = samples.partition_point(|&s| s <= t1);
            self.advance_sampled(t1, &samples[lo..hi], out)?;
        }
        Ok(())
    }
}

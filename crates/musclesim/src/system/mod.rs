//! A system of FMU instances and signal sources, and the co-simulation algorithms.
//!
//! A [`SystemSpec`] is plain data (cheap to clone, `Send + Sync`); [`Simulation::new`]
//! instantiates and initialises it. Every macro step `[t, t + h]`:
//!
//! - **Jacobi**: all inputs from the outputs at `t`, then every FMU steps.
//! - **Gauss-Seidel**: FMUs step in the order they were added; an input whose source has
//!   already stepped gets the source's new value at `t + h` (or, with input derivatives, the
//!   polynomial through its values at `t` and `t + h`).
//! - **Iterative**: the FMU states at `t` are saved (`fmi2GetFMUstate`); the macro step is
//!   repeated Gauss-Seidel fashion, each input following the polynomial from its value at
//!   `t` to the latest estimate of its value at `t + h`, restoring the states
//!   (`fmi2SetFMUstate`) before each repetition, until the largest change of a coupling
//!   value between repetitions, relative to the signal's magnitude, is below `tolerance`.
//!
//! Inputs of FMUs with `canInterpolateInputs` receive derivatives (`input_order` 1 or 2):
//! from the sources' output derivatives when the source FMU provides them, from the
//! interpolating polynomial when the source has already stepped, else from finite
//! differences of past values. Macro steps end exactly at square-wave switches and table
//! breakpoints, and at every requested stop time (for example cycle boundaries).
//!
//! The system is split by concept: [`spec`] (the system as data), [`trace`] (recorded
//! samples and counters), this module (a running simulation: set-up, initialization,
//! probes, the time loop) and `coupling` (one macro step of each scheme, input derivatives).

mod coupling;
pub mod spec;
pub mod trace;

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::error::Result;
use crate::fmu::{Instance, SavedState, Value};

pub use crate::fmu::instance::SavedState as FmuState;
pub use spec::{Algorithm, Component, Connection, Endpoint, SystemSpec};
pub use trace::{Stats, Trace};

/// Where a probe value is read from during a run.
#[derive(Debug, Clone, Copy)]
enum Slot {
    Out { comp: usize, idx: usize },
    Signal(usize),
    Time,
}

/// A running co-simulation.
pub struct Simulation {
    spec: SystemSpec,
    insts: Vec<Instance>,
    /// Variables read from each component after every step.
    reads: Vec<Vec<u32>>,
    /// Their values at the current time.
    values: Vec<Vec<f64>>,
    /// Their values at the previous communication point and the one before (for finite
    /// differences) and the times.
    hist: Vec<[Vec<f64>; 2]>,
    hist_t: [f64; 2],
    hist_n: usize,
    /// Per connection: (source slot, destination index into the component's inputs).
    conn_slot: Vec<Slot>,
    /// Inputs per component: vrs, and connection indices (shared, so that the step code can
    /// hold it while calling `&mut self` methods without copying).
    inputs: Arc<Vec<(Vec<u32>, Vec<usize>)>>,
    /// Scratch copy of `values` at the start of a macro step.
    start_buf: Vec<Vec<f64>>,
    /// Whether each component receives input derivatives.
    interp: Vec<bool>,
    /// Running magnitude of every connection value (residual scaling).
    magnitude: Vec<f64>,
    probes: Vec<(String, Slot)>,
    t: f64,
    grid_k: u64,
    stats: Stats,
    states: Vec<Option<SavedState>>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation").field("t", &self.t).finish()
    }
}

impl Simulation {
    /// Instantiate and initialise every FMU; `record` names the probes to record.
    pub fn new(spec: &SystemSpec, record: &[String]) -> Result<Simulation> {
        spec.validate()?;
        let n = spec.components.len();
        let mut reads: Vec<Vec<u32>> = vec![Vec::new(); n];
        let slot_of = |comp: usize, vr: u32, reads: &mut Vec<Vec<u32>>| -> Slot {
            let idx = match reads[comp].iter().position(|&v| v == vr) {
                Some(i) => i,
                None => {
                    reads[comp].push(vr);
                    reads[comp].len() - 1
                }
            };
            Slot::Out { comp, idx }
        };
        let mut conn_slot = Vec::new();
        let mut inputs: Vec<(Vec<u32>, Vec<usize>)> = vec![(Vec::new(), Vec::new()); n];
        for (ci, c) in spec.connections.iter().enumerate() {
            let s = match &c.from {
                Endpoint::Var { comp, var } => slot_of(*comp, var.vr, &mut reads),
                Endpoint::Signal(i) => Slot::Signal(*i),
                Endpoint::Time => Slot::Time,
            };
            conn_slot.push(s);
            inputs[c.to_comp].0.push(c.to_var.vr);
            inputs[c.to_comp].1.push(ci);
        }
        let mut probes = Vec::new();
        for name in record {
            let s = match spec.endpoint(name)? {
                Endpoint::Var { comp, var } => slot_of(comp, var.vr, &mut reads),
                Endpoint::Signal(i) => Slot::Signal(i),
                Endpoint::Time => Slot::Time,
            };
            probes.push((name.clone(), s));
        }
        let values: Vec<Vec<f64>> = reads.iter().map(|r| vec![0.0; r.len()]).collect();
        let hist = values.iter().map(|v| [v.clone(), v.clone()]).collect();
        let interp = spec
            .components
            .iter()
            .map(|c| spec.input_order > 0 && c.fmu.md.can_interpolate_inputs)
            .collect();
        let mut insts = Vec::with_capacity(n);
        for c in &spec.components {
            insts.push(Instance::new(c.fmu.clone(), &c.name, spec.echo_log)?);
        }
        let mut sim = Simulation {
            spec: spec.clone(),
            insts,
            reads,
            values,
            hist,
            hist_t: [spec.start_time; 2],
            hist_n: 0,
            magnitude: vec![0.0; spec.connections.len()],
            conn_slot,
            inputs: Arc::new(inputs),
            start_buf: Vec::new(),
            interp,
            probes,
            t: spec.start_time,
            grid_k: 0,
            stats: Stats::default(),
            states: (0..n).map(|_| None).collect(),
        };
        sim.initialize()?;
        Ok(sim)
    }

    fn initialize(&mut self) -> Result<()> {
        let t0 = self.spec.start_time;
        for (i, c) in self.spec.components.iter().enumerate() {
            let inst = &mut self.insts[i];
            inst.setup_experiment(self.spec.fmu_tolerance, t0, None)?;
            for (var, value) in &c.params {
                inst.set_value(var, value)?;
            }
        }
        for inst in &mut self.insts {
            inst.enter_initialization_mode()?;
        }
        // Consistent initial inputs: Gauss-Seidel passes over the outputs (enough for
        // loops without direct feedthrough around them).
        let h = self.spec.step;
        for _ in 0..self.insts.len().max(2) {
            for i in 0..self.insts.len() {
                self.set_inputs_hold(i, t0, t0 + h)?;
                self.read(i)?;
            }
        }
        for inst in &mut self.insts {
            inst.exit_initialization_mode()?;
        }
        for i in 0..self.insts.len() {
            self.set_inputs_hold(i, t0, t0 + h)?;
            self.read(i)?;
        }
        self.push_history();
        Ok(())
    }

    fn read(&mut self, i: usize) -> Result<()> {
        if self.reads[i].is_empty() {
            return Ok(());
        }
        self.insts[i].get_reals(&self.reads[i], &mut self.values[i])
    }

    fn push_history(&mut self) {
        for (h, v) in self.hist.iter_mut().zip(&self.values) {
            h.swap(0, 1);
            h[0].copy_from_slice(v);
        }
        self.hist_t.swap(0, 1);
        self.hist_t[0] = self.t;
        self.hist_n += 1;
    }

    fn slot_value(&self, s: Slot, t0: f64, t1: f64) -> f64 {
        match s {
            Slot::Out { comp, idx } => self.values[comp][idx],
            Slot::Signal(k) => self.spec.signals[k].1.value_over(t0, t1),
            Slot::Time => t0,
        }
    }

    /// Set component i's inputs to the current source values, held over the step.
    fn set_inputs_hold(&mut self, i: usize, t0: f64, t1: f64) -> Result<()> {
        if self.inputs[i].0.is_empty() {
            return Ok(());
        }
        let vals: Vec<f64> = self.inputs[i]
            .1
            .iter()
            .map(|&ci| self.slot_value(self.conn_slot[ci], t0, t1))
            .collect();
        let inputs = Arc::clone(&self.inputs);
        self.insts[i].set_reals(&inputs[i].0, &vals)
    }

    /// Current simulation time.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Counters so far.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Names of the probes.
    pub fn probe_names(&self) -> Vec<String> {
        self.probes.iter().map(|(n, _)| n.clone()).collect()
    }

    /// An empty trace with this simulation's columns.
    pub fn new_trace(&self) -> Trace {
        let mut names = vec!["time".to_owned()];
        names.extend(self.probes.iter().map(|(n, _)| n.clone()));
        Trace {
            columns: vec![Vec::new(); names.len()],
            names,
        }
    }

    /// Append the current values of the probes.
    pub fn sample(&self, trace: &mut Trace) {
        trace.columns[0].push(self.t);
        for (k, (_, s)) in self.probes.iter().enumerate() {
            let v = match *s {
                Slot::Out { comp, idx } => self.values[comp][idx],
                Slot::Signal(j) => self.spec.signals[j].1.value(self.t),
                Slot::Time => self.t,
            };
            trace.columns[k + 1].push(v);
        }
    }

    /// Current value of probe `k` (index into [`Simulation::probe_names`]).
    pub fn probe(&self, k: usize) -> f64 {
        match self.probes[k].1 {
            Slot::Out { comp, idx } => self.values[comp][idx],
            Slot::Signal(j) => self.spec.signals[j].1.value(self.t),
            Slot::Time => self.t,
        }
    }

    /// Read a parameter or variable of a component now (any type, as f64 where possible).
    pub fn read_variable(&mut self, path: &str) -> Result<Value> {
        let (comp, name) = self.spec.split(path)?;
        let fmu = self.spec.components[comp].fmu.clone();
        let var = fmu.md.variable(name, &fmu.name)?.clone();
        self.insts[comp].get_value(&var)
    }

    /// Advance to `t_end`, sampling into `trace` after every macro step. Steps end at
    /// signal events. On failure the trace holds everything up to the last good step.
    pub fn advance_to(&mut self, t_end: f64, mut trace: Option<&mut Trace>) -> Result<()> {
        let h = self.spec.step;
        let tiny = 1e-9 * h;
        while self.t < t_end - tiny {
            // The nominal grid start + k h (no accumulated rounding); events and stop times
            // shorten a step, and the next one returns to the grid.
            let mut k = self.grid_k + 1;
            let mut grid = self.spec.start_time + k as f64 * h;
            if grid <= self.t + tiny {
                k += 1;
                grid = self.spec.start_time + k as f64 * h;
            }
            let mut t1 = grid.min(t_end);
            for (_, s) in &self.spec.signals {
                let e = s.next_event(self.t);
                if e < t1 - tiny {
                    t1 = e;
                }
            }
            // Do not leave a sliver before t_end.
            if t_end - t1 < tiny {
                t1 = t_end;
            }
            if (t1 - grid).abs() <= tiny {
                t1 = grid;
            }
            self.macro_step(t1)?;
            if t1 == grid {
                self.grid_k = k;
            }
            if let Some(tr) = trace.as_deref_mut() {
                self.sample(tr);
            }
        }
        Ok(())
    }

    /// Terminate every instance (they are freed on drop).
    pub fn terminate(&mut self) -> Result<()> {
        let mut first = None;
        for inst in &mut self.insts {
            if let Err(e) = inst.terminate() {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(()), Err)
    }
}

/// Result of a plain (transient) run.
#[derive(Debug, Clone, Default)]
pub struct RunResult {
    /// Samples (up to the failure if the run failed).
    pub trace: Trace,
    /// Whether the run reached its end.
    pub ok: bool,
    /// Why it stopped early.
    pub error: Option<String>,
    /// Counters.
    pub stats: Stats,
    /// Wall time of the whole run.
    pub wall: Duration,
}

/// Run `spec` from its start time to `t_end`, recording `record` after every macro step.
/// FMU failures do not return `Err`: the result is marked and keeps the partial trace.
/// Errors of the set-up (unknown probes, instantiation) do return `Err`.
pub fn simulate(spec: &SystemSpec, t_end: f64, record: &[String]) -> Result<RunResult> {
    let clock = Instant::now();
    let mut sim = Simulation::new(spec, record)?;
    let mut trace = sim.new_trace();
    sim.sample(&mut trace);
    let r = sim.advance_to(t_end, Some(&mut trace));
    let r = r.and_then(|_| sim.terminate());
    Ok(RunResult {
        trace,
        ok: r.is_ok(),
        error: r.err().map(|e| format!("at t = {}: {e}", sim.time())),
        stats: sim.stats().clone(),
        wall: clock.elapsed(),
    })
}

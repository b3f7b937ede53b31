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

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::fmu::{Fmu, Instance, SavedState, Value, Variable};
use crate::signal::Signal;

pub use crate::fmu::instance::SavedState as FmuState;

/// The coupling scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Parallel (Jacobi) fixed-step coupling.
    Jacobi,
    /// Sequential (Gauss-Seidel) fixed-step coupling.
    GaussSeidel,
    /// Strong coupling: each macro step repeated until the coupling residual is small.
    Iterative,
}

impl std::str::FromStr for Algorithm {
    type Err = Error;
    fn from_str(s: &str) -> Result<Algorithm> {
        match s.to_ascii_lowercase().replace(['-', ' '], "_").as_str() {
            "jacobi" => Ok(Algorithm::Jacobi),
            "gauss_seidel" | "gaussseidel" | "gs" => Ok(Algorithm::GaussSeidel),
            "iterative" | "strong" | "implicit" => Ok(Algorithm::Iterative),
            _ => Err(Error::Config(format!(
                "unknown algorithm '{s}' (use \"jacobi\", \"gauss_seidel\" or \"iterative\")"
            ))),
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Algorithm::Jacobi => "jacobi",
            Algorithm::GaussSeidel => "gauss_seidel",
            Algorithm::Iterative => "iterative",
        })
    }
}

/// One FMU in a system.
#[derive(Debug, Clone)]
pub struct Component {
    /// Instance name (unique in the system; no dots).
    pub name: String,
    /// The FMU.
    pub fmu: Arc<Fmu>,
    /// Parameters / start values set before initialization, in order.
    pub params: Vec<(Variable, Value)>,
}

/// Where a value comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Endpoint {
    /// A variable of a component.
    Var {
        /// Component index.
        comp: usize,
        /// The variable.
        var: Variable,
    },
    /// A signal source (index).
    Signal(usize),
    /// Simulation time.
    Time,
}

/// A connection from a source to an FMU input.
#[derive(Debug, Clone)]
pub struct Connection {
    /// Source.
    pub from: Endpoint,
    /// Destination component.
    pub to_comp: usize,
    /// Destination input.
    pub to_var: Variable,
}

/// A system of FMUs, sources and connections, and how to simulate it.
#[derive(Debug, Clone)]
pub struct SystemSpec {
    /// FMUs, in Gauss-Seidel order.
    pub components: Vec<Component>,
    /// Named signal sources.
    pub signals: Vec<(String, Signal)>,
    /// Connections.
    pub connections: Vec<Connection>,
    /// Coupling scheme.
    pub algorithm: Algorithm,
    /// Macro step (s).
    pub step: f64,
    /// Residual tolerance of the iterative scheme (relative).
    pub tolerance: f64,
    /// Maximum repetitions of a macro step (iterative scheme).
    pub max_iterations: usize,
    /// Order of the input derivatives supplied to FMUs that can interpolate (0, 1 or 2).
    pub input_order: u32,
    /// Start time.
    pub start_time: f64,
    /// Tolerance handed to `fmi2SetupExperiment` (None: the FMU's default).
    pub fmu_tolerance: Option<f64>,
    /// Print what the FMUs log (and switch on their debug logging).
    pub echo_log: bool,
}

impl Default for SystemSpec {
    fn default() -> Self {
        SystemSpec {
            components: Vec::new(),
            signals: Vec::new(),
            connections: Vec::new(),
            algorithm: Algorithm::GaussSeidel,
            step: 1e-3,
            tolerance: 1e-10,
            max_iterations: 20,
            input_order: 2,
            start_time: 0.0,
            fmu_tolerance: None,
            echo_log: false,
        }
    }
}

impl SystemSpec {
    /// Add an FMU; its name must be new and contain no dot.
    pub fn add_component(&mut self, name: &str, fmu: Arc<Fmu>) -> Result<usize> {
        if name.is_empty() || name.contains('.') {
            return Err(Error::Config(format!(
                "component name '{name}' must be non-empty and contain no '.'"
            )));
        }
        if self.name_taken(name) {
            return Err(Error::Config(format!("the system already has a '{name}'")));
        }
        self.components.push(Component {
            name: name.to_owned(),
            fmu,
            params: Vec::new(),
        });
        Ok(self.components.len() - 1)
    }

    /// Add a named signal source.
    pub fn add_signal(&mut self, name: &str, signal: Signal) -> Result<usize> {
        signal.validate()?;
        if name.is_empty() || name.contains('.') || name == "time" {
            return Err(Error::Config(format!(
                "signal name '{name}' must be non-empty, contain no '.' and not be 'time'"
            )));
        }
        if self.name_taken(name) {
            return Err(Error::Config(format!("the system already has a '{name}'")));
        }
        self.signals.push((name.to_owned(), signal));
        Ok(self.signals.len() - 1)
    }

    /// Replace the signal called `name` (e.g. to change a duty cycle in a sweep).
    pub fn replace_signal(&mut self, name: &str, signal: Signal) -> Result<()> {
        signal.validate()?;
        let i = self.signal_index(name)?;
        self.signals[i].1 = signal;
        Ok(())
    }

    fn name_taken(&self, name: &str) -> bool {
        self.components.iter().any(|c| c.name == name)
            || self.signals.iter().any(|(n, _)| n == name)
    }

    fn names(&self) -> Vec<&str> {
        self.components
            .iter()
            .map(|c| c.name.as_str())
            .chain(self.signals.iter().map(|(n, _)| n.as_str()))
            .collect()
    }

    fn unknown(&self, what: &str) -> Error {
        let hint = crate::suggest::closest(what, self.names())
            .map(|s| format!("; did you mean '{s}'?"))
            .unwrap_or_default();
        let have = self.names().join(", ");
        Error::Config(format!(
            "the system has no component or signal named '{what}'{hint} (it has: {have})"
        ))
    }

    /// Index of a signal by name.
    pub fn signal_index(&self, name: &str) -> Result<usize> {
        self.signals
            .iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| self.unknown(name))
    }

    /// Index of a component by name.
    pub fn component_index(&self, name: &str) -> Result<usize> {
        self.components
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| self.unknown(name))
    }

    fn split<'a>(&self, path: &'a str) -> Result<(usize, &'a str)> {
        let Some((c, v)) = path.split_once('.') else {
            return Err(Error::Config(format!(
                "'{path}' is not a signal; write component.variable (e.g. 'mtu.force')"
            )));
        };
        Ok((self.component_index(c)?, v))
    }

    /// Resolve a readable quantity: a signal name, `time`, or `component.variable`.
    pub fn endpoint(&self, path: &str) -> Result<Endpoint> {
        if path == "time" {
            return Ok(Endpoint::Time);
        }
        if let Some(i) = self.signals.iter().position(|(n, _)| n == path) {
            return Ok(Endpoint::Signal(i));
        }
        if !path.contains('.') {
            return Err(self.unknown(path));
        }
        let (comp, var) = self.split(path)?;
        let fmu = &self.components[comp].fmu;
        let var = fmu.md.readable(var, &fmu.name)?.clone();
        Ok(Endpoint::Var { comp, var })
    }

    /// Connect `from` (signal, `time` or `component.output`) to `to` (`component.input`).
    /// Connecting an input twice replaces the earlier connection.
    pub fn connect(&mut self, from: &str, to: &str) -> Result<()> {
        let src = self.endpoint(from)?;
        let (comp, name) = self.split(to)?;
        let fmu = &self.components[comp].fmu;
        let var = fmu.md.input(name, &fmu.name)?.clone();
        if let Endpoint::Var { comp: c, .. } = &src {
            if *c == comp {
                return Err(Error::Config(format!(
                    "cannot connect '{from}' to '{to}': an FMU's output to its own input"
                )));
            }
        }
        self.connections
            .retain(|c| !(c.to_comp == comp && c.to_var.vr == var.vr));
        self.connections.push(Connection {
            from: src,
            to_comp: comp,
            to_var: var,
        });
        Ok(())
    }

    /// Set a parameter (or start value) `component.name` before initialization.
    pub fn set_parameter(&mut self, path: &str, value: Value) -> Result<()> {
        let (comp, name) = self.split(path)?;
        let fmu = self.components[comp].fmu.clone();
        let var = fmu.md.parameter(name, &fmu.name)?.clone();
        let value = coerce(&var, value, &fmu.name)?;
        let params = &mut self.components[comp].params;
        params.retain(|(v, _)| v.vr != var.vr || v.ty != var.ty);
        params.push((var, value));
        Ok(())
    }

    /// Validate the numeric settings.
    pub fn validate(&self) -> Result<()> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(Error::Config(format!(
                "step must be > 0, got {}",
                self.step
            )));
        }
        if self.input_order > 2 {
            return Err(Error::Config(format!(
                "input derivative order must be 0, 1 or 2, got {}",
                self.input_order
            )));
        }
        if self.tolerance.is_nan() || self.tolerance <= 0.0 || self.max_iterations == 0 {
            return Err(Error::Config(
                "the iterative scheme needs tolerance > 0 and max_iterations >= 1".into(),
            ));
        }
        if self.components.is_empty() {
            return Err(Error::Config("the system has no FMU".into()));
        }
        if self.algorithm == Algorithm::Iterative {
            for c in &self.components {
                if !c.fmu.md.can_get_and_set_state {
                    return Err(Error::Config(format!(
                        "the iterative scheme needs fmi2GetFMUstate/SetFMUstate, which {} ({}) does not support",
                        c.name, c.fmu.name
                    )));
                }
            }
        }
        Ok(())
    }
}

fn coerce(var: &Variable, value: Value, fmu: &str) -> Result<Value> {
    use crate::fmu::VarType as T;
    Ok(match (var.ty, value) {
        (T::Real, Value::Integer(i)) => Value::Real(f64::from(i)),
        (T::Real, Value::Boolean(b)) => Value::Real(f64::from(u8::from(b))),
        (T::Integer | T::Enumeration, Value::Real(x)) if x.fract() == 0.0 && x.abs() < 2e9 => {
            Value::Integer(x as i32)
        }
        (T::Integer | T::Enumeration, Value::Boolean(b)) => Value::Integer(i32::from(b)),
        (T::Boolean, Value::Integer(i)) => Value::Boolean(i != 0),
        (T::Boolean, Value::Real(x)) if x == 0.0 || x == 1.0 => Value::Boolean(x == 1.0),
        (T::Real, v @ Value::Real(_))
        | (T::Integer | T::Enumeration, v @ Value::Integer(_))
        | (T::Boolean, v @ Value::Boolean(_))
        | (T::String, v @ Value::String(_)) => v,
        (_, v) => {
            return Err(Error::Variable(format!(
                "'{}' of {fmu} is {}, cannot set it to {v:?}",
                var.name, var.ty
            )))
        }
    })
}

/// Counters of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Macro steps taken.
    pub macro_steps: u64,
    /// `fmi2DoStep` calls (including repetitions).
    pub do_steps: u64,
    /// Wall time spent inside `fmi2DoStep`.
    pub do_step_time: Duration,
    /// Repetitions beyond the first (iterative scheme).
    pub repetitions: u64,
    /// Macro steps whose residual stayed above the tolerance after `max_iterations`.
    pub unconverged_steps: u64,
    /// Largest residual accepted.
    pub max_residual: f64,
}

/// Where a probe value is read from during a run.
#[derive(Debug, Clone, Copy)]
enum Slot {
    Out { comp: usize, idx: usize },
    Signal(usize),
    Time,
}

/// Recorded samples: one column per probe, one row per macro step (plus the start).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Probe names (`time` first).
    pub names: Vec<String>,
    /// Column-major samples; `columns[0]` is time.
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Column by name.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| {
                let hint = crate::suggest::closest(name, self.names.iter().map(String::as_str))
                    .map(|s| format!("; did you mean '{s}'?"))
                    .unwrap_or_default();
                Error::Config(format!(
                    "'{name}' was not recorded{hint} (recorded: {})",
                    self.names.join(", ")
                ))
            })
    }
    /// Keep only the samples with `t >= t0` (minus a rounding margin).
    pub fn keep_from(&mut self, t0: f64) {
        let eps = 1e-9 * t0.abs().max(1.0);
        let k = self.columns[0].partition_point(|&t| t < t0 - eps);
        for c in &mut self.columns {
            c.drain(..k);
        }
    }
    /// Drop all samples.
    pub fn clear(&mut self) {
        for c in &mut self.columns {
            c.clear();
        }
    }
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

    fn macro_step(&mut self, t1: f64) -> Result<()> {
        let t0 = self.t;
        let h = t1 - t0;
        match self.spec.algorithm {
            Algorithm::Jacobi => {
                for i in 0..self.insts.len() {
                    self.set_inputs_explicit(i, t0, t1, None)?;
                }
                for i in 0..self.insts.len() {
                    self.step_one(i, t0, h)?;
                }
                for i in 0..self.insts.len() {
                    self.read(i)?;
                }
            }
            Algorithm::GaussSeidel => {
                let mut start = std::mem::take(&mut self.start_buf);
                start.resize_with(self.values.len(), Vec::new);
                for (s, v) in start.iter_mut().zip(&self.values) {
                    s.clear();
                    s.extend_from_slice(v);
                }
                let r = (|| -> Result<()> {
                    for i in 0..self.insts.len() {
                        self.set_inputs_explicit(i, t0, t1, Some((&start, i)))?;
                        self.step_one(i, t0, h)?;
                        self.read(i)?;
                    }
                    Ok(())
                })();
                self.start_buf = start;
                r?;
            }
            Algorithm::Iterative => self.iterative_step(t0, t1)?,
        }
        self.stats.macro_steps += 1;
        self.t = t1;
        self.push_history();
        Ok(())
    }

    fn step_one(&mut self, i: usize, t0: f64, h: f64) -> Result<()> {
        let clock = Instant::now();
        let r = self.insts[i].do_step(t0, h, self.spec.algorithm != Algorithm::Iterative);
        self.stats.do_step_time += clock.elapsed();
        self.stats.do_steps += 1;
        r?;
        if self.insts[i].terminate_requested() {
            return Err(Error::Status {
                instance: self.insts[i].name().to_owned(),
                call: format!("fmi2DoStep(t = {t0}, h = {h})"),
                status: "a request to terminate".into(),
                messages: self.insts[i].take_messages(),
            });
        }
        Ok(())
    }

    /// Source value and derivatives at t0 for connection `ci`, extrapolating from t0.
    fn extrapolate(&mut self, ci: usize, t0: f64) -> Result<[f64; 3]> {
        let order = self.spec.input_order;
        match self.conn_slot[ci] {
            Slot::Signal(k) => {
                let s = &self.spec.signals[k].1;
                Ok([s.value(t0), s.derivative(t0, 1), s.derivative(t0, 2)])
            }
            Slot::Time => Ok([t0, 1.0, 0.0]),
            Slot::Out { comp, idx } => {
                let y0 = self.values[comp][idx];
                let mut d = [y0, 0.0, 0.0];
                if order == 0 {
                    return Ok(d);
                }
                let md = &self.spec.components[comp].fmu.md;
                if md.max_output_derivative_order >= order {
                    let vr = [self.reads[comp][idx]];
                    for k in 1..=order {
                        let mut out = [0.0];
                        self.insts[comp].get_output_derivatives(&vr, k as i32, &mut out)?;
                        d[k as usize] = out[0];
                    }
                    return Ok(d);
                }
                // Finite differences of the past communication points.
                if self.hist_n >= 2 {
                    let (ta, tb) = (self.hist_t[0], self.hist_t[1]);
                    let ya = self.hist[comp][0][idx];
                    let yb = self.hist[comp][1][idx];
                    if ta > tb {
                        d[1] = (ya - yb) / (ta - tb);
                    }
                }
                Ok(d)
            }
        }
    }

    /// Polynomial from (t0, y0) to (t1, y1) with, for order 2, the slope at t0 taken from
    /// the previous point (quadratic through t_prev, t0, t1).
    fn interpolate(&self, ci: usize, y0: f64, y1: f64, t0: f64, t1: f64) -> [f64; 3] {
        let h = t1 - t0;
        let s1 = (y1 - y0) / h;
        if self.spec.input_order < 2 || self.hist_n < 2 {
            return [y0, s1, 0.0];
        }
        let tp = self.hist_t[1];
        let yp = match self.conn_slot[ci] {
            Slot::Out { comp, idx } => self.hist[comp][1][idx],
            _ => return [y0, s1, 0.0],
        };
        if t0.partial_cmp(&tp) != Some(std::cmp::Ordering::Greater) {
            return [y0, s1, 0.0];
        }
        let s0 = (y0 - yp) / (t0 - tp);
        let c2 = (s1 - s0) / (t1 - tp); // second divided difference
                                        // p(t) = y0 + s1 (t - t0) + c2 (t - t0)(t - t1): p'(t0) = s1 - c2 h, p'' = 2 c2
        [y0, s1 - c2 * h, 2.0 * c2]
    }

    fn apply_inputs(&mut self, i: usize, polys: &[[f64; 3]], zoh_values: &[f64]) -> Result<()> {
        let inputs = Arc::clone(&self.inputs);
        let vrs = &inputs[i].0;
        if !self.interp[i] {
            return self.insts[i].set_reals(vrs, zoh_values);
        }
        // Piecewise-constant sources (square waves, constants) are held: steps end at
        // their switches, so they need no derivatives (and an FMU may hold such an input
        // without accepting derivatives for it).
        let mut values = Vec::with_capacity(vrs.len());
        let mut smooth = Vec::with_capacity(vrs.len());
        for (k, &ci) in self.inputs[i].1.iter().enumerate() {
            let held = matches!(self.conn_slot[ci], Slot::Signal(j)
                if matches!(self.spec.signals[j].1, Signal::Square { .. } | Signal::Constant(_)));
            values.push(if held { zoh_values[k] } else { polys[k][0] });
            if !held {
                smooth.push(k);
            }
        }
        self.insts[i].set_reals(vrs, &values)?;
        if smooth.is_empty() {
            return Ok(());
        }
        let svrs: Vec<u32> = smooth.iter().map(|&k| vrs[k]).collect();
        for order in 1..=self.spec.input_order {
            let d: Vec<f64> = smooth.iter().map(|&k| polys[k][order as usize]).collect();
            self.insts[i].set_input_derivatives(&svrs, order as i32, &d)?;
        }
        Ok(())
    }

    /// Explicit schemes. `gs = Some((values at t0, i))` marks Gauss-Seidel: sources with
    /// index < i have already stepped.
    fn set_inputs_explicit(
        &mut self,
        i: usize,
        t0: f64,
        t1: f64,
        gs: Option<(&Vec<Vec<f64>>, usize)>,
    ) -> Result<()> {
        if self.inputs[i].0.is_empty() {
            return Ok(());
        }
        let inputs = Arc::clone(&self.inputs);
        let conns = &inputs[i].1;
        let mut polys = Vec::with_capacity(conns.len());
        let mut zoh = Vec::with_capacity(conns.len());
        for &ci in conns {
            let slot = self.conn_slot[ci];
            let stepped = match (gs, slot) {
                (Some((start, order_i)), Slot::Out { comp, idx }) if comp < order_i => {
                    Some((start[comp][idx], self.values[comp][idx]))
                }
                _ => None,
            };
            match stepped {
                Some((y0, y1)) => {
                    polys.push(self.interpolate(ci, y0, y1, t0, t1));
                    zoh.push(y1);
                }
                None => {
                    let p = self.extrapolate(ci, t0)?;
                    zoh.push(match slot {
                        Slot::Signal(k) => self.spec.signals[k].1.value_over(t0, t1),
                        _ => p[0],
                    });
                    polys.push(p);
                }
            }
        }
        self.apply_inputs(i, &polys, &zoh)
    }

    fn iterative_step(&mut self, t0: f64, t1: f64) -> Result<()> {
        let n = self.insts.len();
        for i in 0..n {
            match &mut self.states[i] {
                Some(st) => self.insts[i].update_saved_state(st)?,
                None => self.states[i] = Some(self.insts[i].save_state()?),
            }
        }
        let start = self.values.clone();
        // Initial estimate of the values at t1: extrapolation.
        let h = t1 - t0;
        let mut est: Vec<f64> = Vec::with_capacity(self.conn_slot.len());
        for ci in 0..self.conn_slot.len() {
            let p = match self.conn_slot[ci] {
                Slot::Out { .. } => {
                    let saved = self.spec.input_order;
                    self.spec.input_order = saved.max(1);
                    let p = self.extrapolate(ci, t0);
                    self.spec.input_order = saved;
                    p?
                }
                _ => [0.0; 3],
            };
            est.push(p[0] + p[1] * h + 0.5 * p[2] * h * h);
        }
        let mut residual = f64::INFINITY;
        let mut iter = 0;
        while iter < self.spec.max_iterations {
            if iter > 0 {
                for i in 0..n {
                    if let Some(st) = &self.states[i] {
                        self.insts[i].restore_state(st)?;
                    }
                }
                self.stats.repetitions += 1;
            }
            let mut change: f64 = 0.0;
            let inputs = Arc::clone(&self.inputs);
            for i in 0..n {
                let conns = &inputs[i].1;
                let mut polys = Vec::with_capacity(conns.len());
                let mut zoh = Vec::with_capacity(conns.len());
                for &ci in conns {
                    match self.conn_slot[ci] {
                        Slot::Out { comp, idx } => {
                            let y0 = start[comp][idx];
                            polys.push(self.interpolate(ci, y0, est[ci], t0, t1));
                            zoh.push(0.5 * (y0 + est[ci]));
                        }
                        s @ (Slot::Signal(_) | Slot::Time) => {
                            let p = self.extrapolate(ci, t0)?;
                            zoh.push(self.slot_value(s, t0, t1));
                            polys.push(p);
                        }
                    }
                }
                if !conns.is_empty() {
                    self.apply_inputs(i, &polys, &zoh)?;
                }
                self.step_one(i, t0, h)?;
                self.read(i)?;
                // Update the estimates of connections fed by i (Gauss-Seidel within the
                // repetition) and measure how much they moved.
                for (ci, e) in est.iter_mut().enumerate() {
                    if let Slot::Out { comp, idx } = self.conn_slot[ci] {
                        if comp == i {
                            let y = self.values[comp][idx];
                            let m = self.magnitude[ci].max(y.abs()).max(1e-300);
                            self.magnitude[ci] = m;
                            change = change.max((y - *e).abs() / m);
                            *e = y;
                        }
                    }
                }
            }
            residual = change;
            iter += 1;
            if residual <= self.spec.tolerance {
                break;
            }
        }
        if residual > self.spec.tolerance {
            self.stats.unconverged_steps += 1;
        }
        if residual.is_finite() {
            self.stats.max_residual = self.stats.max_residual.max(residual);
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

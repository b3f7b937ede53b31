//! A system as plain data: FMUs (components), signal sources, connections and the coupling
//! settings, with name resolution and validation.

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::fmu::{Fmu, Value, Variable};
use crate::signal::Signal;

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

    pub(crate) fn split<'a>(&self, path: &'a str) -> Result<(usize, &'a str)> {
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

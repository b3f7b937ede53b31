//! The variable table: the single source of truth for value references, names, attributes,
//! `modelDescription.xml` and the access checks of the glue.

use std::collections::HashMap;
use std::fmt;

/// FMI 2.0 `causality`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// Independent parameter, set by the master.
    Parameter,
    /// Parameter computed from other parameters during initialization.
    CalculatedParameter,
    /// Input, set by the master (between steps).
    Input,
    /// Output, read by the master.
    Output,
    /// Local variable, readable for inspection.
    Local,
    /// The independent variable (time). Rarely needed in Co-Simulation.
    Independent,
}

impl Causality {
    /// XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// FMI 2.0 `variability`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// May be changed by the master between steps (parameters only).
    Tunable,
    /// Changes only at events / communication points.
    Discrete,
    /// Changes continuously (Real only).
    Continuous,
}

impl Variability {
    /// XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// Initialized with the start value.
    Exact,
    /// Iteration variable that starts with the start value.
    Approx,
    /// Computed from other variables during initialization.
    Calculated,
}

impl Initial {
    /// XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
}

impl VarType {
    /// XML element name.
    pub fn as_str(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A typed value (start values, and the values crossing [`crate::Model`]'s getters/setters).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A Real value.
    Real(f64),
    /// An Integer value.
    Integer(i32),
    /// A Boolean value.
    Boolean(bool),
    /// A String value.
    String(String),
}

impl Value {
    /// The base type of this value.
    pub fn var_type(&self) -> VarType {
        match self {
            Value::Real(_) => VarType::Real,
            Value::Integer(_) => VarType::Integer,
            Value::Boolean(_) => VarType::Boolean,
            Value::String(_) => VarType::String,
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Real(v)
    }
}
impl From<i32> for Value {
    fn from(v: i32) -> Self {
        Value::Integer(v)
    }
}
impl From<bool> for Value {
    fn from(v: bool) -> Self {
        Value::Boolean(v)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::String(v.to_owned())
    }
}
impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::String(v)
    }
}

/// One model variable with all the attributes that end up in `modelDescription.xml`.
///
/// Built with [`Variable::real`] (etc.) and the chained setters, e.g.
/// `Variable::real(1, "mass").parameter(Variability::Fixed).start(1.0).unit("kg").min(0.0)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Value reference (unique in the table, across all base types).
    pub vr: u32,
    /// Unique name (flat naming convention).
    pub name: String,
    /// Base type.
    pub var_type: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial` attribute; `None` means the default of the causality/variability combination
    /// (and the attribute is omitted from the XML).
    pub initial: Option<Initial>,
    /// Unit (Real only). Every unit used is declared in `UnitDefinitions`.
    pub unit: Option<String>,
    /// Human-readable description.
    pub description: String,
    /// Start value (required for inputs, parameters and `initial="exact"/"approx"`).
    pub start: Option<Value>,
    /// Minimum (Real and Integer), enforced by the glue on every set.
    pub min: Option<f64>,
    /// Maximum (Real and Integer), enforced by the glue on every set.
    pub max: Option<f64>,
    /// Output only: the value references of the inputs this output depends on directly
    /// (`dependencies` in `ModelStructure/Outputs`). `None` omits the attribute (depends on
    /// everything); `Some(vec![])` declares no direct feedthrough.
    pub dependencies: Option<Vec<u32>>,
}

impl Variable {
    /// A new variable with causality `local`, variability `continuous` (Real) or `discrete`.
    pub fn new(vr: u32, name: &str, var_type: VarType) -> Self {
        Variable {
            vr,
            name: name.to_owned(),
            var_type,
            causality: Causality::Local,
            variability: if var_type == VarType::Real {
                Variability::Continuous
            } else {
                Variability::Discrete
            },
            initial: None,
            unit: None,
            description: String::new(),
            start: None,
            min: None,
            max: None,
            dependencies: None,
        }
    }
    /// A Real variable.
    pub fn real(vr: u32, name: &str) -> Self {
        Self::new(vr, name, VarType::Real)
    }
    /// An Integer variable.
    pub fn integer(vr: u32, name: &str) -> Self {
        Self::new(vr, name, VarType::Integer)
    }
    /// A Boolean variable.
    pub fn boolean(vr: u32, name: &str) -> Self {
        Self::new(vr, name, VarType::Boolean)
    }
    /// A String variable.
    pub fn string(vr: u32, name: &str) -> Self {
        Self::new(vr, name, VarType::String)
    }
    /// Makes it a parameter with the given variability (`Fixed` or `Tunable`).
    pub fn parameter(mut self, variability: Variability) -> Self {
        self.causality = Causality::Parameter;
        self.variability = variability;
        self
    }
    /// Makes it a calculated parameter (`initial="calculated"`).
    pub fn calculated_parameter(mut self, variability: Variability) -> Self {
        self.causality = Causality::CalculatedParameter;
        self.variability = variability;
        self.initial = Some(Initial::Calculated);
        self
    }
    /// Makes it an input (continuous for Real, discrete otherwise).
    pub fn input(mut self) -> Self {
        self.causality = Causality::Input;
        self
    }
    /// Makes it an output (`initial="calculated"` unless changed).
    pub fn output(mut self) -> Self {
        self.causality = Causality::Output;
        self.initial = Some(Initial::Calculated);
        self
    }
    /// Sets the variability.
    pub fn variability(mut self, variability: Variability) -> Self {
        self.variability = variability;
        self
    }
    /// Sets the `initial` attribute.
    pub fn initial(mut self, initial: Initial) -> Self {
        self.initial = Some(initial);
        self
    }
    /// Sets the start value.
    pub fn start(mut self, start: impl Into<Value>) -> Self {
        self.start = Some(start.into());
        self
    }
    /// Sets the unit.
    pub fn unit(mut self, unit: &str) -> Self {
        self.unit = Some(unit.to_owned());
        self
    }
    /// Sets the description.
    pub fn description(mut self, description: &str) -> Self {
        self.description = description.to_owned();
        self
    }
    /// Sets the minimum.
    pub fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    /// Sets the maximum.
    pub fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }
    /// Declares the direct dependencies of an output on inputs (by value reference).
    pub fn depends_on(mut self, inputs: &[u32]) -> Self {
        self.dependencies = Some(inputs.to_vec());
        self
    }

    /// The effective `initial` (explicit, or the FMI 2.0 default for the combination).
    pub fn effective_initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        match (self.causality, self.variability) {
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, _) | (Causality::Local, _) => Some(Initial::Calculated),
            (Causality::Input, _) | (Causality::Independent, _) => None,
        }
    }

    /// Why the variable may not be set in `phase`, or `None` when it may (FMI 2.0 CS rules,
    /// section 3.2.3 / table of "fmi2SetXXX" in the state machine).
    pub fn set_forbidden_reason(&self, phase: SetPhase) -> Option<String> {
        if self.variability == Variability::Constant {
            return Some(format!("variable '{}' is a constant", self.name));
        }
        let initial = self.effective_initial();
        let ok = match phase {
            SetPhase::Instantiated => {
                self.causality == Causality::Input
                    || matches!(initial, Some(Initial::Exact) | Some(Initial::Approx))
            }
            SetPhase::InitializationMode => {
                self.causality == Causality::Input || initial == Some(Initial::Exact)
            }
            SetPhase::StepComplete => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
        };
        if ok {
            return None;
        }
        let what = match (self.causality, self.variability) {
            (Causality::Parameter, Variability::Fixed) => {
                "a fixed parameter and can only be set before fmi2ExitInitializationMode".to_owned()
            }
            (Causality::Parameter, Variability::Tunable) => {
                "a tunable parameter and cannot be set in this state".to_owned()
            }
            (c, _) => format!(
                "of causality '{}' (initial '{}') and cannot be set in this state",
                c.as_str(),
                initial.map(Initial::as_str).unwrap_or("-")
            ),
        };
        Some(format!(
            "variable '{}' (vr {}) is {}",
            self.name, self.vr, what
        ))
    }
}

/// The states in which `fmi2SetXXX` is allowed at all (the per-variable rules differ).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetPhase {
    /// After `fmi2Instantiate` (or `fmi2Reset`), before `fmi2EnterInitializationMode`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode,
    /// Between steps.
    StepComplete,
}

/// Errors found by [`VarTable::new`] in a variable table.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TableError {
    /// Two variables share a value reference.
    #[error("duplicate value reference {0}")]
    DuplicateVr(u32),
    /// Two variables share a name.
    #[error("duplicate variable name '{0}'")]
    DuplicateName(String),
    /// A variable that needs a start value has none.
    #[error("variable '{0}' needs a start value")]
    MissingStart(String),
    /// The start value has the wrong base type.
    #[error("variable '{0}': start value has the wrong type")]
    StartType(String),
    /// A start value lies outside [min, max] or is not finite.
    #[error("variable '{0}': start value outside [min, max] or not finite")]
    StartRange(String),
    /// An attribute combination FMI 2.0 forbids.
    #[error("variable '{name}': {reason}")]
    Invalid {
        /// Variable name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// A validated table with O(1) lookup by value reference.
#[derive(Clone, Debug)]
pub struct VarTable {
    vars: Vec<Variable>,
    by_vr: HashMap<u32, usize>,
    /// `dense[vr]` = index + 1 (0 = none) when all value references are small.
    dense: Vec<u32>,
}

impl VarTable {
    /// Validates a table: unique value references and names, start values where FMI 2.0
    /// requires them (of the right type, finite, within min/max), legal attribute combinations.
    pub fn new(vars: Vec<Variable>) -> Result<Self, TableError> {
        let mut by_vr = HashMap::with_capacity(vars.len());
        let mut names = HashMap::with_capacity(vars.len());
        for (i, v) in vars.iter().enumerate() {
            if by_vr.insert(v.vr, i).is_some() {
                return Err(TableError::DuplicateVr(v.vr));
            }
            if names.insert(v.name.clone(), i).is_some() {
                return Err(TableError::DuplicateName(v.name.clone()));
            }
            let invalid = |reason: &str| TableError::Invalid {
                name: v.name.clone(),
                reason: reason.to_owned(),
            };
            if v.name.is_empty() {
                return Err(invalid("empty name"));
            }
            if v.variability == Variability::Continuous && v.var_type != VarType::Real {
                return Err(invalid("only Real variables can be continuous"));
            }
            if matches!(
                v.causality,
                Causality::Parameter | Causality::CalculatedParameter
            ) && !matches!(v.variability, Variability::Fixed | Variability::Tunable)
            {
                return Err(invalid("parameters must be fixed or tunable"));
            }
            if v.causality == Causality::Input && v.initial.is_some() {
                return Err(invalid("inputs must not have an initial attribute"));
            }
            if v.unit.is_some() && v.var_type != VarType::Real {
                return Err(invalid("only Real variables have a unit"));
            }
            if v.dependencies.is_some() && v.causality != Causality::Output {
                return Err(invalid("dependencies are declared for outputs only"));
            }
            let initial = v.effective_initial();
            let needs_start = v.causality == Causality::Input
                || matches!(initial, Some(Initial::Exact) | Some(Initial::Approx));
            match &v.start {
                None if needs_start => return Err(TableError::MissingStart(v.name.clone())),
                Some(_) if initial == Some(Initial::Calculated) => {
                    return Err(invalid("calculated variables must not have a start value"))
                }
                Some(s) => {
                    if s.var_type() != v.var_type {
                        return Err(TableError::StartType(v.name.clone()));
                    }
                    let x = match s {
                        Value::Real(x) => Some(*x),
                        Value::Integer(i) => Some(f64::from(*i)),
                        _ => None,
                    };
                    if let Some(x) = x {
                        if !x.is_finite()
                            || v.min.is_some_and(|m| x < m)
                            || v.max.is_some_and(|m| x > m)
                        {
                            return Err(TableError::StartRange(v.name.clone()));
                        }
                    }
                }
                None => {}
            }
        }
        for v in &vars {
            if let Some(deps) = &v.dependencies {
                for d in deps {
                    match by_vr.get(d).map(|&i| &vars[i]) {
                        Some(dv) if dv.causality == Causality::Input => {}
                        _ => {
                            return Err(TableError::Invalid {
                                name: v.name.clone(),
                                reason: format!("dependency {d} is not an input"),
                            })
                        }
                    }
                }
            }
        }
        let max_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0);
        let mut dense = Vec::new();
        if max_vr < 65_536 {
            dense = vec![0u32; max_vr as usize + 1];
            for (i, v) in vars.iter().enumerate() {
                dense[v.vr as usize] = i as u32 + 1;
            }
        }
        Ok(VarTable { vars, by_vr, dense })
    }

    /// Looks a variable up by value reference.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        if !self.dense.is_empty() {
            return match self.dense.get(vr as usize) {
                Some(&i) if i > 0 => self.vars.get(i as usize - 1),
                _ => None,
            };
        }
        self.by_vr.get(&vr).map(|&i| &self.vars[i])
    }

    /// Looks a variable up by name.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.vars.iter().find(|v| v.name == name)
    }

    /// 1-based index of the variable in `ModelVariables` (as used by `ModelStructure`).
    pub fn index_of(&self, vr: u32) -> Option<usize> {
        self.by_vr.get(&vr).map(|&i| i + 1)
    }

    /// All variables in declaration (= XML) order.
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_duplicates_and_missing_starts() {
        let a = Variable::real(1, "a").input().start(0.0);
        let b = Variable::real(1, "b").input().start(0.0);
        assert_eq!(
            VarTable::new(vec![a.clone(), b]).err(),
            Some(TableError::DuplicateVr(1))
        );
        let c = Variable::real(2, "a").output();
        assert!(matches!(
            VarTable::new(vec![a.clone(), c]),
            Err(TableError::DuplicateName(_))
        ));
        let d = Variable::real(3, "d").input();
        assert!(matches!(
            VarTable::new(vec![d]),
            Err(TableError::MissingStart(_))
        ));
        let e = Variable::real(4, "e")
            .parameter(Variability::Fixed)
            .start(5.0)
            .max(1.0);
        assert!(matches!(
            VarTable::new(vec![e]),
            Err(TableError::StartRange(_))
        ));
        let f = Variable::integer(5, "f")
            .parameter(Variability::Fixed)
            .start(1.0);
        assert!(matches!(
            VarTable::new(vec![f]),
            Err(TableError::StartType(_))
        ));
    }

    #[test]
    fn set_rules_follow_fmi2_cs() {
        let fixed = Variable::real(1, "p")
            .parameter(Variability::Fixed)
            .start(1.0);
        let tunable = Variable::real(2, "q")
            .parameter(Variability::Tunable)
            .start(1.0);
        let input = Variable::real(3, "u").input().start(0.0);
        let output = Variable::real(4, "y").output();
        use SetPhase::*;
        for phase in [Instantiated, InitializationMode] {
            assert!(fixed.set_forbidden_reason(phase).is_none());
            assert!(tunable.set_forbidden_reason(phase).is_none());
            assert!(input.set_forbidden_reason(phase).is_none());
            assert!(output.set_forbidden_reason(phase).is_some());
        }
        assert!(fixed
            .set_forbidden_reason(StepComplete)
            .is_some_and(|r| r.contains("fixed parameter")));
        assert!(tunable.set_forbidden_reason(StepComplete).is_none());
        assert!(input.set_forbidden_reason(StepComplete).is_none());
        assert!(output.set_forbidden_reason(StepComplete).is_some());
    }
}

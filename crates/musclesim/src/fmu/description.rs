//! The parts of `modelDescription.xml` the master needs, read with the `fmi-schema` crate.
//!
//! `fmi-schema` parses the whole FMI 2.0 schema into typed structures. It drops a few
//! attributes the master only displays (`unit`, `min`, `max` of a Real), which `info` therefore
//! does not show; everything the call sequence depends on (value references, types,
//! causality, variability, initial, start values, capability flags) is kept.

use fmi_schema::fmi2::{
    Causality as SCausality, Fmi2ModelDescription, Initial as SInitial, ScalarVariableElement,
    Variability as SVariability,
};

use fmi_schema::fmi3::{
    AbstractVariableTrait, Causality as S3Causality, Fmi3ModelDescription, Initial as S3Initial,
    Variability as S3Variability, Variable as S3Variable,
};
use fmi_schema::minimal::MinModelDescription;

use crate::error::{Error, Result};
use crate::suggest;

/// Base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
    /// Enumeration (accessed as Integer).
    Enumeration,
}

impl std::fmt::Display for VarType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        })
    }
}

/// Causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Parameter (set by the master before or during the run).
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Input.
    Input,
    /// Output.
    Output,
    /// Internal.
    Local,
    /// Time.
    Independent,
}

impl std::fmt::Display for Causality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        })
    }
}

/// Variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// Changes only when the master sets it.
    Tunable,
    /// Changes at communication points.
    Discrete,
    /// Continuous in time.
    Continuous,
}

impl std::fmt::Display for Variability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        })
    }
}

/// The `initial` attribute (resolved to its default when absent, FMI 2.0 table 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// Start value is exact.
    Exact,
    /// Start value is a guess.
    Approx,
    /// Computed by the FMU.
    Calculated,
    /// Not applicable (inputs, independent).
    None,
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial (resolved).
    pub initial: Initial,
    /// Start value as text, when declared and kept by the parser.
    pub start: Option<String>,
    /// Description.
    pub description: Option<String>,
}

impl Variable {
    /// Whether a master may set it in the instantiated state (FMI 2.0 3.2.3: variables with
    /// initial exact or approx, and inputs).
    pub fn settable_before_init(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant
                && matches!(self.initial, Initial::Exact | Initial::Approx))
    }
    /// Whether it may be set after initialization (inputs and tunable parameters).
    pub fn settable_during_run(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }
}

/// The FMI version of a model description (and of the binary's API).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

impl std::fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        })
    }
}

/// Co-Simulation capabilities and the rest of what the master needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiVersion`.
    pub fmi_version: FmiVersion,
    /// `modelName`.
    pub model_name: String,
    /// `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0).
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// `CoSimulation/@modelIdentifier` (the binary's file stem).
    pub model_identifier: String,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_step: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_state: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub only_once_per_process: bool,
    /// `DefaultExperiment` start time, stop time, step size, tolerance.
    pub default_experiment: (Option<f64>, Option<f64>, Option<f64>, Option<f64>),
    /// All scalar variables in index order.
    pub variables: Vec<Variable>,
}

fn default_initial(c: Causality, v: Variability) -> Initial {
    use Causality as C;
    match c {
        C::Input | C::Independent => Initial::None,
        C::Parameter => Initial::Exact,
        C::CalculatedParameter => Initial::Calculated,
        C::Output | C::Local => {
            if v == Variability::Constant {
                Initial::Exact
            } else {
                Initial::Calculated
            }
        }
    }
}

/// Attributes of FMI 3.0 variables that `fmi-schema` 0.8 does not declare and refuses
/// (its variable elements are strict); the master only displays them, so they are removed
/// before parsing.
const DISPLAY_ONLY_ATTRIBUTES: &[&str] = &[
    "unit",
    "displayUnit",
    "quantity",
    "relativeQuantity",
    "unbounded",
    "nominal",
];

/// `xml` without the attributes `names` (` name="..."`, matched with the leading space, so
/// element names and other attributes ending in the same letters are kept).
fn strip_attributes(xml: &str, names: &[&str]) -> String {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    'outer: while !rest.is_empty() {
        for n in names {
            let pat = format!(" {n}=\"");
            if let Some(tail) = rest.strip_prefix(pat.as_str()) {
                if let Some(end) = tail.find('"') {
                    rest = &tail[end + 1..];
                    continue 'outer;
                }
            }
        }
        let mut chars = rest.chars();
        if let Some(c) = chars.next() {
            out.push(c);
        }
        rest = chars.as_str();
    }
    out
}

/// Parse an FMI 3.0 Co-Simulation model description into the same structure as FMI 2.0:
/// `Float64` is Real, `Int32` Integer, `Boolean` and `String` themselves (the types the
/// master reads and sets); a variable of another type or an array variable is refused with
/// its name.
fn parse3(xml: &str, fmu: &str) -> Result<ModelDescription> {
    let err = |msg: String| Error::Description {
        fmu: fmu.to_owned(),
        msg,
    };
    let stripped = strip_attributes(xml, DISPLAY_ONLY_ATTRIBUTES);
    let md: Fmi3ModelDescription =
        fmi_schema::deserialize(&stripped).map_err(|e| err(e.to_string()))?;
    let cs = md
        .co_simulation
        .as_ref()
        .ok_or_else(|| err("no <CoSimulation> element: this is not a Co-Simulation FMU".into()))?;
    let mut variables = Vec::with_capacity(md.model_variables.variables.len());
    for sv in &md.model_variables.variables {
        let a: &dyn AbstractVariableTrait = match sv {
            S3Variable::Int8(v) => v,
            S3Variable::UInt8(v) => v,
            S3Variable::Int16(v) => v,
            S3Variable::UInt16(v) => v,
            S3Variable::Int32(v) => v,
            S3Variable::UInt32(v) => v,
            S3Variable::Int64(v) => v,
            S3Variable::UInt64(v) => v,
            S3Variable::Float32(v) => v,
            S3Variable::Float64(v) => v,
            S3Variable::Boolean(v) => v,
            S3Variable::String(v) => v,
            S3Variable::Binary(v) => v,
            S3Variable::Clock(v) => v,
        };
        let (ty, start, initial, dims) = match sv {
            S3Variable::Float64(v) => (
                VarType::Real,
                v.start.as_ref().and_then(|s| s.0.first()).map(|x| x.to_string()),
                v.initial,
                v.dimensions.len(),
            ),
            S3Variable::Int32(v) => (
                VarType::Integer,
                v.start.as_ref().and_then(|s| s.0.first()).map(|x| x.to_string()),
                v.initial,
                v.dimensions.len(),
            ),
            S3Variable::Boolean(v) => (
                VarType::Boolean,
                v.start.as_ref().and_then(|s| s.0.first()).map(|x| x.to_string()),
                v.initial,
                v.dimensions.len(),
            ),
            S3Variable::String(v) => (
                VarType::String,
                v.start.first().map(|s| s.value.clone()),
                v.initial,
                v.dimensions.len(),
            ),
            _ => {
                return Err(err(format!(
                    "variable '{}' is of type {:?}: this master reads and sets Float64, Int32, Boolean and String",
                    a.name(),
                    a.data_type()
                )))
            }
        };
        if dims > 0 {
            return Err(err(format!(
                "variable '{}' is an array: this master couples scalar variables only",
                a.name()
            )));
        }
        let causality = match a.causality() {
            S3Causality::Parameter | S3Causality::StructuralParameter => Causality::Parameter,
            S3Causality::CalculatedParameter => Causality::CalculatedParameter,
            S3Causality::Input => Causality::Input,
            S3Causality::Output => Causality::Output,
            S3Causality::Local | S3Causality::Dependent => Causality::Local,
            S3Causality::Independent => Causality::Independent,
        };
        let variability = match a.variability() {
            S3Variability::Constant => Variability::Constant,
            S3Variability::Fixed => Variability::Fixed,
            S3Variability::Tunable => Variability::Tunable,
            S3Variability::Discrete => Variability::Discrete,
            S3Variability::Continuous => Variability::Continuous,
        };
        let initial = match initial {
            Some(S3Initial::Exact) => Initial::Exact,
            Some(S3Initial::Approx) => Initial::Approx,
            Some(S3Initial::Calculated) => Initial::Calculated,
            None => default_initial(causality, variability),
        };
        variables.push(Variable {
            name: a.name().to_owned(),
            vr: a.value_reference(),
            ty,
            causality,
            variability,
            initial,
            start,
            description: a.description().map(str::to_owned),
        });
    }
    let de = md.default_experiment.as_ref();
    Ok(ModelDescription {
        fmi_version: FmiVersion::V3,
        model_name: md.model_name.clone(),
        guid: md.instantiation_token.clone(),
        description: md.description.clone(),
        generation_tool: md.generation_tool.clone(),
        model_identifier: cs.model_identifier.clone(),
        can_handle_variable_step: cs.can_handle_variable_communication_step_size == Some(true),
        // FMI 3.0 Co-Simulation has no input derivatives.
        can_interpolate_inputs: false,
        max_output_derivative_order: cs.max_output_derivative_order.unwrap_or(0),
        can_get_and_set_state: cs.can_get_and_set_fmu_state == Some(true),
        can_serialize_state: cs.can_serialize_fmu_state == Some(true),
        only_once_per_process: cs.can_be_instantiated_only_once_per_process == Some(true),
        default_experiment: (
            de.and_then(|d| d.start_time),
            de.and_then(|d| d.stop_time),
            de.and_then(|d| d.step_size),
            de.and_then(|d| d.tolerance),
        ),
        variables,
    })
}

impl ModelDescription {
    /// Parse an FMI 2.0 or FMI 3.0 Co-Simulation model description (by its `fmiVersion`).
    /// `fmu` names the file in errors.
    pub fn parse(xml: &str, fmu: &str) -> Result<ModelDescription> {
        let err = |msg: String| Error::Description {
            fmu: fmu.to_owned(),
            msg,
        };
        let min: MinModelDescription =
            fmi_schema::deserialize(xml).map_err(|e| err(e.to_string()))?;
        if min.fmi_version.starts_with("3.") {
            return parse3(xml, fmu);
        }
        let md: Fmi2ModelDescription =
            fmi_schema::deserialize(xml).map_err(|e| err(e.to_string()))?;
        if !md.fmi_version.starts_with("2.") {
            return Err(err(format!(
                "fmiVersion is '{}', this master supports FMI 2.0",
                md.fmi_version
            )));
        }
        let cs = md.co_simulation.as_ref().ok_or_else(|| {
            err("no <CoSimulation> element: this is not a Co-Simulation FMU".into())
        })?;
        let mut variables = Vec::with_capacity(md.model_variables.variables.len());
        for sv in &md.model_variables.variables {
            let causality = match sv.causality {
                SCausality::Parameter => Causality::Parameter,
                SCausality::CalculatedParameter => Causality::CalculatedParameter,
                SCausality::Input => Causality::Input,
                SCausality::Output => Causality::Output,
                SCausality::Local => Causality::Local,
                SCausality::Independent => Causality::Independent,
            };
            let variability = match sv.variability.unwrap_or_default() {
                SVariability::Constant => Variability::Constant,
                SVariability::Fixed => Variability::Fixed,
                SVariability::Tunable => Variability::Tunable,
                SVariability::Discrete => Variability::Discrete,
                SVariability::Continuous => Variability::Continuous,
            };
            let (ty, start) = match &sv.elem {
                ScalarVariableElement::Real(r) => (VarType::Real, r.start.map(|v| v.to_string())),
                ScalarVariableElement::Integer(i) => {
                    (VarType::Integer, i.start.map(|v| v.to_string()))
                }
                ScalarVariableElement::Boolean(b) => {
                    (VarType::Boolean, b.start.map(|v| v.to_string()))
                }
                ScalarVariableElement::String => (VarType::String, None),
                ScalarVariableElement::Enumeration => (VarType::Enumeration, None),
            };
            let initial = match &sv.initial {
                Some(SInitial::Exact) => Initial::Exact,
                Some(SInitial::Approx) => Initial::Approx,
                Some(SInitial::Calculated) => Initial::Calculated,
                None => default_initial(causality, variability),
            };
            variables.push(Variable {
                name: sv.name.clone(),
                vr: sv.value_reference,
                ty,
                causality,
                variability,
                initial,
                start,
                description: sv.description.clone(),
            });
        }
        let de = md.default_experiment.as_ref();
        Ok(ModelDescription {
            fmi_version: FmiVersion::V2,
            model_name: md.model_name.clone(),
            guid: md.guid.clone(),
            description: md.description.clone(),
            generation_tool: md.generation_tool.clone(),
            model_identifier: cs.model_identifier.clone(),
            can_handle_variable_step: cs.can_handle_variable_communication_step_size == Some(true),
            can_interpolate_inputs: cs.can_interpolate_inputs == Some(true),
            max_output_derivative_order: cs.max_output_derivative_order.unwrap_or(0),
            can_get_and_set_state: cs.can_get_and_set_fmu_state == Some(true),
            can_serialize_state: cs.can_serialize_fmu_state == Some(true),
            only_once_per_process: cs.can_be_instantiated_only_once_per_process == Some(true),
            default_experiment: (
                de.and_then(|d| d.start_time),
                de.and_then(|d| d.stop_time),
                de.and_then(|d| d.step_size),
                de.and_then(|d| d.tolerance),
            ),
            variables,
        })
    }

    /// The variable called `name`, or an error with the closest name as a suggestion.
    pub fn variable(&self, name: &str, fmu: &str) -> Result<&Variable> {
        self.find(name, "variable", fmu, |_| true)
    }

    /// The input called `name` (Real inputs only are coupled).
    pub fn input(&self, name: &str, fmu: &str) -> Result<&Variable> {
        let v = self.find(name, "input", fmu, |v| v.causality == Causality::Input)?;
        if v.ty != VarType::Real {
            return Err(Error::Variable(format!(
                "input '{name}' of {fmu} is {}, only Real inputs can be connected",
                v.ty
            )));
        }
        Ok(v)
    }

    /// A Real variable that can be read during the run as a signal (output, local, input,
    /// calculated parameter or parameter).
    pub fn readable(&self, name: &str, fmu: &str) -> Result<&Variable> {
        let v = self.find(name, "output", fmu, |v| {
            matches!(
                v.causality,
                Causality::Output
                    | Causality::Local
                    | Causality::Input
                    | Causality::CalculatedParameter
                    | Causality::Parameter
            )
        })?;
        if v.ty != VarType::Real {
            return Err(Error::Variable(format!(
                "'{name}' of {fmu} is {}, only Real variables can be recorded or connected",
                v.ty
            )));
        }
        Ok(v)
    }

    /// A parameter (or input / start value) the master may set before initialization.
    pub fn parameter(&self, name: &str, fmu: &str) -> Result<&Variable> {
        let v = self.find(name, "parameter", fmu, |v| {
            matches!(v.causality, Causality::Parameter | Causality::Input)
                || v.settable_before_init()
        })?;
        if !v.settable_before_init() {
            return Err(Error::Variable(format!(
                "'{name}' of {fmu} is a {} {} variable and cannot be set",
                v.variability, v.causality
            )));
        }
        Ok(v)
    }

    fn find(
        &self,
        name: &str,
        kind: &str,
        fmu: &str,
        ok: impl Fn(&Variable) -> bool,
    ) -> Result<&Variable> {
        if let Some(v) = self.variables.iter().find(|v| v.name == name) {
            if ok(v) {
                return Ok(v);
            }
            return Err(Error::Variable(
                format!(
                    "'{name}' of {fmu} is a {} ({}), not an {kind}",
                    v.causality, v.variability
                )
                .replace("not an parameter", "not a parameter")
                .replace("not an variable", "not a variable"),
            ));
        }
        let suggestion = suggest::closest(
            name,
            self.variables
                .iter()
                .filter(|v| ok(v))
                .map(|v| v.name.as_str()),
        );
        Err(Error::UnknownVariable {
            kind: kind.to_owned(),
            name: name.to_owned(),
            fmu: fmu.to_owned(),
            suggestion,
        })
    }
}

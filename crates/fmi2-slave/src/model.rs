//! The trait a model implements, and what the glue hands it.

use std::path::{Path, PathBuf};

use crate::log::{LogCategory, Logger};
use crate::types::Status;
use crate::variables::Variable;

/// What a model call can fail with. The glue logs the message and returns the matching
/// `fmi2Status`; `Error` moves the instance into the error state, `Fatal` into the fatal state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// `fmi2Discard`: for `fmi2DoStep`, the step could not be completed (the model must then
    /// be left at the start of the step); the master may retry with a smaller step or stop.
    #[error("{0}")]
    Discard(String),
    /// `fmi2Error`: this instance cannot continue (until `fmi2Reset` / `fmi2SetFMUstate`).
    #[error("{0}")]
    Error(String),
    /// `fmi2Fatal`: the model is corrupted.
    #[error("{0}")]
    Fatal(String),
}

impl ModelError {
    /// Shorthand for [`ModelError::Error`].
    pub fn error(msg: impl Into<String>) -> Self {
        ModelError::Error(msg.into())
    }
    /// The status this error maps to.
    pub fn status(&self) -> Status {
        match self {
            ModelError::Discard(_) => Status::Discard,
            ModelError::Error(_) => Status::Error,
            ModelError::Fatal(_) => Status::Fatal,
        }
    }
    /// The message.
    pub fn message(&self) -> &str {
        match self {
            ModelError::Discard(m) | ModelError::Error(m) | ModelError::Fatal(m) => m,
        }
    }
}

/// Result of a model call.
pub type ModelResult<T = ()> = Result<T, ModelError>;

/// Static description of a model: everything in `modelDescription.xml` that is not a variable.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: String,
    /// `modelIdentifier`: the shared library is `binaries/<platform>/<modelIdentifier>.so`.
    pub model_identifier: String,
    /// `description`.
    pub description: String,
    /// `author`.
    pub author: String,
    /// `version`.
    pub version: String,
    /// `license`.
    pub license: String,
    /// Highest order accepted by `fmi2SetRealInputDerivatives`; `canInterpolateInputs` is true
    /// when this is at least 1.
    pub max_input_derivative_order: u32,
    /// `maxOutputDerivativeOrder` (orders served by `fmi2GetRealOutputDerivatives`).
    pub max_output_derivative_order: u32,
    /// `DefaultExperiment` (start, stop, step size); `None` omits the element.
    pub default_experiment: Option<DefaultExperiment>,
    /// Extra log categories of the model (name, description), declared in addition to the
    /// glue's own categories.
    pub log_categories: Vec<(String, String)>,
    /// Shortest communication step (s) `fmi2DoStep` accepts; a shorter one returns
    /// `fmi2Discard` before the model is called (0 = no limit).
    pub min_step_size: f64,
    /// Longest communication step (s) `fmi2DoStep` accepts; a longer one returns
    /// `fmi2Discard` before the model is called (infinity = no limit).
    pub max_step_size: f64,
}

/// `DefaultExperiment` attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: f64,
    /// `stopTime`.
    pub stop_time: f64,
    /// `stepSize` (communication step suggested to masters).
    pub step_size: f64,
}

impl ModelInfo {
    /// A description with the given name and identifier and neutral defaults.
    pub fn new(model_name: &str, model_identifier: &str) -> Self {
        ModelInfo {
            model_name: model_name.to_owned(),
            model_identifier: model_identifier.to_owned(),
            description: String::new(),
            author: String::new(),
            version: "0.1.0".to_owned(),
            license: String::new(),
            max_input_derivative_order: 0,
            max_output_derivative_order: 0,
            default_experiment: None,
            log_categories: Vec::new(),
            min_step_size: 0.0,
            max_step_size: f64::INFINITY,
        }
    }
}

/// What the model gets at instantiation (and again at `fmi2Reset`).
#[derive(Clone, Debug)]
pub struct InstanceInfo {
    /// `instanceName` as given by the master.
    pub instance_name: String,
    /// The decoded resource directory (`fmuResourceLocation`), if one was given and decodable.
    pub resource_dir: Option<PathBuf>,
}

/// Per-call context: logging and termination requests. Every log message raises the status
/// of the current call to at least the message's status (status escalation).
pub struct Context<'a> {
    logger: &'a Logger,
    status: Status,
    resource_dir: Option<&'a Path>,
    terminate_requested: bool,
}

impl<'a> Context<'a> {
    /// A context logging through `logger` (for the glue of an FMI version).
    pub fn new(logger: &'a Logger, resource_dir: Option<&'a Path>) -> Self {
        Context {
            logger,
            status: Status::Ok,
            resource_dir,
            terminate_requested: false,
        }
    }

    /// Logs a message under a category (filtered as the master configured it). A status
    /// above `Ok` escalates the call's return status.
    pub fn log(&mut self, status: Status, category: &str, message: &str) {
        self.status = self.status.escalate(status);
        self.logger.log_named(status, category, message);
    }

    /// Logs a warning (`logStatusWarning`) and makes the call return at least `fmi2Warning`.
    pub fn warn(&mut self, message: &str) {
        self.status = self.status.escalate(Status::Warning);
        self.logger
            .log(Status::Warning, LogCategory::StatusWarning, message);
    }

    /// Logs an informational message under `logEvents` (status OK).
    pub fn event(&mut self, message: &str) {
        self.logger.log(Status::Ok, LogCategory::Events, message);
    }

    /// The resource directory of the FMU, if known.
    pub fn resource_dir(&self) -> Option<&Path> {
        self.resource_dir
    }

    /// From `do_step`: ask the master to stop. The step returns `fmi2Discard` (unless it
    /// already failed) and `fmi2GetBooleanStatus(fmi2Terminated)` reports true.
    pub fn request_terminate(&mut self) {
        self.terminate_requested = true;
    }

    /// The call's status so far (the most severe status logged through this context).
    pub fn status(&self) -> Status {
        self.status
    }

    /// Whether the model asked to terminate ([`Context::request_terminate`]).
    pub fn terminate_requested(&self) -> bool {
        self.terminate_requested
    }
}

/// A model exported through FMI 2.0 Co-Simulation.
///
/// The glue owns the state machine, argument checks (value references, base types, causality /
/// variability rules, min/max, NaN/inf), logging, status escalation and FMU-state handling; the
/// model only sees calls that are legal in the current state, with value references that exist
/// in its table, of the right type, and with values inside the declared [min, max].
///
/// `Clone` is the FMU-state snapshot (`fmi2GetFMUstate`); it must capture everything that
/// influences later outputs.
pub trait Model: Clone + 'static {
    /// Static model information.
    fn info() -> ModelInfo;

    /// The variable table. Must be deterministic: it is the source of `modelDescription.xml`
    /// and of the GUID.
    fn variables() -> Vec<Variable>;

    /// A new instance with all variables at their start values (`fmi2Instantiate`, and again
    /// on `fmi2Reset`).
    fn instantiate(info: &InstanceInfo, ctx: &mut Context) -> ModelResult<Self>;

    /// `fmi2SetupExperiment` (optional). `stop_time` and `tolerance` are `None` when undefined.
    fn setup_experiment(
        &mut self,
        _start_time: f64,
        _stop_time: Option<f64>,
        _tolerance: Option<f64>,
        _ctx: &mut Context,
    ) -> ModelResult {
        Ok(())
    }

    /// `fmi2EnterInitializationMode` (optional).
    fn enter_initialization_mode(&mut self, _ctx: &mut Context) -> ModelResult {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: validate parameters and compute the initial state.
    fn exit_initialization_mode(&mut self, ctx: &mut Context) -> ModelResult;

    /// Advance from `t` to `t + h` (`fmi2DoStep`; `h > 0`, finite). On `Err(Discard)` the model
    /// must be left as it was at `t`.
    fn do_step(&mut self, t: f64, h: f64, ctx: &mut Context) -> ModelResult;

    /// `fmi2Terminate` (optional).
    fn terminate(&mut self, _ctx: &mut Context) -> ModelResult {
        Ok(())
    }

    /// Reads a Real variable.
    fn get_real(&mut self, vr: u32) -> ModelResult<f64>;

    /// True for a Real output that is documented as not computed in this configuration and
    /// reads as NaN (for example a quantity the master switched off). After every
    /// successful `fmi2DoStep` the glue reads all Real outputs; any other non-finite value
    /// moves the instance into the error state with a logged reason, so a non-finite output
    /// is never returned with `fmi2OK`.
    fn output_not_computed(&self, _vr: u32) -> bool {
        false
    }

    /// True when the model checks its outputs after each step itself (returning
    /// `Discard`/`Error` when one would not be finite), so that the glue need not read every
    /// output after every step (outputs computed only on demand would then all be computed).
    /// `fmi2GetReal` still refuses a non-finite output value with fmi2Error.
    fn outputs_checked_by_model(&self) -> bool {
        false
    }
    /// Writes a Real variable (already checked: settable now, finite, within [min, max]).
    fn set_real(&mut self, vr: u32, value: f64, ctx: &mut Context) -> ModelResult;

    /// Reads an Integer variable.
    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        Err(ModelError::error(format!(
            "no Integer variable with vr {vr}"
        )))
    }
    /// Writes an Integer variable.
    fn set_integer(&mut self, vr: u32, _value: i32, _ctx: &mut Context) -> ModelResult {
        Err(ModelError::error(format!(
            "no Integer variable with vr {vr}"
        )))
    }
    /// Reads a Boolean variable.
    fn get_boolean(&mut self, vr: u32) -> ModelResult<bool> {
        Err(ModelError::error(format!(
            "no Boolean variable with vr {vr}"
        )))
    }
    /// Writes a Boolean variable.
    fn set_boolean(&mut self, vr: u32, _value: bool, _ctx: &mut Context) -> ModelResult {
        Err(ModelError::error(format!(
            "no Boolean variable with vr {vr}"
        )))
    }
    /// Reads a String variable.
    fn get_string(&mut self, vr: u32) -> ModelResult<String> {
        Err(ModelError::error(format!(
            "no String variable with vr {vr}"
        )))
    }
    /// Writes a String variable.
    fn set_string(&mut self, vr: u32, _value: &str, _ctx: &mut Context) -> ModelResult {
        Err(ModelError::error(format!(
            "no String variable with vr {vr}"
        )))
    }

    /// `fmi2SetRealInputDerivatives` for one input (`1 <= order <=
    /// max_input_derivative_order`, value finite). The derivatives apply to the next
    /// `do_step`; document how they are anchored and when they are cleared.
    fn set_real_input_derivative(
        &mut self,
        vr: u32,
        _order: u32,
        _value: f64,
        _ctx: &mut Context,
    ) -> ModelResult {
        Err(ModelError::error(format!(
            "input derivatives are not supported (vr {vr})"
        )))
    }

    /// `fmi2GetRealOutputDerivatives` for one output (`1 <= order <=
    /// max_output_derivative_order`).
    fn get_real_output_derivative(&mut self, vr: u32, _order: u32) -> ModelResult<f64> {
        Err(ModelError::error(format!(
            "output derivatives are not supported (vr {vr})"
        )))
    }

    /// Writes the model's state (everything `Clone` captures that matters) as bytes. Use a
    /// fixed, explicit layout (e.g. [`crate::state::ByteWriter`]), never a memory copy.
    fn serialize_state(&self, out: &mut Vec<u8>);

    /// Restores what [`Model::serialize_state`] wrote into `self` (a clone of the instance's
    /// current model). Reject anything malformed with `ModelError::Error`; `self` may be left
    /// modified on error (the glue discards it).
    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult;
}

//! The instance behind an `fmi2Component`, its state machine, and saved FMU states.

use std::ffi::CString;

use crate::log::{LogCategory, Logger};
use crate::model::{InstanceInfo, Model};
use crate::types::Status;
use crate::variables::{SetPhase, VarTable};

/// Marker stored at the start of every live instance (cleared on free).
pub(crate) const INSTANCE_MAGIC: u64 = 0x4649_4d32_494e_5354; // "FIM2INST"
/// Marker stored at the start of every live FMU state (cleared on free).
pub(crate) const STATE_MAGIC: u64 = 0x4649_4d32_5354_4154; // "FIM2STAT"

/// The states of the FMI 2.0 Co-Simulation state machine (the "start and end" state is the
/// absence of an instance).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// After `fmi2Instantiate` / `fmi2Reset`.
    Instantiated = 1,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 2,
    /// Between steps (after `fmi2ExitInitializationMode` or a successful `fmi2DoStep`).
    StepComplete = 3,
    /// During an asynchronous step (never entered: steps are synchronous).
    StepInProgress = 4,
    /// After `fmi2DoStep` returned `fmi2Discard`.
    StepFailed = 5,
    /// After `fmi2CancelStep` (never entered).
    StepCanceled = 6,
    /// After `fmi2Terminate`.
    Terminated = 7,
    /// After a call returned `fmi2Error`.
    Error = 8,
    /// After a call returned `fmi2Fatal`.
    Fatal = 9,
}

impl Phase {
    /// The bit of this phase in a mask.
    pub const fn bit(self) -> u16 {
        1 << (self as u8)
    }
    /// Decodes a phase code (used by state deserialization).
    pub fn from_u8(v: u8) -> Option<Phase> {
        Some(match v {
            1 => Phase::Instantiated,
            2 => Phase::InitializationMode,
            3 => Phase::StepComplete,
            4 => Phase::StepInProgress,
            5 => Phase::StepFailed,
            6 => Phase::StepCanceled,
            7 => Phase::Terminated,
            8 => Phase::Error,
            9 => Phase::Fatal,
            _ => return None,
        })
    }
    /// Human-readable name as in the standard's state diagram.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepInProgress => "stepInProgress",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
        }
    }
    /// The rule set for `fmi2SetXXX` in this phase, if setting is allowed at all.
    pub fn set_phase(self) -> Option<SetPhase> {
        match self {
            Phase::Instantiated => Some(SetPhase::Instantiated),
            Phase::InitializationMode => Some(SetPhase::InitializationMode),
            Phase::StepComplete => Some(SetPhase::StepComplete),
            _ => None,
        }
    }
}

/// Allowed-state masks per function (FMI 2.0 Co-Simulation, section 4.2.4).
pub mod masks {
    use super::Phase::*;

    const I: u16 = Instantiated.bit();
    const N: u16 = InitializationMode.bit();
    const C: u16 = StepComplete.bit();
    const P: u16 = StepInProgress.bit();
    const F: u16 = StepFailed.bit();
    const X: u16 = StepCanceled.bit();
    const T: u16 = Terminated.bit();
    const E: u16 = Error.bit();

    /// `fmi2SetDebugLogging`.
    pub const SET_DEBUG_LOGGING: u16 = I | N | C | P | F | X | T | E;
    /// `fmi2SetupExperiment`.
    pub const SETUP_EXPERIMENT: u16 = I;
    /// `fmi2EnterInitializationMode`.
    pub const ENTER_INITIALIZATION_MODE: u16 = I;
    /// `fmi2ExitInitializationMode`.
    pub const EXIT_INITIALIZATION_MODE: u16 = N;
    /// `fmi2Terminate`.
    pub const TERMINATE: u16 = C | F;
    /// `fmi2Reset`.
    pub const RESET: u16 = I | N | C | F | X | T | E;
    /// `fmi2GetReal/Integer/Boolean/String`.
    pub const GET: u16 = N | C | F | X | T | E;
    /// `fmi2SetReal/Integer/Boolean/String` (per-variable rules apply on top).
    pub const SET: u16 = I | N | C;
    /// `fmi2Get/Set/FreeFMUstate`, `fmi2SerializedFMUstateSize`, `fmi2(De)SerializeFMUstate`.
    pub const FMU_STATE: u16 = I | N | C | F | X | T | E;
    /// `fmi2GetDirectionalDerivative`.
    pub const GET_DIRECTIONAL_DERIVATIVE: u16 = N | C | F | X | T | E;
    /// `fmi2SetRealInputDerivatives`.
    pub const SET_REAL_INPUT_DERIVATIVES: u16 = I | N | C;
    /// `fmi2GetRealOutputDerivatives`.
    pub const GET_REAL_OUTPUT_DERIVATIVES: u16 = C | F | X | T | E;
    /// `fmi2DoStep`.
    pub const DO_STEP: u16 = C;
    /// `fmi2CancelStep`.
    pub const CANCEL_STEP: u16 = P;
    /// `fmi2GetStatus` and the typed variants.
    pub const GET_STATUS: u16 = C | P | F | X | T;
}

/// One FMU instance (what `fmi2Component` points to).
#[repr(C)]
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    pub(crate) phase: Phase,
    pub(crate) logger: Logger,
    pub(crate) table: VarTable,
    pub(crate) guid: String,
    pub(crate) info: InstanceInfo,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) terminate_requested: bool,
    pub(crate) model: M,
    /// Keeps the strings returned by `fmi2GetString` alive until the next call of it.
    pub(crate) strings: Vec<CString>,
    /// Cached from [`crate::ModelInfo`].
    pub(crate) max_input_derivative_order: u32,
    /// Cached from [`crate::ModelInfo`].
    pub(crate) max_output_derivative_order: u32,
    /// Cached from [`crate::ModelInfo`].
    pub(crate) min_step_size: f64,
    /// Cached from [`crate::ModelInfo`].
    pub(crate) max_step_size: f64,
}

impl<M: Model> Instance<M> {
    /// Logs an error message prefixed by the function name and returns `Status::Error`.
    pub(crate) fn fail(&self, func: &str, msg: &str) -> Status {
        self.logger.log(
            Status::Error,
            LogCategory::StatusError,
            &format!("{func}: {msg}"),
        );
        Status::Error
    }

    /// Logs an already prefixed error message and returns `Status::Error`.
    pub(crate) fn fail_msg(&self, msg: &str) -> Status {
        self.logger
            .log(Status::Error, LogCategory::StatusError, msg);
        Status::Error
    }
}

/// A saved FMU state (what `fmi2FMUstate` points to).
#[repr(C)]
pub struct Snapshot<M: Model> {
    pub(crate) magic: u64,
    pub(crate) phase: Phase,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) terminate_requested: bool,
    pub(crate) model: M,
    /// Serialized form, computed on first use by `fmi2SerializedFMUstateSize`.
    pub(crate) serialized: Option<Vec<u8>>,
}

impl<M: Model> Snapshot<M> {
    pub(crate) fn of(inst: &Instance<M>) -> Self {
        Snapshot {
            magic: STATE_MAGIC,
            phase: inst.phase,
            time: inst.time,
            start_time: inst.start_time,
            stop_time: inst.stop_time,
            terminate_requested: inst.terminate_requested,
            model: inst.model.clone(),
            serialized: None,
        }
    }
}

//! The instance behind an `fmi3Instance`, the FMI 3.0 Co-Simulation state machine, and saved
//! FMU states.

use std::ffi::CString;

use fmi2_slave::log::{LogCategory, Logger};
use fmi2_slave::variables::{SetPhase, VarTable};
use fmi2_slave::{InstanceInfo, Model, Status};

/// Marker stored at the start of every live instance (cleared on free).
pub(crate) const INSTANCE_MAGIC: u64 = 0x4649_4d33_494e_5354; // "FIM3INST"
/// Marker stored at the start of every live FMU state (cleared on free).
pub(crate) const STATE_MAGIC: u64 = 0x4649_4d33_5354_4154; // "FIM3STAT"

/// The states of the FMI 3.0 Co-Simulation state machine this glue enters (Event Mode,
/// Configuration Mode, Intermediate Update Mode and the clock states are not supported:
/// `hasEventMode="false"`, `providesIntermediateUpdate="false"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// After `fmi3InstantiateCoSimulation` / `fmi3Reset`.
    Instantiated = 1,
    /// Between `fmi3EnterInitializationMode` and `fmi3ExitInitializationMode`.
    InitializationMode = 2,
    /// Between steps (after `fmi3ExitInitializationMode` or a successful `fmi3DoStep`).
    StepMode = 3,
    /// After `fmi3DoStep` returned `fmi3Discard` (the FMU is still at the start of the step).
    StepDiscarded = 4,
    /// After `fmi3Terminate`.
    Terminated = 5,
    /// After a call returned `fmi3Error`.
    Error = 6,
    /// After a call returned `fmi3Fatal`.
    Fatal = 7,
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
            3 => Phase::StepMode,
            4 => Phase::StepDiscarded,
            5 => Phase::Terminated,
            6 => Phase::Error,
            7 => Phase::Fatal,
            _ => return None,
        })
    }
    /// Name as in the standard's state diagram.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "Initialization Mode",
            Phase::StepMode => "Step Mode",
            Phase::StepDiscarded => "Step Discarded",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
            Phase::Fatal => "Fatal",
        }
    }
    /// The variable rules for `fmi3Set*` in this phase, if setting is allowed at all (the
    /// FMI 3.0 rules for Co-Simulation without Event Mode equal the FMI 2.0 ones).
    pub fn set_phase(self) -> Option<SetPhase> {
        match self {
            Phase::Instantiated => Some(SetPhase::Instantiated),
            Phase::InitializationMode => Some(SetPhase::InitializationMode),
            Phase::StepMode => Some(SetPhase::StepComplete),
            _ => None,
        }
    }
}

/// Allowed-state masks per function (FMI 3.0 Co-Simulation without Event Mode).
pub mod masks {
    use super::Phase::*;

    const I: u16 = Instantiated.bit();
    const N: u16 = InitializationMode.bit();
    const S: u16 = StepMode.bit();
    const D: u16 = StepDiscarded.bit();
    const T: u16 = Terminated.bit();
    const E: u16 = Error.bit();

    /// Every state but Fatal.
    pub const ANY: u16 = I | N | S | D | T | E;
    /// `fmi3SetDebugLogging`.
    pub const SET_DEBUG_LOGGING: u16 = ANY;
    /// `fmi3EnterInitializationMode`.
    pub const ENTER_INITIALIZATION_MODE: u16 = I;
    /// `fmi3ExitInitializationMode`.
    pub const EXIT_INITIALIZATION_MODE: u16 = N;
    /// `fmi3Terminate`.
    pub const TERMINATE: u16 = S | D;
    /// `fmi3Reset`.
    pub const RESET: u16 = ANY;
    /// `fmi3Get*` (in Error for diagnostics only).
    pub const GET: u16 = N | S | D | T | E;
    /// `fmi3Set*` (per-variable rules apply on top).
    pub const SET: u16 = I | N | S;
    /// `fmi3Get/Set/FreeFMUState`, `fmi3SerializedFMUStateSize`, `fmi3(De)serializeFMUState`.
    pub const FMU_STATE: u16 = ANY;
    /// `fmi3GetOutputDerivatives`.
    pub const GET_OUTPUT_DERIVATIVES: u16 = S | D | T | E;
    /// `fmi3DoStep`.
    pub const DO_STEP: u16 = S;
    /// `fmi3EnterStepMode`: only after Event Mode, which is never entered.
    pub const ENTER_STEP_MODE: u16 = 0;
}

/// One FMU instance (what `fmi3Instance` points to).
#[repr(C)]
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    pub(crate) phase: Phase,
    pub(crate) logger: Logger,
    pub(crate) table: VarTable,
    pub(crate) token: String,
    pub(crate) info: InstanceInfo,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) terminate_requested: bool,
    pub(crate) model: M,
    /// Keeps the strings returned by `fmi3GetString` alive until the next call of it.
    pub(crate) strings: Vec<CString>,
    /// Cached from [`fmi2_slave::ModelInfo`].
    pub(crate) max_output_derivative_order: u32,
    /// Cached from [`fmi2_slave::ModelInfo`].
    pub(crate) min_step_size: f64,
    /// Cached from [`fmi2_slave::ModelInfo`].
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

/// A saved FMU state (what `fmi3FMUState` points to).
#[repr(C)]
pub struct Snapshot<M: Model> {
    pub(crate) magic: u64,
    pub(crate) phase: Phase,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) terminate_requested: bool,
    pub(crate) model: M,
    /// Serialized form, computed on first use by `fmi3SerializedFMUStateSize`.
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

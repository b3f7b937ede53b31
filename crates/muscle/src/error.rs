//! Error type of the physics library.

/// Everything that can go wrong in the physics library.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum Error {
    /// A parameter is outside its allowed range; the message names the field and the range.
    #[error("invalid parameter `{field}` = {value}: {allowed}")]
    InvalidParameter {
        /// Name of the offending field, as spelled in the TOML/FMU variable table.
        field: String,
        /// The rejected value, formatted.
        value: String,
        /// The allowed range or rule, in words.
        allowed: String,
    },
    /// A configuration file could not be parsed.
    #[error("cannot parse {what}: {message}")]
    Parse {
        /// What was being parsed (e.g. "preset `rat_plantaris`").
        what: String,
        /// The parser's message.
        message: String,
    },
    /// A curve definition is not a valid composite cubic Bezier curve.
    #[error("invalid curve `{name}`: {message}")]
    InvalidCurve {
        /// Name of the curve.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// The integrator failed (step size underflow, Newton divergence, non-finite state).
    #[error("integration failed at t = {t} s: {message}")]
    Integration {
        /// Simulation time of the failure.
        t: f64,
        /// Diagnosis.
        message: String,
    },
    /// One integration call used up its step budget ([`crate::integrate::Tolerances::max_steps`])
    /// before reaching its end time: the inputs demand more work than a call may take.
    #[error("integration stopped at t = {t:e} s before t = {t_end:e} s: step budget of {steps} steps used up")]
    StepBudget {
        /// Time of the last accepted step.
        t: f64,
        /// Requested end time.
        t_end: f64,
        /// The budget that was used up.
        steps: u64,
    },
    /// An input (excitation, prescribed position) is not finite or out of range.
    #[error("invalid input `{name}` = {value}: {allowed}")]
    InvalidInput {
        /// Input name.
        name: String,
        /// Offending value.
        value: f64,
        /// Allowed range.
        allowed: String,
    },
    /// A simulation did not behave as required (e.g. no steady state, unstable passive cycle).
    #[error("{0}")]
    Simulation(String),
}

/// Result alias of the physics library.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(field: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        Error::InvalidParameter {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

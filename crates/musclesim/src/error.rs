//! The error type of the master and the scenario engine.

use std::path::PathBuf;

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong while importing, coupling or scripting.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The FMU file does not exist.
    #[error("FMU not found: {} (build our FMUs with `cargo xtask dist`)", .0.display())]
    MissingFmu(PathBuf),
    /// The archive is not a valid FMU.
    #[error("{}: not a valid FMU archive: {msg}", path.display())]
    Archive {
        /// The FMU.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// modelDescription.xml could not be parsed or is not a usable FMI 2.0 CS description.
    #[error("{fmu}: modelDescription.xml: {msg}")]
    Description {
        /// FMU name.
        fmu: String,
        /// What is wrong.
        msg: String,
    },
    /// The binary could not be loaded or lacks a function.
    #[error("{fmu}: cannot load the binary {}: {msg}", lib.display())]
    Load {
        /// FMU name.
        fmu: String,
        /// Path of the shared library.
        lib: PathBuf,
        /// The loader's message.
        msg: String,
    },
    /// An FMI call returned Discard, Error or Fatal (or Instantiate returned NULL).
    #[error("{instance}: {call} returned {status}{}", fmt_messages(messages))]
    Status {
        /// Instance name.
        instance: String,
        /// The FMI function (with the time, for doStep).
        call: String,
        /// `fmi2Discard`, `fmi2Error` or `fmi2Fatal`.
        status: String,
        /// What the FMU logged with that call (the last few messages).
        messages: Vec<String>,
    },
    /// A variable name that the FMU does not have (with a suggestion).
    #[error("no {kind} named '{name}' in {fmu}{}", suggestion.as_ref().map(|s| format!("; did you mean '{s}'?")).unwrap_or_default())]
    UnknownVariable {
        /// What was looked for: "variable", "input", "output", "parameter".
        kind: String,
        /// The name given.
        name: String,
        /// The FMU (file name).
        fmu: String,
        /// Closest existing name of the right kind.
        suggestion: Option<String>,
    },
    /// A variable exists but cannot be used that way (type, causality, variability).
    #[error("{0}")]
    Variable(String),
    /// An invalid system, signal or option.
    #[error("{0}")]
    Config(String),
    /// A batch pass stopped at a stage whose tasks are not all stored (or after its one task).
    #[error("the script stopped at a batch stage (its tasks run as separate jobs)")]
    Stopped,
    /// A scenario script failed (parse or runtime error) at a position.
    #[error("{file}:{line}:{column}: {msg}")]
    Script {
        /// Script file.
        file: String,
        /// 1-based line (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// The message.
        msg: String,
    },
    /// Writing a CSV file failed.
    #[error("CSV: {0}")]
    Csv(#[from] csv::Error),
    /// Drawing a plot failed.
    #[error("plot {}: {msg}", path.display())]
    Plot {
        /// Output file.
        path: PathBuf,
        /// The backend's message.
        msg: String,
    },
}

fn fmt_messages(m: &[String]) -> String {
    if m.is_empty() {
        String::new()
    } else {
        format!(": {}", m.join(" | "))
    }
}

impl Error {
    /// Shorthand for an I/O error on a path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

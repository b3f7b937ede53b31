//! Error type of the statistics crate.

/// Everything that can go wrong while reading the data, building a design or fitting a model.
#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    /// A data file could not be read.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The path that was opened.
        path: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A line of a CSV file is malformed.
    #[error("CSV line {line}: {message}")]
    Parse {
        /// 1-based line number in the file.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// The data do not support the requested model or transformation.
    #[error("invalid data: {0}")]
    InvalidData(String),
    /// The fixed-effects normal equations are singular (rank-deficient design).
    #[error("singular fixed-effects system: {0}")]
    Singular(String),
    /// The profile likelihood could not be maximised.
    #[error("profile likelihood maximisation failed: {0}")]
    Optimization(String),
    /// A factor, level or coefficient name is not part of the model.
    #[error("unknown term `{0}`")]
    UnknownTerm(String),
}

/// Result alias of the statistics crate.
pub type Result<T> = std::result::Result<T, StatsError>;

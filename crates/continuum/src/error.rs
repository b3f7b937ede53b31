//! Error type of the continuum model.

use thiserror::Error;

/// Everything that can go wrong while building or solving the continuum model.
#[derive(Debug, Error)]
pub enum Error {
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    Param {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// The deformation inverted an element (J <= 0 at a quadrature point).
    #[error("non-positive volume ratio J = {j:.3e} in element {element}")]
    Inverted {
        /// Element index.
        element: usize,
        /// The offending (dilatation or deformation) Jacobian.
        j: f64,
    },
    /// Newton-Raphson did not converge.
    #[error("Newton did not converge at t = {t:.6} s after {iterations} iterations (residual {residual:.3e})")]
    NoConvergence {
        /// Simulated time of the failing step.
        t: f64,
        /// Iterations spent.
        iterations: usize,
        /// Last residual norm.
        residual: f64,
    },
    /// The sparse factorisation failed.
    #[error("sparse factorisation failed: {0}")]
    Solver(String),
    /// Writing output failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// An error from the 1D muscle library (curves).
    #[error(transparent)]
    Muscle(#[from] muscle::Error),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

//! `musclesim`: an FMI 2.0 Co-Simulation master with a Rhai scenario engine.
//!
//! - [`fmu`]: import (unpack, `modelDescription.xml`, binary, call sequence, status handling).
//! - [`signal`]: built-in sources (square wave, sinusoid, constant, CSV table).
//! - [`system`]: a system of FMU instances and sources, coupled by Jacobi, Gauss-Seidel or an
//!   iterative (strongly coupled) scheme.
//! - [`cycles`]: steady-state cycles, work loops, `W*`, `P*`, `E*`, efficiency.
//! - [`optimize`]: Brent's bounded 1-D minimiser and differential evolution.
//! - [`script`]: the sandboxed Rhai API the scenarios are written in.
//! - [`batch`]: sweeps as batches of tasks with stable ids: a results store, Slurm job arrays.
//! - [`dist`]: the packaged FMUs the main job needs, and whether they are up to date.
//! - [`thesis`]: what the master knows of the thesis (its reported values and verdict rules
//!   from `data/thesis.toml`, the muscle + oscillator loop, the Chapter 4 statistics), kept
//!   apart from the generic master and registered into the scenario engine.
#![warn(missing_docs)]

pub mod batch;
pub mod error;
pub mod fmu;
pub mod suggest;

pub use error::{Error, Result};
pub mod cycles;
pub mod dist;
pub mod optimize;
pub mod script;
pub mod signal;
pub mod system;
pub mod thesis;

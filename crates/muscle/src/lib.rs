//! # `muscle`: the 1D mass-enhanced muscle models of the thesis
//!
//! Plain Rust, no FFI and no I/O beyond parsing TOML strings. Every equation and every
//! decision follows `MODEL_SPEC.md` (see `docs/model.md` for the implemented model).
//!
//! Conventions (spec, "Conventions used everywhere"): SI units, tension-positive force,
//! velocity `v = dl/dt` negative when shortening, power delivered to the load `P = -F v`,
//! net work per cycle `W = \int -F dl`; `^` marks normalised quantities
//! (`l^ = l/l0`, `F^ = F/F0`, `v^ = v/(l0 edot0)`), `*` mass-specific ones (divided by the
//! muscle mass `m_m`).

// Index loops mirror the equations (x_j, v_j, stage i) in the numerical kernels.
#![allow(clippy::needless_range_loop)]

pub mod activation;
pub mod analysis;
pub mod banded;
pub mod chain;
pub mod curves;
pub mod error;
pub mod excitation;
pub mod integrate;
pub mod metabolics;
pub mod params;
pub mod segment;
pub mod simulation;
pub mod snapshot;

pub use error::{Error, Result};

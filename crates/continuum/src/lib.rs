//! # `continuum`: the 3D dynamic continuum muscle model of Chapter 5
//!
//! Physics only (no FFI, no file I/O except the VTU writer). A structured hexahedral mesh of
//! the Chapter 5 geometry ([`mesh`]), the constitutive laws of spec section 10
//! ([`material`]), a statically condensed three-field u-p-J finite element in the manner of
//! deal.II step-44 ([`fem`]), implicit dynamics with Newton-Raphson and energy bookkeeping
//! ([`sim`]), cycle analysis ([`analysis`]) and VTU output ([`vtu`]). See `docs/continuum.md`.

// Index loops mirror the tensor equations.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod error;
pub mod fem;
pub mod material;
pub mod mesh;
pub mod sim;
pub mod vtu;

pub use error::{Error, Result};

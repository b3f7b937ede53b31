//! # `musclestats`: the Chapter 4 statistics of the thesis
//!
//! A repeated-measures linear mixed model with one random intercept per subject, fitted by
//! maximum likelihood through the exact one-dimensional profile likelihood in the variance
//! ratio ([`lmm`]); Wald chi-square main-effect tests, Wald z pairwise comparisons with
//! Holm's adjustment and likelihood-ratio tests ([`inference`]); and the analyses of the
//! thesis's section 4.2.4 on the in situ work-loop data of Table 4.2 ([`chapter4`], data in
//! `data/insitu_work_loops.csv`). See `docs/statistics.md` for the equations and results.
//!
//! ```
//! use musclestats::{chapter4, data};
//! let records = data::load_csv(&data::default_data_path())?;
//! let report = chapter4::analyse(&records)?;
//! let active = report.model("active_absolute")?;
//! assert!((active.loglik - 264.0256).abs() < 1e-3);
//! # Ok::<(), musclestats::StatsError>(())
//! ```

pub mod chapter4;
pub mod data;
pub mod design;
pub mod dist;
pub mod error;
pub mod harmonic;
pub mod inference;
pub mod lmm;
pub mod optimize;

pub use error::{Result, StatsError};

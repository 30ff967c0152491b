//! attitude-campaign: Monte Carlo campaigns over the attitude model core.
//!
//! A campaign ([`Campaign`], read from TOML: see [`spec`]) flies a scenario many
//! times, each run with its own dispersions of plant and controller variables
//! ([`dispersion`]), optionally closing the loop by variable names with a controller
//! of the catalog or an FMU ([`controller`], [`fmi`]) or with an external controller
//! process stepping the plant through a plant service of the run's own
//! ([`process`]); it records what each plant
//! actually ran with, computes metrics and checks requirements ([`metric`]), and
//! writes runs.parquet, summary.json and figures ([`outputs`]).
//!
//! Run k draws from the counter-based stream (seed, k) ([`random`]), so any run
//! reproduces alone and the outputs are the same bytes on any number of threads
//! ([`engine::run_local`]) or workers ([`engine::run_chunk`], which a Dask worker
//! calls through the Python package).

#![warn(missing_docs)]

pub mod controller;
pub mod dispersion;
pub mod distribution;
pub mod engine;
pub mod figures;
pub mod fmi;
pub mod interrupt;
pub mod journal;
mod lock_file;
pub mod metric;
pub mod observe;
pub mod out_dir;
pub mod outputs;
pub mod parquet_out;
pub mod plan;
pub mod process;
pub mod random;
pub mod record;
pub mod rerun;
pub mod run;
pub mod signal;
pub mod spec;
pub mod stats;
pub mod summary;

pub use spec::{Campaign, SpecError};

//! The stepping engine: a model, its state and an integrator, advanced exactly to
//! t + h with inputs held over the step.
//!
//! Every adapter (FMU, plant server, command line) drives models through the
//! object-safe [`Plant`] trait, implemented once by [`Simulator`] for every [`Model`];
//! the FMU's partial derivatives and the modal analysis read its subtrait
//! [`Linearize`]. A step allocates nothing, is deterministic, and leaves the plant
//! exactly as it was when it fails, whether by bad arguments, a non-finite result or a
//! panicking model.
//!
//! One file per concept: the two traits (`plant.rs`), the errors (`error.rs`), the
//! argument checks (`checks.rs`), the guarded calls into model code (`guarded.rs`),
//! what the caches still hold (`freshness.rs`), the stepping engine (`engine.rs`), the
//! outputs (`outputs.rs`), the advance taken in slices (`sliced.rs`), the
//! linearisation (`linearization.rs`) and the snapshot with its checks (`snapshot.rs`).
//!
//! [`Model`]: crate::model::Model

mod checks;
mod engine;
mod error;
mod freshness;
mod guarded;
mod linearization;
mod outputs;
mod plant;
mod sliced;
mod snapshot;

pub use engine::Simulator;
pub use error::{InvalidState, MethodError, PlantError};
pub use guarded::panic_message;
pub use plant::{Advance, Linearize, Plant};
pub use snapshot::{PlantSnapshot, SnapshotError};

/// Default relative tolerance when a caller gives none.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

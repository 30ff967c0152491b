//! Why a scenario cannot be read or run.

/// Why a scenario cannot be read or run.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not valid TOML of the scenario format.
    #[error("the scenario is not valid: {0}")]
    Format(String),
    /// A value is out of its range or names something that does not exist.
    #[error("{0}")]
    Invalid(String),
    /// The plant refused a setting or a step.
    #[error("{0}")]
    Plant(#[from] crate::simulator::PlantError),
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

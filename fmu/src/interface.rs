//! The two interface types an instance is created for, from one model description.

/// Co-Simulation (our integrator steps) or Model Exchange (the importer's solver
/// integrates our continuous states).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Interface {
    /// The importer's solver integrates; the FMU evaluates derivatives and outputs.
    ModelExchange,
    /// The FMU integrates exactly to each communication point.
    CoSimulation,
}

impl Interface {
    /// One bit per interface, for the legality tables' "available in" column.
    pub const fn bit(self) -> u32 {
        match self {
            Interface::ModelExchange => 1,
            Interface::CoSimulation => 2,
        }
    }
}

/// Available in Model Exchange only.
pub const ME: u32 = Interface::ModelExchange.bit();
/// Available in Co-Simulation only.
pub const CS: u32 = Interface::CoSimulation.bit();
/// Available in both.
pub const BOTH: u32 = ME | CS;

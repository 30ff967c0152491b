//! The model catalog. Adding a model means one file here (its declaration and its
//! physics) and one line in [`CATALOG`]; the adapters and the conformance tests find
//! it through this list. Each model's module also holds what `declare_model!`
//! wrote for it: `DESCRIPTION`, `Parameters`, `State` and the index modules
//! (`rigid_spacecraft::state::omega_x` ...).

pub mod aircraft_lateral;
pub mod aircraft_longitudinal;
pub mod dual_spin_spacecraft;
pub mod gravity_gradient_spacecraft;
pub mod inertia_coupled_aircraft;
pub mod launch_vehicle_tvc;
pub mod reaction_wheel_spacecraft;
pub mod rigid_spacecraft;
pub mod shared;
pub mod vscmg_spacecraft;

pub use aircraft_lateral::{AircraftLateral, AircraftLateralData};
pub use aircraft_longitudinal::{AircraftLongitudinal, AircraftLongitudinalData};
pub use dual_spin_spacecraft::{DualSpinSpacecraft, DualSpinSpacecraftData};
pub use gravity_gradient_spacecraft::{GravityGradientData, GravityGradientSpacecraft};
pub use inertia_coupled_aircraft::{InertiaCoupledAircraft, InertiaCoupledAircraftData};
pub use launch_vehicle_tvc::{LaunchVehicleTvc, LaunchVehicleTvcData};
pub use reaction_wheel_spacecraft::{ReactionWheelData, ReactionWheelSpacecraft};
pub use rigid_spacecraft::{RigidSpacecraft, RigidSpacecraftData};
pub use vscmg_spacecraft::{VscmgSpacecraft, VscmgSpacecraftData};

use crate::model::{Model, ModelDescription};
use crate::simulator::{Linearize, PlantError, Simulator};

/// One entry of the catalog: a description and a way to build a plant of it.
#[derive(Clone, Copy)]
pub struct CatalogEntry {
    /// The model's static description.
    pub description: &'static ModelDescription,
    /// Builds a plant at the model's defaults.
    pub create: fn() -> Result<Box<dyn Linearize>, PlantError>,
}

impl std::fmt::Debug for CatalogEntry {
    /// A catalog entry shows as its model's name (the function pointer says nothing).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.description.name)
    }
}

/// Builds a plant of `M` at its defaults (a catalog entry's `create`).
pub fn create<M: Model + Default>() -> Result<Box<dyn Linearize>, PlantError> {
    Ok(Box::new(Simulator::new(M::default())?))
}

/// The catalog entry of `M` (used by the model and controller catalogs).
pub const fn entry<M: Model + Default>() -> CatalogEntry {
    CatalogEntry {
        description: M::DESCRIPTION,
        create: create::<M>,
    }
}

/// Every model, in a fixed order.
pub static CATALOG: &[CatalogEntry] = &[
    entry::<RigidSpacecraft>(),
    entry::<VscmgSpacecraft>(),
    entry::<ReactionWheelSpacecraft>(),
    entry::<DualSpinSpacecraft>(),
    entry::<GravityGradientSpacecraft>(),
    entry::<AircraftLongitudinal>(),
    entry::<AircraftLateral>(),
    entry::<LaunchVehicleTvc>(),
    entry::<InertiaCoupledAircraft>(),
];

/// The catalog entry of the model called `name`.
pub fn find(name: &str) -> Option<CatalogEntry> {
    CATALOG.iter().find(|e| e.description.name == name).copied()
}

/// A plant of the model called `name` at its defaults.
pub fn create_plant(name: &str) -> Option<Result<Box<dyn Linearize>, PlantError>> {
    find(name).map(|e| (e.create)())
}

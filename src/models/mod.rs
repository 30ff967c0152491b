//! The model catalog. Adding a model means one file here (its declaration and its
//! physics) and one line in [`CATALOG`]; the adapters and the conformance tests find
//! it through this list. Each model's module also holds what `declare_model!`
//! wrote for it: `DESCRIPTION`, `Parameters`, `State` and the index modules
//! (`rigid_spacecraft::state::omega_x` ...).

pub mod rigid_spacecraft;
pub mod shared;

pub use rigid_spacecraft::{RigidSpacecraft, RigidSpacecraftData};

use crate::model::{Model, ModelDescription};
use crate::simulator::{Plant, PlantError, Simulator};

/// One entry of the catalog: a description and a way to build a plant of it.
#[derive(Clone, Copy)]
pub struct CatalogEntry {
    /// The model's static description.
    pub description: &'static ModelDescription,
    /// Builds a plant at the model's defaults.
    pub create: fn() -> Result<Box<dyn Plant>, PlantError>,
}

impl std::fmt::Debug for CatalogEntry {
    /// A catalog entry shows as its model's name (the function pointer says nothing).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.description.name)
    }
}

fn create<M: Model + Default>() -> Result<Box<dyn Plant>, PlantError> {
    Ok(Box::new(Simulator::new(M::default())?))
}

const fn entry<M: Model + Default>() -> CatalogEntry {
    CatalogEntry { description: M::DESCRIPTION, create: create::<M> }
}

/// Every model, in a fixed order.
pub static CATALOG: &[CatalogEntry] = &[entry::<RigidSpacecraft>()];

/// The catalog entry of the model called `name`.
pub fn find(name: &str) -> Option<CatalogEntry> {
    CATALOG.iter().find(|e| e.description.name == name).copied()
}

/// A plant of the model called `name` at its defaults.
pub fn create_plant(name: &str) -> Option<Result<Box<dyn Plant>, PlantError>> {
    find(name).map(|e| (e.create)())
}

//! What this binary serves: every plant of `attitude::models::CATALOG`, then every
//! controller of `attitude::controllers::CATALOG`, in that fixed order. The FMU
//! layer knows them only through this list.

use attitude::models::CatalogEntry;

use crate::guid::guid;

/// Every model served, plants first.
pub fn entries() -> impl Iterator<Item = &'static CatalogEntry> {
    attitude::models::CATALOG.iter().chain(attitude::controllers::CATALOG)
}

/// The model with index `i` in [`entries`].
pub fn get(i: usize) -> Option<&'static CatalogEntry> {
    entries().nth(i)
}

/// How many models are served.
pub fn count() -> usize {
    entries().count()
}

/// The model whose GUID (FMI 2.0) or instantiation token (FMI 3.0) is `token`.
pub fn find_by_token(token: &str) -> Option<&'static CatalogEntry> {
    entries().find(|e| guid(e.description) == token)
}

/// What a refused token was compared with, short enough for one sentence however
/// many models there are: the names (each model's GUID is in its XML).
pub fn known_tokens() -> String {
    format!(
        "the GUID of one of {} (each in its modelDescription.xml)",
        entries().map(|e| e.description.name).collect::<Vec<_>>().join(", ")
    )
}

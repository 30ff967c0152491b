//! A small FMI importer: an FMU's archive extracted, its modelDescription.xml read,
//! its binary loaded, and co-simulation instances of FMI 2.0 or 3.0 created, set,
//! got and stepped ([`FmuUnit`], [`FmuController`]).
//!
//! Only what a campaign's controller needs: co-simulation, Real/Integer/Boolean
//! variables, no FMU states, no events. An FMU from any tool may be given; the
//! project's own (`attitude fmu`) are what the tests load.

mod api;
mod controller;
mod description;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

pub use api::FmuInstance;
use api::Functions;
pub use controller::FmuController;
pub use description::{FmiVersion, FmuDescription, FmuVariable, ValueType};

/// Why an FMU cannot be loaded or driven.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FmuError {
    /// The archive cannot be read or extracted.
    #[error("the FMU's archive: {0}")]
    Archive(String),
    /// modelDescription.xml is missing or malformed.
    #[error("the FMU's modelDescription.xml: {0}")]
    Description(String),
    /// The FMU uses what this importer does not support.
    #[error("this importer does not support {0}")]
    Unsupported(String),
    /// The binary is missing or lacks a function.
    #[error("the FMU's binary: {0}")]
    Binary(String),
    /// A call into the FMU failed.
    #[error("the FMU: {0}")]
    Call(String),
}

/// The folders of `binaries/` this machine's binary may be in, per standard.
fn platforms(version: FmiVersion) -> &'static [&'static str] {
    match (version, std::env::consts::ARCH) {
        (FmiVersion::Fmi2, "x86_64") => &["linux64"],
        (FmiVersion::Fmi2, "x86") => &["linux32"],
        (FmiVersion::Fmi3, "x86_64") => &["x86_64-linux"],
        (FmiVersion::Fmi3, "aarch64") => &["aarch64-linux"],
        (FmiVersion::Fmi2, "aarch64") => &["aarch64-linux", "linux64"],
        _ => &[],
    }
}

/// An extracted FMU with its binary loaded; instances are created from it, on any
/// thread. The extracted folder is removed when it is dropped.
pub struct FmuUnit {
    /// What the model description says.
    pub description: FmuDescription,
    functions: Functions,
    _library: libloading::Library,
    dir: PathBuf,
}

impl std::fmt::Debug for FmuUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FmuUnit({})", self.description.model_name)
    }
}

/// A folder of its own under the system's temporary directory.
fn extraction_dir() -> PathBuf {
    static COUNT: AtomicU64 = AtomicU64::new(0);
    std::env::temp_dir().join(format!(
        "attitude-campaign-fmu-{}-{}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ))
}

/// Extracts the archive at `path` into `dir`, refusing entries that would leave it.
fn extract(path: &Path, dir: &Path) -> Result<(), FmuError> {
    let file =
        std::fs::File::open(path).map_err(|e| FmuError::Archive(format!("cannot open {}: {e}", path.display())))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| FmuError::Archive(format!("{}: {e}", path.display())))?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| FmuError::Archive(e.to_string()))?;
        let Some(relative) = entry.enclosed_name() else {
            return Err(FmuError::Archive(format!(
                "the entry {} leaves the archive's folder",
                entry.name_raw().escape_ascii()
            )));
        };
        let target = dir.join(relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(|e| FmuError::Archive(e.to_string()))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(|e| FmuError::Archive(e.to_string()))?;
        }
        let mut bytes = Vec::new();
        entry
            .read_to_end(&mut bytes)
            .map_err(|e| FmuError::Archive(e.to_string()))?;
        std::fs::write(&target, bytes).map_err(|e| FmuError::Archive(e.to_string()))?;
    }
    Ok(())
}

impl FmuUnit {
    /// Extracts the FMU at `path`, reads its description and loads its binary.
    pub fn open(path: &Path) -> Result<FmuUnit, FmuError> {
        let dir = extraction_dir();
        let unit = FmuUnit::open_into(path, &dir);
        if unit.is_err() {
            let _ = std::fs::remove_dir_all(&dir);
        }
        unit
    }

    fn open_into(path: &Path, dir: &Path) -> Result<FmuUnit, FmuError> {
        extract(path, dir)?;
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml"))
            .map_err(|e| FmuError::Description(format!("cannot read it: {e}")))?;
        let description = FmuDescription::parse(&xml)?;
        let binary = platforms(description.version)
            .iter()
            .map(|p| {
                dir.join("binaries")
                    .join(p)
                    .join(format!("{}.so", description.model_identifier))
            })
            .find(|p| p.exists())
            .ok_or_else(|| {
                FmuError::Binary(format!(
                    "it has no {}.so for this machine under binaries/ ({})",
                    description.model_identifier,
                    platforms(description.version).join(" or ")
                ))
            })?;
        // SAFETY: loading an FMU's binary runs its initialisers, as every importer does.
        let library = unsafe { libloading::Library::new(&binary) }
            .map_err(|e| FmuError::Binary(format!("cannot load {}: {e}", binary.display())))?;
        let functions = Functions::load(&library, description.version)?;
        Ok(FmuUnit {
            description,
            functions,
            _library: library,
            dir: dir.to_path_buf(),
        })
    }

    /// A new co-simulation instance called `name`.
    pub fn instantiate(&self, name: &str) -> Result<FmuInstance, FmuError> {
        FmuInstance::instantiate(
            self.functions,
            &self.description.token,
            &self.dir.join("resources"),
            name,
        )
    }
}

impl Drop for FmuUnit {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

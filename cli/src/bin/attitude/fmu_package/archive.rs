//! One `.fmu`: a model's modelDescription.xml, the FMU library as its binary (named
//! for this platform, [`Platform`], and with the binaries of other platforms where
//! FMUs built there are added, [`Elsewhere`]) and a documentation page, zipped; the
//! descriptions from the fmu crate's own writers.

use std::io::Write;
use std::path::{Path, PathBuf};

use attitude::ModelDescription;

use super::merge::{Elsewhere, Entry};
use super::platform::Platform;

/// The FMU library's file name on this platform (`libattitude_fmu.so`,
/// `libattitude_fmu.dylib`, `attitude_fmu.dll`).
fn library_file_name() -> String {
    format!(
        "{}attitude_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// The FMU library beside this executable, where `cargo build --release --workspace` puts both.
fn default_library() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    Ok(exe.with_file_name(library_file_name()))
}

/// The modelDescription.xml of `d` for FMI `version` (3, else 2).
fn model_description_xml(version: u32, d: &'static ModelDescription) -> String {
    if version == 3 {
        attitude_fmu::fmi3::model_description::model_description_xml(d)
    } else {
        attitude_fmu::fmi2::model_description::model_description_xml(d)
    }
}

/// `text` with the characters XML and HTML give a meaning escaped.
pub fn escape_markup(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// documentation/index.html: what the model is and a table of its variables, from
/// the same description the library's XML is generated from.
fn documentation(model: &str, version: u32) -> String {
    let Some(entry) = attitude::models::find(model).or_else(|| attitude::controllers::find(model)) else {
        return format!(
            "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{0}</title></head><body><h1>{0}</h1></body></html>\n",
            escape_markup(model)
        );
    };
    let d = entry.description;
    let mut rows = String::new();
    let groups = [
        ("parameter", d.parameters),
        ("input", d.inputs),
        ("state (output, initial exact)", d.states),
        ("output", d.outputs),
    ];
    for (kind, vars) in groups {
        for v in vars {
            let start = if kind == "output" {
                String::new()
            } else {
                format!("{:?}", v.start)
            };
            rows += &format!(
                "<tr><td><code>{}</code></td><td>{kind}</td><td>{}</td><td>{start}</td><td>{}</td></tr>\n",
                escape_markup(v.name),
                escape_markup(v.unit),
                escape_markup(v.description)
            );
        }
    }
    let e = d.default_experiment;
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title></head><body>\n<h1>{name}</h1>\n<p>{about}</p>\n\
         <p>FMI {version}.0, Model Exchange and Co-Simulation. Default experiment: {} s to {} s, step {} s, relative tolerance {:e}. \
         DoStep integrates exactly to t + h with the inputs held (Dormand-Prince 5(4)); in Model Exchange the importer integrates \
         the states and der(x) are their derivatives.{quaternion}</p>\n\
         <table border=\"1\" cellpadding=\"3\"><tr><th>name</th><th>kind</th><th>unit</th><th>start</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        e.start_time,
        e.stop_time,
        e.step_size,
        e.tolerance,
        name = escape_markup(d.name),
        about = escape_markup(d.description),
        quaternion = if d.states.iter().any(|v| v.name == "q4") {
            " The quaternion q1..q4 (q4 scalar) rotates the reference frame into the body frame."
        } else {
            ""
        },
    )
}

/// Writes `<out>/<model>.fmu` holding the description, the `binaries` (each a path
/// under `binaries/` and its bytes, executable) and `documentation/index.html`;
/// returns the path.
fn write_fmu(out: &Path, model: &str, xml: &str, binaries: &[Entry], version: u32) -> Result<PathBuf, String> {
    let path = out.join(format!("{model}.fmu"));
    let file = std::fs::File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let docs = documentation(model, version);
    let mut entries: Vec<(&str, &[u8], u32)> = vec![("modelDescription.xml", xml.as_bytes(), 0o644)];
    entries.extend(
        binaries
            .iter()
            .map(|(name, bytes)| (name.as_str(), bytes.as_slice(), 0o755)),
    );
    entries.push(("documentation/index.html", docs.as_bytes(), 0o644));
    for (name, bytes, mode) in entries {
        zip.start_file(name, options.unix_permissions(mode))
            .map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(path)
}

/// The FMU library that goes into every `.fmu`, with the platform it was built for
/// and the FMUs built elsewhere whose binaries are added.
pub struct Library {
    bytes: Vec<u8>,
    platform: Platform,
    elsewhere: Elsewhere,
}

impl Library {
    /// Reads the library at `lib`, or beside this executable; FMUs written with
    /// [`Library::write`] also get the binaries of those built `elsewhere`.
    pub fn load(lib: Option<PathBuf>, elsewhere: Elsewhere) -> Result<Library, String> {
        let path = match lib {
            Some(p) => p,
            None => default_library()?,
        };
        let bytes = std::fs::read(&path).map_err(|e| {
            format!(
                "cannot read {} ({e}); build it with `cargo build --release --workspace`",
                path.display()
            )
        })?;
        Ok(Library {
            bytes,
            platform: Platform::current()?,
            elsewhere,
        })
    }

    /// The platform the library was built for.
    pub fn platform(&self) -> Platform {
        self.platform
    }

    /// Writes the FMU of `model` in FMI `version` into `out`, with this platform's
    /// binary and those of the FMUs built elsewhere.
    pub fn write(&self, out: &Path, model: &str, version: u32) -> Result<PathBuf, String> {
        self.write_binaries(out, model, version, true)
    }

    /// Writes the FMU of `model` in FMI `version` into `out` with this platform's
    /// binary only (a cross-check repository is laid out per platform).
    pub fn write_this_platform(&self, out: &Path, model: &str, version: u32) -> Result<PathBuf, String> {
        self.write_binaries(out, model, version, false)
    }

    fn write_binaries(&self, out: &Path, model: &str, version: u32, elsewhere: bool) -> Result<PathBuf, String> {
        let entry = attitude_fmu::catalog::entries()
            .find(|e| e.description.name == model)
            .ok_or_else(|| format!("the library has no model {model}"))?;
        let xml = model_description_xml(version, entry.description);
        let mut binaries = vec![(self.platform.binary_path(version, model), self.bytes.clone())];
        if elsewhere {
            let added = self.elsewhere.binaries(model, version, &xml, &binaries)?;
            binaries.extend(added);
        }
        write_fmu(out, model, &xml, &binaries, version)
    }
}

//! One `.fmu`: a model's modelDescription.xml, the FMU library as its binary and a
//! documentation page, zipped; the descriptions from the fmu crate's own writers.

use std::io::Write;
use std::path::{Path, PathBuf};

use attitude::ModelDescription;

/// `libattitude_fmu.so` beside this executable, where `cargo build --release --workspace` puts both.
fn default_library() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    Ok(exe.with_file_name("libattitude_fmu.so"))
}

/// The modelDescription.xml of `d` for FMI `version` (3, else 2).
fn model_description_xml(version: u32, d: &'static ModelDescription) -> String {
    if version == 3 {
        attitude_fmu::fmi3::model_description::model_description_xml(d)
    } else {
        attitude_fmu::fmi2::model_description::model_description_xml(d)
    }
}

/// Every model the FMU library serves (plants, then controllers): its name and its
/// modelDescription.xml for FMI `version` (2 or 3).
pub fn descriptions(version: u32) -> Vec<(&'static str, String)> {
    attitude_fmu::catalog::entries()
        .map(|e| (e.description.name, model_description_xml(version, e.description)))
        .collect()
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

/// The folder of the binary inside an FMU of FMI `version`.
pub fn binaries_dir(version: u32) -> &'static str {
    if version == 3 {
        "binaries/x86_64-linux"
    } else {
        "binaries/linux64"
    }
}

/// Writes `<out>/<model>.fmu` holding the description, the library as
/// `<binaries>/<model>.so` and `documentation/index.html`; returns the path.
pub fn write_fmu(out: &Path, model: &str, xml: &str, library: &[u8], version: u32) -> Result<PathBuf, String> {
    let path = out.join(format!("{model}.fmu"));
    let file = std::fs::File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let docs = documentation(model, version);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".to_string(), xml.as_bytes()),
        (format!("{}/{model}.so", binaries_dir(version)), library),
        ("documentation/index.html".to_string(), docs.as_bytes()),
    ];
    for (name, bytes) in entries {
        let options = if name.ends_with(".so") {
            options.unix_permissions(0o755)
        } else {
            options
        };
        zip.start_file(name, options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(path)
}

/// The FMU library that goes into every `.fmu`.
pub struct Library {
    /// The .so.
    pub bytes: Vec<u8>,
}

impl Library {
    /// Reads the library at `lib`, or beside this executable.
    pub fn load(lib: Option<PathBuf>) -> Result<Library, String> {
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
        Ok(Library { bytes })
    }

    /// Writes the FMU of `model` in FMI `version` into `out`.
    pub fn write(&self, out: &Path, model: &str, version: u32) -> Result<PathBuf, String> {
        let entry = attitude_fmu::catalog::entries()
            .find(|e| e.description.name == model)
            .ok_or_else(|| format!("the library has no model {model}"))?;
        let xml = model_description_xml(version, entry.description);
        write_fmu(out, model, &xml, &self.bytes, version)
    }
}

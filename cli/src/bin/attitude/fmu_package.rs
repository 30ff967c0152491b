//! `attitude fmu`: one `.fmu` per model and controller, in FMI 2.0 and/or 3.0, with
//! the FMU shared library inside; closed loops as SSP packages; cross-check artifacts.
//!
//! The library (`fmu/`, built as `libattitude_fmu.so`) serves every model. Each
//! model's modelDescription.xml comes from the same crate's writers, linked here as
//! its rlib (`attitude_fmu::fmi2::model_description`,
//! `attitude_fmu::fmi3::model_description`, over `attitude_fmu::catalog`), so the
//! description and the binary of one build agree (`cargo build --release
//! --workspace` builds both); this command zips each with a copy of the library.

mod cross_check;
mod ssp;

use std::io::Write;
use std::path::{Path, PathBuf};

use attitude::ModelDescription;

#[derive(clap::Args)]
pub struct FmuArgs {
    /// Directory to write the FMUs into (created if missing).
    #[arg(long, required_unless_present_any = ["system", "cross_check"])]
    out: Option<PathBuf>,
    /// FMI version: 2 (binaries/linux64), 3 (binaries/x86_64-linux), or all (both,
    /// into fmi2/ and fmi3/ under the output directory).
    #[arg(long, default_value = "2", value_parser = ["2", "3", "all"])]
    fmi: String,
    /// Also write every closed loop (a plant and a controller whose signal names
    /// match) as an SSP 1.0 package into this directory.
    #[arg(long)]
    system: Option<PathBuf>,
    /// Also write FMI cross-check artifacts (FMU, _ref.csv, _ref.opt, _in.csv) laid
    /// out as the cross-check repository wants, under this directory.
    #[arg(long)]
    cross_check: Option<PathBuf>,
    /// The FMU shared library (default: libattitude_fmu.so beside this executable).
    #[arg(long)]
    lib: Option<PathBuf>,
    /// Package only this model.
    #[arg(long)]
    model: Option<String>,
}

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

fn escape_html(text: &str) -> String {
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
            escape_html(model)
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
                escape_html(v.name),
                escape_html(v.unit),
                escape_html(v.description)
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
        name = escape_html(d.name),
        about = escape_html(d.description),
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
    fn load(lib: Option<PathBuf>) -> Result<Library, String> {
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

fn create_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
}

fn write_fmus(library: &Library, out: &Path, versions: &[u32], model: Option<&str>) -> Result<(), String> {
    for &version in versions {
        let dir = if versions.len() > 1 {
            out.join(format!("fmi{version}"))
        } else {
            out.to_path_buf()
        };
        create_dir(&dir)?;
        let mut written = 0;
        for (name, xml) in descriptions(version) {
            if model.is_some_and(|m| m != name) {
                continue;
            }
            println!("{}", write_fmu(&dir, name, &xml, &library.bytes, version)?.display());
            written += 1;
        }
        if written == 0 {
            return Err(match model {
                Some(m) => format!("the library has no model {m}"),
                None => "the library has no models".to_string(),
            });
        }
    }
    Ok(())
}

pub fn run(args: FmuArgs) -> Result<(), String> {
    let library = Library::load(args.lib)?;
    let versions: Vec<u32> = match args.fmi.as_str() {
        "2" => vec![2],
        "3" => vec![3],
        _ => vec![2, 3],
    };
    if let Some(out) = &args.out {
        write_fmus(&library, out, &versions, args.model.as_deref())?;
    }
    if let Some(dir) = &args.system {
        create_dir(dir)?;
        for path in ssp::write_systems(&library, dir)? {
            println!("{}", path.display());
        }
    }
    if let Some(dir) = &args.cross_check {
        for path in cross_check::write(&library, dir, &versions, args.model.as_deref())? {
            println!("{}", path.display());
        }
    }
    Ok(())
}

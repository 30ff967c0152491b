//! `attitude fmu`: one `.fmu` per model and controller, in FMI 2.0 and/or 3.0, from
//! the FMU shared library; closed loops as SSP packages; cross-check artifacts.
//!
//! The library (`fmu/`, built as `libattitude_fmu.so`) serves every model and writes
//! each model's modelDescription.xml itself, so the description always matches the
//! binary; this command only asks it for them and zips each with a copy of it.

mod cross_check;
mod ssp;

use std::ffi::{CStr, c_char};
use std::io::Write;
use std::path::{Path, PathBuf};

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

type CountFn = unsafe extern "C" fn() -> u32;
type NameFn = unsafe extern "C" fn(u32) -> *const c_char;
type DescriptionFn = unsafe extern "C" fn(u32, u32, *mut u8, usize) -> usize;

fn default_library() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    Ok(exe.with_file_name("libattitude_fmu.so"))
}

/// A model name and its modelDescription.xml for FMI `version` (2 or 3), read from
/// the FMU library.
pub fn descriptions(lib_path: &Path, version: u32) -> Result<Vec<(String, String)>, String> {
    // SAFETY: loading our own cdylib, whose initialisers are Rust's and have no side effects.
    let lib = unsafe { libloading::Library::new(lib_path) }.map_err(|e| {
        format!(
            "cannot load {} ({e}); build it with `cargo build --release --workspace`",
            lib_path.display()
        )
    })?;
    // SAFETY: the signatures are those the fmu crate exports (fmu/src/metadata.rs).
    unsafe {
        let count: libloading::Symbol<CountFn> = lib.get(b"attitude_fmu_model_count").map_err(|e| e.to_string())?;
        let name: libloading::Symbol<NameFn> = lib.get(b"attitude_fmu_model_name").map_err(|e| e.to_string())?;
        let describe: libloading::Symbol<DescriptionFn> = lib
            .get(b"attitude_fmu_model_description_xml")
            .map_err(|e| e.to_string())?;
        let mut out = Vec::new();
        for i in 0..count() {
            let p = name(i);
            if p.is_null() {
                return Err(format!("the library gave no name for model {i}"));
            }
            let model = CStr::from_ptr(p).to_string_lossy().into_owned();
            let len = describe(version, i, std::ptr::null_mut(), 0);
            let mut buf = vec![0u8; len];
            let written = describe(version, i, buf.as_mut_ptr(), buf.len());
            if written != len {
                return Err(format!("the description of {model} changed length while being read"));
            }
            out.push((model, String::from_utf8(buf).map_err(|e| e.to_string())?));
        }
        Ok(out)
    }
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

/// The library: its path, its bytes, and its XML for each version.
pub struct Library {
    /// The .so.
    pub bytes: Vec<u8>,
    path: PathBuf,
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
        Ok(Library { bytes, path })
    }

    /// Every model's name and XML for FMI `version`.
    pub fn descriptions(&self, version: u32) -> Result<Vec<(String, String)>, String> {
        descriptions(&self.path, version)
    }

    /// Writes the FMU of `model` in FMI `version` into `out`.
    pub fn write(&self, out: &Path, model: &str, version: u32) -> Result<PathBuf, String> {
        let all = self.descriptions(version)?;
        let (_, xml) = all
            .iter()
            .find(|(m, _)| m == model)
            .ok_or_else(|| format!("the library has no model {model}"))?;
        write_fmu(out, model, xml, &self.bytes, version)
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
        for (name, xml) in library.descriptions(version)? {
            if model.is_some_and(|m| m != name) {
                continue;
            }
            println!("{}", write_fmu(&dir, &name, &xml, &library.bytes, version)?.display());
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

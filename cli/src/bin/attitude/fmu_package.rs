//! `attitude fmu`: one `.fmu` per model and controller, in FMI 2.0 and/or 3.0, with
//! the FMU shared library inside (this platform's, named as each standard says, and
//! with `--add-binaries` those of FMUs built on other platforms); closed loops as
//! SSP packages; cross-check artifacts.
//!
//! The library (`fmu/`, built as `libattitude_fmu.so`, `.dylib` or `.dll`) serves every model. Each
//! model's modelDescription.xml comes from the same crate's writers, linked here as
//! its rlib (`attitude_fmu::fmi2::model_description`,
//! `attitude_fmu::fmi3::model_description`, over `attitude_fmu::catalog`), so the
//! description and the binary of one build agree (`cargo build --release
//! --workspace` builds both); this command zips each with a copy of the library.

mod archive;
mod cross_check;
mod merge;
mod platform;
mod ssp;

use std::path::{Path, PathBuf};

use archive::Library;
use merge::Elsewhere;

#[derive(clap::Args)]
pub struct FmuArgs {
    /// Directory to write the FMUs into (created if missing).
    #[arg(long, required_unless_present_any = ["system", "cross_check"])]
    out: Option<PathBuf>,
    /// FMI version: 2, 3, or all (both, into fmi2/ and fmi3/ under the output
    /// directory). The binary is this platform's: binaries/linux64, darwin64 or
    /// win64 in FMI 2.0, binaries/x86_64-linux, aarch64-darwin ... in FMI 3.0.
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
    /// The FMU shared library (default: libattitude_fmu.so, .dylib or attitude_fmu.dll
    /// beside this executable).
    #[arg(long)]
    lib: Option<PathBuf>,
    /// Also put into each FMU (and each SSP package's) the binaries of the FMU of the
    /// same model and standard in DIR (DIR/fmi2/M.fmu, DIR/fmi3/M.fmu or DIR/M.fmu),
    /// built on another platform from the same sources; its modelDescription.xml must
    /// be this build's byte for byte. May be given once per platform.
    #[arg(long = "add-binaries", value_name = "DIR")]
    add_binaries: Vec<PathBuf>,
    /// Package only this model.
    #[arg(long)]
    model: Option<String>,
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
        for name in attitude_fmu::catalog::entries().map(|e| e.description.name) {
            if model.is_some_and(|m| m != name) {
                continue;
            }
            println!("{}", library.write(&dir, name, version)?.display());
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
    let library = Library::load(args.lib, Elsewhere::new(args.add_binaries))?;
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

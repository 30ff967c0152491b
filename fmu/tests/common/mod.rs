//! What the integration tests share: finding and loading the built .so as an
//! importer would, a capturing logger (a real C-variadic function compiled from
//! tests/c/capture_logger.c), and an in-process reference run.

#![allow(dead_code, non_snake_case)]

use std::ffi::{CStr, CString, c_char, c_void};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

pub use attitude_fmu::fmi2::types::*;
use libloading::Library;

pub const OK: fmi2Status = fmi2Status::fmi2OK;
pub const ERROR: fmi2Status = fmi2Status::fmi2Error;
pub const DISCARD: fmi2Status = fmi2Status::fmi2Discard;

/// target/<profile>: the test executable is target/<profile>/deps/<test>-<hash>.
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps/<test>")
        .to_path_buf()
}

/// The cdylib under test.
///
/// Measured with cargo 1.95: `cargo test` builds the library target of the package
/// under test with all its crate types, so the cdylib is rebuilt for every test run,
/// but into target/<profile>/deps/ (next to the test executable); only `cargo
/// build` copies it up to target/<profile>/. The deps/ one is therefore preferred
/// (it always matches the sources under test), the uplifted one is the fallback.
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    let deps = exe.parent().expect("target/<profile>/deps").join("libattitude_fmu.so");
    if deps.exists() {
        return deps;
    }
    let dir = profile_dir();
    let path = dir.join("libattitude_fmu.so");
    if !path.exists() {
        let release = if dir.ends_with("release") { " --release" } else { "" };
        panic!(
            "neither {} nor {} exists: build the FMU binary first with `cargo build{release} -p attitude-fmu` \
             (same target directory and profile as this test)",
            deps.display(),
            path.display()
        );
    }
    path
}

/// The .so as an importer gets it: the built library packaged into
/// RigidSpacecraft.fmu by the project's packager (`attitude fmu`, built beside this
/// test by `cargo build --workspace`) and extracted from the archive again. The
/// importer-facing tests load this one, so they test what users are given.
pub fn packaged_library_path() -> PathBuf {
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let packager = profile_dir().join("attitude");
        assert!(
            packager.exists(),
            "the packager {} does not exist: build the workspace first with `cargo build --release --workspace` (tests/run.sh does)",
            packager.display()
        );
        let parent = profile_dir().join("fmu-tests");
        // Earlier test processes leave their copies behind; drop those whose process is gone.
        for old in std::fs::read_dir(&parent).into_iter().flatten().flatten() {
            let name = old.file_name().to_string_lossy().into_owned();
            if let Some(pid) = name.strip_prefix("packaged-")
                && !Path::new("/proc").join(pid).exists()
            {
                let _ = std::fs::remove_dir_all(old.path());
            }
        }
        let dir = parent.join(format!("packaged-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = std::process::Command::new(&packager)
            .args(["fmu", "--model", "RigidSpacecraft", "--out"])
            .arg(&dir)
            .arg("--lib")
            .arg(library_path())
            .output()
            .expect("the packager runs");
        assert!(out.status.success(), "attitude fmu failed: {}", String::from_utf8_lossy(&out.stderr));
        let mut archive = zip::ZipArchive::new(std::fs::File::open(dir.join("RigidSpacecraft.fmu")).unwrap()).unwrap();
        let mut so = Vec::new();
        std::io::Read::read_to_end(&mut archive.by_name("binaries/linux64/RigidSpacecraft.so").expect("the binary is in the FMU"), &mut so)
            .unwrap();
        let path = dir.join("RigidSpacecraft.so");
        std::fs::write(&path, so).unwrap();
        path
    })
    .clone()
}

/// What `attitude fmu --fmi all --system --cross-check` wrote, once per test process:
/// `<dir>/fmus/fmi2/<Model>.fmu`, `<dir>/fmus/fmi3/<Model>.fmu`, `<dir>/ssp/*.ssp` and
/// `<dir>/cross-check/fmus/...`, all from the library under test.
pub fn packaged_all() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let packager = profile_dir().join("attitude");
        assert!(
            packager.exists(),
            "the packager {} does not exist: run `cargo build --release --workspace` (tests/run.sh does)",
            packager.display()
        );
        let dir = profile_dir()
            .join("fmu-tests")
            .join(format!("all-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let out = Command::new(&packager)
            .args(["fmu", "--fmi", "all", "--out"])
            .arg(dir.join("fmus"))
            .arg("--system")
            .arg(dir.join("ssp"))
            .arg("--cross-check")
            .arg(dir.join("cross-check"))
            .arg("--lib")
            .arg(library_path())
            .output()
            .expect("the packager runs");
        assert!(
            out.status.success(),
            "attitude fmu failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
    .clone()
}

/// Every model the binary serves, by name (plants, then controllers).
pub fn model_names() -> Vec<&'static str> {
    attitude_fmu::catalog::entries().map(|e| e.description.name).collect()
}

/// The Python with FMPy and libcosimpy: `$ATTITUDE_PYTHON`, else the project's venv;
/// without one the test fails (a missing oracle must not pass silently).
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("ATTITUDE_PYTHON") {
        let p = PathBuf::from(p);
        assert!(p.exists(), "ATTITUDE_PYTHON = {} does not exist", p.display());
        return p;
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with FMPy: {} does not exist and ATTITUDE_PYTHON is not set; run tests/run.sh (it creates target/venv)",
        venv.display()
    );
    venv
}

/// Runs a Python script of tests/ with arguments; returns stdout, asserting exit 0.
pub fn run_python(script: &str, args: &[&std::ffi::OsStr]) -> String {
    run_python_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests").join(script),
        args,
    )
}

/// Runs the Python script at `path` with arguments; returns stdout, asserting exit 0.
pub fn run_python_file(path: &Path, args: &[&std::ffi::OsStr]) -> String {
    let script = path.display();
    let out = Command::new(python())
        .arg(path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run Python: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{script} {args:?} failed ({:?})\nstdout: {stdout}\nstderr: {stderr}",
        out.status
    );
    stdout
}

/// The key=value pairs of a summary line.
pub fn summary(stdout: &str) -> std::collections::HashMap<String, String> {
    stdout
        .split_whitespace()
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// The GUID written in a modelDescription.xml.
pub fn guid_of(xml: &str) -> String {
    let doc = roxmltree::Document::parse(xml).expect("well-formed XML");
    doc.root_element()
        .attribute("guid")
        .expect("a guid attribute")
        .to_string()
}

/// Name -> value reference, read from the XML as an importer does.
pub fn value_references(xml: &str) -> Vec<(String, u32)> {
    let doc = roxmltree::Document::parse(xml).expect("well-formed XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .map(|n| {
            (
                n.attribute("name").unwrap().to_string(),
                n.attribute("valueReference").unwrap().parse().unwrap(),
            )
        })
        .collect()
}

/// Every exported function, resolved from the .so with libloading.
pub struct Fmu {
    _lib: Library,
    pub path: PathBuf,
    pub model_count: unsafe extern "C" fn() -> u32,
    pub model_name: unsafe extern "C" fn(u32) -> *const c_char,
    pub model_description_xml: unsafe extern "C" fn(u32, u32, *mut u8, usize) -> usize,
    pub GetTypesPlatform: unsafe extern "C" fn() -> *const c_char,
    pub GetVersion: unsafe extern "C" fn() -> *const c_char,
    pub SetDebugLogging: unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status,
    pub Instantiate: unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
    pub FreeInstance: unsafe extern "C" fn(fmi2Component),
    pub SetupExperiment: unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
    pub EnterInitializationMode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub ExitInitializationMode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub Terminate: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub Reset: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub GetReal: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    pub GetInteger: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    pub GetBoolean: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    pub GetString: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut fmi2String) -> fmi2Status,
    pub SetReal: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    pub SetInteger: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    pub SetBoolean: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    pub SetString: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const fmi2String) -> fmi2Status,
    pub GetFMUstate: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub SetFMUstate: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    pub FreeFMUstate: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub SerializedFMUstateSize: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status,
    pub SerializeFMUstate: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    pub DeSerializeFMUstate:
        unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status,
    pub GetDirectionalDerivative:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> fmi2Status,
    pub SetRealInputDerivatives:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32, *const f64) -> fmi2Status,
    pub GetRealOutputDerivatives:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32, *mut f64) -> fmi2Status,
    pub DoStep: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status,
    pub CancelStep: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub GetStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status,
    pub GetRealStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut f64) -> fmi2Status,
    pub GetIntegerStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut i32) -> fmi2Status,
    pub GetBooleanStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut i32) -> fmi2Status,
    pub GetStringStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status,
}

macro_rules! sym {
    ($lib:expr, $name:literal) => {
        *$lib
            .get($name.as_bytes())
            .unwrap_or_else(|e| panic!("symbol {} is not exported: {e}", $name))
    };
}

impl Fmu {
    /// Loads the packaged .so (dlopen, as an importer does).
    pub fn load() -> Fmu {
        let path = packaged_library_path();
        unsafe {
            let lib = Library::new(&path).unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
            Fmu {
                model_count: sym!(lib, "attitude_fmu_model_count"),
                model_name: sym!(lib, "attitude_fmu_model_name"),
                model_description_xml: sym!(lib, "attitude_fmu_model_description_xml"),
                GetTypesPlatform: sym!(lib, "fmi2GetTypesPlatform"),
                GetVersion: sym!(lib, "fmi2GetVersion"),
                SetDebugLogging: sym!(lib, "fmi2SetDebugLogging"),
                Instantiate: sym!(lib, "fmi2Instantiate"),
                FreeInstance: sym!(lib, "fmi2FreeInstance"),
                SetupExperiment: sym!(lib, "fmi2SetupExperiment"),
                EnterInitializationMode: sym!(lib, "fmi2EnterInitializationMode"),
                ExitInitializationMode: sym!(lib, "fmi2ExitInitializationMode"),
                Terminate: sym!(lib, "fmi2Terminate"),
                Reset: sym!(lib, "fmi2Reset"),
                GetReal: sym!(lib, "fmi2GetReal"),
                GetInteger: sym!(lib, "fmi2GetInteger"),
                GetBoolean: sym!(lib, "fmi2GetBoolean"),
                GetString: sym!(lib, "fmi2GetString"),
                SetReal: sym!(lib, "fmi2SetReal"),
                SetInteger: sym!(lib, "fmi2SetInteger"),
                SetBoolean: sym!(lib, "fmi2SetBoolean"),
                SetString: sym!(lib, "fmi2SetString"),
                GetFMUstate: sym!(lib, "fmi2GetFMUstate"),
                SetFMUstate: sym!(lib, "fmi2SetFMUstate"),
                FreeFMUstate: sym!(lib, "fmi2FreeFMUstate"),
                SerializedFMUstateSize: sym!(lib, "fmi2SerializedFMUstateSize"),
                SerializeFMUstate: sym!(lib, "fmi2SerializeFMUstate"),
                DeSerializeFMUstate: sym!(lib, "fmi2DeSerializeFMUstate"),
                GetDirectionalDerivative: sym!(lib, "fmi2GetDirectionalDerivative"),
                SetRealInputDerivatives: sym!(lib, "fmi2SetRealInputDerivatives"),
                GetRealOutputDerivatives: sym!(lib, "fmi2GetRealOutputDerivatives"),
                DoStep: sym!(lib, "fmi2DoStep"),
                CancelStep: sym!(lib, "fmi2CancelStep"),
                GetStatus: sym!(lib, "fmi2GetStatus"),
                GetRealStatus: sym!(lib, "fmi2GetRealStatus"),
                GetIntegerStatus: sym!(lib, "fmi2GetIntegerStatus"),
                GetBooleanStatus: sym!(lib, "fmi2GetBooleanStatus"),
                GetStringStatus: sym!(lib, "fmi2GetStringStatus"),
                _lib: lib,
                path,
            }
        }
    }

    /// The index of the model called `name` in the binary.
    pub fn model_index(&self, name: &str) -> u32 {
        (0..unsafe { (self.model_count)() })
            .find(|i| unsafe { CStr::from_ptr((self.model_name)(*i)) }.to_str().unwrap() == name)
            .unwrap_or_else(|| panic!("the binary serves no model {name}"))
    }

    /// FMI 2.0 modelDescription.xml of the model called `name`, through the metadata symbols.
    pub fn xml(&self, name: &str) -> String {
        self.xml_of(2, name)
    }

    /// modelDescription.xml of FMI `version` of the model called `name`.
    pub fn xml_of(&self, version: u32, name: &str) -> String {
        let i = self.model_index(name);
        let len = unsafe { (self.model_description_xml)(version, i, std::ptr::null_mut(), 0) };
        let mut buf = vec![0u8; len];
        assert_eq!(
            unsafe { (self.model_description_xml)(version, i, buf.as_mut_ptr(), len) },
            len
        );
        String::from_utf8(buf).unwrap()
    }
}

// ------------------------------------------------------------ capturing logger

/// One logged message.
#[derive(Debug, Clone)]
pub struct Record {
    pub instance: String,
    pub status: i32,
    pub category: String,
    pub message: String,
}

const CAPTURE_MAGIC: u64 = 0x4341_5054_5552_4531;

#[repr(C)]
struct Sink {
    magic: u64,
    sink: extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char),
    context: *const Mutex<Vec<Record>>,
}

unsafe fn lossy(s: *const c_char) -> String {
    if s.is_null() {
        "<NULL>".into()
    } else {
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

extern "C" fn sink(
    context: *mut c_void,
    instance: *const c_char,
    status: i32,
    category: *const c_char,
    message: *const c_char,
) {
    let records = unsafe { &*(context as *const Mutex<Vec<Record>>) };
    let r = unsafe {
        Record {
            instance: lossy(instance),
            status,
            category: lossy(category),
            message: lossy(message),
        }
    };
    records.lock().unwrap().push(r);
}

/// Compiles tests/c/capture_logger.c once per test process into target/<profile>/.
fn capture_library() -> &'static Library {
    static LIB: std::sync::OnceLock<Library> = std::sync::OnceLock::new();
    LIB.get_or_init(|| {
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/c/capture_logger.c");
        let dir = profile_dir().join("fmu-test-c");
        std::fs::create_dir_all(&dir).unwrap();
        let exe = std::env::current_exe().unwrap();
        let stem = exe.file_stem().unwrap().to_string_lossy().into_owned();
        let out = dir.join(format!("libcapture-{stem}-{}.so", std::process::id()));
        let status = Command::new("gcc")
            .args([
                "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-fPIC", "-shared", "-o",
            ])
            .arg(&out)
            .arg(&source)
            .status()
            .expect("gcc must be installed to build the capturing logger");
        assert!(status.success(), "gcc failed on {}", source.display());
        let lib = unsafe { Library::new(&out).unwrap() };
        // Loaded (mapped) now; the file itself is not needed any more.
        let _ = std::fs::remove_file(&out);
        lib
    })
}

/// A capturing logger and the callbacks struct that points at it. Boxed so the
/// addresses handed to the FMU stay put.
pub struct Capture {
    records: Box<Mutex<Vec<Record>>>,
    sink: Box<Sink>,
    pub callbacks: Box<fmi2CallbackFunctions>,
}

impl Capture {
    pub fn new() -> Capture {
        let records = Box::new(Mutex::new(Vec::new()));
        let sink = Box::new(Sink {
            magic: CAPTURE_MAGIC,
            sink,
            context: &*records,
        });
        let logger: *mut c_void = unsafe { *capture_library().get(b"capture_logger").unwrap() };
        let logger: unsafe extern "C" fn(
            fmi2ComponentEnvironment,
            fmi2String,
            fmi2Status,
            fmi2String,
            fmi2String,
            ...
        ) = unsafe { std::mem::transmute(logger) };
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: (&*sink as *const Sink).cast_mut().cast(),
        });
        Capture {
            records,
            sink,
            callbacks,
        }
    }

    /// Callbacks with a NULL logger (and a NULL environment).
    pub fn null_logger() -> Box<fmi2CallbackFunctions> {
        Box::new(fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        })
    }

    pub fn take(&self) -> Vec<Record> {
        std::mem::take(&mut *self.records.lock().unwrap())
    }
}

/// Asserts `records` is exactly one error sentence, and returns it.
pub fn one_error_sentence(what: &str, records: &[Record]) -> String {
    assert_eq!(
        records.len(),
        1,
        "{what}: expected exactly one logged message but got {records:#?}"
    );
    let r = &records[0];
    assert_eq!(r.status, ERROR as i32, "{what}: {r:?}");
    assert_eq!(r.category, "logStatusError", "{what}: {r:?}");
    one_sentence(what, &r.message)
}

/// Asserts `m` is one sentence on one line, and returns it.
pub fn one_sentence(what: &str, m: &str) -> String {
    assert!(m.ends_with('.'), "{what}: not a sentence: {m}");
    assert!(!m[..m.len() - 1].contains(". "), "{what}: more than one sentence: {m}");
    assert!(!m.contains('\n'), "{what}: more than one line: {m}");
    assert!(m.len() < 400, "{what}: numbers are printed short: {m}");
    m.to_string()
}

// ------------------------------------------------------------ an instance

/// An instance of a model, with its capturing logger.
pub struct Instance<'a> {
    pub fmu: &'a Fmu,
    pub c: fmi2Component,
    pub log: Capture,
    pub xml: String,
    pub vrs: Vec<(String, u32)>,
}

impl<'a> Instance<'a> {
    pub fn new(fmu: &'a Fmu, model: &str) -> Instance<'a> {
        Self::new_logging(fmu, model, false)
    }

    /// A Co-Simulation instance instantiated with `loggingOn`.
    pub fn new_logging(fmu: &'a Fmu, model: &str, logging_on: bool) -> Instance<'a> {
        let xml = fmu.xml(model);
        let log = Capture::new();
        let name = CString::new(format!("test-{model}")).unwrap();
        let guid = CString::new(guid_of(&xml)).unwrap();
        let c = unsafe {
            (fmu.Instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &*log.callbacks,
                0,
                i32::from(logging_on),
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", log.take());
        let vrs = value_references(&xml);
        Instance { fmu, c, log, xml, vrs }
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.vrs
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .1
    }

    pub fn all_vrs(&self) -> Vec<u32> {
        self.vrs.iter().map(|(_, v)| *v).collect()
    }

    pub fn set(&self, name: &str, value: f64) {
        let vr = self.vr(name);
        let s = unsafe { (self.fmu.SetReal)(self.c, &vr, 1, &value) };
        assert_eq!(s, OK, "fmi2SetReal {name} = {value}: {:?}", self.log.take());
    }

    pub fn get_all(&self) -> Vec<f64> {
        let vrs = self.all_vrs();
        let mut v = vec![0.0; vrs.len()];
        let s = unsafe { (self.fmu.GetReal)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        assert_eq!(s, OK, "fmi2GetReal: {:?}", self.log.take());
        v
    }

    pub fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![0.0; vrs.len()];
        let s = unsafe { (self.fmu.GetReal)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        assert_eq!(s, OK, "fmi2GetReal: {:?}", self.log.take());
        v
    }

    pub fn ok(&self, what: &str, s: fmi2Status) {
        assert_eq!(s, OK, "{what}: {:?}", self.log.take());
    }

    /// The saved FMU state, as a handle to restore later (the standard's way back
    /// after an fmi2Error).
    pub fn save(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        self.ok("fmi2GetFMUstate", unsafe { (self.fmu.GetFMUstate)(self.c, &mut s) });
        s
    }

    /// Restores and frees a handle from [`Instance::save`].
    pub fn restore(&self, mut s: fmi2FMUstate) {
        self.ok("fmi2SetFMUstate", unsafe { (self.fmu.SetFMUstate)(self.c, s) });
        self.ok("fmi2FreeFMUstate", unsafe { (self.fmu.FreeFMUstate)(self.c, &mut s) });
    }

    /// The saved state, decoded: what a refusal must leave unchanged.
    pub fn saved(&self) -> attitude_fmu::fmu_state::Saved {
        let guid = guid_of(&self.xml);
        attitude_fmu::snapshot::deserialize(&guid, &self.serialized()).expect("our own serialized state decodes")
    }

    /// The serialized FMU state: every bit that determines the instance's future,
    /// including its state machine state.
    pub fn serialized(&self) -> Vec<u8> {
        unsafe {
            let mut s: fmi2FMUstate = std::ptr::null_mut();
            self.ok("fmi2GetFMUstate", (self.fmu.GetFMUstate)(self.c, &mut s));
            let mut size = 0usize;
            self.ok(
                "fmi2SerializedFMUstateSize",
                (self.fmu.SerializedFMUstateSize)(self.c, s, &mut size),
            );
            let mut bytes = vec![0u8; size];
            self.ok(
                "fmi2SerializeFMUstate",
                (self.fmu.SerializeFMUstate)(self.c, s, bytes.as_mut_ptr().cast(), size),
            );
            self.ok("fmi2FreeFMUstate", (self.fmu.FreeFMUstate)(self.c, &mut s));
            assert!(s.is_null());
            bytes
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.FreeInstance)(self.c) };
    }
}

/// Bitwise equality of two runs, with the first difference in the message.
pub fn assert_bits_eq(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "{what}: element {i} differs: {x:e} vs {y:e}");
    }
}

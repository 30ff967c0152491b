//! The cost of one communication step of every catalog model, in process (through
//! the object-safe `Plant`, as every adapter calls it) and through `fmi2DoStep` of
//! the FMU library, and for RigidSpacecraft beside a bare C DP5(4) of the same
//! physics and tolerance (`fmu/benches/bare/rigid_dp5.c`, compiled here with gcc
//! -O2), all measured in one run with their batches interleaved so that machine noise
//! hits them alike.
//!
//! Run: `cargo build --release --workspace && cargo bench -p attitude-fmu --bench step`
//! (the FMU column needs `target/release/libattitude_fmu.so`; without it the bench
//! says so and measures the rest). `--quick` runs fewer batches.

use std::ffi::{CString, c_char, c_void};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use attitude::models::CATALOG;
use attitude::simulator::Plant;
use attitude_fmu::fmi2::model_description::model_description_xml;

/// Steps per timed batch, and batches per measurement.
const STEPS_PER_BATCH: usize = 5_000;

/// One step taker: a closure advancing one communication step from step index k.
type Stepper<'a> = Box<dyn FnMut(u64) + 'a>;

/// p50, min and max ns per step over `batches` batches of each stepper, interleaved.
fn measure(steppers: &mut [Stepper<'_>], batches: usize, first_step: u64) -> Vec<(f64, f64, f64)> {
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(batches); steppers.len()];
    let mut k = vec![first_step; steppers.len()];
    for _ in 0..batches {
        for (i, step) in steppers.iter_mut().enumerate() {
            let start = Instant::now();
            for _ in 0..STEPS_PER_BATCH {
                step(k[i]);
                k[i] += 1;
            }
            samples[i].push(start.elapsed().as_nanos() as f64 / STEPS_PER_BATCH as f64);
        }
    }
    samples
        .into_iter()
        .map(|mut s| {
            s.sort_by(f64::total_cmp);
            (s[s.len() / 2], s[0], s[s.len() - 1])
        })
        .collect()
}

/// The FMU library as an importer loads it, with the model GUIDs from its own XML.
struct Fmu {
    lib: libloading::Library,
}

type Instantiate =
    unsafe extern "C" fn(*const c_char, i32, *const c_char, *const c_char, *const Callbacks, i32, i32) -> *mut c_void;
type Setup = unsafe extern "C" fn(*mut c_void, i32, f64, f64, i32, f64) -> i32;
type Simple = unsafe extern "C" fn(*mut c_void) -> i32;
type DoStep = unsafe extern "C" fn(*mut c_void, f64, f64, i32) -> i32;
type Free = unsafe extern "C" fn(*mut c_void);

#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    environment: *mut c_void,
}

impl Fmu {
    fn load() -> Option<Fmu> {
        let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .expect("fmu/ is a folder of the workspace");
        let path = workspace.join("target/release/libattitude_fmu.so");
        if !path.exists() {
            println!(
                "(no {}: run `cargo build --release --workspace` for the fmi2DoStep column)\n",
                path.display()
            );
            return None;
        }
        // SAFETY: our own library, whose initialisers have no preconditions.
        unsafe { libloading::Library::new(&path) }.ok().map(|lib| Fmu { lib })
    }

    /// The GUID of catalog model `index`, read from its modelDescription.xml as an
    /// importer reads it (written by this crate, of which the library is the build).
    fn guid(index: usize) -> Option<String> {
        let xml = model_description_xml(attitude_fmu::catalog::get(index)?.description);
        let start = xml.find(" guid=\"")? + 7;
        Some(xml[start..start + xml[start..].find('"')?].to_string())
    }

    /// A stepper calling fmi2DoStep on an initialised co-simulation instance, starting
    /// the experiment again (fmi2Reset) every `per_run` steps.
    fn stepper(&self, index: usize, h: f64, per_run: u64) -> Option<(Stepper<'_>, impl FnOnce() + '_)> {
        let guid = CString::new(Fmu::guid(index)?).ok()?;
        let callbacks = Box::leak(Box::new(Callbacks {
            logger: std::ptr::null(),
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            environment: std::ptr::null_mut(),
        }));
        // SAFETY: FMI 2.0 signatures of symbols the library exports.
        unsafe {
            let instantiate: libloading::Symbol<Instantiate> = self.lib.get(b"fmi2Instantiate").ok()?;
            let setup: libloading::Symbol<Setup> = self.lib.get(b"fmi2SetupExperiment").ok()?;
            let enter: libloading::Symbol<Simple> = self.lib.get(b"fmi2EnterInitializationMode").ok()?;
            let exit: libloading::Symbol<Simple> = self.lib.get(b"fmi2ExitInitializationMode").ok()?;
            let do_step: DoStep = *self.lib.get::<DoStep>(b"fmi2DoStep").ok()?;
            let free: Free = *self.lib.get::<Free>(b"fmi2FreeInstance").ok()?;
            let reset: Simple = *self.lib.get::<Simple>(b"fmi2Reset").ok()?;
            let (setup, enter, exit) = (*setup, *enter, *exit);
            let c = instantiate(c"bench".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), callbacks, 0, 0);
            let start = move || setup(c, 0, 0.0, 0.0, 0, 0.0) == 0 && enter(c) == 0 && exit(c) == 0;
            if c.is_null() || !start() {
                return None;
            }
            let step: Stepper<'_> = Box::new(move |k| {
                if k % per_run == 0 && k > 0 {
                    assert!(reset(c) == 0 && start(), "the FMU restarts its experiment");
                }
                let status = do_step(c, (k % per_run) as f64 * h, h, 1);
                assert_eq!(status, 0, "fmi2DoStep failed at step {k}");
            });
            Some((step, move || free(c)))
        }
    }
}

/// The bare C yardstick, compiled into a shared library with gcc -O2.
struct Bare {
    lib: libloading::Library,
}

impl Bare {
    fn build() -> Result<Bare, String> {
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/bare/rigid_dp5.c");
        let out: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bare_rigid_dp5.so");
        let status = Command::new("gcc")
            .args(["-O2", "-shared", "-fPIC", "-o"])
            .arg(&out)
            .arg(&source)
            .arg("-lm")
            .status()
            .map_err(|e| format!("cannot run gcc: {e}"))?;
        if !status.success() {
            return Err(format!("gcc failed on {}", source.display()));
        }
        // SAFETY: our own C file, with no initialisers.
        let lib = unsafe { libloading::Library::new(&out) }.map_err(|e| e.to_string())?;
        Ok(Bare { lib })
    }

    fn stepper(&self, h: f64) -> (Stepper<'_>, impl Fn() -> f64 + '_) {
        // SAFETY: the signatures of fmu/benches/bare/rigid_dp5.c.
        unsafe {
            let init: unsafe extern "C" fn() = *self.lib.get(b"bare_init").unwrap();
            let advance: unsafe extern "C" fn(f64, f64) = *self.lib.get(b"bare_advance").unwrap();
            let omega_x: unsafe extern "C" fn() -> f64 = *self.lib.get(b"bare_omega_x").unwrap();
            init();
            (
                Box::new(move |k| advance(k as f64 * h, (k + 1) as f64 * h)),
                move || omega_x(),
            )
        }
    }
}

/// Communication steps of length `h` in model `index`'s default experiment: a
/// stepper starts the experiment again when it reaches the stop time, so every
/// model is measured over its own example rather than beyond it.
fn steps_per_experiment(index: usize, h: f64) -> u64 {
    let x = CATALOG[index].description.default_experiment;
    (((x.stop_time - x.start_time) / h).floor() as u64).max(1)
}

/// A stepper owning a plant of catalog model `index` at its defaults, starting the
/// experiment again every `per_run` steps.
fn in_process(index: usize, h: f64, per_run: u64) -> Stepper<'static> {
    let create = CATALOG[index].create;
    let mut plant: Box<dyn Plant> = create().expect("a catalog model builds at its defaults");
    Box::new(move |k| {
        if k % per_run == 0 && k > 0 {
            plant = create().expect("a catalog model builds at its defaults");
        }
        plant.step(black_box(h)).expect("a default step succeeds")
    })
}

/// `--count bare|process|fmu N`: only N RigidSpacecraft steps of one stepper, for
/// counting instructions (`valgrind --tool=callgrind target/release/deps/step-* --count process 100000`;
/// the difference of two counts over the difference of their N is the cost of one step).
fn count(which: &str, n: u64) {
    let index = CATALOG
        .iter()
        .position(|e| e.description.name == "RigidSpacecraft")
        .expect("RigidSpacecraft is in the catalog");
    let h = 0.01;
    let bare;
    let fmu;
    let mut step: Stepper<'_> = match which {
        "bare" => {
            bare = Bare::build().expect("gcc builds the yardstick");
            bare.stepper(h).0
        }
        "process" => in_process(index, h, u64::MAX),
        "fmu" => {
            fmu = Fmu::load().expect("the FMU library is built");
            fmu.stepper(index, h, u64::MAX).expect("an instance").0
        }
        other => panic!("--count takes bare, process or fmu, not {other}"),
    };
    for k in 0..n {
        step(k);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--count") {
        let n = args.get(i + 2).and_then(|n| n.parse().ok()).unwrap_or(100_000);
        return count(args.get(i + 1).map_or("process", String::as_str), n);
    }
    let quick = args.iter().any(|a| a == "--quick");
    let batches = if quick { 5 } else { 31 };
    let fmu = Fmu::load();
    println!("Each model's default experiment (communication step, tolerance), restarted at its stop time;");
    println!("ns per step: p50 (min-max) over {batches} interleaved batches of {STEPS_PER_BATCH}\n");
    println!(
        "{:<28} {:>26} {:>26}",
        "model", "in process (dyn Plant)", "fmi2DoStep (C ABI)"
    );
    for (index, entry) in CATALOG.iter().enumerate() {
        let d = entry.description;
        let h = d.default_experiment.step_size;
        let per_run = steps_per_experiment(index, h);
        let process = in_process(index, h, per_run);
        let mut steppers = vec![process];
        let mut free = None;
        if let Some((step, f)) = fmu.as_ref().and_then(|f| f.stepper(index, h, per_run)) {
            steppers.push(step);
            free = Some(f);
        }
        // Warm up: the step size settles and the caches fill.
        let warm = measure(&mut steppers, 1, 0);
        black_box(warm);
        let r = measure(&mut steppers, batches, STEPS_PER_BATCH as u64);
        let cell = |i: usize| {
            r.get(i)
                .map_or("-".to_string(), |(p, lo, hi)| format!("{p:.1} ({lo:.0}-{hi:.0})"))
        };
        println!("{:<28} {:>26} {:>26}", d.name, cell(0), cell(1));
        drop(steppers);
        if let Some(f) = free {
            f();
        }
    }
    yardstick(fmu.as_ref(), batches);
}

/// RigidSpacecraft against the bare C DP5(4), side by side in one run.
fn yardstick(fmu: Option<&Fmu>, batches: usize) {
    let Some(index) = CATALOG.iter().position(|e| e.description.name == "RigidSpacecraft") else {
        return;
    };
    let bare = match Bare::build() {
        Ok(b) => b,
        Err(e) => {
            println!("\n(no bare yardstick: {e})");
            return;
        }
    };
    let h = 0.01;
    // Torque-free Ex. 13.2 is periodic: every stepper runs on past 40 s, none restarts.
    let (bare_step, bare_omega_x) = bare.stepper(h);
    let process = in_process(index, h, u64::MAX);
    let mut steppers = vec![bare_step, process];
    let mut free = None;
    if let Some((step, f)) = fmu.and_then(|f| f.stepper(index, h, u64::MAX)) {
        steppers.push(step);
        free = Some(f);
    }
    // 40 s of Ex. 13.2 first, as the chapter runs it: every stepper settles.
    black_box(measure(&mut steppers, 1, 0));
    let r = measure(&mut steppers, batches, STEPS_PER_BATCH as u64);
    println!("\nRigidSpacecraft (Ex. 13.2, rtol 1e-10) beside a bare C DP5(4) of the same physics, same run:");
    println!("  bare C (gcc -O2)        {:>8.1} ns   1.00x", r[0].0);
    println!("  in process (dyn Plant)  {:>8.1} ns   {:.2}x", r[1].0, r[1].0 / r[0].0);
    if r.len() > 2 {
        println!("  fmi2DoStep (C ABI)      {:>8.1} ns   {:.2}x", r[2].0, r[2].0 / r[0].0);
    }
    println!("  (bare omega_x after the run: {:.6})", bare_omega_x());
    drop(steppers);
    if let Some(f) = free {
        f();
    }
}

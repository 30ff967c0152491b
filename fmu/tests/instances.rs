//! Many instances and many loads of the packaged `.so`, as importers use it:
//! 100 instances of every model spread over 8 threads give, bit for bit, the results
//! of the same instances run one at a time, in Co-Simulation and Model Exchange of
//! both standards (no shared mutable state); and 1000 cycles of dlopen, instantiate
//! (FMI 2.0 and 3.0), step, free and dlclose leave no memory and no file descriptor
//! behind (glibc's `mallinfo2`, `/proc/self/fd`).

mod common;

use std::ffi::{CString, c_char, c_void};
use std::ptr::{null, null_mut};

use attitude_fmu::interface::Interface;
use attitude_fmu::variables::Slot;
use common::*;
use libloading::Library;

/// The two tests load the same file: one at a time, so the cycles really load and
/// unload it rather than count references to a copy the other test holds.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

const INSTANCES: usize = 100;
const THREADS: usize = 8;
const STEPS: usize = 60;
const H: f64 = 0.01;

type Inst2 = unsafe extern "C" fn(
    *const c_char,
    i32,
    *const c_char,
    *const c_char,
    *const fmi2CallbackFunctions,
    i32,
    i32,
) -> *mut c_void;
type Setup2 = unsafe extern "C" fn(*mut c_void, i32, f64, f64, i32, f64) -> i32;
type Simple = unsafe extern "C" fn(*mut c_void) -> i32;
type Free = unsafe extern "C" fn(*mut c_void);
type GetSet = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64) -> i32;
type GetSet3 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64, usize) -> i32;
type DoStep2 = unsafe extern "C" fn(*mut c_void, f64, f64, i32) -> i32;
type Vector = unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> i32;
type SetTime = unsafe extern "C" fn(*mut c_void, f64) -> i32;
type Completed2 = unsafe extern "C" fn(*mut c_void, i32, *mut i32, *mut i32) -> i32;
type InstCs3 = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    u8,
    u8,
    *const u32,
    usize,
    *mut c_void,
    *const c_void,
    *const c_void,
) -> *mut c_void;
type InstMe3 = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    *mut c_void,
    *const c_void,
) -> *mut c_void;
type Enter3 = unsafe extern "C" fn(*mut c_void, u8, f64, f64, u8, f64) -> i32;
type DoStep3 = unsafe extern "C" fn(*mut c_void, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> i32;
type Completed3 = unsafe extern "C" fn(*mut c_void, u8, *mut u8, *mut u8) -> i32;

/// The functions a run needs, resolved from the library.
struct Api {
    inst2: Inst2,
    setup2: Setup2,
    enter2: Simple,
    exit2: Simple,
    ct2: Simple,
    free2: Free,
    get2: GetSet,
    set2: GetSet,
    step2: DoStep2,
    time2: SetTime,
    states2: Vector,
    der2: Vector,
    completed2: Completed2,
    cs3: InstCs3,
    me3: InstMe3,
    enter3: Enter3,
    exit3: Simple,
    ct3: Simple,
    free3: Free,
    get3: GetSet3,
    set3: GetSet3,
    step3: DoStep3,
    time3: SetTime,
    states3: Vector,
    der3: Vector,
    completed3: Completed3,
}

macro_rules! sym {
    ($lib:expr, $name:literal) => {
        unsafe { *$lib.get($name.as_bytes()).unwrap_or_else(|e| panic!("{}: {e}", $name)) }
    };
}

impl Api {
    fn new(lib: &Library) -> Api {
        Api {
            inst2: sym!(lib, "fmi2Instantiate"),
            setup2: sym!(lib, "fmi2SetupExperiment"),
            enter2: sym!(lib, "fmi2EnterInitializationMode"),
            exit2: sym!(lib, "fmi2ExitInitializationMode"),
            ct2: sym!(lib, "fmi2EnterContinuousTimeMode"),
            free2: sym!(lib, "fmi2FreeInstance"),
            get2: sym!(lib, "fmi2GetReal"),
            set2: sym!(lib, "fmi2SetReal"),
            step2: sym!(lib, "fmi2DoStep"),
            time2: sym!(lib, "fmi2SetTime"),
            states2: sym!(lib, "fmi2SetContinuousStates"),
            der2: sym!(lib, "fmi2GetDerivatives"),
            completed2: sym!(lib, "fmi2CompletedIntegratorStep"),
            cs3: sym!(lib, "fmi3InstantiateCoSimulation"),
            me3: sym!(lib, "fmi3InstantiateModelExchange"),
            enter3: sym!(lib, "fmi3EnterInitializationMode"),
            exit3: sym!(lib, "fmi3ExitInitializationMode"),
            ct3: sym!(lib, "fmi3EnterContinuousTimeMode"),
            free3: sym!(lib, "fmi3FreeInstance"),
            get3: sym!(lib, "fmi3GetFloat64"),
            set3: sym!(lib, "fmi3SetFloat64"),
            step3: sym!(lib, "fmi3DoStep"),
            time3: sym!(lib, "fmi3SetTime"),
            states3: sym!(lib, "fmi3SetContinuousStates"),
            der3: sym!(lib, "fmi3GetContinuousStateDerivatives"),
            completed3: sym!(lib, "fmi3CompletedIntegratorStep"),
        }
    }
}

/// One instance's whole run: instantiate, initialize with inputs that depend on
/// `seed`, step, read every Real value after each step, free.
fn run(api: &Api, standard: u32, interface: Interface, model: usize, seed: usize) -> Vec<f64> {
    let e = attitude_fmu::catalog::get(model).unwrap();
    let d = e.description;
    let token = CString::new(attitude_fmu::guid::guid(d)).unwrap();
    let name = CString::new(format!("i{seed}")).unwrap();
    let layout = if standard == 2 {
        attitude_fmu::fmi2::common::layout(d)
    } else {
        attitude_fmu::fmi3::common::layout(d)
    };
    let inputs: Vec<u32> = (0..d.inputs.len()).map(|i| layout.vr(Slot::Input(i))).collect();
    let u: Vec<f64> = d
        .inputs
        .iter()
        .map(|v| v.start + 0.01 * v.nominal * seed as f64)
        .collect();
    let reals: Vec<u32> = layout
        .all()
        .filter(|(_, s)| layout.ty(*s) == attitude::model::VariableType::Real && !matches!(s, Slot::Time))
        .map(|(vr, _)| vr)
        .collect();
    let states: Vec<u32> = (0..d.states.len()).map(|i| layout.vr(Slot::State(i))).collect();
    let callbacks = Capture::null_logger();
    let mut out = Vec::with_capacity(STEPS * reals.len());
    let mut values = vec![0.0; reals.len()];
    unsafe {
        let me = interface == Interface::ModelExchange;
        let c = if standard == 2 {
            (api.inst2)(name.as_ptr(), i32::from(!me), token.as_ptr(), null(), &*callbacks, 0, 0)
        } else if me {
            (api.me3)(name.as_ptr(), token.as_ptr(), null(), 0, 0, null_mut(), null())
        } else {
            (api.cs3)(
                name.as_ptr(),
                token.as_ptr(),
                null(),
                0,
                0,
                0,
                0,
                null(),
                0,
                null_mut(),
                null(),
                null(),
            )
        };
        assert!(!c.is_null());
        let ok = |s: i32| assert_eq!(s, 0);
        if standard == 2 {
            ok((api.setup2)(c, 1, 1e-10, 0.0, 0, 0.0));
            ok((api.enter2)(c));
            ok((api.set2)(c, inputs.as_ptr(), inputs.len(), u.as_ptr().cast_mut()));
            ok((api.exit2)(c));
            if me {
                ok((api.ct2)(c));
            }
        } else {
            ok((api.enter3)(c, 1, 1e-10, 0.0, 0, 0.0));
            ok((api.set3)(
                c,
                inputs.as_ptr(),
                inputs.len(),
                u.as_ptr().cast_mut(),
                u.len(),
            ));
            ok((api.exit3)(c));
            if me {
                ok((api.ct3)(c));
            }
        }
        let get = |vrs: &[u32], v: &mut [f64]| {
            if standard == 2 {
                ok((api.get2)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()))
            } else {
                ok((api.get3)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()))
            }
        };
        let mut x = vec![0.0; states.len()];
        let mut dx = vec![0.0; states.len()];
        for k in 0..STEPS {
            let t = k as f64 * H;
            if !me {
                if standard == 2 {
                    ok((api.step2)(c, t, H, 1));
                } else {
                    let (mut a, mut b, mut cc, mut last) = (0, 0, 0, 0.0);
                    ok((api.step3)(c, t, H, 1, &mut a, &mut b, &mut cc, &mut last));
                }
            } else {
                // Explicit Euler of the importer's own.
                get(&states, &mut x);
                if standard == 2 {
                    ok((api.der2)(c, dx.as_mut_ptr(), dx.len()));
                } else {
                    ok((api.der3)(c, dx.as_mut_ptr(), dx.len()));
                }
                for i in 0..x.len() {
                    x[i] += H * dx[i];
                }
                if standard == 2 {
                    ok((api.time2)(c, t + H));
                    ok((api.states2)(c, x.as_ptr().cast_mut(), x.len()));
                    let (mut a, mut b) = (0, 0);
                    ok((api.completed2)(c, 1, &mut a, &mut b));
                } else {
                    ok((api.time3)(c, t + H));
                    ok((api.states3)(c, x.as_ptr().cast_mut(), x.len()));
                    let (mut a, mut b) = (0, 0);
                    ok((api.completed3)(c, 1, &mut a, &mut b));
                }
            }
            get(&reals, &mut values);
            out.extend_from_slice(&values);
        }
        if standard == 2 { (api.free2)(c) } else { (api.free3)(c) }
    }
    out
}

#[test]
fn a_hundred_instances_on_eight_threads_equal_one_at_a_time() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let lib = unsafe { Library::new(packaged_library_path()) }.unwrap();
    let api = Api::new(&lib);
    let models = attitude_fmu::catalog::count();
    for standard in [2, 3] {
        for interface in [Interface::CoSimulation, Interface::ModelExchange] {
            let sequential: Vec<Vec<f64>> = (0..INSTANCES)
                .map(|i| run(&api, standard, interface, i % models, i))
                .collect();
            let parallel: Vec<(usize, Vec<f64>)> = std::thread::scope(|s| {
                let handles: Vec<_> = (0..THREADS)
                    .map(|t| {
                        let api = &api;
                        s.spawn(move || {
                            (t..INSTANCES)
                                .step_by(THREADS)
                                .map(|i| (i, run(api, standard, interface, i % models, i)))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
            });
            assert_eq!(parallel.len(), INSTANCES);
            for (i, rows) in parallel {
                assert_bits_eq(
                    &format!("FMI {standard} {interface:?} instance {i}"),
                    &rows,
                    &sequential[i],
                );
            }
            // The runs differ from each other (their inputs do), so equality means something.
            assert_ne!(sequential[0], sequential[models]);
        }
    }
}

#[repr(C)]
#[derive(Default)]
struct Mallinfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

unsafe extern "C" {
    fn mallinfo2() -> Mallinfo2;
}

/// Bytes allocated from glibc now (small blocks plus mmapped ones).
fn allocated() -> usize {
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

fn open_fds() -> usize {
    std::fs::read_dir("/proc/self/fd").unwrap().count()
}

fn cycle(path: &std::path::Path) {
    let lib = unsafe { Library::new(path) }.unwrap();
    let api = Api::new(&lib);
    for standard in [2, 3] {
        std::hint::black_box(run(&api, standard, Interface::CoSimulation, 0, 1).len());
    }
    drop(lib);
}

#[test]
fn a_thousand_load_instantiate_free_unload_cycles_leak_nothing() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let path = packaged_library_path();
    // Warm up: the first loads fill caches of the dynamic loader and of this process.
    for _ in 0..50 {
        cycle(&path);
    }
    let (bytes, fds) = (allocated(), open_fds());
    for _ in 0..1000 {
        cycle(&path);
    }
    let (grown, fds_after) = (allocated().saturating_sub(bytes), open_fds());
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
    let mapped = maps.lines().filter(|l| l.ends_with(path.to_str().unwrap())).count();
    println!(
        "after 1000 cycles: {grown} bytes more allocated, {fds} -> {fds_after} open files, {mapped} mappings of the library left"
    );
    assert!(grown < 64 * 1024, "1000 cycles leaked {grown} bytes");
    assert_eq!(fds_after, fds, "file descriptors leaked");
}

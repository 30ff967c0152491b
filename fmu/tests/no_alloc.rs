//! The hot path allocates nothing: SetReal, GetReal right after it (a loop solver's
//! read of the feed-through), DoStep and GetReal, called through the exported
//! functions (linked as the rlib, so a counting global allocator sees every
//! allocation the FMU code makes).

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::sync::atomic::{AtomicUsize, Ordering};

use attitude_fmu::fmi2::co_simulation::*;
use attitude_fmu::fmi2::common::*;
use attitude_fmu::fmi2::types::*;
use attitude_fmu::variables::Slot;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only this test's thread is counted: the test harness's own thread may
    // allocate at any moment.
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTED.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn set_step_get_do_not_allocate() {
    COUNTED.with(|c| c.set(true));
    for entry in attitude_fmu::catalog::entries() {
        let d = entry.description;
        let guid = CString::new(attitude_fmu::guid::guid(d)).unwrap();
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let ok = fmi2Status::fmi2OK;
        unsafe {
            let counted = ALLOCATIONS.load(Ordering::SeqCst);
            let c = fmi2Instantiate(
                c"alloc".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            // The counter sees the FMU's allocations (instantiation makes some).
            assert!(ALLOCATIONS.load(Ordering::SeqCst) > counted);
            assert_eq!(fmi2SetupExperiment(c, 1, 1e-10, 0.0, 0, 0.0), ok);
            assert_eq!(fmi2EnterInitializationMode(c), ok);
            assert_eq!(fmi2ExitInitializationMode(c), ok);
            let layout = attitude_fmu::fmi2::common::layout(d);
            let all: Vec<u32> = layout
                .all()
                .filter(|(_, s)| layout.ty(*s) == attitude::model::VariableType::Real)
                .map(|(vr, _)| vr)
                .collect();
            let inputs: Vec<u32> = (0..d.inputs.len()).map(|i| layout.vr(Slot::Input(i))).collect();
            let mut y = vec![0.0; all.len()];
            let u = vec![0.25; inputs.len()];
            // Warm up once (first-use initialization is not the hot path).
            assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), ok);
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            for k in 1..200 {
                assert_eq!(fmi2SetReal(c, inputs.as_ptr(), inputs.len(), u.as_ptr()), ok);
                assert_eq!(fmi2GetReal(c, all.as_ptr(), all.len(), y.as_mut_ptr()), ok);
                assert_eq!(fmi2DoStep(c, k as f64 * 0.01, 0.01, 1), ok);
                assert_eq!(fmi2GetReal(c, all.as_ptr(), all.len(), y.as_mut_ptr()), ok);
            }
            let after = ALLOCATIONS.load(Ordering::SeqCst);
            assert_eq!(
                after - before,
                0,
                "{}: {} allocations in 199 steps",
                d.name,
                after - before
            );
            assert!(y.iter().all(|v| v.is_finite()));
            fmi2FreeInstance(c);
        }
    }
}

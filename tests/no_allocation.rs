//! A communication step allocates nothing: counted by a global allocator that records
//! allocations made on the counting thread only (tests run in parallel threads).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use attitude::integrator::Method;
use attitude::models::create_plant;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|n| n.set(n.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> u64 {
    COUNT.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(|n| n.get())
}

#[test]
fn stepping_and_reading_outputs_allocate_nothing() {
    for method in [Method::Dopri5 { rtol: 1e-10 }, Method::Rk4 { max_step: 0.001 }] {
        let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
        p.set_method(method).unwrap();
        let mut y = vec![0.0; 23];
        p.step(0.01).unwrap();
        let n = allocations_during(|| {
            for k in 0..1000 {
                p.set_inputs(&[(k as f64).sin(), 0.0, -1.0]).unwrap();
                p.step(0.01).unwrap();
                p.all_outputs(&mut y);
            }
        });
        assert_eq!(n, 0, "{method:?}: {n} allocations in 1000 steps");
    }
    // The counter works: a Vec allocates.
    assert_eq!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 10]))), 1);
}

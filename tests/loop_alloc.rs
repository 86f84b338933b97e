//! The closed loop (sensor, controller, dead-zone, mj_step, checks, trace) allocates nothing
//! per tick: a 2 s run makes exactly as many allocations as a 1 s run (the trace is
//! reserved up front, MuJoCo steps in its own arena).
#![allow(unsafe_code)]
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use harness::model::{Gantry, Substeps};
use harness::sim::{AxisLoop, LoopSpec};
use rust_ctrl::{Diarc, DiarcParams};

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a plain thread-local Cell.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn allocations_do_not_grow_with_run_length() {
    let g = Gantry::load(&harness::default_model_path(), 2e-4, Substeps::Count(1)).unwrap();
    let mut lp = AxisLoop::new(&g);
    let mut c3 = Diarc::new(DiarcParams::default()).unwrap();
    let mut count = |duration: f64| {
        let spec = LoopSpec { duration, metric_period: 0.5, ..LoopSpec::paper() };
        let before = ALLOCS.with(|c| c.get());
        let r = lp.run(&spec, &mut c3).unwrap();
        let n = ALLOCS.with(|c| c.get()) - before;
        assert_eq!(r.trace.len(), spec.steps());
        n
    };
    let (one, two) = (count(1.0), count(2.0));
    assert_eq!(one, two, "1 s: {one} allocations, 2 s: {two}");
}

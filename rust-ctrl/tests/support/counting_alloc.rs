//! A counting global allocator for allocation tests, per thread (so that parallel tests do
//! not disturb each other). Included by `rust-ctrl/tests/alloc.rs` and `tests/it/main.rs` (for `tests/it/loop_alloc.rs`)
//! with `#[path]`: one file, two test crates.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a plain thread-local Cell.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        let _ = BYTES.try_with(|c| c.set(c.get() + layout.size()));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        let _ = BYTES.try_with(|c| c.set(c.get() + new));
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// The allocations this thread makes while `f` runs.
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCS.with(|c| c.get());
    f();
    ALLOCS.with(|c| c.get()) - before
}

/// The allocations this thread makes while `f` runs, and the bytes they ask for (a
/// reallocation counts its new size).
#[allow(dead_code)]
pub fn allocated_in(f: impl FnOnce()) -> (usize, usize) {
    let (a, b) = (ALLOCS.with(|c| c.get()), BYTES.with(|c| c.get()));
    f();
    (ALLOCS.with(|c| c.get()) - a, BYTES.with(|c| c.get()) - b)
}

//! A global allocator for tests that counts the heap allocations (and
//! reallocations) made on the thread that switched counting on, and passes
//! every call to the system allocator. Included by the crates' allocation
//! tests with `#[path = ".../test-support/counting_alloc.rs"] mod counting_alloc;`.
//!
//! Use: `COUNT.with(|c| c.set(0)); ACTIVE.with(|a| a.set(true));` … the code
//! under test … `ACTIVE.with(|a| a.set(false)); COUNT.with(|c| c.get())`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Counting is on for this thread (the test harness's other threads
    /// allocate at unpredictable times and are not counted).
    pub static ACTIVE: Cell<bool> = const { Cell::new(false) };
    /// Allocations counted on this thread.
    pub static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    let _ = ACTIVE.try_with(|a| {
        if a.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, s: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(p, l, s) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

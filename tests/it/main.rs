//! teq's integration tests, one binary (ripgrep's layout): the command line end to end, known
//! answers against closed forms from the literature, properties, figures, and the allocation
//! count of the step loop.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod algebra;
mod alloc;
mod alpha_methods;
mod bad_inputs;
mod baselines;
mod bdf2_bathe;
mod bitwise;
mod bounded;
mod cli;
mod conventions;
mod convergence;
mod doc_examples;
mod extremes;
mod floors;
mod fuzz;
mod governing;
mod hard;
mod held_out_alpha;
mod huge_steps;
mod interrupt;
mod limits;
mod method_params;
mod modes;
mod order_reduction;
mod overflow_maps;
mod plot;
mod properties;
mod scale;
mod systems;
mod table;
mod time_dependent;

/// A global allocator that counts allocations per thread, so that a test measures only its
/// own thread whatever the other tests (run in parallel by libtest) allocate.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: a thread being torn down has no counter left, and must still allocate.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, new) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made so far on the calling thread.
pub fn allocations_on_this_thread() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// The teq binary under test.
pub fn teq() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("teq").unwrap()
}

/// The standard output of a teq command that must succeed (its stderr in the failure).
pub fn stdout_of(cmd: &mut assert_cmd::Command) -> Vec<u8> {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// `teq limits -e spring -m M` refuses the method name `m` as a usage error (exit 2, no
/// panic) with every piece of `has` in its message; the message, for further checks.
pub fn method_refused(m: &str, has: &[&str]) -> String {
    let out = teq()
        .args(["limits", "-e", "spring", "-m", m])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{m}: {err}");
    assert!(!err.contains("panicked"), "{m}: {err}");
    for h in has {
        assert!(err.contains(h), "{m}: no '{h}' in {err}");
    }
    err
}

/// K of a chain of n unit masses and unit springs fixed at both ends, as an inline matrix.
pub fn fixed_chain(n: usize) -> String {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let r: Vec<&str> = (0..n)
                .map(|j| match i.abs_diff(j) {
                    0 => "2",
                    1 => "-1",
                    _ => "0",
                })
                .collect();
            format!("[{}]", r.join(","))
        })
        .collect();
    format!("[{}]", rows.join(","))
}

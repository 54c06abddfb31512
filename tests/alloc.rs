//! The step loop allocates nothing: a counting global allocator sees the same number of
//! allocations for a run of 10 steps and a run of 10 000 steps, for every method.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use teq::analysis::run::integrate;
use teq::equations::{AnyEquation, Equation, Params};
use teq::methods::{Method, MethodOptions, all_names};
use teq::{with_equation, with_stepper};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(m: &Method, eq: &AnyEquation, steps: u64) -> usize {
    with_equation!(eq, e => {
        let s = m.stepper(eq.name(), e.dim_x(), e.dim_v()).unwrap();
        with_stepper!(s, s => {
            let before = ALLOCS.load(Ordering::Relaxed);
            let out = integrate(e, &mut s, 0.01, steps, None);
            let after = ALLOCS.load(Ordering::Relaxed);
            assert!(out.failure.is_none());
            after - before
        })
    })
}

#[test]
fn the_step_loop_allocates_nothing() {
    for name in ["spring", "oscillator", "damping"] {
        let eq = AnyEquation::from_name(name, &Params::default()).unwrap();
        for n in all_names() {
            let m = Method::from_name(n, &MethodOptions::default()).unwrap();
            let (short, long) = (allocations(&m, &eq, 10), allocations(&m, &eq, 10_000));
            assert_eq!(
                short, long,
                "{n} on {name}: {short} allocations for 10 steps, {long} for 10000"
            );
        }
    }
}

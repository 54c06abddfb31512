//! The step loop allocates nothing: the same number of allocations for a run of 10 steps and a
//! run of 10 000 steps, for every method, counted on this test's own thread only (the counting
//! allocator in main.rs keeps one counter per thread, so other tests cannot disturb it).

use teq::analysis::run::{RunPlan, integrate};
use teq::equations::{AnyEquation, Params};
use teq::methods::{Method, MethodOptions, all_names};
use teq::{with_equation, with_stepper};

use super::allocations_on_this_thread;

fn allocations(m: &Method, eq: &AnyEquation, steps: u64) -> usize {
    with_equation!(eq, e => {
        let s = m.stepper::<_, f64>(e).unwrap();
        with_stepper!(s, s => {
            let plan = RunPlan::new(0.01, steps);
            let before = allocations_on_this_thread();
            let out = integrate(e, &mut s, &plan);
            let after = allocations_on_this_thread();
            assert!(out.failure.is_none());
            after - before
        })
    })
}

#[test]
fn the_step_loop_allocates_nothing() {
    for name in ["spring", "oscillator", "damping", "scalar", "constant"] {
        let eq = AnyEquation::from_name(name, &Params::default()).unwrap();
        for n in all_names() {
            let m = Method::from_name(n, &MethodOptions::default()).unwrap();
            if m.applies_to(&eq).is_err() {
                continue;
            }
            let (short, long) = (allocations(&m, &eq, 10), allocations(&m, &eq, 10_000));
            assert_eq!(
                short, long,
                "{n} on {name}: {short} allocations for 10 steps, {long} for 10000"
            );
        }
    }
}

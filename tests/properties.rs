//! Property: the probed one-step map reproduces the stepper on any state (the map is affine
//! for every method on every linear equation), so analyses built on it see the real method.

use proptest::prelude::*;
use teq::analysis::stepmap::probe;
use teq::equations::{AnyEquation, Equation, Params};
use teq::methods::{Counts, Method, MethodOptions, Stepper, all_names};
use teq::{with_equation, with_stepper};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn probed_map_reproduces_a_step(
        method in 0..all_names().len(),
        k in 0.1f64..10.0,
        d in 0.0f64..3.0,
        g in -10.0f64..10.0,
        h in 0.01f64..3.0,
        z0 in proptest::collection::vec(-5.0f64..5.0, 3),
    ) {
        let m = Method::from_name(all_names()[method], &MethodOptions::default()).unwrap();
        for eq in [
            AnyEquation::from_name("oscillator", &Params { k: Some(k), d: Some(d), ..Params::default() }).unwrap(),
            AnyEquation::from_name("constant", &Params { g: Some(g), ..Params::default() }).unwrap(),
        ] {
            with_equation!(&eq, e => {
                let s = m.stepper(eq.name(), e.dim_x(), e.dim_v()).unwrap();
                with_stepper!(s, s => {
                    let map = probe(e, &mut s, h).unwrap();
                    let n = s.state_len();
                    let mut z: Vec<f64> = z0.iter().copied().take(n).collect();
                    let predicted = &map.matrix * nalgebra::DVector::from_column_slice(&z) + &map.offset;
                    s.step(e, 0.0, &mut z, &mut Counts::default()).unwrap();
                    for i in 0..n {
                        let scale = 1.0 + z[i].abs() + map.matrix.row(i).abs().sum() * 5.0;
                        prop_assert!((predicted[i] - z[i]).abs() <= 1e-12 * scale, "{} component {i}: {} vs {}", m.name, predicted[i], z[i]);
                    }
                    Ok::<(), TestCaseError>(())
                })?;
            });
        }
    }
}

//! Property: the probed one-step map reproduces the stepper on any state (the map is linear
//! for every method on every linear mode), so analyses built on it see the real method.

use proptest::prelude::*;
use teq::analysis::spectral::probe;
use teq::equations::{AnyEquation, Params};
use teq::methods::{Counts, Method, MethodOptions, Stepper, all_names};
use teq::{with_equation, with_stepper};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn probed_map_reproduces_a_step(
        method in 0..all_names().len(),
        k in 0.1f64..10.0,
        d in 0.0f64..3.0,
        h in 0.01f64..3.0,
        z0 in proptest::collection::vec(-5.0f64..5.0, 4),
    ) {
        let m = Method::from_name(all_names()[method], &MethodOptions::default()).unwrap();
        let eq = AnyEquation::from_name("oscillator", &Params { k: Some(k), d: Some(d), ..Params::default() }).unwrap();
        with_equation!(&eq, e => {
            let s = m.stepper::<_, f64>(e).unwrap();
            with_stepper!(s, s => {
                let (map, n, _) = probe(e, &mut s, h).unwrap();
                let mut z = s.new_state(e);
                AsMut::<[f64]>::as_mut(&mut z).copy_from_slice(&z0[..n]);
                let predicted: Vec<f64> = (0..n).map(|i| (0..n).map(|j| map[i * n + j] * z0[j]).sum()).collect();
                s.step(e, 0.0, &mut z, &mut Counts::default()).unwrap();
                for i in 0..n {
                    let zi = AsRef::<[f64]>::as_ref(&z)[i];
                    let scale = 1.0 + zi.abs() + (0..n).map(|j| map[i * n + j].abs()).sum::<f64>() * 5.0;
                    prop_assert!((predicted[i] - zi).abs() <= 1e-12 * scale, "{} component {i}: {} vs {}", m.name, predicted[i], zi);
                }
                Ok::<(), TestCaseError>(())
            })?;
        });
    }
}

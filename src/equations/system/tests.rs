//! The exact solution by the action of the exponential against the modal closed form.

use super::{Exact, SecondOrder, SystemSpec};
use crate::equations::Equation;
use crate::input::MatrixData;
use crate::linalg::Csr;
use crate::linalg::expm::ExpAction;

/// A chain of `n` unit masses between fixed walls, springs of stiffness `k`.
fn chain(n: usize, k: f64) -> Csr {
    let mut t = Vec::new();
    for i in 0..n {
        t.push((i, i, 2.0 * k));
        if i + 1 < n {
            t.push((i, i + 1, -k));
            t.push((i + 1, i, -k));
        }
    }
    Csr::from_triplets(n, n, &t)
}

/// The five-point Laplacian of an `m x m` grid (fixed boundary), times `k`.
fn grid(m: usize, k: f64) -> Csr {
    let id = |i: usize, j: usize| i * m + j;
    let mut t = Vec::new();
    for i in 0..m {
        for j in 0..m {
            t.push((id(i, j), id(i, j), 4.0 * k));
            if i + 1 < m {
                t.push((id(i, j), id(i + 1, j), -k));
                t.push((id(i + 1, j), id(i, j), -k));
            }
            if j + 1 < m {
                t.push((id(i, j), id(i, j + 1), -k));
                t.push((id(i, j + 1), id(i, j), -k));
            }
        }
    }
    Csr::from_triplets(m * m, m * m, &t)
}

fn system(k: Csr, mass: Option<Vec<f64>>, rayleigh: Option<(f64, f64)>) -> SecondOrder {
    let n = k.rows;
    SecondOrder::new(SystemSpec {
        mass: mass.map(|d| {
            MatrixData::Sparse(Csr::from_triplets(
                n,
                n,
                &d.iter()
                    .enumerate()
                    .map(|(i, v)| (i, i, *v))
                    .collect::<Vec<_>>(),
            ))
        }),
        stiffness: MatrixData::Sparse(k),
        damping: None,
        rayleigh,
        x0: None,
        v0: Some((0..n).map(|i| ((i * 13) % 7) as f64 / 7.0 - 0.4).collect()),
    })
    .expect("a valid system")
}

/// The largest error, relative to the largest size of the state, of `exp(tJ) y0` advanced
/// sample to sample (`t_k = k dt`) by the action, against the modal closed form at each
/// `t_k`.
fn worst_against_modal(s: &SecondOrder, dt: f64, samples: u64) -> f64 {
    assert!(
        matches!(s.exact, Some(Exact::Modal { .. })),
        "a modal system"
    );
    let a = ExpAction::new(&s.jacobian_csr()).unwrap();
    let n = s.n;
    let mut y: Vec<f64> = s.x0.iter().chain(&s.v0).copied().collect();
    let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
    let (mut worst, mut size) = (0.0f64, 0.0f64);
    for k in 1..=samples {
        a.apply(dt, &mut y);
        s.exact(k as f64 * dt, &mut x, &mut v);
        let err = x
            .iter()
            .chain(&v)
            .zip(&y)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        size = size.max(x.iter().chain(&v).fold(0.0f64, |m, p| m.max(p.abs())));
        worst = worst.max(err);
    }
    worst / size
}

#[test]
fn the_action_matches_the_modal_solution_on_a_200_mass_chain() {
    // omega up to 2 sqrt(k) = 20: 30 periods of the stiffest mode in 50 samples.
    let undamped = system(chain(200, 100.0), None, None);
    let w = worst_against_modal(&undamped, 0.2, 50);
    eprintln!("chain, undamped: {w:.2e}");
    assert!(w < 1e-12, "undamped chain: {w:.2e}");
    let damped = system(
        chain(200, 100.0),
        Some((0..200).map(|i| 1.0 + (i % 3) as f64).collect()),
        Some((0.1, 1e-3)),
    );
    let w = worst_against_modal(&damped, 0.2, 50);
    eprintln!("chain, Rayleigh, masses 1-3: {w:.2e}");
    assert!(w < 1e-12, "damped chain: {w:.2e}");
}

#[test]
fn the_action_matches_the_modal_solution_on_a_grid() {
    let g = system(grid(15, 50.0), None, Some((0.0, 2e-3)));
    let w = worst_against_modal(&g, 0.05, 100);
    eprintln!("grid: {w:.2e}");
    assert!(w < 1e-12, "grid: {w:.2e}");
}

#[test]
fn a_large_system_has_its_exact_solution_by_the_action() {
    let s = system(chain(3000, 1.0), None, Some((0.01, 0.0)));
    assert!(matches!(s.exact, Some(Exact::Action(_))));
    assert!(s.has_exact());
    // exact(t) from the start and exact_advance from t/2 agree.
    let (mut x1, mut v1) = (vec![0.0; s.n], vec![0.0; s.n]);
    s.exact(3.0, &mut x1, &mut v1);
    let (mut x2, mut v2) = (vec![0.0; s.n], vec![0.0; s.n]);
    s.exact(1.5, &mut x2, &mut v2);
    s.exact_advance(3.0, 1.5, &mut x2, &mut v2);
    let d = x1
        .iter()
        .chain(&v1)
        .zip(x2.iter().chain(&v2))
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(d < 1e-13, "{d:e}");
    assert!(s.exact_work(1.0) > s.exact_work(0.1));
}

//! Bit-for-bit results of the step loop: RK4 and symplectic Euler as teq runs them (`run`, the
//! loop of `sweep`, `order` and `work`) against plain loops written here with the same
//! operations in the same order, and no fused multiply-add. IEEE 754 rounds each of these
//! operations exactly, so equal bits here mean equal bits on any x86-64 CPU; a build that
//! contracted `a * b + c` into one FMA rounds once instead of twice and fails (the FMA loops
//! below show that it would be seen).

use teq::analysis::run::{RunPlan, run};
use teq::equations::{AnyEquation, Params};
use teq::methods::{Method, MethodOptions};

/// The oscillator `x'' = -K x - D v` from `(x0, v0)`.
#[derive(Clone, Copy, Debug)]
struct Case {
    k: f64,
    d: f64,
    x0: f64,
    v0: f64,
    h: f64,
    steps: u64,
}

const CASES: [Case; 4] = [
    Case {
        k: 1.0,
        d: 0.0,
        x0: 1.0,
        v0: 0.0,
        h: 1e-3,
        steps: 100_000,
    },
    Case {
        k: 7.3,
        d: 0.0,
        x0: -0.4,
        v0: 2.5,
        h: 0.013,
        steps: 20_000,
    },
    Case {
        k: 2.0,
        d: 0.3,
        x0: 1.0,
        v0: -1.0,
        h: 0.01,
        steps: 5_000,
    },
    Case {
        k: 0.61,
        d: 1.7,
        x0: 0.25,
        v0: 3.0,
        h: 0.37,
        steps: 333,
    },
];

/// The acceleration as the oscillator evaluates it: `(-K) x`, minus `D v` when damped.
fn accel(c: &Case, x: f64, v: f64) -> f64 {
    let spring = -c.k * x;
    if c.d == 0.0 { spring } else { spring - c.d * v }
}

/// Classic RK4 on `y = (x, v)`, `y' = (v, a(x, v))`: stage `Y_i = y + (h a_ij) K_j` (one
/// nonzero `a_ij` a row), then `y += (h b_i) K_i` for `i = 1..4` in turn.
fn rk4(c: &Case) -> (f64, f64) {
    let h = c.h;
    let (a2, a3, a4) = (h * 0.5, h * 0.5, h * 1.0);
    let b = [
        h * (1.0 / 6.0),
        h * (1.0 / 3.0),
        h * (1.0 / 3.0),
        h * (1.0 / 6.0),
    ];
    let (mut x, mut v) = (c.x0, c.v0);
    for _ in 0..c.steps {
        let k1 = (v, accel(c, x, v));
        let y2 = (x + a2 * k1.0, v + a2 * k1.1);
        let k2 = (y2.1, accel(c, y2.0, y2.1));
        let y3 = (x + a3 * k2.0, v + a3 * k2.1);
        let k3 = (y3.1, accel(c, y3.0, y3.1));
        let y4 = (x + a4 * k3.0, v + a4 * k3.1);
        let k4 = (y4.1, accel(c, y4.0, y4.1));
        for (bi, k) in b.into_iter().zip([k1, k2, k3, k4]) {
            x += bi * k.0;
            v += bi * k.1;
        }
    }
    (x, v)
}

/// Symplectic Euler, velocity first: `v += h a(x, v)`, then `x += h v`.
fn symplectic_euler(c: &Case) -> (f64, f64) {
    let (mut x, mut v) = (c.x0, c.v0);
    for _ in 0..c.steps {
        v += c.h * accel(c, x, v);
        x += c.h * v;
    }
    (x, v)
}

/// The same symplectic Euler with every `a * b + c` fused.
fn symplectic_euler_fma(c: &Case) -> (f64, f64) {
    let (mut x, mut v) = (c.x0, c.v0);
    for _ in 0..c.steps {
        let a = if c.d == 0.0 {
            -c.k * x
        } else {
            (-c.d).mul_add(v, -c.k * x)
        };
        v = c.h.mul_add(a, v);
        x = c.h.mul_add(v, x);
    }
    (x, v)
}

/// teq's final `(x, v)` of `method` on the case, read from the run's recording (whose last
/// sample is the final step).
fn teq(method: &str, c: &Case) -> (f64, f64) {
    let p = Params {
        k: Some(c.k),
        d: Some(c.d),
        x0: Some(c.x0),
        v0: Some(c.v0),
        ..Params::default()
    };
    let eq = AnyEquation::from_name("oscillator", &p).unwrap();
    let m = Method::from_name(method, &MethodOptions::default()).unwrap();
    let plan = RunPlan {
        record: true,
        ..RunPlan::new(c.h, c.steps)
    };
    let r = run(&m, &eq, &plan).unwrap();
    let rec = r.recording.unwrap();
    let (t, x, v) = (
        rec.t.last().unwrap(),
        rec.x.last().unwrap(),
        rec.v.last().unwrap(),
    );
    assert_eq!(
        *t,
        c.steps as f64 * c.h,
        "{method} {c:?}: the last sample is the last step"
    );
    (x[0], v[0])
}

fn bits((x, v): (f64, f64)) -> (u64, u64) {
    (x.to_bits(), v.to_bits())
}

#[test]
fn rk4_is_bitwise_the_plain_loop() {
    for c in &CASES {
        assert_eq!(bits(teq("rk4", c)), bits(rk4(c)), "{c:?}");
    }
}

#[test]
fn symplectic_euler_is_bitwise_the_plain_loop_and_not_the_fused_one() {
    for c in &CASES {
        let plain = symplectic_euler(c);
        assert_eq!(bits(teq("symplectic-euler", c)), bits(plain), "{c:?}");
        assert_ne!(
            bits(plain),
            bits(symplectic_euler_fma(c)),
            "{c:?}: FMA would show"
        );
    }
}

/// The 1 x 1 Newton matrix of an implicit stage with coefficients `hcx = h^2 cx`,
/// `hcv = h cv` (cs533d slide 18: `1 - hcv dF/dv - hcx dF/dx`, with `dF/dx = -K`,
/// `dF/dv = -D`), written as teq assembles it, and its Cholesky factor `sqrt(m)`: a 1 x 1
/// solve `r / l / l` (two divisions, not one by `m`).
fn stage_root(c: &Case, hcx: f64, hcv: f64) -> f64 {
    let m = -hcv * -c.d - hcx * -c.k + 1.0;
    assert!(m > 0.0);
    m.sqrt()
}

/// One Newton iteration of the stage `W = a(px + hcx W, pv + hcv W)` from the warm start
/// `w` (the stage's value at the last step): exact for the linear oscillator.
fn stage_newton(c: &Case, l: f64, (hcx, hcv): (f64, f64), (px, pv): (f64, f64), w: f64) -> f64 {
    let (xs, vs) = (px + hcx * w, pv + hcv * w);
    let r = w - accel(c, xs, vs);
    w - r / l / l
}

/// An implicit Runge-Kutta tableau in teq's stage form (module doc of `methods::implicit`):
/// `X_i = x + (h c'_i) v + sum_j (h^2 (A^2)_ij) W_j`, `V_i = v + sum_j (h a_ij) W_j`, stages in
/// turn (a zero row is explicit: `W_i = a(X_i, V_i)`), then
/// `x += (h sum b) v + sum_j (h^2 (b^T A)_j) W_j`, `v += sum_i (h b_i) W_i`. Written for the
/// one- and two-stage tableaux whose entries and products are exact in binary.
fn implicit_rk(c: &Case, a: &[&[f64]], b: &[f64]) -> (f64, f64) {
    let (h, s) = (c.h, b.len());
    let a2 = |i: usize, j: usize| (0..s).map(|k| a[i][k] * a[k][j]).sum::<f64>();
    let rowsum: Vec<f64> = (0..s).map(|i| a[i].iter().sum()).collect();
    let ba: Vec<f64> = (0..s)
        .map(|j| (0..s).map(|i| b[i] * a[i][j]).sum())
        .collect();
    let bsum: f64 = b.iter().sum();
    let hcx = |i: usize, j: usize| h * h * a2(i, j);
    let hcv = |i: usize, j: usize| h * a[i][j];
    let roots: Vec<f64> = (0..s)
        .map(|i| stage_root(c, hcx(i, i), hcv(i, i)))
        .collect();
    let (mut x, mut v) = (c.x0, c.v0);
    let mut w = vec![0.0; s];
    for _ in 0..c.steps {
        for i in 0..s {
            let (mut xs, mut vs) = (x + h * rowsum[i] * v, v);
            if a[i][i] == 0.0 {
                for j in 0..s {
                    if a2(i, j) != 0.0 {
                        xs += hcx(i, j) * w[j];
                    }
                    if a[i][j] != 0.0 {
                        vs += hcv(i, j) * w[j];
                    }
                }
                w[i] = -(0.0 - accel(c, xs, vs));
                continue;
            }
            for j in 0..i {
                if a2(i, j) != 0.0 {
                    xs += hcx(i, j) * w[j];
                }
                if a[i][j] != 0.0 {
                    vs += hcv(i, j) * w[j];
                }
            }
            w[i] = stage_newton(c, roots[i], (hcx(i, i), hcv(i, i)), (xs, vs), w[i]);
        }
        x += h * bsum * v;
        for j in 0..s {
            x += h * h * ba[j] * w[j];
        }
        for i in 0..s {
            v += h * b[i] * w[i];
        }
    }
    (x, v)
}

/// Newmark (beta, gamma) on the state `(x, v, a)`, `a` started from `a(x0, v0)`:
/// `px = x + h v + h^2 (1/2 - beta) a`, `pv = v + h (1 - gamma) a`, the stage
/// `W = a(px + h^2 beta W, pv + h gamma W)`, then `x = px + h^2 beta W`, `v = pv + h gamma W`,
/// `a = W`.
fn newmark(c: &Case, beta: f64, gamma: f64) -> (f64, f64) {
    let h = c.h;
    let (h2b, hg, bb, gg) = (
        h * h * (0.5 - beta),
        h * (1.0 - gamma),
        h * h * beta,
        h * gamma,
    );
    let l = stage_root(c, bb, gg);
    let (mut x, mut v) = (c.x0, c.v0);
    let mut a = accel(c, x, v);
    let mut w = 0.0;
    for _ in 0..c.steps {
        let (px, pv) = (x + h * v + h2b * a, v + hg * a);
        w = stage_newton(c, l, (bb, gg), (px, pv), w);
        (x, v, a) = (px + bb * w, pv + gg * w, w);
    }
    (x, v)
}

/// The implicit stages as teq takes them on the oscillator: Backward Euler, the trapezoidal
/// rule (two-stage Lobatto IIIA, its first stage explicit), the implicit midpoint rule and
/// Newmark's average acceleration, each against the plain loop above. The stage solver keeps
/// these sizes at compile time (a 1 x 1 factor, arrays of one or two stages); these bits hold
/// it to the run-time path it replaced, operation for operation.
#[test]
fn implicit_stages_are_bitwise_the_plain_loops() {
    let (one, half) = (&[1.0][..], &[0.5][..]);
    for c in &CASES {
        assert_eq!(
            bits(teq("backward-euler", c)),
            bits(implicit_rk(c, &[one], &[1.0])),
            "backward-euler {c:?}"
        );
        assert_eq!(
            bits(teq("trapezoidal", c)),
            bits(implicit_rk(c, &[&[0.0, 0.0], &[0.5, 0.5]], &[0.5, 0.5])),
            "trapezoidal {c:?}"
        );
        assert_eq!(
            bits(teq("implicit-midpoint", c)),
            bits(implicit_rk(c, &[half], &[1.0])),
            "implicit-midpoint {c:?}"
        );
        assert_eq!(
            bits(teq("newmark", c)),
            bits(newmark(c, 0.25, 0.5)),
            "newmark {c:?}"
        );
    }
}

/// The spring `K = 1` from `(1, 0)` as docs/perf/rk4.c computes it (gcc -O3 -march=native
/// -ffp-contract=off): `rk4 1000000 1e-3` printed these bits, an implementation in another
/// language and compiler.
#[test]
fn rk4_on_the_spring_is_bitwise_the_c_loop() {
    let c = Case {
        k: 1.0,
        d: 0.0,
        x0: 1.0,
        v0: 0.0,
        h: 1e-3,
        steps: 1_000_000,
    };
    let c_bits = (0x3fe1ff026794e3d6, 0xbfea75cc1509785f);
    assert_eq!(bits(rk4(&c)), c_bits);
    assert_eq!(bits(teq("rk4", &c)), c_bits);
}

/// The 5-point Laplacian of an `m x m` grid, each row's columns ascending.
fn grid_rows(m: usize) -> Vec<Vec<(usize, f64)>> {
    (0..m * m)
        .map(|p| {
            let (i, j) = (p / m, p % m);
            let mut r = Vec::new();
            if i > 0 {
                r.push((p - m, -1.0));
            }
            if j > 0 {
                r.push((p - 1, -1.0));
            }
            r.push((p, 4.0));
            if j + 1 < m {
                r.push((p + 1, -1.0));
            }
            if i + 1 < m {
                r.push((p + m, -1.0));
            }
            r
        })
        .collect()
}

/// Symplectic Euler on `x'' = -K x - D v` with `D = alpha I + beta K` entry by entry (as
/// `--rayleigh` forms it), each row summed over its entries left to right from zero.
fn grid_symplectic_euler(
    rows: &[Vec<(usize, f64)>],
    (alpha, beta): (f64, f64),
    h: f64,
    steps: usize,
    (x, v): (&mut [f64], &mut [f64]),
) {
    let d = |i: usize, j: usize, k: f64| {
        if i == j {
            alpha * 1.0 + beta * k
        } else {
            beta * k
        }
    };
    let mut a = vec![0.0; x.len()];
    for _ in 0..steps {
        for (i, r) in rows.iter().enumerate() {
            let (mut sk, mut sd) = (0.0, 0.0);
            for &(j, k) in r {
                sk += k * x[j];
            }
            for &(j, k) in r {
                sd += d(i, j, k) * v[j];
            }
            a[i] = -(sk + sd);
        }
        for i in 0..x.len() {
            v[i] += h * a[i];
            x[i] += h * v[i];
        }
    }
}

/// A 200 x 200 grid (40 000 DOF, 2 x 199 200 stored entries: its products run in parallel):
/// teq's symplectic Euler steps equal the plain loop bit for bit with 1, 2 and 3 threads.
#[test]
fn sparse_symplectic_euler_is_bitwise_the_plain_loop_for_any_thread_count() {
    use teq::equations::Equation;
    use teq::input::MatrixData;
    use teq::linalg::Csr;
    use teq::methods::Stepper;

    let (m, rayleigh, h, steps) = (200, (0.1, 0.01), 0.02, 12);
    let rows = grid_rows(m);
    let triplets: Vec<(usize, usize, f64)> = rows
        .iter()
        .enumerate()
        .flat_map(|(i, r)| r.iter().map(move |&(j, k)| (i, j, k)))
        .collect();
    let n = m * m;
    let x0: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.37).sin()).collect();
    let v0: Vec<f64> = (0..n).map(|i| ((i as f64) * 1.13).cos() * 0.5).collect();
    let p = Params {
        stiffness: Some(MatrixData::Sparse(Csr::from_triplets(n, n, &triplets))),
        rayleigh: Some(rayleigh),
        x0_vec: Some(x0.clone()),
        v0_vec: Some(v0.clone()),
        ..Params::default()
    };
    let eq = AnyEquation::from_name("system", &p).unwrap();
    let AnyEquation::System(sys) = &eq else {
        panic!("a system")
    };
    let (mut xr, mut vr) = (x0.clone(), v0.clone());
    grid_symplectic_euler(&rows, rayleigh, h, steps, (&mut xr, &mut vr));
    let se = Method::from_name("symplectic-euler", &MethodOptions::default()).unwrap();
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (x, v) = pool.install(|| {
            let e: &teq::equations::SecondOrder = sys;
            let teq::methods::AnyStepper::SymplecticEuler(mut s) = se.stepper::<_, f64>(e).unwrap()
            else {
                panic!("symplectic Euler's stepper")
            };
            let mut counts = teq::methods::Counts::default();
            let mut z = s.new_state(e);
            s.prepare(e, h, &mut counts).unwrap();
            s.start(e, 0.0, &x0, &v0, &mut z, &mut counts);
            for k in 0..steps {
                s.step(e, k as f64 * h, &mut z, &mut counts).unwrap();
            }
            let (mut x, mut v) = (vec![0.0; e.nx()], vec![0.0; e.nx()]);
            s.observe(&z, &mut x, &mut v);
            (x, v)
        });
        let first_diff = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .position(|(p, q)| p.to_bits() != q.to_bits())
        };
        assert_eq!(first_diff(&x, &xr), None, "x with {threads} threads");
        assert_eq!(first_diff(&v, &vr), None, "v with {threads} threads");
    }
}

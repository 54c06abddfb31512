//! The two matrix equations, `-e linear` (`y' = J y`) and `-e system` (`M a = -K x - D v`):
//! their flags, their descriptions in the registry and their construction from the given
//! matrices. The equations themselves are in [`super::system`].

use std::sync::Arc;

use nalgebra::DMatrix;

use super::catalogue::{V0, X0};
use super::matrix::{Mass, Matrix};
use super::system::{
    DampingSpec, FirstOrder, SecondOrder, SystemSpec, default_state, invalid, square, state,
};
use super::{AnyEquation, Check, Default, Description, Flag, Kind, Param, RegionPlane};
use crate::error::Result;

/// Memory a system takes per degree of freedom besides its matrices' entries (its vectors,
/// modes and factors): a 5e7-DOF diagonal stiffness read from a Matrix Market file took
/// 23.7 GB, 475 bytes per degree of freedom.
pub const SYSTEM_BYTES_PER_DOF: f64 = 512.0;

/// Refuse a system of `n` degrees of freedom (the size of the matrix given by `flag`) that
/// would not fit in memory, before it is built: a Matrix Market header of 5e7 x 5e7 with 3
/// entries is a few bytes of file.
fn check_system_size(flag: &str, n: usize) -> Result<()> {
    let n = n as f64;
    crate::error::check_bytes(
        "this system",
        SYSTEM_BYTES_PER_DOF * n,
        format!(
            "{flag} is {n:.0} x {n:.0}: about {SYSTEM_BYTES_PER_DOF:.0} bytes per degree of freedom for its state, modes and factors"
        ),
    )
}

const fn matrix_flag(name: &'static str, help: &'static str) -> Flag {
    Flag {
        name,
        kind: Kind::Matrix,
        help,
        note: None,
        value_name: "MATRIX",
    }
}

/// `--jacobian`: J of `y' = J y`.
pub static JACOBIAN: Flag = matrix_flag(
    "jacobian",
    "`-e linear`: the Jacobian J of y' = J y (inline `[[0,1],[-4,-1]]`, .csv or .mtx)",
);
/// `--mass`, `--stiffness`, `--damping`: the matrices of `M a = -K x - D v`.
pub static MASS: Flag = matrix_flag(
    "mass",
    "`-e system`: the mass matrix M [default: the identity]",
);
pub static STIFFNESS: Flag = matrix_flag("stiffness", "`-e system`: the stiffness matrix K");
pub static DAMPING: Flag = matrix_flag("damping", "`-e system`: the damping matrix D");
/// `--rayleigh ALPHA,BETA`: `D = ALPHA M + BETA K`.
pub static RAYLEIGH: Flag = Flag {
    name: "rayleigh",
    kind: Kind::Pair,
    help: "`-e system`: Rayleigh damping D = ALPHA M + BETA K",
    note: None,
    value_name: "ALPHA,BETA",
};

const fn param(flag: &'static Flag, default: &'static str, meaning: &'static str) -> Param {
    Param {
        flag,
        default: Default::Text(default),
        meaning,
        check: Check::Finite,
    }
}

const DEFAULT_X0: &str = "x0_i = 2 frac(0.5 + (i+1) phi) - 1";

static LINEAR_PARAMS: [Param; 3] = [
    param(
        &JACOBIAN,
        "(required)",
        "J: inline [[..],[..]], a .csv or a .mtx file",
    ),
    param(&X0, DEFAULT_X0, "initial state (a vector)"),
    Param {
        flag: &V0,
        default: Default::Number(0.0),
        meaning: "initial velocity (block form only)",
        check: Check::Finite,
    },
];

static SYSTEM_PARAMS: [Param; 6] = [
    param(&MASS, "identity", "M: inline, .csv or .mtx"),
    param(
        &STIFFNESS,
        "(required)",
        "K: inline, .csv or .mtx (sparse storage for a coordinate file)",
    ),
    param(&DAMPING, "none", "D: inline, .csv or .mtx"),
    param(&RAYLEIGH, "none", "ALPHA,BETA for D = ALPHA M + BETA K"),
    param(
        &X0,
        DEFAULT_X0,
        "initial position (a vector; every mode excited)",
    ),
    Param {
        flag: &V0,
        default: Default::Number(0.0),
        meaning: "initial velocity (a vector)",
        check: Check::Finite,
    },
];

/// `-e linear`.
pub static LINEAR: Description = Description {
    name: "linear",
    aliases: &[],
    formula: "y' = J y (any real n x n J); J = [[0, I], [A, B]] is the second-order a = A x + B v",
    order: 1,
    params: &LINEAR_PARAMS,
    rate: "the largest |lambda| of J",
    scaled_label: "dt·rate",
    // A region map of a system draws its modes at a step as points of the plane.
    plane: Some(RegionPlane::Complex),
    one_dof: false,
    build: |v| {
        let [j, x0, v0] = &LINEAR_PARAMS;
        let m = v.required_matrix(j, "J")?;
        check_system_size(&j.flag.long(), m.rows())?;
        linear(m, v.vector(x0), v.vector(v0))
    },
};

/// `-e system`.
pub static SYSTEM: Description = Description {
    name: "system",
    aliases: &[],
    formula: "M a = -K x - D v (M SPD, K symmetric PSD, D any)",
    order: 2,
    params: &SYSTEM_PARAMS,
    rate: "the stiffest mode's omega",
    scaled_label: "dt·√K",
    plane: Some(RegionPlane::SecondOrder),
    one_dof: false,
    build: |v| {
        let [mass, stiffness, damping, rayleigh, x0, v0] = &SYSTEM_PARAMS;
        let k = v.required_matrix(stiffness, "K")?;
        check_system_size(&stiffness.flag.long(), k.rows())?;
        let sys = SecondOrder::new(SystemSpec {
            mass: v.matrix(mass),
            stiffness: k,
            damping: v.matrix(damping),
            rayleigh: v.pair(rayleigh),
            x0: v.vector(x0),
            v0: v.vector(v0),
        })?;
        Ok(AnyEquation::System(Arc::new(sys)))
    },
};

/// `-e linear --jacobian J`: the second-order system `a = A x + B v` when J has the block form
/// `[[0, I], [A, B]]` (then every method applies), else the first-order `y' = J y` (Runge-Kutta
/// methods only).
pub fn linear(
    j: crate::input::MatrixData,
    x0: Option<Vec<f64>>,
    v0: Option<Vec<f64>>,
) -> Result<super::AnyEquation> {
    let j = square("--jacobian", j)?;
    let n2 = j.n();
    if n2 % 2 == 0 && n2 > 0 {
        let n = n2 / 2;
        let block =
            (0..n).all(|r| (0..n2).all(|c| j.get(r, c) == if c == n + r { 1.0 } else { 0.0 }));
        if block {
            let pick = |off: usize| Matrix::Dense {
                n,
                data: (0..n)
                    .flat_map(|r| (0..n).map(move |c| (r, c)))
                    .map(|(r, c)| -j.get(n + r, off + c))
                    .collect(),
            };
            let (k, d) = (pick(0), pick(n));
            let has_d = d.first_non_finite().is_none() && d.to_dense().iter().any(|v| *v != 0.0);
            let symmetric = k.symmetry(1e-12).is_ok();
            let x0 = state("--x0", x0, n, || default_state(n))?;
            let v0 = state("--v0", v0, n, || vec![0.0; n])?;
            let sys = SecondOrder::assemble(
                "linear",
                Mass::Identity(n),
                k,
                has_d.then_some(d),
                if has_d {
                    DampingSpec::Matrix
                } else {
                    DampingSpec::None
                },
                x0,
                v0,
                symmetric && positive_semidefinite(&j, n),
            )?;
            return Ok(super::AnyEquation::System(Arc::new(sys)));
        }
    }
    if v0.is_some() {
        return Err(invalid(
            "--v0",
            "given",
            "a first-order system y' = J y has no velocity; give its state with --x0",
        ));
    }
    Ok(super::AnyEquation::Linear(Arc::new(FirstOrder::new(
        j, x0,
    )?)))
}

/// Whether `-A` (from `J = [[0, I], [A, B]]`) is positive semi-definite, so that the block form
/// has undamped modes; read from the symmetric eigenvalues.
fn positive_semidefinite(j: &Matrix, n: usize) -> bool {
    let k = DMatrix::from_fn(n, n, |r, c| -j.get(n + r, c));
    let scale = k.amax().max(f64::MIN_POSITIVE);
    nalgebra::SymmetricEigen::try_new(k, f64::EPSILON, 100 * n + 1000)
        .is_some_and(|e| e.eigenvalues.iter().all(|l| *l >= -1e-10 * scale))
}

//! The Bathe composite method (Bathe & Baig 2005): a trapezoidal sub-step from `t` to
//! `t + gamma h`, then the three-point backward difference over `t, t + gamma h, t + h`.
//!
//! # As a Runge-Kutta method
//! The second sub-step is `c1 y0 + c2 Y + c3 y1 = f(y1)` with `c1 = (1 - gamma)/(gamma h)`,
//! `c2 = -1/((1 - gamma) gamma h)`, `c3 = (2 - gamma)/((1 - gamma) h)` (Bathe & Baig, eq. 6;
//! `c1 + c2 + c3 = 0`), and the first `Y = y0 + gamma h/2 (f(y0) + f(Y))`. Eliminating `Y`:
//! `y1 = y0 + h (a31 f(y0) + a31 f(Y) + a33 f(y1))` with `a31 = 1/(2 (2 - gamma))`,
//! `a33 = (1 - gamma)/(2 - gamma)`: the three-stage, stiffly accurate tableau
//!
//! ```text
//! 0     | 0        0        0
//! gamma | gamma/2  gamma/2  0
//! 1     | a31      a31      a33
//! ------+--------------------------
//!       | a31      a31      a33
//! ```
//!
//! (the TR-BDF2 family of Bank et al. 1985), run by the implicit Runge-Kutta stepper: its
//! first stage is explicit (one force evaluation a step), the other two are solved one after
//! another, each with its own matrix (`M - h a_ii D - h^2 a_ii^2 K`, factored once per step
//! size on a linear equation: two factorizations, one at `gamma = 2 - sqrt 2` where the
//! diagonals agree). The equal weights of `f(y0)` and `f(Y)` make `R(-inf) = 0` for every
//! gamma whatever the rounding of the coefficients (the trapezoidal sub-step's `Y -> -y0` is
//! cancelled exactly).

use super::Tableau;
use crate::error::{Error, Result};

/// The default sub-step fraction (Bathe & Baig 2005).
pub const GAMMA_DEFAULT: f64 = 0.5;

/// The tableau of the Bathe method with sub-step fraction `gamma` in (0, 1).
pub fn tableau(gamma: f64) -> Tableau {
    let a31 = 0.5 / (2.0 - gamma);
    let a33 = (1.0 - gamma) / (2.0 - gamma);
    let g2 = 0.5 * gamma;
    Tableau::new(
        vec![vec![0.0, 0.0, 0.0], vec![g2, g2, 0.0], vec![a31, a31, a33]],
        vec![a31, a31, a33],
        vec![0.0, gamma, 1.0],
    )
}

/// Read `gamma` from the `(key, value)` pairs of the name (`full` as written, for errors):
/// the value and the name teq prints for it (which reads back to the same method).
pub fn parse(name: &str, full: &str, params: &[(String, f64)]) -> Result<(f64, String)> {
    let described = "gamma (in (0, 1), default 0.5)";
    if let Some((k, _)) = params.iter().find(|(k, _)| k != "gamma") {
        return Err(Error::invalid(
            "--methods",
            full,
            format!(
                "{name} has no parameter '{}'; its parameter is {described}",
                crate::text::value(k)
            ),
        ));
    }
    let gamma = params.first().map_or(GAMMA_DEFAULT, |p| p.1);
    if !(gamma.is_finite() && gamma > 0.0 && gamma < 1.0) {
        return Err(Error::invalid(
            "--methods",
            full,
            format!(
                "{name}'s gamma is in (0, 1) (got {})",
                crate::num::Num(gamma)
            ),
        ));
    }
    let printed = if gamma == GAMMA_DEFAULT {
        name.to_string()
    } else {
        format!("{name}(gamma={})", crate::num::Num(gamma))
    };
    Ok((gamma, printed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tableau_is_consistent_and_second_order() {
        for g in [0.1, 0.5, 2.0 - 2f64.sqrt(), 0.9] {
            let t = tableau(g);
            let s = t.stages();
            let bsum: f64 = t.b.iter().sum();
            let bc: f64 = (0..s).map(|i| t.b[i] * t.c[i]).sum();
            assert!(
                (bsum - 1.0).abs() < 1e-15 && (bc - 0.5).abs() < 1e-15,
                "{g}"
            );
            for i in 0..s {
                let row: f64 = (0..s).map(|j| t.a(i, j)).sum();
                assert!((row - t.c[i]).abs() < 1e-15, "{g} row {i}");
            }
        }
    }

    #[test]
    fn gamma_is_read_and_printed_back() {
        let p = |v: &[(&str, f64)]| {
            let v: Vec<(String, f64)> = v.iter().map(|(k, x)| (k.to_string(), *x)).collect();
            parse("bathe", "bathe(...)", &v)
        };
        assert_eq!(p(&[]).unwrap(), (0.5, "bathe".to_string()));
        assert_eq!(
            p(&[("gamma", 0.4)]).unwrap(),
            (0.4, "bathe(gamma=0.4)".to_string())
        );
        for bad in [0.0, 1.0, -0.2, 1.5, f64::NAN] {
            let e = p(&[("gamma", bad)]).unwrap_err().to_string();
            assert!(e.contains("(0, 1)") && e.contains("gamma"), "{e}");
        }
        assert!(
            p(&[("beta", 0.3)])
                .unwrap_err()
                .to_string()
                .contains("beta")
        );
    }
}

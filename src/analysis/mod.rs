//! Analyses: they run methods and return data; they never print.

pub mod advise;
pub mod baseline;
pub mod budget;
pub mod charpoly;
pub mod check;
pub mod figures;
pub mod fullmap;
pub mod limits;
pub mod order;
pub mod overshoot;
pub mod run;
pub mod spectral;
pub mod ssp;
pub mod sweep;
pub mod table;
pub mod theory;
pub mod work;

use crate::error::{Error, Result};

/// Spacing of a step grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    #[default]
    Log,
    Lin,
}

/// A validated grid of step sizes `min..=max` with `points` values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub min: f64,
    pub max: f64,
    pub points: usize,
    pub spacing: Spacing,
}

/// Validate a step range `MIN:MAX` (of `--dt`): both finite and > 0, `MIN <= MAX`.
pub fn check_range(min: f64, max: f64) -> Result<()> {
    let range = format!("{}:{}", crate::num::Num(min), crate::num::Num(max));
    for v in [min, max] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(
                "--dt",
                &range,
                format!(
                    "step sizes must be finite and > 0, got {}",
                    crate::num::Num(v)
                ),
            ));
        }
    }
    if min > max {
        return Err(Error::invalid(
            "--dt",
            &range,
            "MIN must not exceed MAX in MIN:MAX",
        ));
    }
    Ok(())
}

/// The most step sizes a grid may have (a sweep streams its rows, so this bounds only the
/// grid itself and the time spent on the rows' fixed costs).
pub const POINTS_MAX: usize = 1_000_000;

impl Grid {
    /// Validate a range ([`check_range`]) and `points >= 1` (a single value when
    /// `min == max`).
    pub fn new(min: f64, max: f64, points: usize, spacing: Spacing) -> Result<Self> {
        check_range(min, max)?;
        if !(1..=POINTS_MAX).contains(&points) {
            return Err(Error::invalid(
                "--points",
                points,
                format!("from 1 to {POINTS_MAX} step sizes"),
            ));
        }
        Ok(Grid {
            min,
            max,
            points: if min == max { 1 } else { points },
            spacing,
        })
    }

    /// The step sizes, ascending; the ends are exactly `min` and `max`.
    pub fn values(&self) -> Vec<f64> {
        if self.points == 1 {
            return vec![self.min];
        }
        let last = (self.points - 1) as f64;
        (0..self.points)
            .map(|i| {
                if i == 0 {
                    self.min
                } else if i == self.points - 1 {
                    self.max
                } else {
                    let f = i as f64 / last;
                    match self.spacing {
                        // Logarithms taken apart: max / min overflows for ranges wider than
                        // f64's, and max - min for ends of opposite extremes.
                        Spacing::Log => ((1.0 - f) * self.min.ln() + f * self.max.ln()).exp(),
                        Spacing::Lin => (1.0 - f) * self.min + f * self.max,
                    }
                }
            })
            .collect()
    }
}

/// Parse `MIN:MAX` or a single value.
pub fn parse_range(s: &str) -> Result<(f64, f64)> {
    let bad = || {
        Error::invalid(
            "--dt",
            s,
            "MIN:MAX or a single step, e.g. 1e-3:1e-1 or 0.05",
        )
    };
    let parse = |p: &str| p.trim().parse::<f64>().map_err(|_| bad());
    match s.split_once(':') {
        Some((a, b)) => Ok((parse(a)?, parse(b)?)),
        None => {
            let v = parse(s)?;
            Ok((v, v))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_over_the_whole_double_range_stay_finite_and_ordered() {
        for (lo, hi) in [
            (1.49e-308, 3.0),
            (5e-324, 1.7e308),
            (1e-300, 1e300),
            (1.0, f64::MAX),
        ] {
            for spacing in [Spacing::Log, Spacing::Lin] {
                let v = Grid::new(lo, hi, 7, spacing).unwrap().values();
                assert!(v.iter().all(|x| x.is_finite() && *x > 0.0), "{v:?}");
                assert!(v.windows(2).all(|w| w[0] <= w[1]), "{v:?}");
            }
        }
    }

    #[test]
    fn grids_hit_their_ends_exactly() {
        let g = Grid::new(1e-3, 1e-1, 5, Spacing::Log).unwrap();
        let v = g.values();
        assert_eq!(v.len(), 5);
        assert_eq!((v[0], v[4]), (1e-3, 1e-1));
        assert!((v[2] - 1e-2).abs() < 1e-15);
        assert_eq!(
            Grid::new(0.2, 0.2, 9, Spacing::Lin).unwrap().values(),
            vec![0.2]
        );
    }

    #[test]
    fn bad_ranges_name_the_argument() {
        for (min, max, pts) in [
            (0.0, 1.0, 3),
            (-1.0, 1.0, 3),
            (f64::NAN, 1.0, 3),
            (1.0, f64::INFINITY, 3),
            (2.0, 1.0, 3),
            (0.1, 1.0, 0),
        ] {
            let e = Grid::new(min, max, pts, Spacing::Log)
                .unwrap_err()
                .to_string();
            assert!(e.contains("--dt") || e.contains("--points"), "{e}");
        }
        assert!(parse_range("1e-3:abc").is_err());
        assert_eq!(parse_range("1e-3:0.1").unwrap(), (1e-3, 0.1));
    }
}

//! Exact rationals `n/d` in 128-bit integers, for the algebra of a Butcher tableau whose
//! coefficients are given as fractions (`"1/6"`). Every operation is checked: `None` means
//! that a numerator or denominator would leave `i128`, and the caller falls back to floats
//! (saying so) instead of computing a wrong answer.

use std::cmp::Ordering;

/// `n/d` in lowest terms with `d > 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rational {
    n: i128,
    d: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    // Magnitudes stay below 2^127: i128::MIN never enters (see `new`).
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Rational {
    pub const ZERO: Rational = Rational { n: 0, d: 1 };
    pub const ONE: Rational = Rational { n: 1, d: 1 };

    /// `n/d` reduced; None for `d = 0` or where `i128::MIN` would appear (its negation
    /// overflows).
    pub fn new(n: i128, d: i128) -> Option<Rational> {
        if d == 0 || n == i128::MIN || d == i128::MIN {
            return None;
        }
        let g = gcd(n, d).max(1);
        let (mut n, mut d) = (n / g, d / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        Some(Rational { n, d })
    }

    pub fn int(n: i64) -> Rational {
        Rational {
            n: i128::from(n),
            d: 1,
        }
    }

    pub fn numer(self) -> i128 {
        self.n
    }

    pub fn denom(self) -> i128 {
        self.d
    }

    pub fn is_zero(self) -> bool {
        self.n == 0
    }

    pub fn signum(self) -> i32 {
        self.n.signum() as i32
    }

    pub fn abs(self) -> Rational {
        Rational {
            n: self.n.abs(),
            d: self.d,
        }
    }

    pub fn checked_add(self, o: Rational) -> Option<Rational> {
        let g = gcd(self.d, o.d);
        let (da, db) = (self.d / g, o.d / g);
        let n = self.n.checked_mul(db)?.checked_add(o.n.checked_mul(da)?)?;
        Rational::new(n, self.d.checked_mul(db)?)
    }

    pub fn checked_sub(self, o: Rational) -> Option<Rational> {
        self.checked_add(-o)
    }

    pub fn checked_mul(self, o: Rational) -> Option<Rational> {
        let g1 = gcd(self.n, o.d).max(1);
        let g2 = gcd(o.n, self.d).max(1);
        let n = (self.n / g1).checked_mul(o.n / g2)?;
        let d = (self.d / g2).checked_mul(o.d / g1)?;
        Rational::new(n, d)
    }

    /// None also for a division by zero.
    pub fn checked_div(self, o: Rational) -> Option<Rational> {
        if o.n == 0 {
            return None;
        }
        self.checked_mul(Rational { n: o.d, d: o.n }.normalized())
    }

    fn normalized(self) -> Rational {
        if self.d < 0 {
            Rational {
                n: -self.n,
                d: -self.d,
            }
        } else {
            self
        }
    }

    /// The nearest float (correctly rounded when both parts are below 2^53, else within a few
    /// units in the last place).
    pub fn to_f64(self) -> f64 {
        self.n as f64 / self.d as f64
    }

    /// A float as an exact rational when it is a multiple of 2^-10 below 2^40 in magnitude
    /// (0.5, 0.25, 0.375, 3): such a float is exactly the decimal a file writes for it. Any
    /// other float (0.1, 1/6 rounded) is not exactly what it stands for, and gives None.
    pub fn from_dyadic(x: f64) -> Option<Rational> {
        if !x.is_finite() || x.abs() >= 2f64.powi(40) {
            return None;
        }
        let scaled = x * 1024.0;
        (scaled == scaled.trunc()).then(|| Rational::new(scaled as i128, 1024).expect("d = 1024"))
    }

    /// Parse `"p"`, `"p/q"` or a decimal `"-0.125"`, `"1.5e-3"` exactly. `Err` names what is
    /// wrong; `Ok(None)` means the text is a valid number too large for 128 bits.
    pub fn parse(text: &str) -> Result<Option<Rational>, String> {
        let t = text.trim();
        if let Some((p, q)) = t.split_once('/') {
            let (p, q) = (p.trim(), q.trim());
            let int = |s: &str| -> Result<Option<i128>, String> {
                let digits = s.strip_prefix(['-', '+']).unwrap_or(s);
                if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
                    return Err(format!("'{s}' is not an integer"));
                }
                Ok(s.parse::<i128>().ok())
            };
            let (n, d) = (int(p)?, int(q)?);
            if q.trim_start_matches(['-', '+']).bytes().all(|b| b == b'0') {
                return Err("the denominator is zero".into());
            }
            return Ok(match (n, d) {
                (Some(n), Some(d)) => Rational::new(n, d),
                _ => None,
            });
        }
        // A decimal: sign, digits, optional fraction, optional exponent.
        let (mantissa, exp) = match t.find(['e', 'E']) {
            Some(i) => {
                let e: i32 = t[i + 1..]
                    .parse()
                    .map_err(|_| format!("'{}' is not an exponent", &t[i + 1..]))?;
                (&t[..i], e)
            }
            None => (t, 0),
        };
        let (neg, m) = match mantissa.strip_prefix('-') {
            Some(m) => (true, m),
            None => (false, mantissa.strip_prefix('+').unwrap_or(mantissa)),
        };
        let (whole, frac) = m.split_once('.').unwrap_or((m, ""));
        if (whole.is_empty() && frac.is_empty())
            || !whole
                .bytes()
                .chain(frac.bytes())
                .all(|b| b.is_ascii_digit())
        {
            return Err("not a number, a fraction p/q or a decimal".into());
        }
        let digits = format!("{whole}{frac}");
        let Ok(mut n) = digits.parse::<i128>() else {
            return Ok(None);
        };
        if neg {
            n = -n;
        }
        let shift = exp - frac.len() as i32;
        let pow = |k: u32| 10i128.checked_pow(k);
        Ok(if shift >= 0 {
            pow(shift as u32)
                .and_then(|p| n.checked_mul(p))
                .and_then(|n| Rational::new(n, 1))
        } else {
            pow(shift.unsigned_abs()).and_then(|d| Rational::new(n, d))
        })
    }
}

impl std::ops::Neg for Rational {
    type Output = Rational;
    fn neg(self) -> Rational {
        Rational {
            n: -self.n,
            d: self.d,
        }
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, o: &Rational) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Rational {
    fn cmp(&self, o: &Rational) -> Ordering {
        match (self.n.checked_mul(o.d), o.n.checked_mul(self.d)) {
            (Some(a), Some(b)) => a.cmp(&b),
            // Too large to cross-multiply: the sign of the difference, else the floats.
            _ => match self.checked_sub(*o) {
                Some(d) => d.n.cmp(&0),
                None => self
                    .to_f64()
                    .partial_cmp(&o.to_f64())
                    .unwrap_or(Ordering::Equal),
            },
        }
    }
}

impl std::fmt::Display for Rational {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.d == 1 {
            write!(f, "{}", self.n)
        } else {
            write!(f, "{}/{}", self.n, self.d)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i128, d: i128) -> Rational {
        Rational::new(n, d).unwrap()
    }

    #[test]
    fn arithmetic_in_lowest_terms() {
        assert_eq!(r(2, -4), r(-1, 2));
        assert_eq!(r(1, 6).checked_add(r(1, 3)).unwrap(), r(1, 2));
        assert_eq!(r(2, 3).checked_mul(r(9, 4)).unwrap(), r(3, 2));
        assert_eq!(r(1, 2).checked_div(r(-1, 4)).unwrap(), r(-2, 1));
        assert_eq!(r(1, 2).checked_div(Rational::ZERO), None);
        assert!(r(1, 3) < r(1, 2) && r(-1, 2) < r(-1, 3));
        assert_eq!(r(1, 3).to_string(), "1/3");
    }

    #[test]
    fn overflow_is_none_not_wrong() {
        let big = r(i128::MAX / 3, 1);
        assert_eq!(big.checked_mul(r(7, 1)), None);
        assert_eq!(
            big.checked_add(big)
                .and_then(|x| x.checked_add(big))
                .and_then(|x| x.checked_add(big)),
            None
        );
        let tiny = r(1, i128::MAX / 5);
        assert_eq!(tiny.checked_mul(r(1, 11)), None);
    }

    #[test]
    fn parses_fractions_and_decimals_exactly() {
        assert_eq!(Rational::parse("1/6"), Ok(Some(r(1, 6))));
        assert_eq!(Rational::parse(" -2/4 "), Ok(Some(r(-1, 2))));
        assert_eq!(Rational::parse("0.3"), Ok(Some(r(3, 10))));
        assert_eq!(Rational::parse("-1.25e-1"), Ok(Some(r(-1, 8))));
        assert_eq!(Rational::parse("12e2"), Ok(Some(r(1200, 1))));
        assert_eq!(Rational::parse("7"), Ok(Some(r(7, 1))));
        assert!(Rational::parse("1/0").is_err());
        assert!(Rational::parse("sqrt(2)").is_err());
        assert!(Rational::parse("1/x").is_err());
        assert_eq!(
            Rational::parse("1/1000000000000000000000000000000000000000000"),
            Ok(None)
        );
    }

    #[test]
    fn dyadic_floats_only() {
        assert_eq!(Rational::from_dyadic(0.375), Some(r(3, 8)));
        assert_eq!(Rational::from_dyadic(-2.0), Some(r(-2, 1)));
        assert_eq!(Rational::from_dyadic(0.1), None);
        assert_eq!(Rational::from_dyadic(1.0 / 6.0), None);
    }
}

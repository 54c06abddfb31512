//! How numbers are written in headers and messages: as the shortest decimal that reads back
//! to the same `f64`, in exponent form when plain digits would be long (`1e300`, not 301
//! digits; `1e-320`, not 320 zeros).

use std::fmt;

pub mod field;
pub mod rational;

/// A number as headers and messages write it; see the module documentation.
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// `x` with `digits` decimals, as `{:.6}` writes it, where that is short and keeps a digit
/// (`1e-4 <= |x| < 1e15`, or 0); otherwise in exponent form with as many decimals
/// (`1.000000e150`, not 151 digits; `1.000000e-9`, not `0.000000`).
pub fn fixed(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x:.digits$}")
    } else {
        format!("{x:.digits$e}")
    }
}

/// [`fixed`] with a sign always written (`+0.500000`, `-1.000000e150`), for imaginary parts.
pub fn fixed_signed(x: f64, digits: usize) -> String {
    let s = fixed(x, digits);
    if s.starts_with('-') || s.starts_with('+') {
        s
    } else {
        format!("+{s}")
    }
}

/// A complex number as `re+imi` with both parts written as [`Num`] writes them.
pub fn complex(z: nalgebra::Complex<f64>) -> String {
    if z.im == 0.0 {
        Num(z.re).to_string()
    } else if z.im < 0.0 {
        format!("{}-{}i", Num(z.re), Num(-z.im))
    } else {
        format!("{}+{}i", Num(z.re), Num(z.im))
    }
}

/// A size in bytes as a message writes it: `512 bytes`, `1.5 MB`, `20.0 GB` (decimal units).
pub fn bytes(b: f64) -> String {
    if !b.is_finite() {
        return "an unbounded amount".into();
    }
    let units = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB"), (1e3, "kB")];
    for (u, name) in units {
        if b >= u {
            return format!("{:.1} {name}", b / u);
        }
    }
    format!("{b:.0} bytes")
}

/// `text` with a long plain decimal (what `f64`'s `Display` writes for 1e300; integers of up to
/// 24 digits are kept as given) rewritten as
/// [`Num`] writes it; any other text unchanged.
pub fn shorten(text: String) -> String {
    // Longer than any integer argument (u64::MAX has 20 digits): f64's plain digits.
    if text.len() > 24
        && let Ok(x) = text.parse::<f64>()
        && text
            .bytes()
            .all(|b| b.is_ascii_digit() || b == b'.' || b == b'-')
    {
        return Num(x).to_string();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_take_exponent_form_and_read_back_exactly() {
        for x in [
            1e300,
            -1e300,
            1e-320,
            5e-324,
            1e16,
            1.5e-5,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            let s = Num(x).to_string();
            assert!(s.len() <= 24, "{s}");
            assert_eq!(s.parse::<f64>().unwrap(), x);
        }
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert_eq!(Num(1e300).to_string(), "1e300");
        assert_eq!(Num(-2.0).to_string(), "-2");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        assert_eq!(shorten(format!("{}", 1e300)), "1e300");
        assert_eq!(shorten(format!("{}", 1e-300)), "1e-300");
        assert_eq!(shorten("0.001:0.3".into()), "0.001:0.3");
        assert_eq!(shorten("xnotesx".into()), "xnotesx");
        assert_eq!(shorten(u64::MAX.to_string()), "18446744073709551615");
        assert_eq!(fixed(1.5, 6), "1.500000");
        assert_eq!(fixed(1e150, 6), "1.000000e150");
        assert_eq!(fixed(-2e-9, 3), "-2.000e-9");
        assert_eq!(fixed_signed(0.5, 2), "+0.50");
        assert_eq!(fixed_signed(-1e300, 2), "-1.00e300");
    }
}

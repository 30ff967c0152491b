//! Numbers in sentences: short, and still exact enough to act on.
//!
//! Rust's `Display` for `f64` never uses an exponent, so 1e-300 prints as 300
//! digits; every error message of the core and the adapters formats numbers with
//! [`Short`] instead.

use std::fmt;

/// An `f64` printed in at most about a dozen characters: the shortest decimal that
/// reads back to the same value for ordinary magnitudes, exponent form (`1e-300`,
/// `2.5e12`) for very small or large ones, and `NaN`, `inf`, `-inf` as such.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_nan() {
            f.write_str("NaN")
        } else if v.is_infinite() {
            f.write_str(if v > 0.0 { "inf" } else { "-inf" })
        } else if v == 0.0 || (1e-4..1e9).contains(&a) {
            // Shortest round-trip digits; beyond 10 significant ones, round for reading.
            let exact = format!("{v}");
            if exact.trim_start_matches('-').len() <= 12 {
                f.write_str(&exact)
            } else {
                write!(f, "{}", Trimmed(v))
            }
        } else {
            let exact = format!("{v:e}");
            if exact.len() <= 16 {
                f.write_str(&exact)
            } else {
                write!(f, "{v:.9e}")
            }
        }
    }
}

/// An `f64` with a fixed number of decimals, as a table column prints it (`{:.4}`),
/// where that is short: a magnitude from 10^-decimals to 1e9 (and zero). Outside
/// that range, where `{:.4}` would print 300 digits or a bare 0.0000, it is [`Short`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed(pub f64, pub usize);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Fixed(v, decimals) = *self;
        let smallest = 10f64.powi(-(decimals.min(300) as i32));
        let text = if v == 0.0 || (smallest..1e9).contains(&v.abs()) {
            format!("{v:.decimals$}")
        } else {
            Short(v).to_string()
        };
        // Honour a width and alignment given to the whole number (`{:>12}`).
        f.pad(&text)
    }
}

/// Ten significant digits without trailing zeros.
struct Trimmed(f64);

impl fmt::Display for Trimmed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let digits_before = if self.0.abs() >= 1.0 {
            self.0.abs().log10().floor() as usize + 1
        } else {
            0
        };
        let decimals = 10usize.saturating_sub(digits_before);
        let text = format!("{:.*}", decimals, self.0);
        let text = if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.')
        } else {
            &text
        };
        f.write_str(text)
    }
}

#[cfg(test)]
mod tests {
    use super::Short;

    fn s(v: f64) -> String {
        Short(v).to_string()
    }

    #[test]
    fn ordinary_numbers_print_exactly_and_extreme_ones_with_an_exponent() {
        assert_eq!(s(0.0), "0");
        assert_eq!(s(0.01), "0.01");
        assert_eq!(s(-2.5), "-2.5");
        assert_eq!(s(86602.54), "86602.54");
        assert_eq!(s(1e-300), "1e-300");
        assert_eq!(s(-1e300), "-1e300");
        assert_eq!(s(6.02214076e23), "6.02214076e23");
        assert_eq!(s(f64::NAN), "NaN");
        assert_eq!(s(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn fixed_decimals_where_short_and_short_form_beyond() {
        let f = |v: f64, d: usize| super::Fixed(v, d).to_string();
        assert_eq!(f(1.5, 4), "1.5000");
        assert_eq!(f(0.0, 2), "0.00");
        assert_eq!(f(-123456.0, 1), "-123456.0");
        assert_eq!(f(1e300, 4), "1e300");
        assert_eq!(f(2.5e-7, 4), "2.5e-7");
        assert_eq!(f(f64::INFINITY, 4), "inf");
        assert_eq!(format!("{:>8}", super::Fixed(1.5, 2)), "    1.50");
    }

    #[test]
    fn long_expansions_are_rounded_to_ten_significant_digits() {
        assert_eq!(s(0.1 + 0.2), "0.3");
        assert_eq!(s(1.0 / 3.0), "0.3333333333");
        assert_eq!(s(std::f64::consts::PI * 1e5), "314159.2654");
        assert_eq!(s(f64::MIN_POSITIVE), "2.225073859e-308");
        for v in [1e-300, 1.0 / 3.0, 123456.789, -7e-5, f64::MAX] {
            assert!(s(v).len() <= 16, "{v}: {}", s(v));
        }
    }
}

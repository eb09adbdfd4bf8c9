//! How a message quotes a number read from a file: the scene's problems and the faults of a
//! damaged checkpoint say `1e300`, not three hundred digits; and how it counts (`1 step`,
//! `2 steps`).

use glam::DVec2;

/// A number as a message quotes it: plain when of an everyday size, otherwise in exponent form
/// (`1e300`, not three hundred digits).
pub fn number(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-4..1e12).contains(&value.abs()) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// A number as a message quotes it to `places` decimals: plain when of an everyday size
/// (`0.800`, `30.000`), otherwise in exponent form with as many significant digits
/// (`1.00e-7`, not `0.000`; `1.89e148`, not a hundred and fifty digits).
pub fn decimals(value: f64, places: usize) -> String {
    let smallest = 10f64.powi(-(places as i32));
    if value == 0.0 || !value.is_finite() || (smallest..1e6).contains(&value.abs()) {
        format!("{value:.places$}")
    } else {
        format!("{value:.0$e}", places.saturating_sub(1))
    }
}

/// `n` of `noun` as a message counts them: `1 step`, `0 steps`, `2 steps` (every noun counted
/// takes an `s`).
pub fn count<N: Copy + std::fmt::Display + PartialEq + From<u8>>(n: N, noun: &str) -> String {
    let ending = if n == N::from(1) { "" } else { "s" };
    format!("{n} {noun}{ending}")
}

/// A point or vector as a message quotes it: `[x, y]`, each as [`number`].
pub fn point(value: DVec2) -> String {
    format!("[{}, {}]", number(value.x), number(value.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Everyday sizes are plain, the extremes in exponent form, and the exponent form reads
    /// back as the same number; to a number of decimals, the extremes keep as many digits.
    #[test]
    fn numbers_are_quoted_plainly_or_in_exponent_form() {
        assert_eq!(number(2.5), "2.5");
        assert_eq!(number(-0.001), "-0.001");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-1e-300), "-1e-300");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::INFINITY), "inf");
        assert_eq!(number(1.5e308).parse::<f64>(), Ok(1.5e308));
        assert_eq!(point(DVec2::new(1.0, 1e308)), "[1, 1e308]");
        assert_eq!(decimals(0.8, 3), "0.800");
        assert_eq!(count(1_u64, "step"), "1 step");
        assert_eq!(count(0_usize, "step"), "0 steps");
        assert_eq!(count(2_u32, "thread"), "2 threads");
        assert_eq!(decimals(0.0, 3), "0.000");
        assert_eq!(decimals(30.0001, 3), "30.000");
        assert_eq!(decimals(1e-7, 3), "1.00e-7");
        assert_eq!(decimals(1.887e148, 3), "1.89e148");
        assert_eq!(decimals(f64::INFINITY, 3), "inf");
    }
}

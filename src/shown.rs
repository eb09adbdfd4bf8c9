//! How a message quotes a number read from a file: the scene's problems and the faults of a
//! damaged checkpoint say `1e300`, not three hundred digits.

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

/// A point or vector as a message quotes it: `[x, y]`, each as [`number`].
pub fn point(value: DVec2) -> String {
    format!("[{}, {}]", number(value.x), number(value.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Everyday sizes are plain, the extremes in exponent form, and the exponent form reads
    /// back as the same number.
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
    }
}

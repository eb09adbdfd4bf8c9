//! CSV output of a [`History`].

use std::io::{self, Write};

use crate::analysis::History;

/// Writes the history as CSV: a header of column names, then one line per row. Integers
/// (step, counts) print without a fraction; other values in Rust's shortest round-trip form.
pub fn write_history(out: &mut impl Write, history: &History) -> io::Result<()> {
    writeln!(out, "{}", history.columns().join(","))?;
    for row in history.rows() {
        let line: Vec<String> = row.iter().map(|v| format_value(*v)).collect();
        writeln!(out, "{}", line.join(","))?;
    }
    Ok(())
}

/// A value as CSV text: whole numbers below 2⁵³ without a fraction, others shortest
/// round-trip.
pub fn format_value(value: f64) -> String {
    if value.fract() == 0.0 && value.abs() < 9.0e15 {
        format!("{}", value as i64)
    } else {
        format!("{value:e}")
    }
}

//! CSV output of a [`History`].

use std::io::{self, Write};

use crate::analysis::History;
use crate::sim::BreakEvent;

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

/// Writes bond failures as CSV with the columns
/// `step,time,stage,bond,base_particle,mode,sigma,sigma_bending,tau` (stresses in Pa, σ
/// tension-positive); `stage_of` names the stage a step belongs to.
pub fn write_breaks(
    out: &mut impl Write,
    breaks: &[BreakEvent],
    stage_of: impl Fn(u64) -> String,
) -> io::Result<()> {
    writeln!(
        out,
        "step,time,stage,bond,base_particle,mode,sigma,sigma_bending,tau"
    )?;
    for event in breaks {
        let s = &event.stresses;
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            event.step,
            format_value(event.time),
            stage_of(event.step),
            event.bond,
            event.base,
            event.mode.name(),
            format_value(s.sigma),
            format_value(s.sigma_bending),
            format_value(s.tau)
        )?;
    }
    Ok(())
}

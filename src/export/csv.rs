//! CSV tables: the [`History`] (`history.csv`), the bond failures (`breaks.csv`) and the
//! contacts dumps (`contacts/contacts-<step>.csv`).

use std::io::{self, Write};

use crate::analysis::History;
use crate::analysis::history::STAGE;
use crate::analysis::stress::ContactRecord;
use crate::sim::BreakEvent;

/// Writes the history as CSV: a header of column names, then one line per row. Integers
/// (step, counts) print without a fraction, other values in exponent form that round-trips;
/// the [`STAGE`] column holds the stage's name.
pub fn write_history(out: &mut impl Write, history: &History) -> io::Result<()> {
    let names: Vec<&str> = history.columns().iter().map(|c| c.name.as_ref()).collect();
    writeln!(out, "{}", names.join(","))?;
    let stage_column = history.position(STAGE);
    for (index, row) in history.rows().iter().enumerate() {
        let line: Vec<String> = row
            .iter()
            .enumerate()
            .map(
                |(k, v)| match (Some(k) == stage_column, history.stage(index)) {
                    (true, Some(stage)) => stage.name().to_owned(),
                    _ => format_value(*v),
                },
            )
            .collect();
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

/// Writes a contacts dump: `body_i,body_j,particle_i,particle_j,px,py,nx,ny,fn,ft,lx,ly` —
/// the contact point, the unit normal from i to j, the normal force (≥ 0) and the tangential
/// force along t = (−n_y, n_x) (both of the force on j), and the branch vector from particle
/// i's centroid to particle j's (to the contact point for a wall contact, `particle_j = -1`).
pub fn write_contacts(out: &mut impl Write, records: &[ContactRecord]) -> io::Result<()> {
    writeln!(
        out,
        "body_i,body_j,particle_i,particle_j,px,py,nx,ny,fn,ft,lx,ly"
    )?;
    for r in records {
        let values = [
            r.point.x, r.point.y, r.normal.x, r.normal.y, r.f_n, r.f_t, r.branch.x, r.branch.y,
        ];
        let numbers: Vec<String> = values.iter().map(|v| format_value(*v)).collect();
        writeln!(
            out,
            "{},{},{},{},{}",
            r.body_i,
            r.body_j,
            r.particle_i,
            r.particle_j,
            numbers.join(",")
        )?;
    }
    Ok(())
}

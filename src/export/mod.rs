//! Files written by runs, one module a format:
//!
//! - [`csv`]: the history, the bond failures and the contacts dumps;
//! - [`summary`]: the JSON summary of a run (`summary.json`);
//! - [`svg`]: SVG line plots (features `cli` and `gui`);
//! - [`checkpoint`]: a simulation's whole state, to resume bit for bit (`--save`, `--resume`);
//! - [`frame`]: a frame of the draw list as SVG, and as PNG (feature `export-image`, through
//!   [`raster`]); [`svg_doc`] is the SVG writer both use;
//! - [`roses`]: the rose plots of the contacts, SVG and PNG;
//! - [`vtk`]: ParaView's PolyData of the particles and of the bonds and contacts, and the
//!   `.pvd` collection over time.
//!
//! Each writer takes an `impl Write` (or returns the text); [`to_file`] puts one in a file.

pub mod checkpoint;
pub mod csv;
pub mod frame;
#[cfg(feature = "export-image")]
pub mod raster;
pub mod roses;
pub mod summary;
#[cfg(any(feature = "cli", feature = "gui"))]
pub mod svg;
pub mod svg_doc;
pub mod vtk;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Creates `path` and writes it with `write` through a buffer; the error names the file.
pub fn to_file(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), String> {
    let file = File::create(path).map_err(|e| format!("{}: cannot create: {e}", path.display()))?;
    let mut writer = BufWriter::new(file);
    write(&mut writer)
        .and_then(|()| writer.flush())
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

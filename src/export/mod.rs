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
//!   `.pvd` collection over time;
//! - `archive`: a ZIP archive of files made in memory, the one download the browser's viewer
//!   offers for an export of several files (feature `gui`, in the web build and the tests).
//!
//! Each writer takes an `impl Write` (or returns the text); [`to_file`] puts one in a file,
//! [`write_file`] puts bytes made in memory in one, and [`create_folder`] makes the folder
//! they go into; [`make_room_for`] checks, before long work, that its file can be written at
//! its end. Each error names the file or folder.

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

#[cfg(all(feature = "gui", any(target_arch = "wasm32", test)))]
pub mod archive;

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

/// Writes `bytes` into the file `path`; the error names the file.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), String> {
    std::fs::write(path, bytes).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// The text of the file `path` that a user named, as `what` ("the checkpoint"); the error
/// names the file, and says so when it is a folder or a device, which is not read
/// (`/dev/zero` would fill the memory). A pipe is read (`--resume <(gunzip -c …)`).
pub fn read_text_file(path: &Path, what: &str) -> Result<String, String> {
    let refused = |why: &str| format!("{}: cannot read {what}: {why}", path.display());
    match std::fs::metadata(path) {
        Ok(found) if found.is_dir() => Err(refused("it is a folder")),
        Ok(found) if is_device(&found.file_type()) => Err(refused("it is a device, not a file")),
        _ => std::fs::read_to_string(path).map_err(|e| refused(&e.to_string())),
    }
}

/// Whether `file_type` is a device (character or block), which may never end.
#[cfg(unix)]
fn is_device(file_type: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    file_type.is_char_device() || file_type.is_block_device()
}

/// Whether `file_type` is a device: not told apart from a file here.
#[cfg(not(unix))]
fn is_device(_file_type: &std::fs::FileType) -> bool {
    false
}

/// Creates the folder `folder` and its parents, if missing; the error names the folder, and
/// the file in the way if there is one ("it is a file", "f is a file, not a folder").
pub fn create_folder(folder: &Path) -> Result<(), String> {
    let refused = |why: String| format!("{}: cannot create the folder: {why}", folder.display());
    if let Some(file) = file_in_the_way(folder) {
        return Err(refused(if file == folder {
            "it is a file".to_owned()
        } else {
            format!("{} is a file, not a folder", file.display())
        }));
    }
    std::fs::create_dir_all(folder).map_err(|e| refused(e.to_string()))
}

/// The file (anything but a folder) that stands at `folder` or at a folder above it, if one
/// does: the folder cannot be made through it.
fn file_in_the_way(folder: &Path) -> Option<&Path> {
    folder
        .ancestors()
        .find(|a| a.exists())
        .filter(|a| !a.is_dir())
}

/// The step in the name of a file of a series, `<prefix><step><suffix>` (`frame-40.png`), if
/// the name is one.
pub fn step_in_name(name: &str, prefix: &str, suffix: &str) -> Option<u64> {
    name.strip_prefix(prefix)?
        .strip_suffix(suffix)?
        .parse()
        .ok()
}

/// Makes room for the file `path` that a command writes as `what` ("the report") once its work
/// is done: creates the file's folder and opens the file for appending, which leaves a file
/// already there as it was (a file it had to create is removed again). A command calls it before
/// long work, so that a path it cannot write (a folder, a folder under a file, a folder it may
/// not write in) fails it at once, not after hours.
pub fn make_room_for(path: &Path, what: &str) -> Result<(), String> {
    let refused = |why: String| format!("{}: cannot write {what}: {why}", path.display());
    if path.is_dir() {
        return Err(refused("it is a folder".to_owned()));
    }
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        if let Some(file) = file_in_the_way(folder) {
            return Err(refused(format!(
                "{} is a file, not a folder",
                file.display()
            )));
        }
        std::fs::create_dir_all(folder).map_err(|e| {
            refused(format!(
                "cannot create its folder {}: {e}",
                folder.display()
            ))
        })?;
    }
    let existed = path.exists();
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(|e| refused(e.to_string()))?;
    if !existed {
        std::fs::remove_file(path).map_err(|e| refused(e.to_string()))?;
    }
    Ok(())
}

/// Removes the file at `path` if there is one; an error, naming the file, if it cannot.
pub fn remove_if_there(path: &Path) -> Result<(), String> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(format!("{}: cannot remove it: {e}", path.display()))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Room is made for a file in a folder still to be made, without leaving the file; a file
    /// already there is left as it was; a folder, and a path through a file, are refused with
    /// the path and the reason (the file in the way named).
    #[test]
    fn room_is_made_for_a_file_or_refused_with_the_reason() {
        let dir = std::env::temp_dir().join(format!("crumble-room-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let new = dir.join("reports").join("study.md");
        make_room_for(&new, "the report").unwrap();
        assert!(dir.join("reports").is_dir() && !new.exists());
        std::fs::write(&new, "kept").unwrap();
        make_room_for(&new, "the report").unwrap();
        assert_eq!(std::fs::read_to_string(&new).unwrap(), "kept");
        let folder = make_room_for(&dir, "the report").unwrap_err();
        assert_eq!(
            folder,
            format!("{}: cannot write the report: it is a folder", dir.display())
        );
        let under_a_file = make_room_for(&new.join("deeper/x.md"), "the report").unwrap_err();
        assert_eq!(
            under_a_file,
            format!(
                "{}: cannot write the report: {} is a file, not a folder",
                new.join("deeper/x.md").display(),
                new.display()
            )
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A folder is made with its parents; a file where it would be, or where a folder above
    /// it would be, is refused with the path and the file in the way.
    #[test]
    fn a_folder_is_made_or_refused_naming_the_file_in_its_way() {
        let dir = std::env::temp_dir().join(format!("crumble-folder-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let nested = dir.join("a").join("b");
        create_folder(&nested).unwrap();
        assert!(nested.is_dir());
        create_folder(&nested).unwrap();
        let file = dir.join("f");
        std::fs::write(&file, "kept").unwrap();
        assert_eq!(
            create_folder(&file).unwrap_err(),
            format!("{}: cannot create the folder: it is a file", file.display())
        );
        let under = file.join("sub");
        assert_eq!(
            create_folder(&under).unwrap_err(),
            format!(
                "{}: cannot create the folder: {} is a file, not a folder",
                under.display(),
                file.display()
            )
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "kept");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

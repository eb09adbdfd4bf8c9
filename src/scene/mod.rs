//! Scenes: what a simulation asks for (a TOML file or an embedded preset), checked field by
//! field, and built into a [`World`].

pub mod build;
pub mod cutting;
pub mod fidelity;
pub mod generate;
pub mod overrides;
pub mod presets;
pub mod rng;
pub mod source;
pub mod spec;
mod start;

pub use source::{FieldPath, Problem, SceneError};
pub use spec::SceneSpec;

use crate::sim::World;

/// When a run stops by itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EndCondition {
    /// After this many steps.
    Steps(u64),
    /// After this much simulated time, s.
    Duration(f64),
}

impl EndCondition {
    /// The number of steps this condition means at time step `dt`.
    pub fn steps(&self, dt: f64) -> u64 {
        match *self {
            Self::Steps(steps) => steps,
            Self::Duration(duration) => (duration / dt).ceil() as u64,
        }
    }
}

/// A built scene: the World at step 0 and what the scene says about running it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The scene's name.
    pub name: String,
    /// Its one-line description.
    pub description: String,
    /// The seed of its random choices.
    pub seed: u64,
    /// A history row every this many steps.
    pub output_every: u64,
    /// When a run ends by itself, if the scene says.
    pub end: Option<EndCondition>,
    /// Whether a run also ends once every bond has broken.
    pub until_all_bonds_broken: bool,
    /// The biaxial test the scene asks for, with the indices of its four walls.
    pub biaxial: Option<(crate::protocol::BiaxialSpec, crate::protocol::BoxWalls)>,
    /// The world, ready to step.
    pub world: World,
    /// The spec it was built from.
    pub spec: SceneSpec,
    /// What the check noticed that does not stop the scene (bodies that start in contact),
    /// each located as a problem is: `origin:line:column: path: message`.
    pub notes: Vec<String>,
}

/// Reads and builds a scene from TOML text; `origin` names it in messages.
pub fn from_toml(origin: &str, text: &str) -> Result<Scene, SceneError> {
    let source = source::SceneSource::parse(origin, text)?;
    let (spec, problems) = source.spec()?;
    build::build(&source, spec, problems)
}

/// Reads a spec without building it (e.g. for its description), refusing unknown keys.
pub fn spec_from_toml(origin: &str, text: &str) -> Result<SceneSpec, SceneError> {
    let source = source::SceneSource::parse(origin, text)?;
    match source.spec()? {
        (spec, problems) if problems.is_empty() => Ok(spec),
        (_, problems) => Err(source.error(problems)),
    }
}

/// The TOML text of a scene given as a file path or a preset name, with its origin for
/// messages. A regular file or a pipe (`crumble run <(sed … scene.toml)`, or `/dev/stdin` fed
/// by `|`) is read; anything else (a folder, a device) is not: a folder of a preset's name
/// stands aside for the preset.
pub fn read(path_or_preset: &str) -> Result<(String, String), SceneError> {
    let path = std::path::Path::new(path_or_preset);
    if path.is_file() || is_pipe(path) {
        return std::fs::read_to_string(path)
            .map(|text| (path_or_preset.to_owned(), text))
            .map_err(|error| {
                SceneError::whole(
                    path_or_preset,
                    None,
                    format!("cannot read the file: {error}"),
                )
            });
    }
    match presets::find(path_or_preset) {
        Some(preset) => Ok((format!("preset {}", preset.name), preset.text.to_owned())),
        None => {
            let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
            let what = match std::fs::metadata(path) {
                Ok(found) if found.is_dir() => "a folder, not a scene file",
                Ok(_) => {
                    "a device or a socket, not a scene file (one is read from a file or a pipe)"
                }
                Err(_) => "no such file",
            };
            Err(SceneError::whole(
                path_or_preset,
                None,
                format!(
                    "{what}, and no preset of that name (presets: {})",
                    names.join(", ")
                ),
            ))
        }
    }
}

/// Whether `path` is a pipe, named or not: read like a file, it ends when its writer closes it.
#[cfg(unix)]
fn is_pipe(path: &std::path::Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|found| found.file_type().is_fifo())
}

/// Whether `path` is a pipe: not told apart from other files here.
#[cfg(not(unix))]
fn is_pipe(_path: &std::path::Path) -> bool {
    false
}

/// Reads and builds a scene given as a file path or a preset name.
pub fn load(path_or_preset: &str) -> Result<Scene, SceneError> {
    let (origin, text) = read(path_or_preset)?;
    from_toml(&origin, &text)
}

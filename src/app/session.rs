//! [`Session`]: the scene the viewer shows (where it came from, its text, the built scene)
//! and what the user must be told (a banner). Panels read it; commands (new seed, edits,
//! another preset or file) replace it. Its simulation runs in the viewer's runner.

use crate::scene::{self, Scene, SceneError};

/// The scene shown when the viewer starts.
pub const DEFAULT_PRESET: &str = "paper-b-small";

/// Something the user must be told, shown as a banner above the canvas until dismissed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Banner {
    /// A scene could not be built; the previous scene stays.
    InvalidScene(String),
    /// The run cannot go on (a step failed, or a stage of its test cannot end); the
    /// simulation keeps its last good state and is paused.
    Stopped(String),
    /// The scene's run has reached its end (the biaxial test is done).
    Finished(String),
    /// An export or the recording could not write its file (the recording has stopped).
    ExportFailed(String),
    /// The viewer carries on, more slowly than it could (in the browser: the simulation's
    /// Web Worker did not start, and the page steps it itself).
    Slower(String),
    /// The scene's check noticed something that does not stop it (bodies that start in
    /// contact: `Scene::notes`).
    Noted(String),
}

impl Banner {
    /// The text of the banner.
    pub fn message(&self) -> &str {
        match self {
            Self::InvalidScene(m)
            | Self::Stopped(m)
            | Self::Finished(m)
            | Self::ExportFailed(m)
            | Self::Slower(m)
            | Self::Noted(m) => m,
        }
    }

    /// Whether it reports an error (as opposed to news).
    pub fn is_error(&self) -> bool {
        !matches!(self, Self::Finished(_) | Self::Slower(_) | Self::Noted(_))
    }
}

/// The scene on screen.
pub struct Session {
    /// Where the scene came from ("preset paper-b-small" or a file name), for messages.
    pub origin: String,
    /// The scene's TOML text (edits rebuild from it).
    pub text: String,
    /// The built scene at step 0.
    pub scene: Scene,
    /// What the user must be told, if anything.
    pub banner: Option<Banner>,
}

impl Session {
    /// A session on the TOML text of a scene; `origin` names it in messages. The scene's
    /// notes, if it has any, are its banner.
    pub fn from_toml(origin: &str, text: &str) -> Result<Self, SceneError> {
        let scene = scene::from_toml(origin, text)?;
        let notes = scene.notes.join("\n");
        Ok(Self {
            origin: origin.to_owned(),
            text: text.to_owned(),
            scene,
            banner: (!notes.is_empty()).then_some(Banner::Noted(notes)),
        })
    }

    /// A session on an embedded preset.
    pub fn from_preset(name: &str) -> Result<Self, SceneError> {
        let (origin, text) = scene::read(name)?;
        Self::from_toml(&origin, &text)
    }

    /// The default scene ([`DEFAULT_PRESET`]).
    pub fn default_scene() -> Self {
        Self::from_preset(DEFAULT_PRESET).expect("the default preset is valid (tests check it)")
    }

    /// This scene's text with `edit` applied to its TOML table, rebuilt. The session is
    /// unchanged; on success the caller replaces it with the result.
    pub fn rebuilt(&self, edit: impl FnOnce(&mut toml::Table)) -> Result<Self, SceneError> {
        let mut table: toml::Table = self.text.parse().map_err(|error: toml::de::Error| {
            // The text was valid when this session was built; a failure here is ours.
            SceneError {
                origin: self.origin.clone(),
                problems: vec![scene::Problem {
                    path: scene::FieldPath::default(),
                    location: None,
                    message: format!("cannot re-read the scene text: {error}"),
                }],
            }
        })?;
        edit(&mut table);
        Self::from_toml(&self.origin, &table.to_string())
    }

    /// The same scene with another seed (a new random assembly).
    pub fn reseeded(&self, seed: u64) -> Result<Self, SceneError> {
        self.rebuilt(|table| {
            // Seeds above i64::MAX do not fit TOML's integers; fold them into range.
            let seed = (seed & i64::MAX as u64) as i64;
            table.insert("seed".to_owned(), toml::Value::Integer(seed));
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_invalid_edit_leaves_the_session_and_names_the_field() {
        let session = Session::from_preset("pile").unwrap();
        let error = session
            .rebuilt(|table| {
                let contact = table.get_mut("contact").unwrap().as_table_mut().unwrap();
                contact.insert("friction".into(), toml::Value::Float(-1.0));
            })
            .err()
            .expect("negative friction is refused");
        assert!(error.to_string().contains("contact.friction"), "{error}");
    }

    /// A scene whose body starts in a wall opens with its note as the banner, news rather than
    /// an error; a preset opens with none.
    #[test]
    fn a_scene_opens_with_its_notes_as_the_banner() {
        let text = "[[walls]]\nname = \"floor\"\npoint = [0, 0.02]\nnormal = [0, 1]\n\
                    [[bodies]]\nvertices = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]\n";
        let session = Session::from_toml("resting.toml", text).unwrap();
        let banner = session.banner.expect("a note");
        assert!(matches!(banner, Banner::Noted(_)) && !banner.is_error());
        assert!(
            banner
                .message()
                .starts_with("resting.toml:5:1: bodies[0]: body 0"),
            "{}",
            banner.message()
        );
        assert!(Session::default_scene().banner.is_none());
    }

    #[test]
    fn a_new_seed_changes_the_assembly() {
        let session = Session::from_preset("paper-a-small").unwrap();
        let other = session.reseeded(12345).unwrap();
        assert_eq!(other.scene.seed, 12345);
        assert_ne!(
            session.scene.world.bodies()[0].position,
            other.scene.world.bodies()[0].position
        );
    }
}

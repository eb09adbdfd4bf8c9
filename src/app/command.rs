//! [`Command`]: every action of the viewer, whichever button, key or panel asks for it.
//! [`CrumbleApp::run_command`](super::CrumbleApp::run_command) carries them out, in one place.

use std::mem::discriminant;

use egui::Key;

use super::export::Export;
use super::run_control::Speed;
use super::session::Session;
use crate::draw::plot::Abscissa;
use crate::scene::SceneError;

/// An action of the viewer.
pub enum Command {
    /// Play/pause: paused → running; running or stepping → paused.
    TogglePlay,
    /// Take exactly one step, then pause.
    StepOnce,
    /// Take exactly "N" steps (the value beside the Step N button), then pause.
    StepMany,
    /// Start the same scene again from step 0 (same seed: the same history), paused.
    Reset,
    /// The same scene with the next seed (a new random assembly), paused at step 0.
    NewSeed,
    /// Run at this speed.
    SetSpeed(Speed),
    /// Show this scene (a preset, a file, or edits applied), paused at step 0; or say why it
    /// could not be built (the scene on screen stays).
    Open(Box<Result<Session, SceneError>>),
    /// Fit the canvas to the scene and follow it as it moves.
    FitView,
    /// Open or close the panel of this title.
    TogglePanel(&'static str),
    /// Hide the banner.
    DismissBanner,
    /// Write this of the state on screen into the export folder.
    Export(Export),
    /// Start recording a frame every K steps into the export folder, or stop.
    ToggleRecord,
    /// The rose panel's bin count changed to this: exported roses take it.
    SetRoseBins(usize),
    /// The plot panel's horizontal axis changed to this: exported plots take it.
    SetPlotAbscissa(Abscissa),
}

/// The keyboard shortcuts: a key and the command it gives.
const SHORTCUTS: [(Key, Command); 6] = [
    (Key::Space, Command::TogglePlay),
    (Key::ArrowRight, Command::StepOnce),
    (Key::S, Command::StepOnce),
    (Key::N, Command::StepMany),
    (Key::R, Command::Reset),
    (Key::F, Command::FitView),
];

impl Command {
    /// The keys that give this command, as a button's hover text names them ("Right or S");
    /// empty when none does.
    pub fn keys(&self) -> String {
        SHORTCUTS
            .into_iter()
            .filter(|(_, command)| discriminant(command) == discriminant(self))
            .map(|(key, _)| key.name())
            .collect::<Vec<_>>()
            .join(" or ")
    }
}

/// The commands of the shortcut keys pressed this frame, in the order of [`SHORTCUTS`]; one
/// of each even when two of its keys were pressed together.
pub fn pressed(input: &egui::InputState) -> Vec<Command> {
    let mut commands: Vec<Command> = Vec::new();
    for (key, command) in SHORTCUTS {
        let repeated = commands
            .iter()
            .any(|c| discriminant(c) == discriminant(&command));
        if input.key_pressed(key) && !repeated {
            commands.push(command);
        }
    }
    commands
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The input of a frame in which `keys` were pressed.
    fn input_with(keys: &[Key]) -> egui::InputState {
        let ctx = egui::Context::default();
        let events = keys
            .iter()
            .map(|&key| egui::Event::Key {
                key,
                physical_key: None,
                pressed: true,
                repeat: false,
                modifiers: egui::Modifiers::NONE,
            })
            .collect();
        let mut input = None;
        let mut output = ctx.run_ui(
            egui::RawInput {
                events,
                ..Default::default()
            },
            |ui| input = Some(ui.input(|i| i.clone())),
        );
        // Nothing renders the font atlas here.
        output.textures_delta.clear();
        input.expect("the frame ran")
    }

    #[test]
    fn shortcut_keys_give_their_commands_once_each() {
        let commands = pressed(&input_with(&[Key::ArrowRight, Key::S, Key::R]));
        assert_eq!(commands.len(), 2, "→ and S together step once");
        assert!(matches!(commands[0], Command::StepOnce));
        assert!(matches!(commands[1], Command::Reset));
        assert!(pressed(&input_with(&[Key::Q])).is_empty());
    }

    #[test]
    fn a_command_names_its_keys() {
        assert_eq!(Command::StepOnce.keys(), "Right or S");
        assert_eq!(Command::TogglePlay.keys(), "Space");
        assert_eq!(Command::NewSeed.keys(), "");
    }
}

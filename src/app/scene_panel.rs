//! The scene panel: choose a preset, open a scene file (a path, or a file dropped onto the
//! window), and edit the scene's main parameters with their problems shown in place.
//!
//! Edits are applied by [`ScenePanel::apply`], a pure function of the panel's fields and the
//! session, so the whole path from typed text to a rebuilt [`Session`] is tested without a
//! window.

use super::command::Command;
use super::panel::{Dock, Panel, View};
use super::session::Session;
use crate::scene::fidelity::Fidelity;
use crate::scene::source::line_column;
use crate::scene::{self, FieldPath, Problem, SceneError, overrides, presets};

/// A scene parameter the panel edits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// Confining stress σ₃ of the biaxial test (`biaxial.confining_stress`).
    ConfiningStress,
    /// Axial strain rate of the shear stage (`biaxial.axial_strain_rate`).
    AxialStrainRate,
    /// Coulomb friction μ between grains (`contact.friction`).
    ContactFriction,
    /// Bond tensile strength σ_t (`bonds.tensile_strength`).
    TensileStrength,
    /// Bond compressive strength σ_c (`bonds.compressive_strength`).
    CompressiveStrength,
    /// Shear intercept c of the bond criterion (`bonds.cohesion`).
    Cohesion,
    /// Friction μ_b of the bond shear criterion (`bonds.friction`).
    BondFriction,
    /// Time step as a fraction of the critical step (`time.dt_fraction`; replaces `time.dt`).
    DtFraction,
    /// Base particles of the first generator (`generate[0].count`).
    ParticleCount,
    /// Seed of the scene's random choices (`seed`).
    Seed,
    /// A fidelity preset (`fidelity`: draft, balanced, accurate), which replaces the time
    /// step and scales the strain rate.
    Fidelity,
}

/// How a parameter's text is read.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// A real number shown in a unit that is `scale` SI units (MPa: 1e6 Pa).
    Real {
        /// SI value of one shown unit.
        scale: f64,
    },
    /// A whole number ≥ 0 (it must fit TOML's 64-bit signed integers).
    Whole,
    /// The name of a fidelity preset.
    FidelityName,
}

/// One pascal in megapascals' terms: the strengths and σ₃ are shown in MPa.
const MPA: f64 = 1.0e6;

impl Parameter {
    /// Every parameter, in the order the panel shows them.
    pub const ALL: [Self; 11] = [
        Self::ConfiningStress,
        Self::AxialStrainRate,
        Self::ContactFriction,
        Self::TensileStrength,
        Self::CompressiveStrength,
        Self::Cohesion,
        Self::BondFriction,
        Self::DtFraction,
        Self::ParticleCount,
        Self::Seed,
        Self::Fidelity,
    ];

    /// The name shown next to the field.
    pub fn label(self) -> &'static str {
        match self {
            Self::ConfiningStress => "σ₃ confining stress",
            Self::AxialStrainRate => "axial strain rate",
            Self::ContactFriction => "μ grain friction",
            Self::TensileStrength => "σ_t bond tensile strength",
            Self::CompressiveStrength => "σ_c bond compressive strength",
            Self::Cohesion => "c bond cohesion",
            Self::BondFriction => "μ_b bond friction",
            Self::DtFraction => "dt / dt_crit",
            Self::ParticleCount => "particle count",
            Self::Seed => "seed",
            Self::Fidelity => "fidelity preset",
        }
    }

    /// The unit the field is shown and typed in.
    pub fn unit(self) -> &'static str {
        match self {
            Self::ConfiningStress
            | Self::TensileStrength
            | Self::CompressiveStrength
            | Self::Cohesion => "MPa",
            Self::AxialStrainRate => "1/s",
            Self::ContactFriction | Self::BondFriction | Self::DtFraction => "–",
            Self::ParticleCount => "base particles",
            Self::Seed => "integer",
            Self::Fidelity => "draft, balanced or accurate",
        }
    }

    fn kind(self) -> Kind {
        match self {
            Self::ConfiningStress
            | Self::TensileStrength
            | Self::CompressiveStrength
            | Self::Cohesion => Kind::Real { scale: MPA },
            Self::AxialStrainRate
            | Self::ContactFriction
            | Self::BondFriction
            | Self::DtFraction => Kind::Real { scale: 1.0 },
            Self::ParticleCount | Self::Seed => Kind::Whole,
            Self::Fidelity => Kind::FidelityName,
        }
    }

    /// Where the parameter is written in the scene.
    pub fn path(self) -> FieldPath {
        match self {
            Self::ConfiningStress => FieldPath::key("biaxial").field("confining_stress"),
            Self::AxialStrainRate => FieldPath::key("biaxial").field("axial_strain_rate"),
            Self::ContactFriction => FieldPath::key("contact").field("friction"),
            Self::TensileStrength => FieldPath::key("bonds").field("tensile_strength"),
            Self::CompressiveStrength => FieldPath::key("bonds").field("compressive_strength"),
            Self::Cohesion => FieldPath::key("bonds").field("cohesion"),
            Self::BondFriction => FieldPath::key("bonds").field("friction"),
            Self::DtFraction => FieldPath::key("time").field("dt_fraction"),
            Self::ParticleCount => FieldPath::key("generate").index(0).field("count"),
            Self::Seed => FieldPath::key("seed"),
            Self::Fidelity => FieldPath::key("fidelity"),
        }
    }

    /// Whether a problem at `path` is about this parameter (the time step's problems, at `dt`
    /// or `dt_fraction`, are the fraction's).
    fn answers_for(self, path: &FieldPath) -> bool {
        *path == self.path()
            || (self == Self::DtFraction && *path == FieldPath::key("time").field("dt"))
    }

    /// The parameter's value in `session`'s scene, as the field shows it; `None` if the scene
    /// has no such parameter (no `[biaxial]`, no breakage, no generator).
    fn shown_value(self, session: &Session) -> Option<String> {
        let spec = &session.scene.spec;
        let biaxial = spec.biaxial.as_ref();
        let bonds = spec.material.breakage.then_some(&spec.bonds);
        let scale = match self.kind() {
            Kind::Real { scale } => scale,
            Kind::Whole | Kind::FidelityName => 1.0,
        };
        let real = |value: f64| format!("{}", value / scale);
        match self {
            Self::ConfiningStress => biaxial.map(|b| real(b.confining_stress)),
            Self::AxialStrainRate => biaxial.map(|b| real(b.axial_strain_rate)),
            Self::ContactFriction => Some(real(spec.contact.friction)),
            Self::TensileStrength => bonds.map(|b| real(b.tensile_strength)),
            Self::CompressiveStrength => bonds.map(|b| real(b.compressive_strength)),
            Self::Cohesion => bonds.map(|b| real(b.cohesion)),
            Self::BondFriction => bonds.map(|b| real(b.friction)),
            // A scene that gives `dt` shows the fraction it amounts to (rounded: it is only
            // written if the user changes it).
            Self::DtFraction => Some(match spec.time.dt_fraction {
                Some(fraction) => real(fraction),
                None => format!("{:.3}", session.scene.world.dt_fraction()),
            }),
            Self::ParticleCount => spec.generate.first().map(|g| g.count.to_string()),
            Self::Seed => Some(spec.seed.to_string()),
            Self::Fidelity => Some(spec.fidelity.map_or(String::new(), |f| f.name().to_owned())),
        }
    }

    /// The TOML value of the typed `text`, or what is wrong with it. Rejects what is not a
    /// number and what is not finite in SI units (NaN, inf, 1e400, 1e305 MPa).
    pub fn parse(self, text: &str) -> Result<toml::Value, String> {
        let text = text.trim();
        match self.kind() {
            Kind::Real { scale } => {
                let shown: f64 = text
                    .parse()
                    .map_err(|_| format!("“{text}” is not a number"))?;
                let si = shown * scale;
                if si.is_finite() {
                    Ok(toml::Value::Float(si))
                } else {
                    Err(format!("“{text}” is not a finite number"))
                }
            }
            Kind::Whole => {
                let whole: u64 = text
                    .parse()
                    .map_err(|_| format!("“{text}” is not a whole number ≥ 0"))?;
                i64::try_from(whole)
                    .map(toml::Value::Integer)
                    .map_err(|_| format!("{whole} is too large: at most {}", i64::MAX))
            }
            Kind::FidelityName => Fidelity::ALL
                .iter()
                .find(|f| f.name() == text)
                .map(|f| toml::Value::String(f.name().to_owned()))
                .ok_or_else(|| format!("“{text}” is not draft, balanced or accurate")),
        }
    }
}

/// A message for the user about an edit: on a parameter's field, or (naming no parameter
/// shown) below them all.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldMessage {
    /// The field it belongs to; `None` for a problem elsewhere in the scene.
    pub parameter: Option<Parameter>,
    /// What is wrong.
    pub message: String,
}

/// One parameter's field: the value as the scene has it and as the user has typed it.
#[derive(Clone, Debug)]
struct ParameterField {
    parameter: Parameter,
    /// The value shown for the current scene.
    original: String,
    /// The text in the field.
    text: String,
    /// The scene builder's problems with the last applied value (cleared on typing).
    problems: Vec<String>,
}

impl ParameterField {
    /// The value to write if the user changed the field (`Ok(None)` if unchanged).
    fn edit(&self) -> Result<Option<toml::Value>, String> {
        if self.text.trim() == self.original.trim() {
            return Ok(None);
        }
        self.parameter.parse(&self.text).map(Some)
    }
}

/// The bytes of a dropped or picked file, read in the browser's own time.
#[cfg(target_arch = "wasm32")]
struct PendingDrop {
    origin: String,
    bytes: std::pin::Pin<Box<dyn Future<Output = Result<Vec<u8>, String>>>>,
}

/// The scene panel's state.
pub struct ScenePanel {
    /// Index into [`presets::PRESETS`] of the preset in the combo box.
    preset: usize,
    /// The scene file path typed by the user.
    #[cfg(not(target_arch = "wasm32"))]
    path: String,
    /// A dropped or picked file being read (on the web, reading is asynchronous).
    #[cfg(target_arch = "wasm32")]
    pending_drop: Option<PendingDrop>,
    /// The browser's file dialog, open or closed without a choice (on the web).
    #[cfg(target_arch = "wasm32")]
    picking: Option<super::web::Picked>,
    /// The fields of the parameters `session`'s scene has.
    fields: Vec<ParameterField>,
    /// Problems of the last applied edit that name none of the fields.
    unplaced: Vec<String>,
}

impl Panel for ScenePanel {
    fn title(&self) -> &'static str {
        "Scene"
    }

    fn dock(&self) -> Dock {
        Dock::Left
    }

    fn show(&mut self, ui: &mut egui::Ui, view: &View<'_>, commands: &mut Vec<Command>) {
        if let Some(opened) = self.show_parts(ui, view.session) {
            commands.push(Command::Open(Box::new(opened)));
        }
    }

    /// The fields show the new scene's values; the preset chooser its preset.
    fn scene_changed(&mut self, session: &Session) {
        *self = Self::new(session);
    }
}

impl ScenePanel {
    /// The panel for `session`'s scene: its preset chosen (if it is one), its parameters in
    /// the fields.
    pub fn new(session: &Session) -> Self {
        let preset = presets::PRESETS
            .iter()
            .position(|p| session.origin == format!("preset {}", p.name))
            .unwrap_or(0);
        let fields = Parameter::ALL
            .into_iter()
            .filter_map(|parameter| {
                let original = parameter.shown_value(session)?;
                Some(ParameterField {
                    parameter,
                    text: original.clone(),
                    original,
                    problems: Vec::new(),
                })
            })
            .collect();
        Self {
            preset,
            #[cfg(not(target_arch = "wasm32"))]
            path: String::new(),
            #[cfg(target_arch = "wasm32")]
            pending_drop: None,
            #[cfg(target_arch = "wasm32")]
            picking: None,
            fields,
            unplaced: Vec::new(),
        }
    }

    /// The parameters this scene has fields for, in order.
    fn parameters(&self) -> impl Iterator<Item = Parameter> + '_ {
        self.fields.iter().map(|f| f.parameter)
    }

    /// A session on the chosen preset.
    pub fn load_preset(&self) -> Result<Session, SceneError> {
        Session::from_preset(presets::PRESETS[self.preset].name)
    }

    /// `session`'s scene with the changed fields written into it, rebuilt; or the messages
    /// that stop it: fields that do not parse (then nothing is built), or the scene builder's
    /// problems, each on the field it names. `session` is untouched either way.
    pub fn apply(&self, session: &Session) -> Result<Session, Vec<FieldMessage>> {
        let mut edits = Vec::new();
        let mut unreadable = Vec::new();
        for field in &self.fields {
            match field.edit() {
                Ok(Some(value)) => edits.push((field.parameter, value)),
                Ok(None) => {}
                Err(message) => unreadable.push(FieldMessage {
                    parameter: Some(field.parameter),
                    message,
                }),
            }
        }
        if !unreadable.is_empty() {
            return Err(unreadable);
        }
        let assignments: Vec<_> = edits.iter().map(|(p, v)| (p.path(), v.clone())).collect();
        if let Some((k, other)) = overrides::contradiction(&assignments) {
            return Err(vec![FieldMessage {
                parameter: Some(edits[k].0),
                message: format!("replaces {other}, which is changed too: change one of them"),
            }]);
        }
        let mut misplaced = Vec::new();
        let rebuilt = session.rebuilt(|table| {
            for (parameter, value) in edits {
                let path = parameter.path();
                for old in overrides::replaced_by(&path, &value) {
                    overrides::remove(table, &old);
                }
                if let Err(message) = overrides::set(table, &path, value) {
                    misplaced.push(FieldMessage {
                        parameter: Some(parameter),
                        message,
                    });
                }
            }
        });
        if !misplaced.is_empty() {
            return Err(misplaced);
        }
        rebuilt.map_err(|error| {
            error
                .problems
                .into_iter()
                .map(|problem| self.place(problem))
                .collect()
        })
    }

    /// The message for `problem`, on the field it names if the panel shows that field.
    fn place(&self, problem: Problem) -> FieldMessage {
        match self.parameters().find(|p| p.answers_for(&problem.path)) {
            Some(parameter) => FieldMessage {
                parameter: Some(parameter),
                message: problem.message,
            },
            None => FieldMessage {
                parameter: None,
                message: format!("{}: {}", problem.path, problem.message),
            },
        }
    }

    /// Draws the panel; returns a new session when the user loads a preset or a file, or
    /// applies edits that build; the error of a preset or file that does not build. Edits
    /// that do not build return `None` and show their problems on their fields.
    fn show_parts(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
    ) -> Option<Result<Session, SceneError>> {
        ui.heading("Scene");
        ui.label(&session.origin);
        if !session.scene.description.is_empty() {
            ui.weak(&session.scene.description);
        }
        ui.separator();
        // Every part is drawn every frame; if two act in one frame, the first wins.
        let chosen = self.preset_chooser(ui);
        let opened = self.file_opener(ui);
        let applied = self.parameter_editor(ui, session);
        chosen.or(opened).or(applied)
    }

    /// The preset combo box and its Load button.
    fn preset_chooser(&mut self, ui: &mut egui::Ui) -> Option<Result<Session, SceneError>> {
        let label = ui.label("Preset");
        let mut load = false;
        ui.horizontal(|ui| {
            egui::ComboBox::from_id_salt("scene preset")
                .selected_text(presets::PRESETS[self.preset].name)
                .show_ui(ui, |ui| {
                    for (index, preset) in presets::PRESETS.iter().enumerate() {
                        ui.selectable_value(&mut self.preset, index, preset.name)
                            .on_hover_ui(|ui| {
                                ui.label(preset_description(preset));
                            });
                    }
                })
                .response
                .labelled_by(label.id);
            load = ui.button("Load").clicked();
        });
        load.then(|| self.load_preset())
    }

    /// The path field (native) or the file dialog's button (web), and the drop target.
    fn file_opener(&mut self, ui: &mut egui::Ui) -> Option<Result<Session, SceneError>> {
        ui.add_space(6.0);
        ui.label("Scene file");
        #[cfg(not(target_arch = "wasm32"))]
        let opened = {
            let mut open = false;
            ui.horizontal(|ui| {
                let field = ui.add(
                    egui::TextEdit::singleline(&mut self.path)
                        .hint_text("path/to/scene.toml")
                        .desired_width(180.0),
                );
                let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                open = ui.button("Open").clicked() || entered;
            });
            (open && !self.path.trim().is_empty()).then(|| open_path(self.path.trim()))
        };
        #[cfg(target_arch = "wasm32")]
        let opened = {
            if ui.button("Open a scene file…").clicked() {
                match super::web::pick_file(".toml,text/plain", ui.ctx()) {
                    Ok(picking) => self.picking = Some(picking),
                    Err(message) => return Some(Err(unreadable("the file dialog", message))),
                }
            }
            None
        };
        let hovering = ui.input(|i| !i.raw.hovered_files.is_empty());
        let hint = "or drop a .toml file here (onto the window)";
        if hovering {
            ui.strong(format!("⬇ {hint}"));
        } else {
            ui.weak(hint);
        }
        opened.or_else(|| self.dropped_file(ui))
    }

    /// The scene of a file dropped onto the window, once it is read.
    #[cfg(not(target_arch = "wasm32"))]
    fn dropped_file(&mut self, ui: &mut egui::Ui) -> Option<Result<Session, SceneError>> {
        let file = ui.input(|i| i.raw.dropped_files.first().cloned())?;
        Some(open_dropped(&file))
    }

    /// The scene of a file dropped onto the window or chosen in the file dialog, once the
    /// browser has read it.
    #[cfg(target_arch = "wasm32")]
    fn dropped_file(&mut self, ui: &mut egui::Ui) -> Option<Result<Session, SceneError>> {
        use std::task::{Context, Poll, Waker};
        if let Some(file) = ui.input(|i| i.raw.dropped_files.first().cloned()) {
            let origin = file.path().display().to_string();
            self.pending_drop = Some(PendingDrop {
                origin,
                bytes: Box::pin(async move { file.bytes_async().await }),
            });
        }
        let chosen = self.picking.as_ref().and_then(|p| p.borrow_mut().take());
        if let Some(file) = chosen {
            self.picking = None;
            self.pending_drop = Some(PendingDrop {
                origin: file.name(),
                bytes: Box::pin(super::web::read_file(file)),
            });
        }
        let pending = self.pending_drop.as_mut()?;
        // The browser settles the read between frames; look again each frame until it has.
        match pending
            .bytes
            .as_mut()
            .poll(&mut Context::from_waker(Waker::noop()))
        {
            Poll::Ready(bytes) => {
                let origin = std::mem::take(&mut pending.origin);
                self.pending_drop = None;
                Some(
                    bytes
                        .map_err(|e| unreadable(&origin, e))
                        .and_then(|bytes| session_from_bytes(&origin, &bytes)),
                )
            }
            Poll::Pending => {
                ui.weak(format!("reading {} …", pending.origin));
                ui.ctx().request_repaint();
                None
            }
        }
    }

    /// The parameter fields, their messages, and the Apply and Revert buttons.
    fn parameter_editor(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
    ) -> Option<Result<Session, SceneError>> {
        ui.separator();
        ui.label("Parameters");
        for field in &mut self.fields {
            parameter_row(ui, field);
        }
        let error = ui.visuals().error_fg_color;
        for message in &self.unplaced {
            ui.colored_label(error, message);
        }
        let changed = self.fields.iter().any(|f| f.edit() != Ok(None));
        let readable = self.fields.iter().all(|f| f.edit().is_ok());
        let mut outcome = None;
        ui.horizontal(|ui| {
            let apply = ui
                .add_enabled(changed && readable, egui::Button::new("Apply"))
                .on_hover_text("rebuild the scene with these values (the run restarts)")
                .on_disabled_hover_text(if readable {
                    "change a value first"
                } else {
                    "fix the values marked in red first"
                });
            if apply.clicked() {
                match self.apply(session) {
                    Ok(rebuilt) => outcome = Some(Ok(rebuilt)),
                    Err(messages) => self.show_messages(messages),
                }
            }
            if ui
                .add_enabled(changed, egui::Button::new("Revert"))
                .clicked()
            {
                for field in &mut self.fields {
                    field.text.clone_from(&field.original);
                    field.problems.clear();
                }
                self.unplaced.clear();
            }
        });
        outcome
    }

    /// Puts each message on its field, or below the fields.
    fn show_messages(&mut self, messages: Vec<FieldMessage>) {
        for field in &mut self.fields {
            field.problems.clear();
        }
        self.unplaced.clear();
        for message in messages {
            match self
                .fields
                .iter_mut()
                .find(|f| Some(f.parameter) == message.parameter)
            {
                Some(field) => field.problems.push(message.message),
                None => self.unplaced.push(message.message),
            }
        }
    }
}

/// Width of the parameter names, so that the fields line up, points.
const LABEL_WIDTH: f32 = 190.0;

/// One parameter's row: name, text field, unit; below it, in red (wrapped to the panel), what
/// is wrong with the typed text or with the value last applied.
fn parameter_row(ui: &mut egui::Ui, field: &mut ParameterField) {
    let parameter = field.parameter;
    ui.horizontal(|ui| {
        let label = ui
            .label(parameter.label())
            .on_hover_text(parameter.path().to_string());
        ui.add_space((LABEL_WIDTH - label.rect.width()).max(0.0));
        let response = ui
            .add(egui::TextEdit::singleline(&mut field.text).desired_width(90.0))
            .labelled_by(label.id);
        if response.changed() {
            field.problems.clear();
        }
        ui.label(parameter.unit());
    });
    let error = ui.visuals().error_fg_color;
    let unreadable = field.edit().err();
    for message in unreadable.iter().chain(&field.problems) {
        ui.colored_label(error, message);
    }
}

/// The description line of a preset (its `description` key).
fn preset_description(preset: &presets::Preset) -> String {
    match scene::spec_from_toml(preset.name, preset.text) {
        Ok(spec) => spec.description.unwrap_or_default(),
        Err(error) => error.to_string(),
    }
}

/// A session on the scene file at `path` (or the preset of that name).
#[cfg(not(target_arch = "wasm32"))]
fn open_path(path: &str) -> Result<Session, SceneError> {
    let (origin, text) = scene::read(path)?;
    Session::from_toml(&origin, &text)
}

/// A session on a file dropped onto the window.
#[cfg(not(target_arch = "wasm32"))]
fn open_dropped(file: &egui::DroppedFileHandle) -> Result<Session, SceneError> {
    let origin = file.path().display().to_string();
    let bytes = file.bytes().map_err(|e| unreadable(&origin, e))?;
    session_from_bytes(&origin, &bytes)
}

/// A session on the bytes of a scene file; text that is not UTF-8 is refused at the line and
/// column of the first bad byte.
pub fn session_from_bytes(origin: &str, bytes: &[u8]) -> Result<Session, SceneError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => Session::from_toml(origin, text),
        Err(error) => {
            let valid = std::str::from_utf8(&bytes[..error.valid_up_to()]).unwrap_or_default();
            Err(SceneError {
                origin: origin.to_owned(),
                problems: vec![Problem {
                    path: FieldPath::default(),
                    location: Some(line_column(valid, valid.len())),
                    message: "not UTF-8 text: a scene file is TOML".to_owned(),
                }],
            })
        }
    }
}

/// The error for a file that could not be read.
fn unreadable(origin: &str, message: String) -> SceneError {
    SceneError {
        origin: origin.to_owned(),
        problems: vec![Problem {
            path: FieldPath::default(),
            location: None,
            message: format!("cannot read the file: {message}"),
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn session(preset: &str) -> Session {
        Session::from_preset(preset).unwrap()
    }

    /// Types `text` into `parameter`'s field, as the user would.
    fn typed(session: &Session, edits: &[(Parameter, &str)]) -> ScenePanel {
        let mut panel = ScenePanel::new(session);
        for &(parameter, text) in edits {
            let field = panel
                .fields
                .iter_mut()
                .find(|f| f.parameter == parameter)
                .unwrap_or_else(|| panic!("{parameter:?} has no field"));
            field.text = text.to_owned();
        }
        panel
    }

    /// The messages of an edit that must not apply.
    fn refused(session: &Session, edits: &[(Parameter, &str)]) -> Vec<FieldMessage> {
        match typed(session, edits).apply(session) {
            Ok(_) => panic!("{edits:?} applied"),
            Err(messages) => messages,
        }
    }

    fn messages_on(messages: &[FieldMessage], parameter: Parameter) -> Vec<&str> {
        messages
            .iter()
            .filter(|m| m.parameter == Some(parameter))
            .map(|m| m.message.as_str())
            .collect()
    }

    #[test]
    fn scene_panel_refuses_a_negative_or_unreadable_confining_stress_on_its_field() {
        let session = session("paper-b-small");
        let negative = refused(&session, &[(Parameter::ConfiningStress, "-3")]);
        let on_field = messages_on(&negative, Parameter::ConfiningStress);
        assert_eq!(on_field.len(), 1, "{negative:?}");
        assert!(on_field[0].contains("confining stress"), "{on_field:?}");
        assert!(on_field[0].contains("-3000000"), "{on_field:?}");

        let letters = refused(&session, &[(Parameter::ConfiningStress, "abc")]);
        assert_eq!(
            letters,
            vec![FieldMessage {
                parameter: Some(Parameter::ConfiningStress),
                message: "“abc” is not a number".to_owned(),
            }]
        );
        // The running session keeps its scene.
        assert_eq!(session.scene.spec.biaxial.unwrap().confining_stress, 2.0e6);
    }

    #[test]
    fn scene_panel_applies_a_confining_stress_in_mpa() {
        let session = session("paper-b-small");
        let applied = typed(&session, &[(Parameter::ConfiningStress, " 1.5 ")])
            .apply(&session)
            .unwrap();
        let simulation = crate::simulation::Simulation::new(&applied.scene);
        let protocol = simulation.protocol.biaxial().unwrap();
        assert_eq!(protocol.spec().confining_stress, 1.5e6);
        assert_eq!(
            applied.scene.biaxial.as_ref().unwrap().0.confining_stress,
            1.5e6
        );
        // The other fields were not touched.
        assert_eq!(applied.scene.spec.time.dt_fraction, Some(0.8));
        assert_eq!(applied.scene.spec.generate[0].count, 100);
    }

    #[test]
    fn scene_panel_regenerates_with_the_particle_count() {
        let session = session("paper-b-small");
        let applied = typed(&session, &[(Parameter::ParticleCount, "40")])
            .apply(&session)
            .unwrap();
        let bases: BTreeSet<u32> = applied
            .scene
            .world
            .bodies()
            .iter()
            .map(|b| b.base)
            .collect();
        assert_eq!(bases.len(), 40);
        assert!(applied.scene.world.bodies().len() > 40, "breakable: cut");

        let too_many = refused(&session, &[(Parameter::ParticleCount, "5000")]);
        assert!(
            messages_on(&too_many, Parameter::ParticleCount)[0].contains("do not fit"),
            "{too_many:?}"
        );
        let none = refused(&session, &[(Parameter::ParticleCount, "0")]);
        assert_eq!(messages_on(&none, Parameter::ParticleCount).len(), 1);
    }

    #[test]
    fn scene_panel_switches_presets_and_shows_only_their_fields() {
        let session = session("paper-b-small");
        let mut panel = ScenePanel::new(&session);
        assert_eq!(presets::PRESETS[panel.preset].name, "paper-b-small");
        assert_eq!(panel.parameters().collect::<Vec<_>>(), Parameter::ALL);

        panel.preset = presets::PRESETS
            .iter()
            .position(|p| p.name == "collision")
            .unwrap();
        let collision = panel.load_preset().unwrap();
        assert_eq!(collision.origin, "preset collision");
        // No [biaxial], no breakage, no generator.
        let shown: Vec<Parameter> = ScenePanel::new(&collision).parameters().collect();
        assert_eq!(
            shown,
            [
                Parameter::ContactFriction,
                Parameter::DtFraction,
                Parameter::Seed,
                Parameter::Fidelity
            ]
        );
    }

    /// Choosing a fidelity preset in the panel rebuilds the scene with its time step (draft's
    /// 0.6 × dt_crit is below `paper-b-small`'s own 0.8, which it keeps) and strain rate; a
    /// name that is not a preset is refused on the field; setting dt / dt_crit afterwards
    /// removes the preset, so the typed fraction is the one used; changing both at once is
    /// refused.
    #[test]
    fn scene_panel_fidelity_sets_the_time_step_and_dt_fraction_replaces_it() {
        let session = session("paper-b-small");
        let draft = typed(&session, &[(Parameter::Fidelity, "draft")])
            .apply(&session)
            .unwrap();
        assert_eq!(draft.scene.spec.fidelity, Some(Fidelity::Draft));
        assert!((draft.scene.world.dt_fraction() - 0.8).abs() < 1e-12);
        let rate = |s: &Session| s.scene.spec.biaxial.as_ref().map(|b| b.axial_strain_rate);
        assert_eq!(rate(&draft), rate(&session).map(|r| r * 2.5));
        let wrong = refused(&session, &[(Parameter::Fidelity, "fastest")]);
        assert_eq!(messages_on(&wrong, Parameter::Fidelity).len(), 1);
        let fraction = typed(&draft, &[(Parameter::DtFraction, "0.3")])
            .apply(&draft)
            .unwrap();
        assert_eq!(fraction.scene.spec.fidelity, None);
        assert!((fraction.scene.world.dt_fraction() - 0.3).abs() < 1e-12);
        // Both changed at once contradict each other: refused on the fraction's field.
        let both = refused(
            &session,
            &[
                (Parameter::Fidelity, "draft"),
                (Parameter::DtFraction, "0.3"),
            ],
        );
        assert_eq!(
            messages_on(&both, Parameter::DtFraction).len(),
            1,
            "{both:?}"
        );
    }

    #[test]
    fn scene_panel_setting_dt_fraction_removes_dt() {
        let session = session("paper-b-small");
        let applied = typed(&session, &[(Parameter::DtFraction, "0.5")])
            .apply(&session)
            .unwrap();
        assert_eq!(applied.scene.spec.time.dt, None);
        assert_eq!(applied.scene.spec.time.dt_fraction, Some(0.5));
        assert!((applied.scene.world.dt_fraction() - 0.5).abs() < 1e-12);

        let unstable = refused(&session, &[(Parameter::DtFraction, "1.5")]);
        assert_eq!(messages_on(&unstable, Parameter::DtFraction).len(), 1);
        // A problem with a given dt belongs to the time-step field too.
        let panel = ScenePanel::new(&session);
        let placed = panel.place(Problem {
            path: FieldPath::key("time").field("dt"),
            location: None,
            message: "too large".to_owned(),
        });
        assert_eq!(placed.parameter, Some(Parameter::DtFraction));
    }

    #[test]
    fn scene_panel_puts_builder_problems_on_the_field_they_name() {
        let session = session("paper-b-small");
        // σ_t above σ_c is the compressive strength's problem, and friction's is its own.
        let messages = refused(
            &session,
            &[
                (Parameter::TensileStrength, "400"),
                (Parameter::ContactFriction, "-1"),
            ],
        );
        assert_eq!(messages_on(&messages, Parameter::TensileStrength).len(), 0);
        assert!(messages_on(&messages, Parameter::CompressiveStrength)[0].contains("exceed"));
        assert_eq!(messages_on(&messages, Parameter::ContactFriction).len(), 1);
        // A problem naming no field shown goes below them, with its path.
        let panel = ScenePanel::new(&session);
        let unplaced = panel.place(Problem {
            path: FieldPath::key("cutting").field("pieces"),
            location: None,
            message: "pieces must be at least 1".to_owned(),
        });
        assert_eq!(unplaced.parameter, None);
        assert_eq!(
            unplaced.message,
            "cutting.pieces: pieces must be at least 1"
        );
    }

    #[test]
    fn scene_panel_survives_any_text_in_any_field() {
        let session = session("paper-b-small");
        let texts = [
            "",
            " ",
            "nan",
            "NaN",
            "inf",
            "-inf",
            "infinity",
            "1e400",
            "1e305",
            "1e300",
            "-1e300",
            "0",
            "-0",
            "1e-320",
            "+7",
            "0x10",
            "9223372036854775807",
            "9223372036854775808",
            "18446744073709551616",
            "3.5",
            "½",
        ];
        for parameter in Parameter::ALL {
            for text in texts {
                // Either outcome is fine; what is refused says why, on some field.
                if let Err(messages) = typed(&session, &[(parameter, text)]).apply(&session) {
                    assert!(!messages.is_empty());
                }
            }
        }
        for text in ["nan", "inf", "1e305"] {
            let messages = refused(&session, &[(Parameter::ConfiningStress, text)]);
            assert!(
                messages_on(&messages, Parameter::ConfiningStress)[0].contains("not a finite"),
                "{text}: {messages:?}"
            );
        }
        let seed = refused(&session, &[(Parameter::Seed, "9223372036854775808")]);
        assert!(messages_on(&seed, Parameter::Seed)[0].contains("too large"));
    }

    #[test]
    fn scene_panel_reports_where_dropped_bytes_are_not_toml() {
        let error = session_from_bytes("dropped.toml", b"seed = 1\n[contact\nfriction = 0.5\n")
            .err()
            .expect("invalid TOML is refused");
        let (line, column) = error.problems[0].location.expect("located");
        assert_eq!(line, 2);
        assert!(
            error
                .to_string()
                .contains(&format!("dropped.toml:{line}:{column}")),
            "{error}"
        );

        let binary = session_from_bytes("grains.png", b"seed = 1\nname = \"\xff\"\n")
            .err()
            .expect("not UTF-8");
        assert_eq!(binary.problems[0].location, Some((2, 9)));
    }

    #[derive(Debug)]
    struct DroppedScene {
        path: std::path::PathBuf,
        text: &'static str,
    }

    impl egui::DroppedFile for DroppedScene {
        fn path(&self) -> &std::path::Path {
            &self.path
        }

        fn bytes(&self) -> Result<Vec<u8>, String> {
            Ok(self.text.as_bytes().to_vec())
        }
    }

    #[test]
    fn scene_panel_opens_a_dropped_file() {
        let dropped = |text| -> egui::DroppedFileHandle {
            std::sync::Arc::new(DroppedScene {
                path: "/tmp/my-scene.toml".into(),
                text,
            })
        };
        let pile = open_dropped(&dropped(presets::find("pile").unwrap().text)).unwrap();
        assert_eq!(pile.origin, "/tmp/my-scene.toml");
        assert_eq!(pile.scene.world.bodies().len(), 1500);
        let error = open_dropped(&dropped("name = \"mine\"\nseed = -1\n"))
            .err()
            .expect("a bad scene is refused");
        assert!(
            error.to_string().contains("/tmp/my-scene.toml:2:8: seed"),
            "{error}"
        );
    }

    #[test]
    fn scene_panel_makes_missing_tables_but_not_array_elements() {
        let mut table = toml::Table::new();
        let fraction = toml::Value::Float(0.3);
        overrides::set(&mut table, &Parameter::DtFraction.path(), fraction).unwrap();
        assert_eq!(table.to_string().trim(), "[time]\ndt_fraction = 0.3");
        let count = toml::Value::Integer(5);
        assert!(overrides::set(&mut table, &Parameter::ParticleCount.path(), count).is_err());
    }
}

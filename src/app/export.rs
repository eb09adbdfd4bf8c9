//! The Export menu and Record: the state on screen as files, all from the one draw list (the
//! canvas's layers apply), by the writers of [`crate::export`]. On the desktop they are
//! written into a chosen folder; in the browser each is downloaded.
//!
//! [`Export`] is one item of the menu (a frame as PNG or SVG, the roses, the history, the
//! VTK files), made in memory as [`ExportFile`]s and handed to [`deliver`]; [`Recording`]
//! (desktop only) writes a frame every K steps of a running simulation, on the thread that
//! steps it, so that no K-th step is missed however fast the run goes.

use std::path::PathBuf;

use super::command::Command;
use crate::analysis::fabric::rose;
use crate::analysis::stress::contact_records;
use crate::draw::plot::Abscissa;
use crate::draw::rose::DEFAULT_BINS;
use crate::draw::{DrawList, Layers};
use crate::export::frame::{self, FrameOptions};
use crate::export::roses::{self, RoseCaption};
use crate::export::{create_folder, write_file};
use crate::export::{csv, svg, vtk};
use crate::simulation::Simulation;

/// Where exports go and how frames look.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportSettings {
    /// The folder the files are written into (created if missing; the desktop's).
    pub folder: String,
    /// A frame's width and height, pixels.
    pub size: (u32, u32),
    /// Whether frames carry the legend and the scale bar.
    pub legend: bool,
    /// Record: a frame every this many steps (≥ 1).
    pub record_every: u64,
    /// The bin count of exported roses: the rose panel's, so that the file shows what the
    /// panel does.
    pub rose_bins: usize,
    /// The horizontal axis of exported plots: the plot panel's.
    pub plot_abscissa: Abscissa,
}

impl Default for ExportSettings {
    /// `crumble-export` in the working folder, 1280 × 960 with a legend, a frame every 100
    /// steps, roses of [`DEFAULT_BINS`] bins and plots against the axis a new plot panel
    /// has.
    fn default() -> Self {
        let frame = FrameOptions::default();
        Self {
            folder: "crumble-export".to_owned(),
            size: (frame.width, frame.height),
            legend: frame.legend,
            record_every: 100,
            rose_bins: DEFAULT_BINS,
            plot_abscissa: Abscissa::default(),
        }
    }
}

impl ExportSettings {
    /// The frame options of `simulation` (of scene `origin`) at these settings: the whole
    /// scene, captioned with the scene, step and stage.
    fn frame_options(&self, origin: &str, simulation: &Simulation) -> FrameOptions {
        let stage = simulation
            .stage()
            .map_or(String::new(), |s| format!(" · {}", s.name()));
        FrameOptions {
            width: self.size.0.max(1),
            height: self.size.1.max(1),
            legend: self.legend,
            scale_bar: self.legend,
            caption: Some(format!(
                "{origin} · step {}{stage}",
                simulation.world.step_count()
            )),
            ..FrameOptions::default()
        }
    }
}

/// One item of the Export menu: a file (or files) of the state on screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Export {
    /// `frame-<step>.png`.
    #[cfg(feature = "export-image")]
    FramePng,
    /// `frame-<step>.svg`: vector paths, one group per layer.
    FrameSvg,
    /// `roses-<step>.svg` (and `.png`): contact normals, mean f_n and mean f_t.
    Roses,
    /// `history-<step>.csv`: the history so far.
    HistoryCsv,
    /// `plot-<id>-<step>.svg`: each of the plot panel's plots that the history has columns
    /// for, against the panel's horizontal axis, with the stages shaded.
    Plots,
    /// `particles-<step>.vtp` and `links-<step>.vtp` for ParaView.
    Vtk,
}

impl Export {
    /// The menu's items, in order.
    pub const ALL: &'static [Export] = &[
        #[cfg(feature = "export-image")]
        Self::FramePng,
        Self::FrameSvg,
        Self::Roses,
        Self::HistoryCsv,
        Self::Plots,
        Self::Vtk,
    ];

    /// Its label in the menu.
    pub fn label(self) -> &'static str {
        match self {
            #[cfg(feature = "export-image")]
            Self::FramePng => "Frame as PNG",
            Self::FrameSvg => "Frame as SVG",
            Self::Roses => "Roses (SVG and PNG)",
            Self::HistoryCsv => "History as CSV",
            Self::Plots => "Plots (SVG)",
            Self::Vtk => "VTK of this state (ParaView)",
        }
    }

    /// The name of the one archive its files are downloaded as in the browser, when they are
    /// several, at step `step`: `<what>-<step>.zip`.
    pub fn archive_name(self, step: u64) -> String {
        let what = match self {
            #[cfg(feature = "export-image")]
            Self::FramePng => "frame",
            Self::FrameSvg => "frame",
            Self::Roses => "roses",
            Self::HistoryCsv => "history",
            Self::Plots => "plots",
            Self::Vtk => "vtk",
        };
        format!("{what}-{step}.zip")
    }

    /// Its files of `simulation` (scene `origin`, drawn with `layers`), made in memory, or
    /// what went wrong, naming the file.
    pub fn files(
        self,
        settings: &ExportSettings,
        origin: &str,
        simulation: &Simulation,
        layers: &Layers,
    ) -> Result<Vec<ExportFile>, String> {
        let world = &simulation.world;
        let step = world.step_count();
        let frame = |extension: &str| -> Result<Vec<ExportFile>, String> {
            let name = format!("frame-{step}.{extension}");
            let bytes = frame_bytes(&name, settings, origin, simulation, layers)?;
            Ok(vec![ExportFile { name, bytes }])
        };
        match self {
            #[cfg(feature = "export-image")]
            Self::FramePng => frame("png"),
            Self::FrameSvg => frame("svg"),
            Self::Roses => {
                let rose = rose(&contact_records(world), settings.rose_bins);
                let caption = RoseCaption {
                    step,
                    stage: simulation.stage().map(|s| s.name()),
                };
                #[allow(unused_mut, reason = "a PNG is added where it can be drawn")]
                let mut files = vec![ExportFile {
                    name: format!("roses-{step}.svg"),
                    bytes: roses::to_svg(&rose, &caption).into_bytes(),
                }];
                #[cfg(feature = "export-image")]
                files.push(ExportFile {
                    name: format!("roses-{step}.png"),
                    bytes: roses::to_png(&rose, &caption)?,
                });
                Ok(files)
            }
            Self::HistoryCsv => Ok(vec![ExportFile::written(
                format!("history-{step}.csv"),
                |w| csv::write_history(w, &simulation.history),
            )?]),
            Self::Plots => {
                let plots = svg::history_plots(
                    &simulation.history,
                    &simulation.protocol,
                    settings.plot_abscissa,
                )?;
                if plots.is_empty() {
                    return Err(
                        "no plots: the history has no time column or none of the plots' columns"
                            .to_owned(),
                    );
                }
                Ok(plots
                    .into_iter()
                    .map(|(id, svg)| ExportFile {
                        name: format!("plot-{id}-{step}.svg"),
                        bytes: svg.into_bytes(),
                    })
                    .collect())
            }
            Self::Vtk => Ok(vec![
                ExportFile::written(format!("particles-{step}.vtp"), |w| {
                    vtk::write_particles(w, world)
                })?,
                ExportFile::written(format!("links-{step}.vtp"), |w| vtk::write_links(w, world))?,
            ]),
        }
    }
}

/// A file an export made: its name and its contents.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExportFile {
    /// The file's name (no folder).
    pub name: String,
    /// Its contents.
    pub bytes: Vec<u8>,
}

impl ExportFile {
    /// The file `name` that `write` writes, or what went wrong, naming it.
    fn written(
        name: String,
        write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>,
    ) -> Result<Self, String> {
        let mut bytes = Vec::new();
        write(&mut bytes).map_err(|e| format!("{name}: cannot write: {e}"))?;
        Ok(Self { name, bytes })
    }
}

/// Delivers `files` into the settings' folder (created if missing), each a file of its own
/// (`_archive` is the browser's); says what it wrote, or what went wrong, naming the file.
#[cfg(not(target_arch = "wasm32"))]
pub fn deliver(
    files: &[ExportFile],
    settings: &ExportSettings,
    _archive: &str,
) -> Result<String, String> {
    let folder = export_folder(&settings.folder)?;
    let mut written = Vec::with_capacity(files.len());
    for file in files {
        let path = folder.join(&file.name);
        write_file(&path, &file.bytes)?;
        written.push(path.display().to_string());
    }
    Ok(format!("wrote {}", written.join(", ")))
}

/// Delivers `files` as the browser's download (the page has no folder to write into): a
/// single file as it is, several as the one ZIP archive `archive` (a browser asks the
/// visitor before it lets a page download several files at once); says what it offered, or
/// what went wrong, naming the file.
#[cfg(target_arch = "wasm32")]
pub fn deliver(
    files: &[ExportFile],
    _settings: &ExportSettings,
    archive: &str,
) -> Result<String, String> {
    let cannot = |name: &str, e: String| format!("{name}: cannot download: {e}");
    if let [file] = files {
        super::web::download(&file.name, &file.bytes).map_err(|e| cannot(&file.name, e))?;
        return Ok(format!("downloaded {}", file.name));
    }
    let entries = files.iter().map(|f| (f.name.as_str(), f.bytes.as_slice()));
    let zip = crate::export::archive::stored_zip(entries, super::web::now())?;
    super::web::download(archive, &zip).map_err(|e| cannot(archive, e))?;
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    Ok(format!("downloaded {archive}: {}", names.join(", ")))
}

/// The format Record writes frames in: PNG where the CPU rasteriser is built in (feature
/// `export-image`), else SVG.
const RECORD_EXTENSION: &str = if cfg!(feature = "export-image") {
    "png"
} else {
    "svg"
};

/// A frame of `simulation` for the file `name`: PNG if it ends in `.png` (with the feature
/// `export-image`), else SVG.
fn frame_bytes(
    name: &str,
    settings: &ExportSettings,
    origin: &str,
    simulation: &Simulation,
    layers: &Layers,
) -> Result<Vec<u8>, String> {
    let list = DrawList::of_world(&simulation.world, layers, None);
    let options = settings.frame_options(origin, simulation);
    #[cfg(feature = "export-image")]
    if name.ends_with(".png") {
        return frame::to_png(&list, layers, &options).map_err(|e| format!("{name}: {e}"));
    }
    Ok(frame::to_svg(&list, layers, &options).into_bytes())
}

/// The export folder `folder` (surrounding blanks dropped), created if missing; the error
/// names it.
fn export_folder(folder: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(folder.trim());
    if path.as_os_str().is_empty() {
        return Err("choose a folder to export into".to_owned());
    }
    create_folder(&path)?;
    Ok(path)
}

/// A run being recorded: a frame (`frame-<step>.png`, or `.svg` without PNG support) every
/// K steps into a folder, written by whoever steps the simulation, right after the step.
#[derive(Clone, Debug)]
pub struct Recording {
    settings: ExportSettings,
    folder: PathBuf,
    origin: String,
    layers: Layers,
    /// Frames written so far.
    pub written: u64,
}

impl Recording {
    /// A recording at `settings` (its folder created now) of scene `origin` drawn with
    /// `layers`.
    pub fn start(settings: &ExportSettings, origin: &str, layers: Layers) -> Result<Self, String> {
        Ok(Self {
            folder: export_folder(&settings.folder)?,
            settings: ExportSettings {
                record_every: settings.record_every.max(1),
                ..settings.clone()
            },
            origin: origin.to_owned(),
            layers,
            written: 0,
        })
    }

    /// After a step of `simulation`: writes its frame if the step is a multiple of K.
    pub fn after_step(&mut self, simulation: &Simulation) -> Result<(), String> {
        let step = simulation.world.step_count();
        if step == 0 || !step.is_multiple_of(self.settings.record_every) {
            return Ok(());
        }
        let name = format!("frame-{step}.{RECORD_EXTENSION}");
        let bytes = frame_bytes(
            &name,
            &self.settings,
            &self.origin,
            simulation,
            &self.layers,
        )?;
        write_file(&self.folder.join(name), &bytes)?;
        self.written += 1;
        Ok(())
    }
}

/// The Export menu: the folder (desktop) and the frame size, one button per [`Export`], and
/// Record (its K and the toggle) where it is offered: `recording` says whether Record is on,
/// `None` where there is no Record (the browser: no folder to record into). `last` is what the
/// last export did. Pushes the commands asked for.
pub fn menu(
    ui: &mut egui::Ui,
    settings: &mut ExportSettings,
    recording: Option<bool>,
    last: Option<&str>,
    commands: &mut Vec<Command>,
) {
    ui.menu_button("Export", |ui| {
        #[cfg(not(target_arch = "wasm32"))]
        ui.horizontal(|ui| {
            let label = ui.label("folder");
            ui.text_edit_singleline(&mut settings.folder)
                .labelled_by(label.id);
        });
        #[cfg(target_arch = "wasm32")]
        ui.weak("each export is one download: a file, or a ZIP archive of several");
        ui.horizontal(|ui| {
            ui.label("frame");
            ui.add(
                egui::DragValue::new(&mut settings.size.0)
                    .range(16..=8192)
                    .suffix(" px"),
            );
            ui.label("×");
            ui.add(
                egui::DragValue::new(&mut settings.size.1)
                    .range(16..=8192)
                    .suffix(" px"),
            );
            ui.checkbox(&mut settings.legend, "legend and scale bar");
        });
        ui.separator();
        for &export in Export::ALL {
            if ui.button(export.label()).clicked() {
                commands.push(Command::Export(export));
                ui.close();
            }
        }
        if let Some(recording) = recording {
            ui.separator();
            ui.horizontal(|ui| {
                let mut on = recording;
                if ui.checkbox(&mut on, "Record").changed() {
                    commands.push(Command::ToggleRecord);
                }
                ui.label("a frame every");
                ui.add_enabled(
                    !recording,
                    egui::DragValue::new(&mut settings.record_every)
                        .range(1..=10_000_000)
                        .suffix(" steps"),
                );
            });
        }
        if let Some(last) = last {
            ui.separator();
            ui.weak(last);
        }
    });
}

//! The pictures and ParaView files of a run: a frame or the roses of the current state
//! (`crumble snapshot`), the ones `crumble run` writes every K steps (`--frames-every`,
//! `--roses-every`, `--vtk-every`) with the frame's options (`--frame-size`, `--layers`), and
//! the history's plots (`--plots`).

use std::path::{Path, PathBuf};

use crate::analysis::fabric::rose;
use crate::analysis::history::{History, STAGE};
use crate::analysis::record;
use crate::analysis::stress::contact_records;
use crate::draw::plot::Abscissa;
use crate::draw::rose::DEFAULT_BINS;
use crate::draw::{DrawList, Layers};
use crate::export::frame::{self, FrameOptions};
use crate::export::roses::{self, RoseCaption};
use crate::export::svg::{Series, history_plots, line_plot};
use crate::export::vtk::VtkSeries;
use crate::export::{create_folder, make_room_for, step_in_name, write_file};
use crate::protocol::Protocol;
use crate::simulation::Simulation;

/// The names `--layers` accepts, with the layer each turns on.
pub const LAYER_NAMES: [&str; 4] = ["bonds", "force-chains", "contact-normals", "particle-ids"];

/// The layers named in `names` (each one of [`LAYER_NAMES`]) on, the others off; no names
/// at all is the viewer's default ([`Layers::default`]).
pub fn parse_layers(names: &[String]) -> Result<Layers, String> {
    if names.is_empty() {
        return Ok(Layers::default());
    }
    let mut layers = Layers {
        bond_utilisation: false,
        force_chains: false,
        contact_normals: false,
        particle_ids: false,
    };
    for name in names {
        let flag = match name.trim() {
            "bonds" => &mut layers.bond_utilisation,
            "force-chains" => &mut layers.force_chains,
            "contact-normals" => &mut layers.contact_normals,
            "particle-ids" => &mut layers.particle_ids,
            other => {
                return Err(format!(
                    "--layers: unknown layer `{other}` (one of {})",
                    LAYER_NAMES.join(", ")
                ));
            }
        };
        *flag = true;
    }
    Ok(layers)
}

/// The smallest and largest side of a frame, pixels.
pub const FRAME_SIDES: std::ops::RangeInclusive<u32> = 16..=8192;

/// The size `WxH` in pixels (e.g. `1280x960`), each side within [`FRAME_SIDES`].
pub fn parse_frame_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || {
        format!(
            "--frame-size {text}: expected WIDTHxHEIGHT in pixels, each from {} to {}, e.g. 1280x960",
            FRAME_SIDES.start(),
            FRAME_SIDES.end()
        )
    };
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| FRAME_SIDES.contains(v))
    };
    Ok((side(w).ok_or_else(bad)?, side(h).ok_or_else(bad)?))
}

/// How a frame is drawn: its size and layers (the rest as [`FrameOptions::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameStyle {
    /// Width and height, pixels.
    pub size: (u32, u32),
    /// The layers drawn.
    pub layers: Layers,
}

/// The caption of a frame: the scene, the step, the time and the stage.
fn caption(scene: &str, simulation: &Simulation) -> String {
    let world = &simulation.world;
    let stage = simulation
        .stage()
        .map_or(String::new(), |s| format!(" · {}", s.name()));
    format!(
        "{scene} · step {} · t = {}{stage}",
        world.step_count(),
        seconds(world.time())
    )
}

/// A time in seconds: four decimals from 1 ms up, four significant digits below.
fn seconds(t: f64) -> String {
    if t == 0.0 || t.abs() >= 1e-3 {
        format!("{t:.4} s")
    } else {
        format!("{t:.3e} s")
    }
}

/// Writes a frame of `simulation` to `path`: PNG or SVG by its extension.
pub fn write_frame(
    path: &Path,
    scene: &str,
    simulation: &Simulation,
    style: &FrameStyle,
) -> Result<(), String> {
    let list = DrawList::of_world(&simulation.world, &style.layers, None);
    let options = FrameOptions {
        width: style.size.0,
        height: style.size.1,
        caption: Some(caption(scene, simulation)),
        ..FrameOptions::default()
    };
    let bytes = match extension(path).as_deref() {
        Some("png") => frame::to_png(&list, &style.layers, &options)?,
        Some("svg") => frame::to_svg(&list, &style.layers, &options).into_bytes(),
        _ => {
            return Err(format!(
                "{}: the file must end in .png or .svg",
                path.display()
            ));
        }
    };
    write_file(path, bytes)
}

/// The lower-case extension of `path`, if any.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// Writes `roses-<step>.svg` and `roses-<step>.png` of the interparticle contacts of
/// `simulation` into `folder`.
pub fn write_roses(folder: &Path, simulation: &Simulation) -> Result<(), String> {
    let world = &simulation.world;
    let rose = rose(&contact_records(world), DEFAULT_BINS);
    let caption = RoseCaption {
        step: world.step_count(),
        stage: simulation.stage().map(|s| s.name()),
    };
    let stem = folder.join(format!("roses-{}", world.step_count()));
    let svg = stem.with_extension("svg");
    write_file(&svg, roses::to_svg(&rose, &caption))?;
    write_file(&stem.with_extension("png"), roses::to_png(&rose, &caption)?)
}

/// What `crumble run` writes every K steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicOptions {
    /// A frame (`frames/frame-<step>.png`) every this many steps.
    pub frames_every: Option<u64>,
    /// Roses (`roses/roses-<step>.svg` and `.png`) every this many steps.
    pub roses_every: Option<u64>,
    /// VTK files (`vtk/`) every this many steps.
    pub vtk_every: Option<u64>,
    /// How frames are drawn.
    pub style: FrameStyle,
}

/// An error for an interval `every` (of the flag `flag`) of 0 steps.
pub fn check_interval(flag: &str, every: Option<u64>) -> Result<(), String> {
    match every {
        Some(0) => Err(format!("{flag} 0: the interval must be at least 1 step")),
        _ => Ok(()),
    }
}

/// The frames `frame-<step>.png` in `folder` of the steps before `before` that are multiples
/// of `every`, in order of their steps.
fn earlier_frames(folder: &Path, every: u64, before: u64) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Vec::new();
    };
    let mut frames: Vec<(u64, PathBuf)> = entries
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let step = step_in_name(path.file_name()?.to_str()?, "frame-", ".png")?;
            (step < before && step.is_multiple_of(every)).then_some((step, path))
        })
        .collect();
    frames.sort_unstable();
    frames.into_iter().map(|(_, path)| path).collect()
}

/// The periodic outputs of a run in progress.
#[derive(Debug)]
pub struct PeriodicOutputs {
    options: PeriodicOptions,
    out: PathBuf,
    scene: String,
    vtk: Option<VtkSeries>,
    frames: Vec<PathBuf>,
}

impl PeriodicOutputs {
    /// The outputs of a run of `scene` into `out` (its sub-folders created as needed) from step
    /// `from_step` on: a run resumed into its own folder goes on with the frames (for its
    /// video) and VTK collection that the folder holds of earlier steps. An interval of 0 is an
    /// error.
    pub fn new(
        out: &Path,
        scene: &str,
        options: PeriodicOptions,
        from_step: u64,
    ) -> Result<Self, String> {
        for (flag, every) in [
            ("--frames-every", options.frames_every),
            ("--roses-every", options.roses_every),
            ("--vtk-every", options.vtk_every),
        ] {
            check_interval(flag, every)?;
        }
        let frames = match options.frames_every {
            Some(every) => {
                create_folder(&out.join("frames"))?;
                earlier_frames(&out.join("frames"), every, from_step)
            }
            None => Vec::new(),
        };
        if options.roses_every.is_some() {
            create_folder(&out.join("roses"))?;
        }
        let vtk = match options.vtk_every {
            Some(_) => Some(VtkSeries::new(&out.join("vtk"), from_step)?),
            None => None,
        };
        Ok(Self {
            options,
            out: out.to_owned(),
            scene: scene.to_owned(),
            vtk,
            frames,
        })
    }

    /// Writes whatever is due at the simulation's current step (a multiple of its interval).
    pub fn at_step(&mut self, simulation: &Simulation) -> Result<(), String> {
        let step = simulation.world.step_count();
        let due = |every: Option<u64>| every.is_some_and(|k| step.is_multiple_of(k));
        if due(self.options.frames_every) {
            let path = self.out.join("frames").join(format!("frame-{step}.png"));
            write_frame(&path, &self.scene, simulation, &self.options.style)?;
            self.frames.push(path);
        }
        if due(self.options.roses_every) {
            write_roses(&self.out.join("roses"), simulation)?;
        }
        if due(self.options.vtk_every)
            && let Some(series) = &mut self.vtk
        {
            series.write(&simulation.world)?;
        }
        Ok(())
    }

    /// The frames written so far, in order.
    pub fn frames(&self) -> &[PathBuf] {
        &self.frames
    }
}

/// `crumble snapshot`: runs `scene` to step `at` and writes its frame to `path` (PNG or SVG by
/// the extension). A run that stops early (an unstable step, or the protocol's end) is an
/// error naming the step it reached.
pub fn snapshot(
    scene: &crate::scene::Scene,
    at: u64,
    path: &Path,
    style: &FrameStyle,
) -> Result<(), String> {
    if extension(path).is_none_or(|e| e != "png" && e != "svg") {
        return Err(format!(
            "{}: the file must end in .png or .svg",
            path.display()
        ));
    }
    make_room_for(path, "the picture")?;
    let mut simulation = Simulation::new(scene);
    let progress = super::run::progress_bar(at);
    let reached = run_to(&mut simulation, scene, at, progress.as_ref());
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    reached?;
    write_frame(path, &scene.name, &simulation, style)?;
    eprintln!(
        "{}: step {} drawn into {}",
        scene.name,
        simulation.world.step_count(),
        path.display()
    );
    Ok(())
}

/// Advances `simulation` (of `scene`) to step `at`, moving `progress` along; an error names
/// the step where the run stopped short.
fn run_to(
    simulation: &mut Simulation,
    scene: &crate::scene::Scene,
    at: u64,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<(), String> {
    while simulation.world.step_count() < at {
        let step = simulation.world.step_count();
        if let Some(bar) = progress
            && step.is_multiple_of(256)
        {
            bar.set_position(step);
        }
        if simulation.finished() {
            return Err(format!(
                "{}: the test ended at step {step}, before step {at}",
                scene.name
            ));
        }
        simulation
            .advance()
            .map_err(|e| format!("{}: the run stopped at step {step}: {e}", scene.name))?;
    }
    Ok(())
}

/// Writes the history's plots into `folder` (created if missing): `<column>.svg` for each
/// column but the step, the time and the stage, against the step; and `plot-<id>.svg` for
/// each plot of the viewer's Plots panel that the history has columns for, as its Export menu
/// writes them, against the axial strain (time when the history has none, or while it is
/// still 0), stages shaded and the guides of `protocol` drawn ([`history_plots`]).
pub fn write_history_plots(
    folder: &Path,
    history: &History,
    protocol: &Protocol,
) -> Result<(), String> {
    create_folder(folder)?;
    let Some(steps) = history.column(record::STEP) else {
        return Err("the history has no step column to plot against".to_owned());
    };
    for column in history.columns() {
        let name = column.name.as_ref();
        if [record::STEP, record::TIME, STAGE].contains(&name) {
            continue;
        }
        let values = history.column(name).unwrap_or_default();
        let title = match column.unit {
            "" => name.to_owned(),
            unit => format!("{name} ({unit})"),
        };
        let series: Series = (name.to_owned(), steps.iter().copied().zip(values).collect());
        line_plot(
            &folder.join(format!("{name}.svg")),
            &title,
            record::STEP,
            &[series],
        )?;
    }
    for (id, svg) in history_plots(history, protocol, Abscissa::AxialStrain)? {
        write_file(&folder.join(format!("plot-{id}.svg")), svg)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_read_in_seconds() {
        assert_eq!(seconds(0.0), "0.0000 s");
        assert_eq!(seconds(0.304), "0.3040 s");
        assert_eq!(seconds(2.5e-5), "2.500e-5 s");
    }

    #[test]
    fn frame_sizes_and_layers_parse() {
        assert_eq!(parse_frame_size("640x480"), Ok((640, 480)));
        assert_eq!(parse_frame_size("16X8192"), Ok((16, 8192)));
        assert!(parse_frame_size("640").is_err());
        assert!(parse_frame_size("0x10").is_err());
        let layers = parse_layers(&["force-chains".to_owned(), "particle-ids".to_owned()]);
        let expected = Layers {
            bond_utilisation: false,
            force_chains: true,
            contact_normals: false,
            particle_ids: true,
        };
        assert_eq!(layers, Ok(expected));
        assert_eq!(parse_layers(&[]), Ok(Layers::default()));
    }
}

//! `crumble bench-draw`: the cost of drawing a frame of a scene.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::{machine_line, room_for_report};
use crate::scene;
use crate::sim::World;

/// The canvas `bench-draw` fits the scene to, points.
const CANVAS: [f32; 2] = [1280.0, 800.0];

/// `crumble bench-draw`: the cost per frame of drawing `scene` after `steps` steps (at least
/// one, so that its contacts are listed) on a canvas of [`CANVAS`] points, over `frames` frames:
/// building the draw list, batching its fills into one mesh, and (with the viewer) all its
/// shapes tessellated by egui or painted on the CPU. Median and 95th percentile of each.
pub fn draw(
    scene_name: &str,
    steps: u64,
    frames: usize,
    report: Option<&Path>,
) -> Result<(), String> {
    use crate::draw::{DrawList, Layers};

    room_for_report(report)?;
    let scene = scene::load(scene_name).map_err(|e| e.to_string())?;
    let mut simulation = crate::simulation::Simulation::new(&scene);
    for _ in 0..steps.max(1) {
        simulation.advance().map_err(|e| e.to_string())?;
    }
    let world = &simulation.world;
    let frames = frames.max(1);
    let layer_sets = [
        ("default layers (bonds)", Layers::default()),
        (
            "bonds, force chains and contact normals",
            Layers {
                particle_ids: false,
                ..Layers::ALL
            },
        ),
    ];
    let mut text = String::new();
    for (name, layers) in layer_sets {
        let list = DrawList::of_world(world, &layers, Some(0));
        let mut rows = vec![(
            "draw list (`DrawList::of_world`)",
            time_frames(frames, || {
                std::hint::black_box(DrawList::of_world(world, &layers, Some(0)));
            }),
        )];
        rows.extend(gui_timings(&list, frames));
        let heading = format!(
            "{name}: {} polygons, {} segments, {} arrows, {} markers",
            list.polygons.len(),
            list.segments.len(),
            list.arrows.len(),
            list.markers.len()
        );
        say!("{heading}");
        let _ = writeln!(text, "### {heading}\n");
        let _ = writeln!(text, "| stage | median | p95 |\n|---|---:|---:|");
        for (stage, timing) in rows {
            say!(
                "  {stage}: median {:.3} ms, p95 {:.3} ms",
                timing.median_ms,
                timing.p95_ms
            );
            let _ = writeln!(
                text,
                "| {stage} | {:.3} ms | {:.3} ms |",
                timing.median_ms, timing.p95_ms
            );
        }
        let _ = writeln!(text);
    }
    if let Some(path) = report {
        write_draw_report(path, scene_name, frames, world, &text)?;
    }
    Ok(())
}

/// The median and 95th percentile of a frame's time, ms.
struct FrameTiming {
    median_ms: f64,
    p95_ms: f64,
}

/// Runs `frame` `frames` times and sums up how long each took.
fn time_frames(frames: usize, mut frame: impl FnMut()) -> FrameTiming {
    let mut ms: Vec<f64> = (0..frames)
        .map(|_| {
            let started = Instant::now();
            frame();
            started.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    let at = |q: f64| ms[((q * (ms.len() - 1) as f64).round() as usize).min(ms.len() - 1)];
    FrameTiming {
        median_ms: at(0.5),
        p95_ms: at(0.95),
    }
}

/// The viewer's part of a frame: the one fill mesh, every shape tessellated by egui, and the
/// canvas painted on the CPU instead.
#[cfg(feature = "gui")]
fn gui_timings(list: &crate::draw::DrawList, frames: usize) -> Vec<(&'static str, FrameTiming)> {
    use crate::app::canvas::{ScreenTransform, mesh_of, shapes_of};
    let Some(extent) = list.extent else {
        return Vec::new();
    };
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(CANVAS[0], CANVAS[1]));
    let transform = ScreenTransform::fit(extent, rect);
    let ctx = egui::Context::default();
    // One pass loads the fonts the tessellator needs.
    let _ = ctx.run_ui(egui::RawInput::default(), |_| {});
    vec![
        (
            "fill mesh (`mesh_of`)",
            time_frames(frames, || {
                std::hint::black_box(mesh_of(list, &transform));
            }),
        ),
        (
            "all shapes built and tessellated (`shapes_of` + `Context::tessellate`)",
            time_frames(frames, || {
                let shapes = shapes_of(list, &transform)
                    .into_iter()
                    .map(|shape| egui::epaint::ClippedShape {
                        clip_rect: rect,
                        shape,
                        transform_after_tessellation: egui::emath::TSTransform::IDENTITY,
                    })
                    .collect();
                std::hint::black_box(ctx.tessellate(shapes, 1.0));
            }),
        ),
        (
            "painted on the CPU into one picture (`canvas_raster::paint`)",
            time_frames(frames, || {
                std::hint::black_box(crate::app::canvas_raster::paint(
                    list, &transform, rect, 1.0,
                ));
            }),
        ),
    ]
}

/// Without the viewer there is no mesh to time.
#[cfg(not(feature = "gui"))]
fn gui_timings(_list: &crate::draw::DrawList, _frames: usize) -> Vec<(&'static str, FrameTiming)> {
    Vec::new()
}

fn write_draw_report(
    path: &Path,
    scene_name: &str,
    frames: usize,
    world: &World,
    tables: &str,
) -> Result<(), String> {
    let steps = world.step_count();
    let text = format!(
        "# Draw benchmark\n\n\
         Written by `cargo run --release -- bench-draw --scene {scene_name} --steps {steps} --frames {frames} --report {}`.\n\n\
         The `{scene_name}` world after {steps} steps: {} sub-particles, {} bonds, {} contacts \
         ({} with walls), drawn on a {} × {} canvas fitted to the scene, with body 0 \
         selected. Each stage is timed over {frames} frames; the draw list is rebuilt every \
         frame, as the viewer does.\n\n\
         {tables}\
         The 95th percentile is sensitive to other load on the machine (a rerun on an idle \
         machine gives a cleaner tail); the medians are the figures to compare. \
         What is not measured: the GPU's share (uploading the tessellated vertices and \
         rasterising them). It needs a window and a GPU, which a headless run has not; the \
         viewer's frame-rate readout shows the whole frame on a real machine.\n\n\
         {}",
        path.display(),
        world.bodies().len(),
        world.bonds().len(),
        world.contacts().len() + world.wall_contacts().len(),
        world.wall_contacts().len(),
        CANVAS[0],
        CANVAS[1],
        machine_line(),
    );
    crate::export::write_file(path, &text)
}

//! Live rose diagrams (docs/ARCHITECTURE.md, "Measurements"): the contact normals and the mean normal and
//! tangential forces of the interparticle contacts by direction, as polar petals with the
//! fitted second-harmonic curves of [`Fabric`](crate::analysis::fabric::Fabric) overlaid.
//!
//! Directions are axes: a bin at θ is drawn at θ and θ + π. The diagrams have y up (the
//! axial direction of a biaxial test) and x to the right, like the canvas. The rose is
//! computed only while the panel is shown, and again only when the state on screen (run and
//! step) or the bin count has changed.

use std::ops::RangeInclusive;

use egui::{Color32, Pos2, Rect, Shape, Stroke, Vec2};
use glam::DVec2;

use super::canvas::{CanvasRenderer, colour32};
use super::canvas_raster;
use super::command::Command;
use super::panel::{Dock, Panel, View};
use crate::analysis::fabric::{Rose, rose};
use crate::analysis::stress::contact_records;
use crate::draw::rose::{DEFAULT_BINS, KEY, ROSES, RoseDiagram};

/// The bin counts the slider offers (bins over [0, π)).
pub const BIN_RANGE: RangeInclusive<usize> = 8..=72;

/// Side of a rose diagram, points.
const DIAGRAM_SIZE: f32 = 150.0;

/// The fitted curves.
const FIT_COLOUR: Color32 = Color32::from_rgb(240, 220, 80);
/// The major direction.
const MAJOR_COLOUR: Color32 = Color32::from_rgb(230, 60, 60);

/// Which state of the world a rose was computed from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct RoseKey {
    /// The run ([`View::run`]).
    run: u64,
    /// The world's step count.
    step: u64,
    /// Bins over [0, π).
    bins: usize,
}

/// A rose and the state it was computed from.
#[derive(Clone, Debug)]
struct CachedRose {
    key: RoseKey,
    rose: Rose,
}

/// What a diagram painted on the CPU shows: its rose, and how it was painted.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PictureKey {
    rose: RoseKey,
    pixels_per_point: f32,
    dark_mode: bool,
}

/// The diagrams painted on the CPU (where the canvas is, see [`View::renderer`]), one
/// texture per kind of rose, and what they show.
#[derive(Clone)]
struct Pictures {
    key: PictureKey,
    textures: Vec<egui::TextureHandle>,
}

/// The rose panel: its bin count and the rose last computed.
#[derive(Clone)]
pub struct RosePanel {
    /// Number of angular bins over [0, π).
    pub bins: usize,
    cache: Option<CachedRose>,
    pictures: Option<Pictures>,
}

impl Default for RosePanel {
    /// [`DEFAULT_BINS`] bins, nothing computed yet.
    fn default() -> Self {
        Self {
            bins: DEFAULT_BINS,
            cache: None,
            pictures: None,
        }
    }
}

impl Panel for RosePanel {
    fn title(&self) -> &'static str {
        "Roses"
    }

    fn dock(&self) -> Dock {
        Dock::Right
    }

    /// Draws the bin slider, the three roses of the current contacts and their anisotropies.
    fn progress(&self) -> Option<u64> {
        self.computed_at()
    }

    fn show(&mut self, ui: &mut egui::Ui, view: &View<'_>, commands: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            ui.strong("Roses");
            let slider = ui.add(egui::Slider::new(&mut self.bins, BIN_RANGE).text("bins"));
            if slider.changed() {
                commands.push(Command::SetRoseBins(self.bins));
            }
        });
        // Painted on the CPU where the canvas is, once for each state shown.
        let picture_key = (view.renderer == CanvasRenderer::Raster).then(|| PictureKey {
            rose: self.key(view),
            pixels_per_point: ui.pixels_per_point(),
            dark_mode: ui.visuals().dark_mode,
        });
        let mut pictures = self.pictures.take().filter(|p| Some(p.key) == picture_key);
        let painting = pictures.is_none();
        let rose = self.rose(view);
        let fabric = &rose.fabric;
        if fabric.contacts == 0 {
            ui.label("no contacts yet");
            return;
        }
        ui.label(format!(
            "{} contacts, sin φ_SFF = {:.3}",
            fabric.contacts,
            fabric.sin_phi_sff(rose.stress_direction)
        ));
        let mut painted = Vec::new();
        for (index, kind) in ROSES.iter().enumerate() {
            ui.label(kind.title);
            let drawing = match (&pictures, picture_key) {
                (Some(pictures), _) => Drawing::Painted(pictures.textures.get(index)),
                (None, Some(_)) => Drawing::Paint(&mut painted),
                (None, None) => Drawing::Shapes,
            };
            show_rose(ui, &kind.diagram(rose), drawing, |ui| {
                for (figure, colour) in (kind.figures)(fabric) {
                    match colour {
                        Some(colour) => ui.colored_label(colour32(colour), figure),
                        None => ui.label(figure),
                    };
                }
            });
        }
        if let Some(key) = picture_key.filter(|_| painting) {
            pictures = Some(Pictures {
                key,
                textures: painted,
            });
        }
        self.pictures = pictures;
        ui.weak(format!(
            "at step {}",
            self.computed_at().unwrap_or_default()
        ))
        .on_hover_text(format!(
            "{KEY}. Here the curve is yellow and the line red. The tangential rose shows the \
             bins' |mean f_t| coloured by sign, and the magnitude of the fit."
        ));
    }
}

impl RosePanel {
    /// The state on screen, and the bin count.
    fn key(&self, view: &View<'_>) -> RoseKey {
        RoseKey {
            run: view.run,
            step: view.simulation.world.step_count(),
            bins: self.bins.clamp(*BIN_RANGE.start(), *BIN_RANGE.end()),
        }
    }

    /// The step the cached rose was computed at, if one is cached.
    pub fn computed_at(&self) -> Option<u64> {
        self.cache.as_ref().map(|cached| cached.key.step)
    }

    /// The rose of the current contacts, computed again only when the world has stepped,
    /// the run has changed or the bin count has changed.
    fn rose(&mut self, view: &View<'_>) -> &Rose {
        let world = &view.simulation.world;
        let key = self.key(view);
        if self.cache.as_ref().is_none_or(|cached| cached.key != key) {
            self.cache = Some(CachedRose {
                key,
                rose: rose(&contact_records(world), key.bins),
            });
        }
        &self.cache.as_ref().expect("the rose was cached above").rose
    }
}

/// The shapes of `diagram` centred at `centre` with outer radius `radius`: a reference
/// circle, the petals, the fit and the major direction.
fn diagram_shapes(
    diagram: &RoseDiagram<'_>,
    centre: Pos2,
    radius: f32,
    visuals: &egui::Visuals,
) -> Vec<Shape> {
    let frame = Stroke::new(1.0, visuals.weak_text_color());
    let mut shapes = vec![
        Shape::circle_stroke(centre, radius, frame),
        Shape::line_segment(
            [centre - radius * Vec2::X, centre + radius * Vec2::X],
            frame,
        ),
        Shape::line_segment(
            [centre - radius * Vec2::Y, centre + radius * Vec2::Y],
            frame,
        ),
    ];
    // The diagram's points have y up; the screen's y grows downwards.
    let on_screen = |p: DVec2| centre + Vec2::new(p.x as f32, -p.y as f32);
    let radius_of_diagram = f64::from(radius);
    for (fill, outline) in diagram.petal_outlines(radius_of_diagram) {
        let fill = colour32(fill);
        shapes.push(Shape::convex_polygon(
            outline.into_iter().map(on_screen).collect(),
            fill.gamma_multiply(0.75),
            Stroke::new(0.5, fill),
        ));
    }
    if let Some((curve, [from, to])) = diagram.fit_and_major(radius_of_diagram) {
        shapes.push(Shape::line(
            curve.into_iter().map(on_screen).collect(),
            Stroke::new(1.5, FIT_COLOUR),
        ));
        shapes.push(Shape::line_segment(
            [on_screen(from), on_screen(to)],
            Stroke::new(1.5, MAJOR_COLOUR),
        ));
    }
    shapes
}

/// How a diagram is drawn.
enum Drawing<'a> {
    /// As shapes, for egui to tessellate.
    Shapes,
    /// Painted on the CPU into a texture, pushed here.
    Paint(&'a mut Vec<egui::TextureHandle>),
    /// The texture painted for the same state earlier.
    Painted(Option<&'a egui::TextureHandle>),
}

/// Draws `diagram` as `drawing` says, with its figures (`figures`) beside it.
fn show_rose(
    ui: &mut egui::Ui,
    diagram: &RoseDiagram<'_>,
    drawing: Drawing<'_>,
    figures: impl FnOnce(&mut egui::Ui),
) {
    ui.horizontal(|ui| {
        let (response, painter) =
            ui.allocate_painter(Vec2::splat(DIAGRAM_SIZE), egui::Sense::hover());
        let rect = response.rect;
        let shapes = || diagram_shapes(diagram, rect.center(), 0.47 * rect.width(), ui.visuals());
        let texture = match drawing {
            Drawing::Shapes => {
                painter.extend(shapes());
                None
            }
            Drawing::Painted(texture) => texture.cloned(),
            Drawing::Paint(textures) => {
                let image = canvas_raster::paint_shapes(&shapes(), rect, ui.pixels_per_point());
                let texture = image.map(|image| {
                    ui.ctx()
                        .load_texture("rose", image, egui::TextureOptions::LINEAR)
                });
                textures.extend(texture.clone());
                texture
            }
        };
        if let Some(texture) = texture {
            let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
            painter.image(texture.id(), rect, uv, Color32::WHITE);
        }
        ui.vertical(figures);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::panel::testing;
    use crate::app::session::Session;
    use crate::draw::rose::testing::rose_of_vertical_normals;
    use crate::simulation::Simulation;

    /// Draws the panel once on `simulation` (of the default scene) as run `run`.
    fn draw(panel: &mut RosePanel, simulation: &Simulation, run: u64) {
        let session = Session::default_scene();
        testing::draw(panel, &testing::view(&session, simulation, run));
    }

    /// The rose the panel shows for `simulation` as run `run`.
    fn rose_of<'p>(panel: &'p mut RosePanel, simulation: &Simulation, run: u64) -> &'p Rose {
        let session = Session::default_scene();
        panel.rose(&testing::view(&session, simulation, run))
    }

    /// Most normals vertical: on screen the diagram's farthest point (petal or fit) is on its
    /// outer circle straight above or below the centre, and the longest petal's tip is above
    /// it (screen y grows downwards, the diagram's y up).
    #[test]
    fn the_panels_rose_of_vertical_normals_is_longest_upwards_on_screen() {
        let rose = rose_of_vertical_normals();
        let centre = Pos2::new(100.0, 100.0);
        let shapes = diagram_shapes(
            &ROSES[0].diagram(&rose),
            centre,
            50.0,
            &egui::Visuals::dark(),
        );
        let points: Vec<Pos2> = shapes
            .iter()
            .filter_map(|shape| match shape {
                Shape::Path(path) => Some(path.points.clone()),
                _ => None,
            })
            .flatten()
            .collect();
        let farthest = points
            .iter()
            .max_by(|p, q| p.distance(centre).total_cmp(&q.distance(centre)))
            .unwrap();
        assert!(
            (farthest.distance(centre) - 50.0).abs() < 1e-3,
            "{farthest:?}"
        );
        assert!(
            (farthest.x - centre.x).abs() < 10.0,
            "{farthest:?} not vertical"
        );
        let highest = points.iter().min_by(|p, q| p.y.total_cmp(&q.y)).unwrap();
        assert!(
            highest.y < centre.y - 49.0,
            "{highest:?} is not above {centre:?}"
        );
    }

    /// A simulation of `preset` after `steps` steps.
    fn stepped(preset: &str, steps: u64) -> Simulation {
        let mut simulation = Simulation::new(&Session::from_preset(preset).unwrap().scene);
        for _ in 0..steps {
            simulation.advance().unwrap();
        }
        simulation
    }

    #[test]
    fn the_rose_cache_skips_recomputation_until_the_state_changes() {
        let simulation = stepped("paper-b-small", 400);
        let mut panel = RosePanel::default();
        draw(&mut panel, &simulation, 0);
        assert_eq!(panel.computed_at(), Some(400));
        let cached = rose_of(&mut panel, &simulation, 0).clone();

        // Another assembly at the same step, passed off as the same run: its own rose
        // differs, but the cache (keyed on run and step) must not recompute it.
        let other = stepped("paper-a-small", 400);
        let own = rose(&contact_records(&other.world), DEFAULT_BINS);
        assert_ne!(
            own, cached,
            "the test needs a different state at the same step"
        );
        draw(&mut panel, &other, 0);
        assert_eq!(rose_of(&mut panel, &other, 0), &cached);

        // As another run it is recomputed at the same step.
        assert_eq!(rose_of(&mut panel, &other, 1), &own);

        // One step later it is recomputed.
        let mut later = other;
        later.advance().unwrap();
        draw(&mut panel, &later, 1);
        assert_eq!(panel.computed_at(), Some(401));
        let fresh = rose(&contact_records(&later.world), DEFAULT_BINS);
        assert_eq!(rose_of(&mut panel, &later, 1), &fresh);
    }

    #[test]
    fn the_rose_is_recomputed_for_a_new_bin_count() {
        let simulation = stepped("paper-b-small", 0);
        let mut panel = RosePanel::default();
        assert_eq!(
            rose_of(&mut panel, &simulation, 0).counts.len(),
            DEFAULT_BINS
        );
        panel.bins = 36;
        assert_eq!(rose_of(&mut panel, &simulation, 0).counts.len(), 36);
        // Out of the slider's range: clamped, never zero bins.
        panel.bins = 0;
        assert_eq!(
            rose_of(&mut panel, &simulation, 0).counts.len(),
            *BIN_RANGE.start()
        );
    }

    #[test]
    fn the_rose_panel_says_so_without_contacts() {
        let simulation = stepped("collision", 0);
        let mut panel = RosePanel::default();
        draw(&mut panel, &simulation, 0);
        assert_eq!(rose_of(&mut panel, &simulation, 0).fabric.contacts, 0);
    }

    /// Where the canvas is painted on the CPU, the three diagrams are painted once for each
    /// state shown: drawn again on the same state, the panel keeps its pictures (the same
    /// textures); a step later it paints new ones. With the mesh canvas it paints none.
    #[test]
    fn painted_roses_are_painted_once_for_each_state() {
        let session = Session::default_scene();
        let simulation = stepped("paper-b-small", 400);
        let mut panel = RosePanel::default();
        let view = View {
            renderer: CanvasRenderer::Raster,
            ..testing::view(&session, &simulation, 0)
        };
        let ctx = egui::Context::default();
        let frame = |panel: &mut RosePanel, view: &View<'_>| {
            let _ = ctx.run_ui(egui::RawInput::default(), |ui| {
                panel.show(ui, view, &mut Vec::new());
            });
            panel.pictures.as_ref().map(|p| {
                (
                    p.key.rose.step,
                    p.textures.iter().map(|t| t.id()).collect::<Vec<_>>(),
                )
            })
        };
        let (step, first) = frame(&mut panel, &view).expect("painted");
        assert_eq!((step, first.len()), (400, ROSES.len()));
        assert_eq!(frame(&mut panel, &view), Some((400, first.clone())));
        let mut later = simulation.clone();
        later.advance().unwrap();
        let view = View {
            simulation: &later,
            ..view
        };
        let (step, second) = frame(&mut panel, &view).expect("painted");
        assert_eq!(step, 401);
        assert!(second.iter().all(|id| !first.contains(id)), "new pictures");
        let mesh = View {
            renderer: CanvasRenderer::Mesh,
            ..view
        };
        assert_eq!(frame(&mut panel, &mesh), None);
    }
}

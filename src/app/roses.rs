//! Live rose diagrams (docs/ARCHITECTURE.md, "Measurements"): the contact normals and the mean normal and
//! tangential forces of the interparticle contacts by direction, as polar petals with the
//! fitted second-harmonic curves of [`Fabric`](crate::analysis::fabric::Fabric) overlaid.
//!
//! Directions are axes: a bin at θ is drawn at θ and θ + π. The diagrams have y up (the
//! axial direction of a biaxial test) and x to the right, like the canvas. The rose is
//! computed only while the panel is shown, and again only when the state on screen (run and
//! step) or the bin count has changed.

use std::f64::consts::PI;
use std::ops::RangeInclusive;

use egui::{Color32, Pos2, Rect, Shape, Stroke, Vec2};

use super::canvas::{CanvasRenderer, colour32};
use super::canvas_raster;
use super::command::Command;
use super::panel::{Dock, Panel, View};
use crate::analysis::fabric::{Fabric, Rose, rose};
use crate::analysis::stress::contact_records;
use crate::draw::Rgba;
use crate::export::roses::{
    NEGATIVE_SHEAR_FILL, NORMAL_FILL, NORMAL_FORCE_FILL, POSITIVE_SHEAR_FILL, Petal, petals,
    shear_fill,
};

/// The bin counts the slider offers (bins over [0, π)).
pub const BIN_RANGE: RangeInclusive<usize> = 8..=72;

/// The bin count of a new panel.
pub const DEFAULT_BINS: usize = 18;

/// Side of a rose diagram, points.
const DIAGRAM_SIZE: f32 = 150.0;

/// Arc segments per radian of a petal's or the fit's outline.
const SEGMENTS_PER_RADIAN: f64 = 12.0;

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

    fn show(&mut self, ui: &mut egui::Ui, view: &View<'_>, _commands: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            ui.strong("Roses");
            ui.add(egui::Slider::new(&mut self.bins, BIN_RANGE).text("bins"));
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
        let half_width = 0.5 * rose.bin_width();
        let mut painted = Vec::new();
        for (index, kind) in ROSES.iter().enumerate() {
            ui.label(kind.title);
            let diagram = RoseDiagram {
                petals: petals(rose, (kind.values)(rose), kind.fill),
                half_width,
                fit: &|theta| (kind.fit)(rose, theta),
                major: (kind.major)(fabric),
            };
            let drawing = match (&pictures, picture_key) {
                (Some(pictures), _) => Drawing::Painted(pictures.textures.get(index)),
                (None, Some(_)) => Drawing::Paint(&mut painted),
                (None, None) => Drawing::Shapes,
            };
            show_rose(ui, &diagram, drawing, |ui| {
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
        .on_hover_text(
            "Petals: bins; yellow: the fitted second-harmonic curve; red: its major \
                 direction (for f_t, θ_t where the fit changes sign). The tangential rose \
                 shows the bins' |mean f_t| coloured by sign, and the magnitude of the fit.",
        );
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

/// A line of figures beside a diagram, in its colour if it has one.
type Figure = (String, Option<Rgba>);

/// One of the panel's rose diagrams: what its petals and fit are, and the figures beside it.
struct RoseKind {
    /// The label above it.
    title: &'static str,
    /// The petal values, one per bin.
    values: fn(&Rose) -> &[f64],
    /// The colour of a petal of a value.
    fill: fn(f64) -> Rgba,
    /// The fitted curve's radius at θ (≥ 0).
    fit: fn(&Rose, f64) -> f64,
    /// The fit's major direction, rad.
    major: fn(&Fabric) -> f64,
    /// The lines beside the diagram, each in its colour if it has one.
    figures: fn(&Fabric) -> Vec<Figure>,
}

/// The panel's roses, top to bottom: contact normals, mean f_n and mean |f_t|.
const ROSES: [RoseKind; 3] = [
    RoseKind {
        title: "contact normals",
        values: |rose| &rose.normal_fraction,
        fill: |_| NORMAL_FILL,
        fit: |rose, theta| rose.fitted_normal_fraction(theta).max(0.0),
        major: |fabric| fabric.theta_a,
        figures: |fabric| {
            vec![
                (format!("a = {:.3}", fabric.a), None),
                (format!("θ_a = {:.1}°", fabric.theta_a.to_degrees()), None),
            ]
        },
    },
    RoseKind {
        title: "mean normal force",
        values: |rose| &rose.mean_fn,
        fill: |_| NORMAL_FORCE_FILL,
        fit: |rose, theta| rose.fitted_mean_fn(theta).max(0.0),
        major: |fabric| fabric.theta_n,
        figures: |fabric| {
            vec![
                (format!("f₀ = {:.3} kN", fabric.f0 * 1e-3), None),
                (format!("a_n = {:.3}", fabric.a_n), None),
                (format!("θ_n = {:.1}°", fabric.theta_n.to_degrees()), None),
            ]
        },
    },
    RoseKind {
        title: "mean tangential force |f_t|",
        values: |rose| &rose.mean_ft,
        fill: shear_fill,
        fit: |rose, theta| rose.fitted_mean_ft(theta).abs(),
        major: |fabric| fabric.theta_t,
        figures: |fabric| {
            vec![
                (format!("a_t = {:.3}", fabric.a_t), None),
                (format!("θ_t = {:.1}°", fabric.theta_t.to_degrees()), None),
                ("f_t > 0".to_owned(), Some(POSITIVE_SHEAR_FILL)),
                ("f_t < 0".to_owned(), Some(NEGATIVE_SHEAR_FILL)),
            ]
        },
    },
];

/// A polar diagram: petals, a fitted curve and its major direction.
struct RoseDiagram<'a> {
    petals: Vec<Petal>,
    /// Half the angular width of a petal, rad.
    half_width: f64,
    /// The fitted curve's radius at θ in the petals' units (≥ 0), π-periodic.
    fit: &'a dyn Fn(f64) -> f64,
    /// The major direction, rad.
    major: f64,
}

impl RoseDiagram<'_> {
    /// The largest radius of the petals and the fitted curve (0 when all are 0 or not
    /// finite), which the diagram's outer circle stands for.
    fn extent(&self) -> f64 {
        let petals = self.petals.iter().map(|p| p.length);
        let fit = (0..180).map(|k| (self.fit)(k as f64 * PI / 180.0));
        petals
            .chain(fit)
            .filter(|r| r.is_finite())
            .fold(0.0, f64::max)
    }

    /// The shapes of the diagram centred at `centre` with outer radius `radius`: a reference
    /// circle, the petals, the fit and the major direction.
    fn shapes(&self, centre: Pos2, radius: f32, visuals: &egui::Visuals) -> Vec<Shape> {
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
        let extent = self.extent();
        if extent <= 0.0 {
            return shapes;
        }
        let scale = f64::from(radius) / extent;
        for petal in &self.petals {
            let length = (petal.length * scale) as f32;
            // Empty bins, and NaN lengths, have no petal.
            if length.is_nan() || length <= 0.0 {
                continue;
            }
            for theta in [petal.theta, petal.theta + PI] {
                let outline = petal_outline(centre, theta, self.half_width, length);
                let fill = colour32(petal.fill);
                shapes.push(Shape::convex_polygon(
                    outline,
                    fill.gamma_multiply(0.75),
                    Stroke::new(0.5, fill),
                ));
            }
        }
        let steps = (2.0 * PI * SEGMENTS_PER_RADIAN).ceil() as usize;
        let fit = (0..steps)
            .map(|k| {
                let theta = 2.0 * PI * k as f64 / steps as f64;
                let r = (self.fit)(theta) * scale;
                centre + (if r.is_finite() { r as f32 } else { 0.0 }) * screen_direction(theta)
            })
            .collect();
        shapes.push(Shape::closed_line(fit, Stroke::new(1.5, FIT_COLOUR)));
        let major = radius * screen_direction(self.major);
        shapes.push(Shape::line_segment(
            [centre - major, centre + major],
            Stroke::new(1.5, MAJOR_COLOUR),
        ));
        shapes
    }
}

/// The unit vector on screen of the direction θ measured counter-clockwise from x, with y
/// up (screen y grows downwards).
fn screen_direction(theta: f64) -> Vec2 {
    Vec2::new(theta.cos() as f32, -theta.sin() as f32)
}

/// The outline of a petal: the circular sector at `centre` of radius `length` from
/// θ − half_width to θ + half_width.
fn petal_outline(centre: Pos2, theta: f64, half_width: f64, length: f32) -> Vec<Pos2> {
    let segments = ((2.0 * half_width * SEGMENTS_PER_RADIAN).ceil() as usize).max(2);
    std::iter::once(centre)
        .chain((0..=segments).map(|k| {
            let angle = theta - half_width + 2.0 * half_width * k as f64 / segments as f64;
            centre + length * screen_direction(angle)
        }))
        .collect()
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
        let shapes = || diagram.shapes(rect.center(), 0.47 * rect.width(), ui.visuals());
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
    use crate::analysis::stress::ContactRecord;
    use crate::app::panel::testing;
    use crate::app::session::Session;
    use crate::simulation::Simulation;
    use glam::DVec2;

    /// An interparticle contact with this normal and these forces.
    fn contact(normal: DVec2, f_n: f64, f_t: f64) -> ContactRecord {
        ContactRecord {
            body_i: 0,
            body_j: 1,
            particle_i: 0,
            particle_j: 1,
            wall: -1,
            point: DVec2::ZERO,
            normal: normal.normalize(),
            f_n,
            f_t,
            branch: normal,
        }
    }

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

    #[test]
    fn rose_petals_of_vertical_normals_are_longest_upwards() {
        let mut records = vec![contact(DVec2::Y, 2.0, 0.0); 10];
        records.extend([
            contact(DVec2::X, 1.0, 0.0),
            contact(DVec2::new(1.0, 1.0), 1.0, 0.0),
        ]);
        let rose = rose(&records, 18);
        let diagram = RoseDiagram {
            petals: petals(&rose, &rose.normal_fraction, |_| NORMAL_FILL),
            half_width: 0.5 * rose.bin_width(),
            fit: &|theta| rose.fitted_normal_fraction(theta).max(0.0),
            major: rose.fabric.theta_a,
        };
        let centre = Pos2::new(100.0, 100.0);
        // The point of the petals and the fit farthest from the centre.
        let farthest = diagram
            .shapes(centre, 50.0, &egui::Visuals::dark())
            .iter()
            .filter_map(|shape| match shape {
                Shape::Path(path) => Some(path.points.clone()),
                _ => None,
            })
            .flatten()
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
        // The longest petal points up (screen y decreases) and down.
        let longest = diagram
            .petals
            .iter()
            .max_by(|p, q| p.length.total_cmp(&q.length))
            .unwrap();
        assert!((longest.theta - 0.5 * PI).abs() <= diagram.half_width);
        let tip = petal_outline(centre, longest.theta, 0.0, 50.0)[1];
        assert!(tip.y < centre.y - 49.0, "{tip:?} is not above {centre:?}");
        assert!((diagram.major - 0.5 * PI).abs() < 0.1, "{}", diagram.major);
    }

    #[test]
    fn a_rose_petal_is_the_sector_of_its_bin() {
        let centre = Pos2::new(10.0, 20.0);
        let outline = petal_outline(centre, 0.0, 0.1, 30.0);
        assert_eq!(outline[0], centre);
        for point in &outline[1..] {
            assert!((point.distance(centre) - 30.0).abs() < 1e-4);
            let angle = f64::from(-(point.y - centre.y)).atan2(f64::from(point.x - centre.x));
            assert!(angle.abs() <= 0.1 + 1e-6, "{angle}");
        }
        // It spans the whole bin, from one edge to the other.
        let first = outline[1] - centre;
        let last = outline.last().unwrap().to_owned() - centre;
        assert!(first.y > 0.0 && last.y < 0.0, "{first:?} {last:?}");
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

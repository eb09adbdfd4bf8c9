//! The canvas: the world drawn to scale from its [`DrawList`], with pan (drag), zoom (wheel or
//! pinch, about the pointer), "Follow" (the view fitted to the specimen every frame as it
//! compacts and shears: on by default, off after a pan or zoom, on again with F),
//! click-to-select, layer toggles and a legend.
//!
//! All polygon fills go into one [`egui::Mesh`] ([`mesh_of`]); outlines, bonds, force chains
//! and marks are separate shapes ([`shapes_of`]). The draw list is built again only when the
//! state on screen (run, step), the layers or the selection change, and its shapes are
//! tessellated into one mesh only when that list or the view change ([`CanvasCache`]): a
//! paused viewer hands egui the same mesh every frame instead of thousands of thin lines to
//! tessellate again. On a CPU adapter the list is instead painted on the CPU into one texture
//! ([`CanvasRenderer::Raster`], [`canvas_raster`]), kept the same way.

use std::sync::Arc;

use egui::epaint::{TessellationOptions, Tessellator};
use egui::{Align2, Color32, FontId, Mesh, Pos2, Rect, Sense, Shape, Stroke, StrokeKind, Vec2};
use glam::DVec2;

use super::canvas_raster;
use super::command::Command;
use crate::draw::{self, DrawList, Extent, Layers, MarkerShape, Rgba};
use crate::sim::World;

/// The map from world coordinates (m, y up) to screen points (y down):
/// screen = screen_centre + (x − centre)·scale, with y flipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenTransform {
    /// The world point at the middle of the canvas, m.
    pub centre: DVec2,
    /// Screen points per metre (> 0).
    pub scale: f64,
    /// The middle of the canvas, screen points.
    pub screen_centre: Pos2,
}

impl ScreenTransform {
    /// The transform that shows all of `extent` in `rect`, centred, with 3 % to spare.
    pub fn fit(extent: Extent, rect: Rect) -> Self {
        let size = extent.size();
        let scale =
            0.97 * (f64::from(rect.width()) / size.x).min(f64::from(rect.height()) / size.y);
        Self {
            centre: extent.centre(),
            scale: if scale.is_finite() && scale > 0.0 {
                scale
            } else {
                1.0
            },
            screen_centre: rect.center(),
        }
    }

    /// Where world point `p` (m) is on screen.
    pub fn to_screen(&self, p: DVec2) -> Pos2 {
        let d = (p - self.centre) * self.scale;
        Pos2::new(
            self.screen_centre.x + d.x as f32,
            self.screen_centre.y - d.y as f32,
        )
    }

    /// The world point (m) under screen point `p`.
    pub fn to_world(&self, p: Pos2) -> DVec2 {
        let d = p - self.screen_centre;
        self.centre + DVec2::new(f64::from(d.x), -f64::from(d.y)) / self.scale
    }

    /// The view moved with a drag of `delta` screen points (the world follows the pointer).
    pub fn panned(self, delta: Vec2) -> Self {
        Self {
            centre: self.centre - DVec2::new(f64::from(delta.x), -f64::from(delta.y)) / self.scale,
            ..self
        }
    }

    /// The view zoomed by `factor` (> 1 closer) keeping the world point under `pointer` fixed.
    /// The scale stays within 10⁻⁶‥10⁹ points per metre.
    pub fn zoomed_about(self, pointer: Pos2, factor: f64) -> Self {
        let anchor = self.to_world(pointer);
        let scale = (self.scale * factor).clamp(1e-6, 1e9);
        if !scale.is_finite() {
            return self;
        }
        Self {
            centre: anchor - (anchor - self.centre) * (self.scale / scale),
            scale,
            ..self
        }
    }
}

/// The egui colour of a draw-list colour.
pub fn colour32(c: Rgba) -> Color32 {
    Color32::from_rgba_unmultiplied(c.r, c.g, c.b, c.a)
}

/// The egui stroke of a draw-list stroke.
fn stroke(s: draw::Stroke) -> Stroke {
    Stroke::new(s.width_px, colour32(s.colour))
}

/// All polygon fills of `list` as one mesh in screen coordinates (fan triangulation of each
/// convex polygon).
pub fn mesh_of(list: &DrawList, transform: &ScreenTransform) -> Mesh {
    let mut mesh = Mesh::default();
    let vertices: usize = list.polygons.iter().map(|p| p.vertices.len()).sum();
    mesh.reserve_vertices(vertices);
    mesh.reserve_triangles(vertices.saturating_sub(2 * list.polygons.len()));
    for polygon in list.polygons.iter().filter(|p| p.vertices.len() >= 3) {
        let first = mesh.vertices.len() as u32;
        let fill = colour32(polygon.fill);
        for &v in &polygon.vertices {
            mesh.colored_vertex(transform.to_screen(v), fill);
        }
        for k in 1..polygon.vertices.len() as u32 - 1 {
            mesh.add_triangle(first, first + k, first + k + 1);
        }
    }
    mesh
}

/// Everything of `list` but its labels as shapes, in drawing order: the fill mesh, then
/// [`line_shapes_of`].
pub fn shapes_of(list: &DrawList, transform: &ScreenTransform) -> Vec<Shape> {
    let mut shapes = vec![Shape::mesh(mesh_of(list, transform))];
    shapes.extend(line_shapes_of(list, transform));
    shapes
}

/// The lines of `list` as shapes, in drawing order: outlines, segments, arrows, markers and the
/// selection outlines on top.
pub fn line_shapes_of(list: &DrawList, transform: &ScreenTransform) -> Vec<Shape> {
    let screen = |p| transform.to_screen(p);
    let outline = |polygon: &draw::DrawPolygon| {
        Shape::closed_line(
            polygon.vertices.iter().copied().map(screen).collect(),
            stroke(polygon.outline),
        )
    };
    let mut shapes = Vec::with_capacity(
        list.polygons.len()
            + list.segments.len()
            + 3 * (list.arrows.len() + list.markers.len())
            + list.highlights.len(),
    );
    shapes.extend(list.polygons.iter().map(outline));
    shapes.extend(
        list.segments
            .iter()
            .map(|s| Shape::line_segment([screen(s.a), screen(s.b)], stroke(s.stroke))),
    );
    for arrow in &list.arrows {
        arrow_shapes(
            &mut shapes,
            screen(arrow.tail),
            screen(arrow.tip),
            stroke(arrow.stroke),
        );
    }
    for marker in &list.markers {
        marker_shapes(&mut shapes, marker, screen(marker.at));
    }
    shapes.extend(list.highlights.iter().map(outline));
    shapes
}

/// An arrow from `tail` to `tip` with a head a quarter of its length.
fn arrow_shapes(shapes: &mut Vec<Shape>, tail: Pos2, tip: Pos2, stroke: Stroke) {
    let along = tip - tail;
    let head = along * 0.25;
    let side = head.rot90() * 0.6;
    shapes.push(Shape::line_segment([tail, tip], stroke));
    shapes.push(Shape::line_segment([tip, tip - head + side], stroke));
    shapes.push(Shape::line_segment([tip, tip - head - side], stroke));
}

/// The glyph of `marker` at screen point `at`.
fn marker_shapes(shapes: &mut Vec<Shape>, marker: &draw::Marker, at: Pos2) {
    let r = marker.radius_px;
    let stroke = Stroke::new(1.8, colour32(marker.colour));
    match marker.shape {
        MarkerShape::Ring => shapes.push(Shape::circle_stroke(at, r, stroke)),
        MarkerShape::Square => shapes.push(Shape::rect_stroke(
            Rect::from_center_size(at, Vec2::splat(2.0 * r)),
            0.0,
            stroke,
            StrokeKind::Middle,
        )),
        MarkerShape::Cross => {
            shapes.push(Shape::line_segment(
                [at + Vec2::new(-r, -r), at + Vec2::new(r, r)],
                stroke,
            ));
            shapes.push(Shape::line_segment(
                [at + Vec2::new(-r, r), at + Vec2::new(r, -r)],
                stroke,
            ));
        }
    }
}

/// What the draw list was built from: the state on screen, the layers and the selection.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ListKey {
    run: u64,
    step: u64,
    layers: Layers,
    selection: Option<usize>,
}

/// The last draw list and its picture, kept while what they were made from holds.
#[derive(Clone, Debug)]
struct CanvasCache {
    key: ListKey,
    list: DrawList,
    /// `list` drawn, if it has been for this view.
    drawn: Option<Drawn>,
}

/// How the canvas is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CanvasRenderer {
    /// Every shape tessellated into one mesh of triangles for the GPU.
    #[default]
    Mesh,
    /// Painted on the CPU into one picture ([`canvas_raster`](super::canvas_raster)), drawn as
    /// one textured rectangle: the faster where the GPU is itself emulated on the CPU.
    Raster,
}

impl CanvasRenderer {
    /// The renderer for a viewer drawn by the adapter `info` describes: [`Self::Raster`] on a
    /// CPU (llvmpipe, lavapipe, SwiftShader), else [`Self::Mesh`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn for_adapter(info: &eframe::wgpu::AdapterInfo) -> Self {
        if info.device_type == eframe::wgpu::DeviceType::Cpu {
            Self::Raster
        } else {
            Self::Mesh
        }
    }

    /// The renderer for a viewer drawn through the (Web)GL renderer named `name` (the browser's
    /// unmasked renderer string, e.g. "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device …)"):
    /// [`Self::Raster`] when it names a rasteriser that runs on the CPU (SwiftShader,
    /// llvmpipe, lavapipe, softpipe), else [`Self::Mesh`].
    #[cfg(any(test, target_arch = "wasm32"))]
    pub fn for_renderer_name(name: &str) -> Self {
        let name = name.to_ascii_lowercase();
        if ["swiftshader", "llvmpipe", "lavapipe", "softpipe"]
            .iter()
            .any(|cpu| name.contains(cpu))
        {
            Self::Raster
        } else {
            Self::Mesh
        }
    }
}

/// The draw list drawn: for which view, and the picture.
#[derive(Clone, Debug)]
struct Drawn {
    transform: ScreenTransform,
    pixels_per_point: f32,
    /// The canvas's rectangle, points.
    clip: Rect,
    picture: Picture,
}

/// A drawn draw list.
#[derive(Clone, Debug)]
enum Picture {
    /// Tessellated ([`CanvasRenderer::Mesh`]).
    Mesh(Arc<Mesh>),
    /// Painted into the canvas's texture, which goes where this says (points); `None` when
    /// nothing of the list is in the canvas ([`CanvasRenderer::Raster`]).
    Raster(Option<Rect>),
}

impl Picture {
    /// The renderer that made it.
    fn renderer(&self) -> CanvasRenderer {
        match self {
            Self::Mesh(_) => CanvasRenderer::Mesh,
            Self::Raster(_) => CanvasRenderer::Raster,
        }
    }
}

/// Whether the canvas's lines get egui's feathered (anti-aliased) edges. Off: feathering
/// adds a strip of thin triangles along every outline and bond, which doubles the triangles
/// a software rasteriser (llvmpipe, SwiftShader) must set up for the canvas.
const CANVAS_FEATHERING: bool = false;

/// The shapes of `list` under `transform` as one mesh, tessellated as egui would at
/// `pixels_per_point` with `options`.
fn tessellated(
    list: &DrawList,
    transform: &ScreenTransform,
    pixels_per_point: f32,
    options: TessellationOptions,
) -> Mesh {
    // No text and no prepared discs: the font texture's size is never used.
    let mut tessellator = Tessellator::new(pixels_per_point, options, [1, 1], Vec::new());
    let mut mesh = Mesh::default();
    for shape in shapes_of(list, transform) {
        tessellator.tessellate_shape(shape, &mut mesh);
    }
    mesh
}

/// Where the canvas looks: the world point at its middle and the zoom.
#[derive(Clone, Copy, Debug, PartialEq)]
struct View {
    centre: DVec2,
    scale: f64,
}

/// The canvas's view, layers and selection.
#[derive(Clone)]
pub struct CanvasView {
    /// The selected body, if any.
    pub selection: Option<usize>,
    /// Which optional layers are drawn.
    pub layers: Layers,
    /// Whether the view is fitted to the world every frame (off once the user pans or zooms).
    pub follow: bool,
    /// `None` until the first frame fits the world.
    view: Option<View>,
    /// How it is drawn.
    pub renderer: CanvasRenderer,
    /// The transform of the last frame drawn.
    last_transform: Option<ScreenTransform>,
    cache: Option<CanvasCache>,
    /// The picture of [`CanvasRenderer::Raster`], once painted.
    texture: Option<egui::TextureHandle>,
}

impl Default for CanvasView {
    /// Nothing selected, the default layers and renderer, following the world.
    fn default() -> Self {
        Self {
            selection: None,
            layers: Layers::default(),
            follow: true,
            view: None,
            renderer: CanvasRenderer::default(),
            last_transform: None,
            cache: None,
            texture: None,
        }
    }
}

impl CanvasView {
    /// Fit the world to the canvas from the next frame on, following it.
    pub fn follow(&mut self) {
        self.follow = true;
    }

    /// Where world point `p` was drawn in the last frame, if one was drawn.
    pub fn to_screen(&self, p: DVec2) -> Option<Pos2> {
        self.last_transform.map(|t| t.to_screen(p))
    }

    /// A new scene is on screen: clear the selection and follow it.
    pub fn scene_changed(&mut self) {
        self.selection = None;
        self.follow = true;
    }

    /// Draws `world`, the state on screen of run `run` (layer toggles above it, a legend
    /// over its corner) and handles pan, zoom and clicks.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        world: &World,
        run: u64,
        commands: &mut Vec<Command>,
    ) {
        self.layer_toggles(ui, commands);
        if self.selection.is_some_and(|k| k >= world.bodies().len()) {
            self.selection = None;
        }
        let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
        let rect = response.rect;
        let key = ListKey {
            run,
            step: world.step_count(),
            layers: self.layers,
            selection: self.selection,
        };
        let mut cache = match self.cache.take() {
            Some(cache) if cache.key == key => cache,
            _ => CanvasCache {
                key,
                list: DrawList::of_world(world, &self.layers, self.selection),
                drawn: None,
            },
        };
        let list = &cache.list;
        let Some(mut transform) = self.transform(list, rect) else {
            painter.text(
                rect.center(),
                Align2::CENTER_CENTER,
                "nothing to draw: the scene has no bodies or walls",
                FontId::proportional(14.0),
                ui.visuals().weak_text_color(),
            );
            return;
        };
        if let Some(moved) = navigate(ui, &response, transform) {
            transform = moved;
            self.follow = false;
        }
        if response.clicked()
            && let Some(pointer) = response.interact_pointer_pos()
        {
            self.selection = list.body_at(transform.to_world(pointer));
            ui.ctx().request_repaint();
        }
        self.view = Some(View {
            centre: transform.centre,
            scale: transform.scale,
        });
        self.last_transform = Some(transform);
        let pixels_per_point = ui.ctx().pixels_per_point();
        let drawn = match cache.drawn.take() {
            Some(drawn)
                if drawn.transform == transform
                    && drawn.pixels_per_point == pixels_per_point
                    && drawn.clip == rect
                    && drawn.picture.renderer() == self.renderer =>
            {
                drawn
            }
            _ => Drawn {
                transform,
                pixels_per_point,
                clip: rect,
                picture: self.draw(ui.ctx(), list, &transform, rect),
            },
        };
        match &drawn.picture {
            Picture::Mesh(mesh) => {
                painter.add(Shape::Mesh(Arc::clone(mesh)));
            }
            Picture::Raster(Some(at)) => {
                if let Some(texture) = &self.texture {
                    let whole = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
                    painter.image(texture.id(), *at, whole, Color32::WHITE);
                }
            }
            Picture::Raster(None) => {}
        }
        for label in &list.labels {
            painter.text(
                transform.to_screen(label.at),
                Align2::CENTER_CENTER,
                &label.text,
                FontId::proportional(10.0),
                colour32(label.colour),
            );
        }
        self.legend(ui, rect);
        cache.drawn = Some(drawn);
        self.cache = Some(cache);
    }

    /// `list` under `transform` drawn by this canvas's renderer into the canvas `rect`.
    fn draw(
        &mut self,
        ctx: &egui::Context,
        list: &DrawList,
        transform: &ScreenTransform,
        rect: Rect,
    ) -> Picture {
        let pixels_per_point = ctx.pixels_per_point();
        match self.renderer {
            CanvasRenderer::Mesh => {
                let options = TessellationOptions {
                    feathering: CANVAS_FEATHERING,
                    ..ctx.tessellation_options(|o| *o)
                };
                Picture::Mesh(Arc::new(tessellated(
                    list,
                    transform,
                    pixels_per_point,
                    options,
                )))
            }
            CanvasRenderer::Raster => {
                let painted = canvas_raster::paint(list, transform, rect, pixels_per_point);
                Picture::Raster(painted.map(|painted| {
                    let options = egui::TextureOptions::NEAREST;
                    match &mut self.texture {
                        Some(texture) => texture.set(painted.image, options),
                        None => {
                            self.texture = Some(ctx.load_texture("canvas", painted.image, options));
                        }
                    }
                    painted.rect
                }))
            }
        }
    }

    /// This frame's transform: a fit of the world while following it (or on the first frame),
    /// else the stored view on `rect`. `None` when there is nothing to draw.
    fn transform(&mut self, list: &DrawList, rect: Rect) -> Option<ScreenTransform> {
        let extent = list.extent?;
        if self.follow || self.view.is_none() {
            let fit = ScreenTransform::fit(extent, rect);
            self.view = Some(View {
                centre: fit.centre,
                scale: fit.scale,
            });
        }
        let view = self.view?;
        Some(ScreenTransform {
            centre: view.centre,
            scale: view.scale,
            screen_centre: rect.center(),
        })
    }

    /// The row of layer toggles.
    fn layer_toggles(&mut self, ui: &mut egui::Ui, commands: &mut Vec<Command>) {
        let layers = &mut self.layers;
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut layers.bond_utilisation, "Bonds")
                .on_hover_text("intact bonds by utilisation; recent breaks by mode");
            ui.checkbox(&mut layers.force_chains, "Force chains")
                .on_hover_text("width ∝ normal force");
            ui.checkbox(&mut layers.contact_normals, "Contact normals");
            ui.checkbox(&mut layers.particle_ids, "Ids")
                .on_hover_text("body index at each centroid");
            let mut follow = self.follow;
            let hint = format!(
                "keep the whole specimen in view as it moves ({}); a pan or zoom turns it off",
                Command::FitView.keys()
            );
            if ui
                .checkbox(&mut follow, "Follow")
                .on_hover_text(hint)
                .changed()
            {
                if follow {
                    commands.push(Command::FitView);
                } else {
                    self.follow = false;
                }
            }
            let mut raster = self.renderer == CanvasRenderer::Raster;
            if ui
                .checkbox(&mut raster, "CPU drawing")
                .on_hover_text(
                    "paint the specimen on the CPU into one picture: faster where the graphics \
                     card is itself emulated on the CPU, where it is on by default",
                )
                .changed()
            {
                self.renderer = if raster {
                    CanvasRenderer::Raster
                } else {
                    CanvasRenderer::Mesh
                };
            }
        });
    }

    /// The legend, collapsible, over the canvas's lower-left corner.
    fn legend(&self, ui: &egui::Ui, rect: Rect) {
        egui::Area::new(ui.scope_id().with("canvas legend"))
            .pivot(Align2::LEFT_BOTTOM)
            .fixed_pos(rect.left_bottom() + Vec2::new(6.0, -6.0))
            .constrain_to(rect)
            .show(ui.ctx(), |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    egui::CollapsingHeader::new("Legend")
                        .default_open(false)
                        .show(ui, |ui| {
                            ui.spacing_mut().item_spacing.y = 1.0;
                            for entry in draw::legend(&self.layers) {
                                ui.horizontal(|ui| {
                                    let (swatch, _) = ui
                                        .allocate_exact_size(Vec2::new(14.0, 10.0), Sense::hover());
                                    ui.painter()
                                        .rect_filled(swatch, 2.0, colour32(entry.colour));
                                    ui.small(entry.text);
                                });
                            }
                        });
                });
            });
    }
}

/// Pan by dragging; zoom about the pointer by the wheel, or by pinch or ctrl + wheel. Returns
/// the moved view, if the user moved it.
fn navigate(
    ui: &egui::Ui,
    response: &egui::Response,
    transform: ScreenTransform,
) -> Option<ScreenTransform> {
    let before = transform;
    let mut transform = transform;
    if response.dragged() && response.drag_delta() != Vec2::ZERO {
        transform = transform.panned(response.drag_delta());
    }
    if response.hovered()
        && let Some(pointer) = response.hover_pos()
    {
        let (zoom, scroll) = ui.input(|i| (i.zoom_delta(), i.smooth_scroll_delta()));
        let factor = f64::from(zoom) * (f64::from(scroll.y) * 0.0025).exp();
        if factor.is_finite() && factor > 0.0 && factor != 1.0 {
            transform = transform.zoomed_about(pointer, factor);
        }
    }
    (transform != before).then_some(transform)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn transform() -> ScreenTransform {
        ScreenTransform {
            centre: DVec2::new(1.0, 2.0),
            scale: 100.0,
            screen_centre: Pos2::new(400.0, 300.0),
        }
    }

    #[test]
    fn canvas_transform_round_trips_and_flips_y() {
        let t = transform();
        let p = DVec2::new(1.5, 2.25);
        let s = t.to_screen(p);
        assert_eq!(s, Pos2::new(450.0, 275.0));
        assert!(t.to_world(s).distance(p) < 1e-9);
    }

    #[test]
    fn canvas_zoom_keeps_the_point_under_the_pointer() {
        let t = transform();
        let pointer = Pos2::new(123.0, 456.0);
        let before = t.to_world(pointer);
        let zoomed = t.zoomed_about(pointer, 2.5);
        assert!((zoomed.scale - 250.0).abs() < 1e-9);
        assert!(zoomed.to_world(pointer).distance(before) < 1e-9);
        let panned = t.panned(Vec2::new(10.0, -20.0));
        assert!((panned.to_screen(DVec2::new(1.0, 2.0)) - Pos2::new(410.0, 280.0)).length() < 1e-4);
    }

    #[test]
    fn canvas_fit_shows_the_whole_extent() {
        let extent = Extent {
            min: DVec2::new(-1.0, 0.0),
            max: DVec2::new(3.0, 1.0),
        };
        let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(800.0, 600.0));
        let t = ScreenTransform::fit(extent, rect);
        assert!(rect.contains(t.to_screen(extent.min)) && rect.contains(t.to_screen(extent.max)));
        let zero = ScreenTransform::fit(extent, Rect::NOTHING);
        assert!(zero.scale.is_finite() && zero.scale > 0.0);
    }

    #[test]
    fn canvas_mesh_has_one_fan_per_polygon() {
        let scene = crate::scene::load("paper-b-small").unwrap();
        let list = DrawList::of_world(&scene.world, &Layers::default(), None);
        let mesh = mesh_of(&list, &transform());
        let vertices: usize = list.polygons.iter().map(|p| p.vertices.len()).sum();
        assert_eq!(mesh.vertices.len(), vertices);
        assert_eq!(mesh.indices.len(), 3 * (vertices - 2 * list.polygons.len()));
        assert!(mesh.is_valid());
        assert_eq!(mesh.vertices[0].color, colour32(list.polygons[0].fill));
    }

    /// The browser's renderer strings: SwiftShader (Chromium without a GPU) and Mesa's CPU
    /// drivers are painted on the CPU, a hardware GPU tessellated.
    #[test]
    fn a_cpu_renderer_name_chooses_the_cpu_picture() {
        for cpu in [
            "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)",
            "llvmpipe (LLVM 19.1.7, 256 bits)",
            "Mesa lavapipe",
        ] {
            assert_eq!(
                CanvasRenderer::for_renderer_name(cpu),
                CanvasRenderer::Raster,
                "{cpu}"
            );
        }
        for gpu in [
            "ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 Direct3D11 vs_5_0 ps_5_0, D3D11)",
            "Apple M2",
        ] {
            assert_eq!(
                CanvasRenderer::for_renderer_name(gpu),
                CanvasRenderer::Mesh,
                "{gpu}"
            );
        }
    }
}

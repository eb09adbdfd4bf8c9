//! The canvas painted on the CPU (tiny-skia) into one picture, for renderers that are
//! themselves CPU code: Mesa's llvmpipe and lavapipe, SwiftShader in a browser without a GPU.
//! The rose diagrams' petals are fans of thin triangles too, and [`paint_shapes`] paints them
//! the same way.
//!
//! There every pixel a triangle touches runs egui's fragment shader on the CPU, in blocks of
//! 4 × 4 pixels: the thousands of thin outlines and fan triangles of a specimen make it shade
//! more than a screen of blocks for half a screen of picture (`docs/viewer-fps.md`). Painted
//! here, the specimen is one textured rectangle, each of whose pixels is shaded once.
//!
//! The picture is the one the tessellated canvas shows: the draw list's polygon fills, then
//! every line shape of [`canvas::line_shapes_of`](super::canvas::line_shapes_of) in its order,
//! not anti-aliased (as the tessellated canvas's lines are not feathered). Consecutive shapes
//! of one colour and width are painted as one path, so that neighbouring fills of one colour
//! show no seam.

use egui::{Color32, ColorImage, Pos2, Rect, Shape, Stroke};
use resvg::tiny_skia::{self, FillRule, Paint, PathBuilder, PixmapMut, Transform};

use super::canvas::{ScreenTransform, colour32, line_shapes_of};
use crate::draw::DrawList;

/// Whether edges are anti-aliased. Off, as the tessellated canvas's lines are not feathered:
/// anti-aliased, the thin outlines and bonds are painted a pixel or two at a time and the
/// picture costs about four times as long (`crumble bench-draw`); with its rose
/// diagrams anti-aliased too, the viewer's UI took 16–19 ms a frame in headless Chromium,
/// against 8–9 ms without.
const ANTI_ALIAS: bool = false;

/// The space kept around the specimen's extent for strokes and markers, points.
const MARGIN: f32 = 12.0;

/// A painted canvas: the picture and where on screen (points) it goes, one picture pixel to
/// one screen pixel.
#[derive(Clone, Debug)]
pub struct Painted {
    /// The picture, premultiplied sRGB.
    pub image: ColorImage,
    /// Where it is drawn, points; its corners on the pixel grid.
    pub rect: Rect,
}

/// `list` under `transform` painted at `pixels_per_point`, over the part of `clip` (points)
/// that its extent covers; `None` when that part is empty.
pub fn paint(
    list: &DrawList,
    transform: &ScreenTransform,
    clip: Rect,
    pixels_per_point: f32,
) -> Option<Painted> {
    let extent = list.extent?;
    let covered = Rect::from_two_pos(
        transform.to_screen(extent.min),
        transform.to_screen(extent.max),
    )
    .expand(MARGIN)
    .intersect(clip);
    // The covered pixels, whole ones only.
    let min = (covered.min.to_vec2() * pixels_per_point).floor();
    let max = (covered.max.to_vec2() * pixels_per_point).ceil();
    let (width, height) = (max.x - min.x, max.y - min.y);
    if !(width >= 1.0 && height >= 1.0) {
        return None;
    }
    let size = [width as usize, height as usize];
    let mut image = ColorImage::filled(size, Color32::TRANSPARENT);
    let mut canvas = Canvas {
        pixmap: PixmapMut::from_bytes(image.as_raw_mut(), width as u32, height as u32)?,
        origin: min.to_pos2(),
        pixels_per_point,
        pending: None,
    };
    for polygon in list.polygons.iter().filter(|p| p.vertices.len() >= 3) {
        let points = polygon
            .vertices
            .iter()
            .map(|&v| transform.to_screen(v))
            .collect::<Vec<_>>();
        canvas.add(Ink::Fill(colour32(polygon.fill)), &points, true);
    }
    for shape in line_shapes_of(list, transform) {
        canvas.shape(&shape, Part::Strokes);
    }
    canvas.flush();
    Some(Painted {
        image,
        rect: Rect::from_min_max(
            (min / pixels_per_point).to_pos2(),
            (max / pixels_per_point).to_pos2(),
        ),
    })
}

/// `shapes` (screen points) painted at `pixels_per_point` into a picture of
/// `rect` (points), one picture pixel to one screen pixel at its top-left corner: the fills of
/// closed paths, then in order the strokes of paths and line segments and the outlines of
/// circles and rectangles (the picture of shapes that do not overlap but at their outlines,
/// such as a rose diagram's).
/// `None` when `rect` holds no whole pixel.
pub fn paint_shapes(shapes: &[Shape], rect: Rect, pixels_per_point: f32) -> Option<ColorImage> {
    let size = (rect.size() * pixels_per_point).round();
    if !(size.x >= 1.0 && size.y >= 1.0) {
        return None;
    }
    let mut image = ColorImage::filled([size.x as usize, size.y as usize], Color32::TRANSPARENT);
    let mut canvas = Canvas {
        pixmap: PixmapMut::from_bytes(image.as_raw_mut(), size.x as u32, size.y as u32)?,
        origin: (rect.min.to_vec2() * pixels_per_point).to_pos2(),
        pixels_per_point,
        pending: None,
    };
    // The fills first, then the strokes: the fills of one colour become one path, and so do
    // the strokes (a rose's petals are each filled and outlined in one colour).
    for part in [Part::Fills, Part::Strokes] {
        for shape in shapes {
            canvas.shape(shape, part);
        }
    }
    canvas.flush();
    Some(image)
}

/// Which part of a shape is painted.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Part {
    /// The fill of a closed path.
    Fills,
    /// The strokes and outlines.
    Strokes,
}

/// How a path is painted.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Ink {
    /// Filled with a colour.
    Fill(Color32),
    /// Stroked with a colour and a width, points.
    Stroke(Color32, f32),
}

impl Ink {
    /// The ink of an egui stroke, if it shows.
    fn of(stroke: Stroke) -> Option<Self> {
        (stroke.width > 0.0 && stroke.color.a() > 0)
            .then_some(Self::Stroke(stroke.color, stroke.width))
    }
}

/// The picture being painted, with the path of the last ink not yet painted.
struct Canvas<'a> {
    pixmap: PixmapMut<'a>,
    /// The picture's top-left corner, screen pixels.
    origin: Pos2,
    pixels_per_point: f32,
    pending: Option<(Ink, PathBuilder)>,
}

impl Canvas<'_> {
    /// Adds the polyline through `points` (screen points), closed if `closed`, to what `ink`
    /// paints.
    fn add(&mut self, ink: Ink, points: &[Pos2], closed: bool) {
        if self
            .pending
            .as_ref()
            .is_some_and(|(pending, _)| *pending != ink)
        {
            self.flush();
        }
        let (origin, scale) = (self.origin, self.pixels_per_point);
        let (_, path) = self
            .pending
            .get_or_insert_with(|| (ink, PathBuilder::new()));
        for (k, p) in points.iter().enumerate() {
            let (x, y) = (p.x * scale - origin.x, p.y * scale - origin.y);
            if k == 0 {
                path.move_to(x, y);
            } else {
                path.line_to(x, y);
            }
        }
        if closed {
            path.close();
        }
    }

    /// Adds `part` of a shape: one of those [`line_shapes_of`] makes, or of a rose diagram.
    fn shape(&mut self, shape: &Shape, part: Part) {
        if part == Part::Fills {
            if let Shape::Path(path) = shape
                && path.closed
                && path.fill.a() > 0
            {
                self.add(Ink::Fill(path.fill), &path.points, true);
            }
            return;
        }
        match shape {
            Shape::Path(path) => {
                if let egui::epaint::ColorMode::Solid(colour) = path.stroke.color
                    && let Some(ink) = Ink::of(Stroke::new(path.stroke.width, colour))
                {
                    self.add(ink, &path.points, path.closed);
                }
            }
            Shape::LineSegment { points, stroke } => {
                if let Some(ink) = Ink::of(*stroke) {
                    self.add(ink, points, false);
                }
            }
            Shape::Circle(circle) => {
                if let Some(ink) = Ink::of(circle.stroke) {
                    let ring = (0..CIRCLE_SEGMENTS)
                        .map(|k| {
                            let angle = std::f32::consts::TAU * k as f32 / CIRCLE_SEGMENTS as f32;
                            circle.center + circle.radius * egui::Vec2::angled(angle)
                        })
                        .collect::<Vec<_>>();
                    self.add(ink, &ring, true);
                }
            }
            Shape::Rect(rect) => {
                if let Some(ink) = Ink::of(rect.stroke) {
                    let r = rect.rect;
                    let corners = [
                        r.left_top(),
                        r.right_top(),
                        r.right_bottom(),
                        r.left_bottom(),
                    ];
                    self.add(ink, &corners, true);
                }
            }
            _ => {}
        }
    }

    /// Paints the pending path.
    fn flush(&mut self) {
        let Some((ink, path)) = self.pending.take() else {
            return;
        };
        let Some(path) = path.finish() else {
            return;
        };
        let mut paint = Paint {
            anti_alias: ANTI_ALIAS,
            ..Paint::default()
        };
        let (colour, width) = match ink {
            Ink::Fill(colour) => (colour, None),
            Ink::Stroke(colour, width) => (colour, Some(width)),
        };
        let [r, g, b, a] = colour.to_srgba_unmultiplied();
        paint.set_color_rgba8(r, g, b, a);
        match width {
            None => self.pixmap.fill_path(
                &path,
                &paint,
                FillRule::Winding,
                Transform::identity(),
                None,
            ),
            Some(width) => {
                // A line of a pixel or less is a hairline, a pixel wide (width 0): painted
                // as a run of pixels, where a wider one is outlined and filled.
                let pixels = width * self.pixels_per_point;
                let stroke = tiny_skia::Stroke {
                    width: if pixels <= 1.0 { 0.0 } else { pixels },
                    ..tiny_skia::Stroke::default()
                };
                self.pixmap
                    .stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
        }
    }
}

/// The segments of a marker's ring.
const CIRCLE_SEGMENTS: usize = 16;

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::draw::{self, DrawPolygon, Extent, Rgba};

    /// A 1 m square at the origin filled red and outlined white, 100 points per metre on a
    /// canvas centred on the square.
    fn square() -> (DrawList, ScreenTransform) {
        let vertices = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        let list = DrawList {
            polygons: vec![DrawPolygon {
                body: 0,
                vertices,
                fill: Rgba::rgb(200, 0, 0),
                outline: draw::Stroke {
                    width_px: 0.7,
                    colour: Rgba::rgb(255, 255, 255),
                },
            }],
            extent: Some(Extent {
                min: DVec2::ZERO,
                max: DVec2::ONE,
            }),
            ..DrawList::default()
        };
        let transform = ScreenTransform {
            centre: DVec2::splat(0.5),
            scale: 100.0,
            screen_centre: Pos2::new(200.0, 150.0),
        };
        (list, transform)
    }

    /// The picture covers the square's 100 × 100 points and the margin at 2 pixels per point,
    /// on the pixel grid; inside, the fill's colour; on the left edge, the outline's (a hairline); beyond
    /// the margin's strokes, nothing (transparent).
    #[test]
    fn a_square_is_painted_where_the_canvas_puts_it_in_its_colours() {
        let (list, transform) = square();
        let clip = Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0, 300.0));
        let painted = paint(&list, &transform, clip, 2.0).expect("the square is in the canvas");
        let expected = Rect::from_min_max(Pos2::new(138.0, 88.0), Pos2::new(262.0, 212.0));
        assert_eq!(painted.rect, expected);
        assert_eq!(painted.image.size, [248, 248]);
        // Screen point p is picture pixel 2·(p − rect.min).
        let pixel = |p: Pos2| {
            let at = (p - painted.rect.min) * 2.0;
            painted.image.pixels[at.y as usize * 248 + at.x as usize]
        };
        assert_eq!(pixel(Pos2::new(200.0, 150.0)), Color32::from_rgb(200, 0, 0));
        // A one-pixel hairline on the boundary between two pixel columns: one of them.
        let edge = [149.5, 150.0].map(|x| pixel(Pos2::new(x, 150.0)));
        assert!(edge.contains(&Color32::WHITE), "the left edge: {edge:?}");
        assert_eq!(pixel(Pos2::new(140.0, 150.0)), Color32::TRANSPARENT);
        assert_eq!(pixel(Pos2::new(200.0, 90.0)), Color32::TRANSPARENT);
    }

    /// A canvas that shows none of the specimen paints nothing; one that shows part of it
    /// paints that part only.
    #[test]
    fn only_the_part_in_the_canvas_is_painted() {
        let (list, transform) = square();
        let away = Rect::from_min_size(Pos2::new(1000.0, 0.0), egui::vec2(100.0, 100.0));
        assert!(paint(&list, &transform, away, 1.0).is_none());
        let half = Rect::from_min_max(Pos2::new(200.0, 0.0), Pos2::new(400.0, 300.0));
        let painted = paint(&list, &transform, half, 1.0).unwrap();
        assert_eq!(painted.rect.min.x, 200.0);
        assert_eq!(painted.image.size, [62, 124]);
    }

    /// A square filled red and outlined blue (2 points wide), and a green one listed after
    /// it that overlaps its right edge, at 2 pixels per point: inside, the fills; on the
    /// first square's left edge, its outline; where the second square's fill covers the first
    /// one's right edge, the outline still (fills are painted before any outline); outside,
    /// nothing.
    #[test]
    fn shapes_are_painted_fills_first_then_outlines() {
        let square = |min: f32, fill: Color32, stroke: Color32| {
            let (a, b) = (min, min + 20.0);
            let points = vec![
                Pos2::new(a, 10.0),
                Pos2::new(b, 10.0),
                Pos2::new(b, 30.0),
                Pos2::new(a, 30.0),
            ];
            Shape::convex_polygon(points, fill, Stroke::new(2.0, stroke))
        };
        let shapes = [
            square(10.0, Color32::RED, Color32::BLUE),
            square(25.0, Color32::GREEN, Color32::TRANSPARENT),
        ];
        let rect = Rect::from_min_size(Pos2::new(5.0, 5.0), egui::vec2(50.0, 30.0));
        let image = paint_shapes(&shapes, rect, 2.0).expect("the shapes are in the picture");
        assert_eq!(image.size, [100, 60]);
        // Screen point p is picture pixel 2·(p − rect.min).
        let pixel = |x: f32, y: f32| {
            let (col, row) = (2.0 * (x - rect.min.x), 2.0 * (y - rect.min.y));
            image.pixels[row as usize * 100 + col as usize]
        };
        assert_eq!(pixel(18.0, 20.0), Color32::RED);
        assert_eq!(pixel(10.0, 20.0), Color32::BLUE);
        assert_eq!(pixel(30.0, 20.0), Color32::BLUE);
        assert_eq!(pixel(40.0, 20.0), Color32::GREEN);
        assert_eq!(pixel(7.0, 20.0), Color32::TRANSPARENT);
        let empty = Rect::from_min_size(Pos2::ZERO, egui::vec2(0.2, 10.0));
        assert!(paint_shapes(&shapes, empty, 2.0).is_none());
    }
}

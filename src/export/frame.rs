//! A frame of the draw list as a file: SVG with real vector paths, one `<g>` per layer
//! ([`to_svg`]), and PNG painted from that SVG on the CPU ([`to_png`], feature
//! `export-image`). A file shows what the screen shows: it draws the [`DrawList`] the canvas
//! draws, in the same order and colours, with the same layers.
//!
//! The groups, in drawing order (ids as in [`layer_groups`]): `particles` (fills and
//! outlines), `walls`, `force-chains`, `bonds`, `breaks` (recent failures: segments and
//! markers), `contact-normals`, `selection`, `particle-ids`, then the optional `legend`,
//! `scale-bar` and `caption`. A layer that is off has no group.

use glam::DVec2;

use super::svg_doc::{Anchor, Paint, SvgDocument};
use crate::draw::{self, DrawList, Extent, Layers, MarkerShape, Rgba, SegmentKind};

/// The background of an exported frame: the viewer's dark canvas.
pub const BACKGROUND: Rgba = Rgba::rgb(27, 27, 27);

/// The colour of the legend's, the scale bar's and the caption's text and lines.
const TEXT: Rgba = Rgba::rgb(230, 230, 230);

/// Line width of a marker's glyph, pixels (as on the canvas).
const MARKER_STROKE_PX: f64 = 1.8;

/// Height of a particle id's text, pixels.
const LABEL_SIZE_PX: f64 = 10.0;

/// Height of the legend's, scale bar's and caption's text, pixels.
const TEXT_SIZE_PX: f64 = 13.0;

/// Which part of the world a frame shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrameView {
    /// The draw list's extent: the whole scene.
    Fit,
    /// This box of the world (e.g. what the viewer's canvas shows), centred and fitted into
    /// the frame keeping the aspect ratio.
    Region(Extent),
}

/// How to export a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOptions {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Which part of the world to show.
    pub view: FrameView,
    /// Whether to draw the legend of the layers (top left).
    pub legend: bool,
    /// Whether to draw a scale bar (bottom left).
    pub scale_bar: bool,
    /// A line of text at the bottom right (e.g. the step and the stage), if any.
    pub caption: Option<String>,
    /// The background colour.
    pub background: Rgba,
}

impl Default for FrameOptions {
    /// 1280 × 960 pixels, the whole scene, with legend and scale bar, no caption, on
    /// [`BACKGROUND`].
    fn default() -> Self {
        Self {
            width: 1280,
            height: 960,
            view: FrameView::Fit,
            legend: true,
            scale_bar: true,
            caption: None,
            background: BACKGROUND,
        }
    }
}

/// The ids of the groups a frame of a draw list with `layers` and `options` has, in drawing
/// order (`selection` only when the list has highlights, so it is not listed here).
pub fn layer_groups(layers: &Layers, options: &FrameOptions) -> Vec<&'static str> {
    let mut groups = vec!["particles", "walls"];
    if layers.force_chains {
        groups.push("force-chains");
    }
    if layers.bond_utilisation {
        groups.extend(["bonds", "breaks"]);
    }
    if layers.contact_normals {
        groups.push("contact-normals");
    }
    if layers.particle_ids {
        groups.push("particle-ids");
    }
    if options.legend {
        groups.push("legend");
    }
    if options.scale_bar {
        groups.push("scale-bar");
    }
    if options.caption.is_some() {
        groups.push("caption");
    }
    groups
}

/// World to pixel coordinates: the view's box centred in the frame at the largest scale that
/// shows all of it, y up in the world and down in the picture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelTransform {
    /// The world point at the frame's centre, m.
    pub centre: DVec2,
    /// Pixels per metre.
    pub scale: f64,
    /// The frame's size, pixels.
    pub size: DVec2,
}

impl PixelTransform {
    /// The transform of a frame of `list` with `options`. A view with no extent (an empty
    /// list) shows the unit box around the origin.
    pub fn of(list: &DrawList, options: &FrameOptions) -> Self {
        let region = match options.view {
            FrameView::Fit => list.extent,
            FrameView::Region(extent) => Some(extent),
        }
        .unwrap_or(Extent {
            min: DVec2::splat(-0.5),
            max: DVec2::splat(0.5),
        });
        let size = DVec2::new(f64::from(options.width), f64::from(options.height));
        let span = region.size().max(DVec2::splat(f64::MIN_POSITIVE));
        let scale = (size.x / span.x).min(size.y / span.y);
        Self {
            centre: region.centre(),
            scale: if scale.is_finite() && scale > 0.0 {
                scale
            } else {
                1.0
            },
            size,
        }
    }

    /// The pixel of world point `p`.
    pub fn to_pixel(&self, p: DVec2) -> (f64, f64) {
        let d = (p - self.centre) * self.scale;
        (0.5 * self.size.x + d.x, 0.5 * self.size.y - d.y)
    }
}

/// The SVG of a frame of `list` (drawn with `layers`) with `options`.
pub fn to_svg(list: &DrawList, layers: &Layers, options: &FrameOptions) -> String {
    let t = PixelTransform::of(list, options);
    let px = |p: DVec2| t.to_pixel(p);
    let mut doc = SvgDocument::new(options.width, options.height, options.background);

    doc.open_group("particles");
    for polygon in list.polygons.iter().filter(|p| p.vertices.len() >= 3) {
        let paint = Paint::fill(polygon.fill)
            .with_stroke(polygon.outline.colour, f64::from(polygon.outline.width_px));
        doc.polygon(polygon.vertices.iter().map(|&v| px(v)), paint);
    }
    doc.close_group();

    let segments = |doc: &mut SvgDocument, keep: &dyn Fn(SegmentKind) -> bool| {
        for s in list.segments.iter().filter(|s| keep(s.kind)) {
            doc.line(
                px(s.a),
                px(s.b),
                s.stroke.colour,
                f64::from(s.stroke.width_px),
            );
        }
    };
    for (id, on, kind) in [
        ("walls", true, SegmentKind::Wall),
        ("force-chains", layers.force_chains, SegmentKind::ForceChain),
        ("bonds", layers.bond_utilisation, SegmentKind::Bond),
    ] {
        if on {
            doc.open_group(id);
            segments(&mut doc, &|k| k == kind);
            doc.close_group();
        }
    }
    if layers.bond_utilisation {
        doc.open_group("breaks");
        segments(&mut doc, &|k| matches!(k, SegmentKind::BrokenBond(_)));
        for marker in &list.markers {
            marker_glyph(&mut doc, marker, px(marker.at));
        }
        doc.close_group();
    }
    if layers.contact_normals {
        doc.open_group("contact-normals");
        for arrow in &list.arrows {
            arrow_lines(&mut doc, px(arrow.tail), px(arrow.tip), arrow.stroke);
        }
        doc.close_group();
    }
    if !list.highlights.is_empty() {
        doc.open_group("selection");
        for polygon in &list.highlights {
            let paint = Paint::stroke(polygon.outline.colour, f64::from(polygon.outline.width_px));
            doc.polygon(polygon.vertices.iter().map(|&v| px(v)), paint);
        }
        doc.close_group();
    }
    if layers.particle_ids {
        doc.open_group("particle-ids");
        for label in &list.labels {
            let (x, y) = px(label.at);
            let baseline = (x, y + 0.35 * LABEL_SIZE_PX);
            doc.text(
                baseline,
                LABEL_SIZE_PX,
                Anchor::Middle,
                label.colour,
                &label.text,
            );
        }
        doc.close_group();
    }
    if options.legend {
        legend(&mut doc, &draw::legend(layers));
    }
    if options.scale_bar {
        scale_bar(&mut doc, &t);
    }
    if let Some(caption) = &options.caption {
        doc.open_group("caption");
        let at = (t.size.x - 12.0, t.size.y - 14.0);
        doc.text(at, TEXT_SIZE_PX, Anchor::End, TEXT, caption);
        doc.close_group();
    }
    doc.finish()
}

/// The PNG of a frame of `list` (drawn with `layers`) with `options`: the picture of
/// [`to_svg`]'s document, `options.width` × `options.height` pixels.
#[cfg(feature = "export-image")]
pub fn to_png(list: &DrawList, layers: &Layers, options: &FrameOptions) -> Result<Vec<u8>, String> {
    super::raster::svg_to_png(&to_svg(list, layers, options))
}

/// An arrow from `tail` to `tip` with a head a quarter of its length (as on the canvas).
fn arrow_lines(doc: &mut SvgDocument, tail: (f64, f64), tip: (f64, f64), stroke: draw::Stroke) {
    let (tail, tip) = (DVec2::from(tail), DVec2::from(tip));
    let head = 0.25 * (tip - tail);
    let side = 0.6 * head.perp();
    let width = f64::from(stroke.width_px);
    for end in [tail, tip - head + side, tip - head - side] {
        doc.line(tip.into(), end.into(), stroke.colour, width);
    }
}

/// The glyph of a marker at pixel `at`: a ring, a square or a cross.
fn marker_glyph(doc: &mut SvgDocument, marker: &draw::Marker, at: (f64, f64)) {
    let r = f64::from(marker.radius_px);
    let paint = Paint::stroke(marker.colour, MARKER_STROKE_PX);
    match marker.shape {
        MarkerShape::Ring => doc.circle(at, r, paint),
        MarkerShape::Square => doc.rect((at.0 - r, at.1 - r), (2.0 * r, 2.0 * r), paint),
        MarkerShape::Cross => {
            for (dx, dy) in [(r, r), (r, -r)] {
                doc.line(
                    (at.0 - dx, at.1 - dy),
                    (at.0 + dx, at.1 + dy),
                    marker.colour,
                    MARKER_STROKE_PX,
                );
            }
        }
    }
}

/// The legend at the top left: a swatch and a line of text per entry, on a dark box.
fn legend(doc: &mut SvgDocument, entries: &[draw::LegendEntry]) {
    const ROW: f64 = 18.0;
    const MARGIN: f64 = 10.0;
    // A generous estimate of the text's width (the font's widest glyphs are ~0.6 em).
    let longest = entries
        .iter()
        .map(|e| e.text.chars().count())
        .max()
        .unwrap_or(0);
    let width = 34.0 + 0.6 * TEXT_SIZE_PX * longest as f64;
    let height = 8.0 + ROW * entries.len() as f64;
    doc.open_group("legend");
    doc.rect(
        (MARGIN, MARGIN),
        (width, height),
        Paint::fill(Rgba::rgb(0, 0, 0).with_opacity(0.6)),
    );
    for (k, entry) in entries.iter().enumerate() {
        let top = MARGIN + 6.0 + ROW * k as f64;
        doc.rect((MARGIN + 8.0, top), (12.0, 12.0), Paint::fill(entry.colour));
        doc.text(
            (MARGIN + 28.0, top + 11.0),
            TEXT_SIZE_PX,
            Anchor::Start,
            TEXT,
            &entry.text,
        );
    }
    doc.close_group();
}

/// A scale bar at the bottom left: a round length (1, 2 or 5 × 10ᵏ m) near a fifth of the
/// frame's width, with its length written above it.
fn scale_bar(doc: &mut SvgDocument, t: &PixelTransform) {
    let (metres, label) = round_length(0.2 * t.size.x / t.scale);
    let length = metres * t.scale;
    let (x, y) = (16.0, t.size.y - 16.0);
    doc.open_group("scale-bar");
    doc.line((x, y), (x + length, y), TEXT, 2.0);
    for end in [x, x + length] {
        doc.line((end, y - 5.0), (end, y + 1.0), TEXT, 2.0);
    }
    doc.text(
        (x + 0.5 * length, y - 8.0),
        TEXT_SIZE_PX,
        Anchor::Middle,
        TEXT,
        &label,
    );
    doc.close_group();
}

/// The round length (1, 2 or 5 × 10ᵏ m) at or just below `target` metres, and how it reads
/// ("20 mm", "1 m", "500 µm"). A target that is not positive and finite gives 1 m.
pub fn round_length(target: f64) -> (f64, String) {
    if !(target.is_finite() && target > 0.0) {
        return (1.0, "1 m".to_owned());
    }
    let exponent = target.log10().floor() as i32;
    let decade = 10f64.powi(exponent);
    let mantissa = [5u32, 2, 1]
        .into_iter()
        .find(|&m| f64::from(m) * decade <= target * (1.0 + 1e-12))
        .unwrap_or(1);
    let (unit, unit_exponent) = match exponent {
        e if e >= 0 => ("m", 0),
        e if e >= -3 => ("mm", -3),
        _ => ("µm", -6),
    };
    // mantissa × 10^(exponent − unit_exponent) in the unit, exact as an integer when the
    // power is not negative.
    let power = exponent - unit_exponent;
    let number = if power >= 0 {
        (u64::from(mantissa) * 10u64.pow(power as u32)).to_string()
    } else {
        format!("{}", f64::from(mantissa) * 10f64.powi(power))
    };
    (f64::from(mantissa) * decade, format!("{number} {unit}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_lengths_are_one_two_or_five_of_a_decade() {
        assert_eq!(round_length(0.023).1, "20 mm");
        assert_eq!(round_length(0.0051).1, "5 mm");
        assert_eq!(round_length(1.9).1, "1 m");
        assert_eq!(round_length(250.0).1, "200 m");
        assert_eq!(round_length(0.0007).1, "500 µm");
        assert_eq!(round_length(1e-8).1, "0.01 µm");
        let (metres, _) = round_length(0.023);
        assert!((metres - 0.02).abs() < 1e-15);
        assert_eq!(round_length(f64::NAN), (1.0, "1 m".to_owned()));
    }

    #[test]
    fn the_view_fits_its_box_and_keeps_y_up() {
        let list = DrawList {
            extent: Some(Extent {
                min: DVec2::new(0.0, 0.0),
                max: DVec2::new(2.0, 1.0),
            }),
            ..DrawList::default()
        };
        let options = FrameOptions {
            width: 400,
            height: 400,
            ..FrameOptions::default()
        };
        let t = PixelTransform::of(&list, &options);
        assert_eq!(t.scale, 200.0);
        assert_eq!(t.to_pixel(DVec2::new(0.0, 0.0)), (0.0, 300.0));
        assert_eq!(t.to_pixel(DVec2::new(2.0, 1.0)), (400.0, 100.0));
    }
}

//! Rose plots as a file: the contact normals, the mean normal force f_n and the mean
//! tangential force f_t of the interparticle contacts by direction ([`Rose`]), each with its
//! fitted second-harmonic curve and its anisotropy printed, under a heading with the step and
//! the stage. SVG ([`to_svg`]) and PNG ([`to_png`], feature `export-image`).
//!
//! Directions are axes: a bin at θ is a petal at θ and θ + π, y up (the axial direction of a
//! biaxial test). The tangential rose shows the bins' |mean f_t| coloured by sign and the
//! magnitude of the fit. The diagrams are those of the viewer's rose panel
//! ([`crate::draw::rose`]). The document has one group per diagram (`rose-normals`,
//! `rose-normal-force`, `rose-tangential-force`), each with a `petals` group holding one
//! `<polygon>` per drawn petal and a `fit` group holding the fitted curve, and a `key` group
//! under them saying what the petals, curves and lines are.

use glam::DVec2;

use super::svg_doc::{Anchor, Paint, SvgDocument};
use crate::analysis::fabric::Rose;
use crate::draw::Rgba;
use crate::draw::rose::{KEY, ROSES, RoseKind};

/// The picture's width and height, pixels: three diagrams side by side, the key under them.
pub const SIZE: (u32, u32) = (960, 450);

/// The fitted curves (on the white page).
const FIT_COLOUR: Rgba = Rgba::rgb(30, 30, 30);
/// The major direction.
const MAJOR_COLOUR: Rgba = Rgba::rgb(220, 40, 40);
/// The page.
const PAGE: Rgba = Rgba::rgb(255, 255, 255);
/// Text and the reference circle.
const INK: Rgba = Rgba::rgb(40, 40, 40);
/// The reference circle and axes.
const FRAME: Rgba = Rgba::rgb(170, 170, 170);

/// What the heading says besides the rose: the step it was measured at and the stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RoseCaption<'a> {
    /// The step.
    pub step: u64,
    /// The protocol's stage, if it has stages.
    pub stage: Option<&'a str>,
}

/// The SVG of the three roses of `rose` with the heading of `caption`, [`SIZE`] pixels.
pub fn to_svg(rose: &Rose, caption: &RoseCaption<'_>) -> String {
    let (width, height) = SIZE;
    let mut doc = SvgDocument::new(width, height, PAGE);
    let fabric = &rose.fabric;
    let stage = caption
        .stage
        .map_or(String::new(), |s| format!(" · stage {s}"));
    let heading = format!(
        "step {}{stage} · {} contacts · sin φ_SFF = {:.3}",
        caption.step,
        fabric.contacts,
        fabric.sin_phi_sff(rose.stress_direction)
    );
    doc.open_group("heading");
    doc.text(
        (0.5 * f64::from(width), 26.0),
        16.0,
        Anchor::Middle,
        INK,
        &heading,
    );
    doc.close_group();
    let column = f64::from(width) / 3.0;
    for (k, kind) in ROSES.iter().enumerate() {
        let centre = ((k as f64 + 0.5) * column, 200.0);
        draw_diagram(&mut doc, kind, rose, centre, 120.0);
    }
    doc.open_group("key");
    doc.text(
        (0.5 * f64::from(width), f64::from(height) - 12.0),
        12.0,
        Anchor::Middle,
        INK,
        KEY,
    );
    doc.close_group();
    doc.finish()
}

/// The PNG of [`to_svg`]'s document.
#[cfg(feature = "export-image")]
pub fn to_png(rose: &Rose, caption: &RoseCaption<'_>) -> Result<Vec<u8>, String> {
    super::raster::svg_to_png(&to_svg(rose, caption))
}

/// Draws the diagram of `kind` of `rose` centred at `centre` with outer radius `radius`
/// (pixels): its title, a reference circle and axes, the petals, the fit, the major direction
/// and its figures (each in its colour, if it has one).
fn draw_diagram(
    doc: &mut SvgDocument,
    kind: &RoseKind,
    rose: &Rose,
    centre: (f64, f64),
    radius: f64,
) {
    let diagram = kind.diagram(rose);
    let at = |p: DVec2| (centre.0 + p.x, centre.1 - p.y);
    doc.open_group(kind.id);
    doc.text(
        at(DVec2::new(0.0, radius + 20.0)),
        14.0,
        Anchor::Middle,
        INK,
        kind.title,
    );
    doc.circle(centre, radius, Paint::stroke(FRAME, 1.0));
    doc.line(at(-radius * DVec2::X), at(radius * DVec2::X), FRAME, 1.0);
    doc.line(at(-radius * DVec2::Y), at(radius * DVec2::Y), FRAME, 1.0);
    doc.open_group("petals");
    for (fill, outline) in diagram.petal_outlines(radius) {
        let paint = Paint::fill(fill.with_opacity(0.75)).with_stroke(fill, 0.5);
        doc.polygon(outline.into_iter().map(at), paint);
    }
    doc.close_group();
    doc.open_group("fit");
    if let Some((curve, [from, to])) = diagram.fit_and_major(radius) {
        doc.polyline(curve.into_iter().map(at), Paint::stroke(FIT_COLOUR, 1.5));
        doc.line(at(from), at(to), MAJOR_COLOUR, 1.5);
    }
    doc.close_group();
    for (k, (figure, colour)) in (kind.figures)(&rose.fabric).iter().enumerate() {
        let y = -radius - 30.0 - 18.0 * k as f64;
        let colour = colour.unwrap_or(INK);
        doc.text(at(DVec2::new(0.0, y)), 14.0, Anchor::Middle, colour, figure);
    }
    doc.close_group();
}

//! Rose plots as a file: the contact normals, the mean normal force f_n and the mean
//! tangential force f_t of the interparticle contacts by direction ([`Rose`]), each with its
//! fitted second-harmonic curve and its anisotropy printed, under a heading with the step and
//! the stage. SVG ([`to_svg`]) and PNG ([`to_png`], feature `export-image`).
//!
//! Directions are axes: a bin at θ is a petal at θ and θ + π, y up (the axial direction of a
//! biaxial test). The tangential rose shows the bins' |mean f_t| coloured by sign and the
//! magnitude of the fit. The document has one group per diagram (`rose-normals`,
//! `rose-normal-force`, `rose-tangential-force`), each with a `petals` group holding one
//! `<polygon>` per drawn petal and a `fit` group holding the fitted curve.

use std::f64::consts::PI;

use super::svg_doc::{Anchor, Paint, SvgDocument};
use crate::analysis::fabric::Rose;
use crate::draw::Rgba;

/// The bin count of an exported rose (bins over [0, π)).
pub const DEFAULT_BINS: usize = 18;

/// The picture's width and height, pixels: three diagrams side by side.
pub const SIZE: (u32, u32) = (960, 420);

/// Normal petals.
pub const NORMAL_FILL: Rgba = Rgba::rgb(70, 130, 200);
/// Normal force petals.
pub const NORMAL_FORCE_FILL: Rgba = Rgba::rgb(210, 120, 50);
/// Tangential force petals where the mean f_t is positive (along t = (−n_y, n_x), that is
/// counter-clockwise on particle j).
pub const POSITIVE_SHEAR_FILL: Rgba = Rgba::rgb(60, 170, 90);
/// Tangential force petals where the mean f_t is negative (clockwise on particle j).
pub const NEGATIVE_SHEAR_FILL: Rgba = Rgba::rgb(170, 80, 170);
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

/// Arc segments per radian of a petal's or the fit's outline.
const SEGMENTS_PER_RADIAN: f64 = 12.0;

/// What the heading says besides the rose: the step it was measured at and the stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RoseCaption<'a> {
    /// The step.
    pub step: u64,
    /// The protocol's stage, if it has stages.
    pub stage: Option<&'a str>,
}

/// One bin of a diagram: its direction, its length in the diagram's units and its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Petal {
    /// Bin centre, rad in [0, π).
    pub theta: f64,
    /// Length (≥ 0).
    pub length: f64,
    /// Fill colour.
    pub fill: Rgba,
}

/// A polar diagram: its group id, title, petals, fitted curve, major direction and the
/// figures printed under it.
struct Diagram<'a> {
    id: &'static str,
    title: &'static str,
    petals: Vec<Petal>,
    fit: &'a dyn Fn(f64) -> f64,
    major: f64,
    figures: Vec<String>,
}

/// The petals of `values` (one per bin of `rose`): lengths |value|, coloured by `fill` of the
/// value.
pub fn petals(rose: &Rose, values: &[f64], fill: impl Fn(f64) -> Rgba) -> Vec<Petal> {
    rose.bin_centres
        .iter()
        .zip(values)
        .map(|(&theta, &value)| Petal {
            theta,
            length: value.abs(),
            fill: fill(value),
        })
        .collect()
}

/// The colour of a tangential force petal: by the sign of the bin's mean f_t.
pub fn shear_fill(mean_ft: f64) -> Rgba {
    if mean_ft >= 0.0 {
        POSITIVE_SHEAR_FILL
    } else {
        NEGATIVE_SHEAR_FILL
    }
}

/// The outline of a petal: the circular sector at the origin of radius `length` from
/// θ − half_width to θ + half_width, as points (x, y) with y up.
pub fn petal_outline(theta: f64, half_width: f64, length: f64) -> Vec<(f64, f64)> {
    let segments = ((2.0 * half_width * SEGMENTS_PER_RADIAN).ceil() as usize).max(2);
    std::iter::once((0.0, 0.0))
        .chain((0..=segments).map(|k| {
            let angle = theta - half_width + 2.0 * half_width * k as f64 / segments as f64;
            (length * angle.cos(), length * angle.sin())
        }))
        .collect()
}

/// The three diagrams of `rose`.
fn diagrams<'a>(
    rose: &'a Rose,
    normal_fit: &'a dyn Fn(f64) -> f64,
    normal_force_fit: &'a dyn Fn(f64) -> f64,
    shear_fit: &'a dyn Fn(f64) -> f64,
) -> [Diagram<'a>; 3] {
    let fabric = &rose.fabric;
    [
        Diagram {
            id: "rose-normals",
            title: "contact normals",
            petals: petals(rose, &rose.normal_fraction, |_| NORMAL_FILL),
            fit: normal_fit,
            major: fabric.theta_a,
            figures: vec![
                format!("a = {:.3}", fabric.a),
                format!("θ_a = {:.1}°", fabric.theta_a.to_degrees()),
            ],
        },
        Diagram {
            id: "rose-normal-force",
            title: "mean normal force f_n",
            petals: petals(rose, &rose.mean_fn, |_| NORMAL_FORCE_FILL),
            fit: normal_force_fit,
            major: fabric.theta_n,
            figures: vec![
                format!("a_n = {:.3}", fabric.a_n),
                format!("θ_n = {:.1}°", fabric.theta_n.to_degrees()),
                format!("f0 = {:.4} kN", fabric.f0 * 1e-3),
            ],
        },
        Diagram {
            id: "rose-tangential-force",
            title: "mean tangential force |f_t|",
            petals: petals(rose, &rose.mean_ft, shear_fill),
            fit: shear_fit,
            major: fabric.theta_t,
            figures: vec![
                format!("a_t = {:.3}", fabric.a_t),
                format!("θ_t = {:.1}°", fabric.theta_t.to_degrees()),
            ],
        },
    ]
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
    let normal_fit = |theta| rose.fitted_normal_fraction(theta).max(0.0);
    let normal_force_fit = |theta| rose.fitted_mean_fn(theta).max(0.0);
    let shear_fit = |theta: f64| rose.fitted_mean_ft(theta).abs();
    let column = f64::from(width) / 3.0;
    let half_width = 0.5 * rose.bin_width();
    for (k, diagram) in diagrams(rose, &normal_fit, &normal_force_fit, &shear_fit)
        .iter()
        .enumerate()
    {
        let centre = ((k as f64 + 0.5) * column, 200.0);
        draw_diagram(
            &mut doc,
            diagram,
            centre,
            120.0,
            half_width,
            fabric.contacts,
        );
    }
    doc.finish()
}

/// The PNG of [`to_svg`]'s document.
#[cfg(feature = "export-image")]
pub fn to_png(rose: &Rose, caption: &RoseCaption<'_>) -> Result<Vec<u8>, String> {
    super::raster::svg_to_png(&to_svg(rose, caption))
}

/// Draws `diagram` centred at `centre` with outer radius `radius` (pixels): its title, a
/// reference circle and axes, the petals, the fit, the major direction and its figures.
fn draw_diagram(
    doc: &mut SvgDocument,
    diagram: &Diagram<'_>,
    centre: (f64, f64),
    radius: f64,
    half_width: f64,
    contacts: usize,
) {
    let at = |x: f64, y: f64| (centre.0 + x, centre.1 - y);
    doc.open_group(diagram.id);
    doc.text(
        at(0.0, radius + 20.0),
        14.0,
        Anchor::Middle,
        INK,
        diagram.title,
    );
    doc.circle(centre, radius, Paint::stroke(FRAME, 1.0));
    doc.line(at(-radius, 0.0), at(radius, 0.0), FRAME, 1.0);
    doc.line(at(0.0, -radius), at(0.0, radius), FRAME, 1.0);
    let extent = diagram
        .petals
        .iter()
        .map(|p| p.length)
        .chain((0..180).map(|k| (diagram.fit)(k as f64 * PI / 180.0)))
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max);
    doc.open_group("petals");
    let scale = if extent > 0.0 { radius / extent } else { 0.0 };
    for petal in &diagram.petals {
        let length = petal.length * scale;
        // Empty bins, and NaN lengths, have no petal.
        if length.is_nan() || length <= 0.0 {
            continue;
        }
        for theta in [petal.theta, petal.theta + PI] {
            let outline = petal_outline(theta, half_width, length);
            let paint = Paint::fill(petal.fill.with_opacity(0.75)).with_stroke(petal.fill, 0.5);
            doc.polygon(outline.into_iter().map(|(x, y)| at(x, y)), paint);
        }
    }
    doc.close_group();
    doc.open_group("fit");
    if contacts > 0 && scale > 0.0 {
        let steps = (2.0 * PI * SEGMENTS_PER_RADIAN).ceil() as usize;
        let curve = (0..=steps).map(|k| {
            let theta = 2.0 * PI * k as f64 / steps as f64;
            let r = (diagram.fit)(theta) * scale;
            let r = if r.is_finite() { r } else { 0.0 };
            at(r * theta.cos(), r * theta.sin())
        });
        doc.polyline(curve, Paint::stroke(FIT_COLOUR, 1.5));
        let (dx, dy) = (radius * diagram.major.cos(), radius * diagram.major.sin());
        doc.line(at(-dx, -dy), at(dx, dy), MAJOR_COLOUR, 1.5);
    }
    doc.close_group();
    for (k, figure) in diagram.figures.iter().enumerate() {
        let y = -radius - 30.0 - 18.0 * k as f64;
        doc.text(at(0.0, y), 14.0, Anchor::Middle, INK, figure);
    }
    doc.close_group();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_petal_is_the_sector_of_its_bin() {
        let outline = petal_outline(0.5 * PI, 0.1, 30.0);
        assert_eq!(outline[0], (0.0, 0.0));
        for &(x, y) in &outline[1..] {
            assert!((x.hypot(y) - 30.0).abs() < 1e-9);
            assert!((y.atan2(x) - 0.5 * PI).abs() <= 0.1 + 1e-9);
        }
        // It spans the whole bin, from one edge to the other.
        let (first, last) = (outline[1], *outline.last().unwrap());
        assert!(first.0 > 0.0 && last.0 < 0.0, "{first:?} {last:?}");
    }

    #[test]
    fn shear_petals_are_coloured_by_sign() {
        assert_eq!(shear_fill(1.0), POSITIVE_SHEAR_FILL);
        assert_eq!(shear_fill(-1.0), NEGATIVE_SHEAR_FILL);
    }
}

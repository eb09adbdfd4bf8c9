//! The rose diagrams, renderer-neutral: the contact normals, the mean normal force f_n and
//! the mean tangential force f_t of the interparticle contacts by direction
//! ([`Rose`](crate::analysis::fabric::Rose)), each as polar petals with its fitted
//! second-harmonic curve, its major direction and the figures printed beside it. One
//! definition ([`ROSES`]) for the viewer's rose panel (`app::roses`, egui) and the exported
//! file (`export::roses`, SVG and PNG), so that both show the same diagrams.
//!
//! Directions are axes: a bin at θ is a petal at θ and θ + π. Geometry is in the diagram's
//! own frame: origin at its centre, y up (the axial direction of a biaxial test), the outer
//! circle of radius `radius` standing for the largest petal or fit ([`RoseDiagram::extent`]).

use std::f64::consts::PI;

use glam::DVec2;

use super::Rgba;
use crate::analysis::fabric::{Fabric, Rose};

/// The bin count of a new rose panel, and of the roses `crumble run --roses-every` writes
/// (bins over [0, π)).
pub const DEFAULT_BINS: usize = 18;

/// Normal petals.
const NORMAL_FILL: Rgba = Rgba::rgb(70, 130, 200);
/// Normal force petals.
const NORMAL_FORCE_FILL: Rgba = Rgba::rgb(210, 120, 50);
/// Tangential force petals where the mean f_t is positive (along t = (−n_y, n_x), that is
/// counter-clockwise on particle j).
const POSITIVE_SHEAR_FILL: Rgba = Rgba::rgb(60, 170, 90);
/// Tangential force petals where the mean f_t is negative (clockwise on particle j).
const NEGATIVE_SHEAR_FILL: Rgba = Rgba::rgb(170, 80, 170);

/// Arc segments per radian of a petal's or the fit's outline.
const SEGMENTS_PER_RADIAN: f64 = 12.0;

/// One bin of a diagram: its direction, its length in the diagram's units and its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Petal {
    /// Bin centre, rad in [0, π).
    theta: f64,
    /// Length (≥ 0).
    length: f64,
    /// Fill colour.
    fill: Rgba,
}

/// A line of figures beside a diagram, in its colour if it has one (else the text colour).
pub type Figure = (String, Option<Rgba>);

/// One kind of rose diagram: what its petals and fit are, and the figures beside it.
pub struct RoseKind {
    /// A name for the diagram (the id of its group in an SVG).
    pub id: &'static str,
    /// The label above it.
    pub title: &'static str,
    /// The petal values, one per bin.
    pub values: fn(&Rose) -> &[f64],
    /// The colour of a petal of a value.
    pub fill: fn(f64) -> Rgba,
    /// The fitted curve's radius at θ (≥ 0), π-periodic, in the petals' units.
    pub fit: fn(&Rose, f64) -> f64,
    /// The fit's major direction, rad.
    pub major: fn(&Fabric) -> f64,
    /// The lines beside the diagram, each in its colour if it has one.
    pub figures: fn(&Fabric) -> Vec<Figure>,
}

/// The three diagrams, in the order they are shown: contact normals, mean f_n and mean |f_t|.
pub const ROSES: [RoseKind; 3] = [
    RoseKind {
        id: "rose-normals",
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
        id: "rose-normal-force",
        title: "mean normal force f_n",
        values: |rose| &rose.mean_fn,
        fill: |_| NORMAL_FORCE_FILL,
        fit: |rose, theta| rose.fitted_mean_fn(theta).max(0.0),
        major: |fabric| fabric.theta_n,
        figures: |fabric| {
            vec![
                (format!("a_n = {:.3}", fabric.a_n), None),
                (format!("θ_n = {:.1}°", fabric.theta_n.to_degrees()), None),
                (format!("f₀ = {:.3} kN", fabric.f0 * 1e-3), None),
            ]
        },
    },
    RoseKind {
        id: "rose-tangential-force",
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

/// What the petals, the curve and the line of every diagram are, for a key beside them.
pub const KEY: &str = "petals: the bins · curve: the fitted second harmonic · line: its major \
                       direction (for f_t, θ_t, where the fit changes sign)";

/// The colour of a tangential force petal: by the sign of the bin's mean f_t.
fn shear_fill(mean_ft: f64) -> Rgba {
    if mean_ft >= 0.0 {
        POSITIVE_SHEAR_FILL
    } else {
        NEGATIVE_SHEAR_FILL
    }
}

/// A diagram of one rose: its petals, fitted curve and major direction.
pub struct RoseDiagram<'a> {
    /// The petals, one per bin.
    petals: Vec<Petal>,
    /// Half the angular width of a petal, rad.
    half_width: f64,
    /// The fitted curve's radius at θ in the petals' units (≥ 0), π-periodic.
    fit: Box<dyn Fn(f64) -> f64 + 'a>,
    /// The major direction, rad.
    major: f64,
}

impl RoseKind {
    /// This kind's diagram of `rose` (a rose of no contacts has no fit to draw).
    pub fn diagram<'a>(&self, rose: &'a Rose) -> RoseDiagram<'a> {
        let fit = self.fit;
        let contacts = rose.fabric.contacts;
        RoseDiagram {
            petals: petals(rose, (self.values)(rose), self.fill),
            half_width: 0.5 * rose.bin_width(),
            fit: Box::new(move |theta| if contacts > 0 { fit(rose, theta) } else { 0.0 }),
            major: (self.major)(&rose.fabric),
        }
    }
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

    /// The petals drawn in a circle of `radius`: each drawn petal's fill and outline, twice
    /// per bin (at θ and θ + π). Empty bins, NaN lengths and a diagram with nothing to show
    /// have none.
    pub fn petal_outlines(&self, radius: f64) -> Vec<(Rgba, Vec<DVec2>)> {
        let Some(scale) = self.scale(radius) else {
            return Vec::new();
        };
        self.petals
            .iter()
            .filter(|petal| petal.length * scale > 0.0)
            .flat_map(|petal| {
                [petal.theta, petal.theta + PI].map(|theta| {
                    let outline = petal_outline(theta, self.half_width, petal.length * scale);
                    (petal.fill, outline)
                })
            })
            .collect()
    }

    /// The fitted curve drawn in a circle of `radius`, closed (its last point is its first),
    /// and the major direction as a diameter; `None` when there is nothing to show.
    pub fn fit_and_major(&self, radius: f64) -> Option<(Vec<DVec2>, [DVec2; 2])> {
        let scale = self.scale(radius)?;
        let steps = (2.0 * PI * SEGMENTS_PER_RADIAN).ceil() as usize;
        let curve = (0..=steps)
            .map(|k| {
                let theta = 2.0 * PI * k as f64 / steps as f64;
                let r = (self.fit)(theta) * scale;
                (if r.is_finite() { r } else { 0.0 }) * DVec2::from_angle(theta)
            })
            .collect();
        let major = radius * DVec2::from_angle(self.major);
        Some((curve, [-major, major]))
    }

    /// Radius per unit of the petals in a circle of `radius`, if there is anything to show.
    fn scale(&self, radius: f64) -> Option<f64> {
        let extent = self.extent();
        (extent > 0.0).then(|| radius / extent)
    }
}

/// The petals of `values` (one per bin of `rose`): lengths |value|, coloured by `fill` of the
/// value.
fn petals(rose: &Rose, values: &[f64], fill: impl Fn(f64) -> Rgba) -> Vec<Petal> {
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

/// The outline of a petal: the circular sector at the origin of radius `length` from
/// θ − half_width to θ + half_width, y up.
fn petal_outline(theta: f64, half_width: f64, length: f64) -> Vec<DVec2> {
    let segments = ((2.0 * half_width * SEGMENTS_PER_RADIAN).ceil() as usize).max(2);
    std::iter::once(DVec2::ZERO)
        .chain((0..=segments).map(|k| {
            let angle = theta - half_width + 2.0 * half_width * k as f64 / segments as f64;
            length * DVec2::from_angle(angle)
        }))
        .collect()
}

/// Roses for the tests of this module and of the viewer's panel.
#[cfg(test)]
pub(crate) mod testing {
    use glam::DVec2;

    use crate::analysis::fabric::{Rose, rose};
    use crate::analysis::stress::ContactRecord;

    /// An interparticle contact with this normal and normal force.
    fn contact(normal: DVec2, f_n: f64) -> ContactRecord {
        ContactRecord {
            body_i: 0,
            body_j: 1,
            particle_i: 0,
            particle_j: 1,
            wall: -1,
            point: DVec2::ZERO,
            normal: normal.normalize(),
            f_n,
            f_t: 0.0,
            branch: normal,
        }
    }

    /// The 18-bin rose of twelve contacts, ten of them with vertical normals.
    pub(crate) fn rose_of_vertical_normals() -> Rose {
        let mut records = vec![contact(DVec2::Y, 2.0); 10];
        records.extend([contact(DVec2::X, 1.0), contact(DVec2::new(1.0, 1.0), 1.0)]);
        rose(&records, 18)
    }
}

#[cfg(test)]
mod tests {
    use super::testing::rose_of_vertical_normals;
    use super::*;
    use crate::analysis::fabric::rose;

    #[test]
    fn a_petal_is_the_sector_of_its_bin() {
        let outline = petal_outline(0.5 * PI, 0.1, 30.0);
        assert_eq!(outline[0], DVec2::ZERO);
        for &p in &outline[1..] {
            assert!((p.length() - 30.0).abs() < 1e-9);
            assert!((p.y.atan2(p.x) - 0.5 * PI).abs() <= 0.1 + 1e-9);
        }
        // It spans the whole bin, from one edge to the other.
        let (first, last) = (outline[1], *outline.last().unwrap());
        assert!(first.x > 0.0 && last.x < 0.0, "{first:?} {last:?}");
    }

    #[test]
    fn shear_petals_are_coloured_by_sign() {
        assert_eq!(shear_fill(1.0), POSITIVE_SHEAR_FILL);
        assert_eq!(shear_fill(-1.0), NEGATIVE_SHEAR_FILL);
    }

    /// Most normals vertical: the longest petals point up and down, reach the outer circle
    /// with the fit, and the major direction is vertical.
    #[test]
    fn the_normal_rose_of_vertical_normals_is_longest_upwards() {
        let rose = rose_of_vertical_normals();
        let diagram = ROSES[0].diagram(&rose);
        let outlines = diagram.petal_outlines(50.0);
        // Three bins filled, each drawn twice.
        assert_eq!(outlines.len(), 6);
        let (curve, major) = diagram.fit_and_major(50.0).unwrap();
        let farthest = outlines
            .iter()
            .flat_map(|(_, outline)| outline.iter())
            .chain(&curve)
            .max_by(|p, q| p.length().total_cmp(&q.length()))
            .unwrap();
        assert!((farthest.length() - 50.0).abs() < 1e-9, "{farthest:?}");
        assert!(farthest.x.abs() < 10.0, "{farthest:?} not vertical");
        assert_eq!(curve.first(), curve.last(), "the curve is closed");
        assert!(major[1].x.abs() < 5.0 && major[1].y > 49.0, "{major:?}");
    }

    #[test]
    fn a_rose_without_contacts_draws_nothing() {
        let rose = rose(&[], 18);
        for kind in &ROSES {
            let diagram = kind.diagram(&rose);
            assert!(diagram.petal_outlines(50.0).is_empty(), "{}", kind.id);
            assert!(diagram.fit_and_major(50.0).is_none(), "{}", kind.id);
        }
    }
}

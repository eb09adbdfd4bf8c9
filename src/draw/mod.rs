//! The draw list: what the screen (and, later, SVG and PNG export) shows of a [`World`], in
//! world coordinates and backend-neutral colours (docs/ARCHITECTURE.md, "Rendering"). No GUI code.
//!
//! [`DrawList::of_world`] turns the bodies, bonds, contacts and walls into filled polygons,
//! line segments, markers and labels, coloured by bond state:
//! - each intact base particle one calm colour ([`colour::base_colour`]); the sub-particles of
//!   a base particle with broken bonds take one fragment colour per fragment
//!   ([`colour::fragment_colour`]);
//! - intact bonds as short segments along their common edge, coloured by utilisation
//!   (stress/strength, [`colour::utilisation_colour`]);
//! - a bond that broke less than [`BREAK_FADE_STEPS`] steps ago as a segment and a marker in
//!   its mode's colour ([`colour::break_colour`]), fading out;
//! - optional layers ([`Layers`]): force chains, contact normals and particle ids;
//! - walls as thick lines over their loaded span (a biaxial box's walls meet at its corners),
//!   and the selected body's cluster outlined.

pub mod colour;
pub mod plot;
pub mod rose;

use glam::DVec2;

use crate::sim::{BreakMode, Clusters, Wall, WallSpan, World};
pub use colour::Rgba;

/// Steps over which the mark of a broken bond fades out.
pub const BREAK_FADE_STEPS: u64 = 2000;

/// Widest force chain (the largest normal force), screen points.
pub const FORCE_CHAIN_MAX_WIDTH_PX: f32 = 7.0;

/// Which optional layers to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    /// Intact bonds coloured by utilisation, and recent breaks marked by mode.
    pub bond_utilisation: bool,
    /// A line between the centroids of each contact, width ∝ normal force.
    pub force_chains: bool,
    /// A short arrow along the normal at each contact point.
    pub contact_normals: bool,
    /// The body index at each centroid.
    pub particle_ids: bool,
}

impl Default for Layers {
    /// Bonds on; force chains, contact normals and ids off.
    fn default() -> Self {
        Self {
            bond_utilisation: true,
            force_chains: false,
            contact_normals: false,
            particle_ids: false,
        }
    }
}

impl Layers {
    /// Every layer on.
    pub const ALL: Self = Self {
        bond_utilisation: true,
        force_chains: true,
        contact_normals: true,
        particle_ids: true,
    };
}

/// A line width or outline on screen: colour and width in screen points (it does not scale
/// with the zoom).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// Width, screen points.
    pub width_px: f32,
    /// Colour.
    pub colour: Rgba,
}

/// One body's polygon.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawPolygon {
    /// Index of the body in the world.
    pub body: usize,
    /// Its vertices in world coordinates, m, counter-clockwise.
    pub vertices: Vec<DVec2>,
    /// Fill colour (by bond state).
    pub fill: Rgba,
    /// Outline.
    pub outline: Stroke,
}

/// What a segment stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentKind {
    /// A wall.
    Wall,
    /// An intact bond, coloured by utilisation.
    Bond,
    /// A bond that broke recently, coloured by its mode.
    BrokenBond(BreakMode),
    /// A force chain link between contacting bodies (or a body and a wall).
    ForceChain,
}

/// A straight line in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// One end, m.
    pub a: DVec2,
    /// The other end, m.
    pub b: DVec2,
    /// Colour and width.
    pub stroke: Stroke,
    /// What it stands for.
    pub kind: SegmentKind,
}

/// An arrow in world coordinates (contact normals).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Where it starts, m.
    pub tail: DVec2,
    /// Where its head points, m.
    pub tip: DVec2,
    /// Colour and width.
    pub stroke: Stroke,
}

/// The glyph of a marker: one per break mode, so modes read without colour too.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    /// A ring (tension).
    Ring,
    /// A square (compression).
    Square,
    /// A cross (shear).
    Cross,
}

impl MarkerShape {
    /// The glyph marking a break in `mode`.
    pub fn of_break(mode: BreakMode) -> Self {
        match mode {
            BreakMode::Tension => Self::Ring,
            BreakMode::Compression => Self::Square,
            BreakMode::Shear => Self::Cross,
        }
    }
}

/// A fixed-size glyph at a world point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    /// Where, m.
    pub at: DVec2,
    /// Which glyph.
    pub shape: MarkerShape,
    /// Its half-size, screen points.
    pub radius_px: f32,
    /// Its colour.
    pub colour: Rgba,
}

/// Text centred at a world point.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Where, m.
    pub at: DVec2,
    /// The text.
    pub text: String,
    /// Its colour.
    pub colour: Rgba,
}

/// An axis-aligned box in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    /// The lower-left corner, m.
    pub min: DVec2,
    /// The upper-right corner, m.
    pub max: DVec2,
}

impl Extent {
    /// The smallest box around `points`; `None` if there are none (or none finite).
    pub fn around(points: impl IntoIterator<Item = DVec2>) -> Option<Self> {
        points
            .into_iter()
            .filter(|p| p.is_finite())
            .fold(None, |extent: Option<Self>, p| {
                Some(match extent {
                    Some(e) => Self {
                        min: e.min.min(p),
                        max: e.max.max(p),
                    },
                    None => Self { min: p, max: p },
                })
            })
    }

    /// The box grown by `margin` on every side, m.
    pub fn grown(self, margin: f64) -> Self {
        Self {
            min: self.min - DVec2::splat(margin),
            max: self.max + DVec2::splat(margin),
        }
    }

    /// Its centre, m.
    pub fn centre(&self) -> DVec2 {
        0.5 * (self.min + self.max)
    }

    /// Its width and height, m.
    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }

    /// The part of the infinite line through `point` along `direction` inside the box, if it
    /// crosses it (Liang–Barsky clipping).
    pub fn clip_line(&self, point: DVec2, direction: DVec2) -> Option<(DVec2, DVec2)> {
        let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
        for axis in 0..2 {
            let (p, d) = (point[axis], direction[axis]);
            let (lo, hi) = (self.min[axis], self.max[axis]);
            if d == 0.0 {
                if p < lo || p > hi {
                    return None;
                }
            } else {
                let (t0, t1) = ((lo - p) / d, (hi - p) / d);
                low = low.max(t0.min(t1));
                high = high.min(t0.max(t1));
            }
        }
        (low.is_finite() && high.is_finite() && low <= high)
            .then(|| (point + direction * low, point + direction * high))
    }
}

/// Everything to draw, in drawing order within each list: polygons (fills, then outlines),
/// segments, arrows, markers, highlights, labels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawList {
    /// One polygon per body, in body order (later ones on top).
    pub polygons: Vec<DrawPolygon>,
    /// Walls, bonds, broken bonds and force chains.
    pub segments: Vec<Segment>,
    /// Contact normals.
    pub arrows: Vec<Arrow>,
    /// Glyphs of recent bond failures.
    pub markers: Vec<Marker>,
    /// Outlines drawn over everything else: the selected body and the rest of its cluster.
    pub highlights: Vec<DrawPolygon>,
    /// Particle ids.
    pub labels: Vec<Label>,
    /// The box around the bodies and the walls as drawn: what "fit" shows.
    pub extent: Option<Extent>,
}

impl DrawList {
    /// The draw list of `world` with the optional `layers`, outlining body `selection` and the
    /// rest of its cluster (an index out of range selects nothing).
    pub fn of_world(world: &World, layers: &Layers, selection: Option<usize>) -> Self {
        let clusters = world.clusters();
        let mut list = Self {
            polygons: body_polygons(world, &clusters),
            ..Self::default()
        };
        let walls = wall_lines(world, &list.polygons);
        list.extent = scene_extent(&list.polygons, &walls);
        list.segments.extend(walls);
        if layers.force_chains {
            list.segments.extend(force_chains(world));
        }
        if layers.bond_utilisation {
            list.segments.extend(intact_bonds(world));
            let (segments, markers) = recent_breaks(world);
            list.segments.extend(segments);
            list.markers = markers;
        }
        if layers.contact_normals {
            list.arrows = contact_normals(world);
        }
        if let Some(selected) = selection.filter(|&k| k < world.bodies().len()) {
            list.highlights = selection_outlines(&list.polygons, &clusters, selected);
        }
        if layers.particle_ids {
            list.labels = particle_ids(world);
        }
        list
    }

    /// The body whose polygon contains world point `point`: the topmost (last drawn) if several
    /// do, `None` on empty space.
    pub fn body_at(&self, point: DVec2) -> Option<usize> {
        self.polygons
            .iter()
            .rev()
            .find(|p| convex_polygon_contains(&p.vertices, point))
            .map(|p| p.body)
    }
}

/// Whether `point` lies inside (or on the edge of) the convex counter-clockwise polygon
/// `vertices`: on the left of every edge.
pub fn convex_polygon_contains(vertices: &[DVec2], point: DVec2) -> bool {
    vertices.len() >= 3
        && vertices
            .iter()
            .zip(vertices.iter().cycle().skip(1))
            .all(|(&a, &b)| (b - a).perp_dot(point - a) >= 0.0)
}

/// One entry of the legend: a colour swatch and what it means.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// The swatch.
    pub colour: Rgba,
    /// What it means.
    pub text: String,
}

/// The legend of a draw list with `layers`: only the entries of layers that are on.
pub fn legend(layers: &Layers) -> Vec<LegendEntry> {
    let entry = |colour, text: &str| LegendEntry {
        colour,
        text: text.to_owned(),
    };
    let mut entries = vec![
        entry(colour::base_colour(0), "intact particle"),
        entry(
            colour::fragment_colour(0, 0),
            "fragment of a broken particle",
        ),
        entry(colour::WALL, "wall"),
    ];
    if layers.bond_utilisation {
        entries.extend([
            entry(colour::utilisation_colour(0.0), "bond, utilisation 0"),
            entry(colour::utilisation_colour(0.5), "bond, utilisation ½"),
            entry(colour::utilisation_colour(1.0), "bond, utilisation 1"),
        ]);
        entries.extend(BreakMode::ALL.map(|mode| {
            entry(
                colour::break_colour(mode),
                &format!(
                    "broke in {} ({})",
                    mode.name(),
                    match MarkerShape::of_break(mode) {
                        MarkerShape::Ring => "ring",
                        MarkerShape::Square => "square",
                        MarkerShape::Cross => "cross",
                    }
                ),
            )
        }));
    }
    if layers.force_chains {
        entries.push(entry(
            colour::FORCE_CHAIN,
            "force chain, width ∝ normal force",
        ));
    }
    if layers.contact_normals {
        entries.push(entry(colour::CONTACT_NORMAL, "contact normal"));
    }
    entries.push(entry(colour::SELECTED, "selected body"));
    entries.push(entry(colour::SELECTED_CLUSTER, "rest of its particle"));
    entries
}

/// Which base particles have at least one broken bond, indexed by base id.
fn broken_bases(world: &World) -> Vec<bool> {
    let count = world
        .bodies()
        .iter()
        .map(|b| b.base as usize + 1)
        .max()
        .unwrap_or(0);
    let mut broken = vec![false; count];
    for bond in world.bonds().iter().filter(|b| !b.is_intact()) {
        if let Some(flag) = broken.get_mut(bond.base as usize) {
            *flag = true;
        }
    }
    broken
}

/// For each body of a base particle in `broken`, the rank of its cluster among the clusters of
/// that base particle (0, 1, … in order of each cluster's lowest body); 0 for the others.
fn fragment_ranks(world: &World, clusters: &Clusters, broken: &[bool]) -> Vec<usize> {
    // Clusters are numbered in order of their lowest body, so walking the bodies in order
    // meets each base's fragments in rank order.
    let mut seen: std::collections::HashMap<u32, Vec<u32>> = std::collections::HashMap::new();
    world
        .bodies()
        .iter()
        .enumerate()
        .map(|(k, body)| {
            if !broken.get(body.base as usize).copied().unwrap_or(false) {
                return 0;
            }
            let label = clusters.label(k);
            let fragments = seen.entry(body.base).or_default();
            match fragments.iter().position(|&l| l == label) {
                Some(rank) => rank,
                None => {
                    fragments.push(label);
                    fragments.len() - 1
                }
            }
        })
        .collect()
}

/// The bodies' polygons, filled by bond state: an intact base particle in its calm colour, a
/// piece of a broken one in its fragment's colour.
fn body_polygons(world: &World, clusters: &Clusters) -> Vec<DrawPolygon> {
    let broken = broken_bases(world);
    let ranks = fragment_ranks(world, clusters, &broken);
    world
        .bodies()
        .iter()
        .enumerate()
        .map(|(k, body)| {
            let base = body.base;
            let fill = if broken.get(base as usize).copied().unwrap_or(false) {
                colour::fragment_colour(base, ranks[k])
            } else {
                colour::base_colour(base)
            };
            let mut vertices = Vec::with_capacity(body.local_vertices.len());
            body.world_vertices_into(&mut vertices);
            DrawPolygon {
                body: k,
                vertices,
                fill,
                outline: Stroke {
                    width_px: 0.7,
                    colour: fill.darker(0.55),
                },
            }
        })
        .collect()
}

/// The box around the body polygons and the walls as drawn, grown by 2 % of its larger side
/// (or by 0.5 m if it is a single point).
fn scene_extent(polygons: &[DrawPolygon], walls: &[Segment]) -> Option<Extent> {
    let points = polygons
        .iter()
        .flat_map(|p| p.vertices.iter().copied())
        .chain(walls.iter().flat_map(|s| [s.a, s.b]));
    let extent = Extent::around(points)?;
    let side = extent.size().max_element();
    Some(extent.grown(if side > 0.0 { 0.02 * side } else { 0.5 }))
}

/// Each wall's face as a thick line over its loaded span ([`wall_span`]).
fn wall_lines(world: &World, polygons: &[DrawPolygon]) -> Vec<Segment> {
    let vertices = polygons.iter().flat_map(|p| p.vertices.iter().copied());
    let points = vertices.chain(world.walls().iter().map(|w| w.point));
    let Some(around) = Extent::around(points).map(|e| {
        e.grown(if e.size().max_element() > 0.0 {
            0.0
        } else {
            0.5
        })
    }) else {
        return Vec::new();
    };
    world
        .walls()
        .iter()
        .filter_map(|wall| {
            let (a, b) = wall_span(world.walls(), wall, around)?;
            Some(Segment {
                a,
                b,
                stroke: Stroke {
                    width_px: 3.0,
                    colour: colour::WALL,
                },
                kind: SegmentKind::Wall,
            })
        })
        .collect()
}

/// The ends of the loaded part of `wall`'s face (one of `walls`): between the faces of the two
/// walls it spans (a lateral wall of a biaxial box between the platens), or its fixed length
/// centred across from the middle of `around` (the box around the bodies and the walls'
/// points); a wall without a span (or whose span walls are parallel to it) across `around`.
fn wall_span(walls: &[Wall], wall: &Wall, around: Extent) -> Option<(DVec2, DVec2)> {
    let along = wall.normal.perp();
    let spanned = match wall.span {
        WallSpan::BetweenWalls(a, b) => walls
            .get(a)
            .zip(walls.get(b))
            .and_then(|(a, b)| Some((face_meets(wall, a)?, face_meets(wall, b)?))),
        WallSpan::Fixed(length) if length > 0.0 && length.is_finite() => {
            let middle = wall.point + along * (around.centre() - wall.point).dot(along);
            Some((middle - along * 0.5 * length, middle + along * 0.5 * length))
        }
        WallSpan::Fixed(_) => None,
    };
    spanned.or_else(|| around.clip_line(wall.point, along))
}

/// Where the face of `wall` meets the line of `other`'s face (`None` if they are parallel).
fn face_meets(wall: &Wall, other: &Wall) -> Option<DVec2> {
    let along = wall.normal.perp();
    let across = along.dot(other.normal);
    if across.abs() < 1e-9 {
        return None;
    }
    let t = (other.point - wall.point).dot(other.normal) / across;
    Some(wall.point + along * t).filter(|p| p.is_finite())
}

/// Each intact bond as a short segment along its common edge (80 % of L_b, centred at the bond
/// point), coloured by its governing utilisation.
fn intact_bonds(world: &World) -> impl Iterator<Item = Segment> + '_ {
    world
        .bonds()
        .iter()
        .enumerate()
        .filter(|(_, bond)| bond.is_intact())
        .map(|(k, bond)| {
            let (_, utilisation) = bond.utilisation(&world.bond_stresses(k)).governing();
            let (a, b) = world.bond_edge(k, DRAWN_EDGE_FRACTION);
            Segment {
                a,
                b,
                stroke: Stroke {
                    width_px: 2.0,
                    colour: colour::utilisation_colour(utilisation),
                },
                kind: SegmentKind::Bond,
            }
        })
}

/// The share of a bond's common edge drawn for it (centred at the bond point).
const DRAWN_EDGE_FRACTION: f64 = 0.8;

/// The bonds that broke in the last [`BREAK_FADE_STEPS`] steps: a segment along the edge and a
/// marker at its centre, in the mode's colour, fading with age.
fn recent_breaks(world: &World) -> (Vec<Segment>, Vec<Marker>) {
    let now = world.step_count();
    let recent = world
        .breaks()
        .iter()
        .rev()
        .take_while(|event| now.saturating_sub(event.step) < BREAK_FADE_STEPS);
    let mut segments = Vec::new();
    let mut markers = Vec::new();
    for event in recent {
        if event.bond >= world.bonds().len() {
            continue;
        }
        let age = now.saturating_sub(event.step) as f64 / BREAK_FADE_STEPS as f64;
        let colour = colour::break_colour(event.mode).with_opacity(1.0 - age);
        let (a, b) = world.bond_edge(event.bond, DRAWN_EDGE_FRACTION);
        segments.push(Segment {
            a,
            b,
            stroke: Stroke {
                width_px: 2.5,
                colour,
            },
            kind: SegmentKind::BrokenBond(event.mode),
        });
        markers.push(Marker {
            at: 0.5 * (a + b),
            shape: MarkerShape::of_break(event.mode),
            radius_px: 5.0,
            colour,
        });
    }
    (segments, markers)
}

/// Each contact of the last step as a line between the two centroids (to the contact point,
/// for a wall), width ∝ normal force: [`FORCE_CHAIN_MAX_WIDTH_PX`] for the largest.
fn force_chains(world: &World) -> Vec<Segment> {
    let bodies = world.bodies();
    let links = world
        .contacts()
        .iter()
        .map(|c| {
            (
                bodies[c.i as usize].position,
                bodies[c.j as usize].position,
                c.normal_force,
            )
        })
        .chain(
            world
                .wall_contacts()
                .iter()
                .map(|c| (bodies[c.i as usize].position, c.point, c.normal_force)),
        );
    let largest = world
        .contacts()
        .iter()
        .chain(world.wall_contacts())
        .map(|c| c.normal_force)
        .filter(|f| f.is_finite())
        .fold(0.0, f64::max);
    if largest <= 0.0 {
        return Vec::new();
    }
    links
        .filter(|&(_, _, force)| force > 0.0 && force.is_finite())
        .map(|(a, b, force)| Segment {
            a,
            b,
            stroke: Stroke {
                width_px: force_chain_width(force, largest),
                colour: colour::FORCE_CHAIN,
            },
            kind: SegmentKind::ForceChain,
        })
        .collect()
}

/// Width of a force chain link carrying normal force `force` when the largest is `largest`,
/// screen points: proportional, [`FORCE_CHAIN_MAX_WIDTH_PX`] at the largest.
pub fn force_chain_width(force: f64, largest: f64) -> f32 {
    (f64::from(FORCE_CHAIN_MAX_WIDTH_PX) * (force / largest).clamp(0.0, 1.0)) as f32
}

/// An arrow along the normal at each contact point, half the smaller body's radius long
/// (pointing into body j, or into the body for a wall contact).
fn contact_normals(world: &World) -> Vec<Arrow> {
    let bodies = world.bodies();
    let arrow = |point: DVec2, normal: DVec2, length: f64| Arrow {
        tail: point,
        tip: point + normal * length,
        stroke: Stroke {
            width_px: 1.2,
            colour: colour::CONTACT_NORMAL,
        },
    };
    let body_contacts = world.contacts().iter().map(|c| {
        let radius = bodies[c.i as usize].radius.min(bodies[c.j as usize].radius);
        arrow(c.point, c.normal, 0.5 * radius)
    });
    let wall_contacts = world
        .wall_contacts()
        .iter()
        .map(|c| arrow(c.point, c.normal, 0.5 * bodies[c.i as usize].radius));
    body_contacts.chain(wall_contacts).collect()
}

/// Outlines of the selected body (white, on top) and of the other bodies of its cluster.
fn selection_outlines(
    polygons: &[DrawPolygon],
    clusters: &Clusters,
    selected: usize,
) -> Vec<DrawPolygon> {
    let cluster = clusters.label(selected);
    let outline = |polygon: &DrawPolygon, colour, width_px| DrawPolygon {
        outline: Stroke { width_px, colour },
        ..polygon.clone()
    };
    let mut outlines: Vec<DrawPolygon> = polygons
        .iter()
        .filter(|p| p.body != selected && clusters.label(p.body) == cluster)
        .map(|p| outline(p, colour::SELECTED_CLUSTER, 1.5))
        .collect();
    outlines.push(outline(&polygons[selected], colour::SELECTED, 2.5));
    outlines
}

/// The body index at each centroid.
fn particle_ids(world: &World) -> Vec<Label> {
    world
        .bodies()
        .iter()
        .enumerate()
        .map(|(k, body)| Label {
            at: body.position,
            text: k.to_string(),
            colour: colour::LABEL,
        })
        .collect()
}

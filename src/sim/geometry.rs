//! Polygon geometry: area, centroid and inertia of a polygon, convexity checks, and the
//! overlap region of two convex polygons (or of a polygon and a half-plane) together with the
//! points where their boundaries cross.
//!
//! The overlap is built in fixed-capacity buffers (no heap allocation), since it runs once per
//! candidate contact pair per step; only an overlap whose boundaries cross more than twice (a
//! rare, degenerate case) collects its crossing points into a `Vec` to pick the chord.

use glam::DVec2;

/// Largest vertex count of one polygon accepted by the engine. Scene validation enforces it.
pub const MAX_POLYGON_VERTICES: usize = 32;

/// Capacity of an overlap polygon: the overlap of an n-gon and an m-gon (and every
/// intermediate polygon of the clipping) has at most n + m vertices.
const CAP: usize = 2 * MAX_POLYGON_VERTICES;

/// Area, centroid and polar second moment of area of a polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaProperties {
    /// Signed area (positive for a counter-clockwise polygon), m².
    pub area: f64,
    /// Centroid of the area, m.
    pub centroid: DVec2,
    /// Polar second moment of area about the centroid, ∫ r² dA, m⁴.
    pub polar_moment: f64,
}

/// Area, centroid and polar second moment of a simple polygon, by the shoelace formulas:
/// A = ½ Σ (pᵢ × pᵢ₊₁), c = Σ (pᵢ + pᵢ₊₁)(pᵢ × pᵢ₊₁) / 6A,
/// J₀ = Σ (pᵢ × pᵢ₊₁)(pᵢ·pᵢ + pᵢ·pᵢ₊₁ + pᵢ₊₁·pᵢ₊₁) / 12, then J_c = J₀ − A|c|².
///
/// Vertices are shifted to the first vertex before summing, which keeps the result accurate
/// for small polygons far from the origin.
pub fn area_properties(vertices: &[DVec2]) -> AreaProperties {
    let Some(&origin) = vertices.first() else {
        return AreaProperties {
            area: 0.0,
            centroid: DVec2::ZERO,
            polar_moment: 0.0,
        };
    };
    let mut twice_area = 0.0;
    let mut centroid_sum = DVec2::ZERO;
    let mut moment_sum = 0.0;
    let mut p = vertices[vertices.len() - 1] - origin;
    for &vertex in vertices {
        let q = vertex - origin;
        let cross = p.perp_dot(q);
        twice_area += cross;
        centroid_sum += (p + q) * cross;
        moment_sum += cross * (p.dot(p) + p.dot(q) + q.dot(q));
        p = q;
    }
    let area = 0.5 * twice_area;
    if area == 0.0 {
        return AreaProperties {
            area,
            centroid: origin,
            polar_moment: 0.0,
        };
    }
    let local_centroid = centroid_sum / (3.0 * twice_area);
    let polar_about_origin = moment_sum / 12.0;
    AreaProperties {
        area,
        centroid: origin + local_centroid,
        polar_moment: polar_about_origin - area * local_centroid.length_squared(),
    }
}

/// Area and centroid of a polygon (the part of [`area_properties`] an overlap needs).
pub fn area_centroid(vertices: &[DVec2]) -> (f64, DVec2) {
    let origin = vertices[0];
    let mut twice_area = 0.0;
    let mut centroid_sum = DVec2::ZERO;
    let mut p = DVec2::ZERO;
    for &vertex in &vertices[1..] {
        let q = vertex - origin;
        let cross = p.perp_dot(q);
        twice_area += cross;
        centroid_sum += (p + q) * cross;
        p = q;
    }
    if twice_area == 0.0 {
        return (0.0, origin);
    }
    (0.5 * twice_area, origin + centroid_sum / (3.0 * twice_area))
}

/// What makes a vertex list unusable as a rigid convex body.
#[derive(Clone, Debug, PartialEq)]
pub enum PolygonProblem {
    /// Fewer than three vertices.
    TooFewVertices(usize),
    /// More than [`MAX_POLYGON_VERTICES`] vertices.
    TooManyVertices(usize),
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// The polygon encloses no area.
    ZeroArea,
    /// The vertices run clockwise; the engine wants counter-clockwise.
    Clockwise,
    /// Vertex `index` lies on the line through its neighbours (or repeats one).
    Collinear(usize),
    /// The polygon turns the wrong way at vertex `index`.
    NonConvex(usize),
}

impl std::fmt::Display for PolygonProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooFewVertices(n) => write!(f, "a polygon needs at least 3 vertices, got {n}"),
            Self::TooManyVertices(n) => write!(
                f,
                "a polygon may have at most {MAX_POLYGON_VERTICES} vertices, got {n}"
            ),
            Self::NonFinite => write!(f, "a vertex coordinate is not a finite number"),
            Self::ZeroArea => write!(f, "the polygon has zero area"),
            Self::Clockwise => write!(f, "the vertices run clockwise; list them counter-clockwise"),
            Self::Collinear(i) => write!(
                f,
                "vertex {i} is collinear with its neighbours (or repeats one); remove it"
            ),
            Self::NonConvex(i) => write!(f, "the polygon is not convex at vertex {i}"),
        }
    }
}

/// Checks that `vertices` form a strictly convex, counter-clockwise polygon of positive area.
///
/// A vertex counts as collinear when the turn there is below 1e-9 of the product of its two
/// edge lengths (an angle below about 1e-9 rad).
pub fn check_convex_polygon(vertices: &[DVec2]) -> Result<(), PolygonProblem> {
    let n = vertices.len();
    if n < 3 {
        return Err(PolygonProblem::TooFewVertices(n));
    }
    if n > MAX_POLYGON_VERTICES {
        return Err(PolygonProblem::TooManyVertices(n));
    }
    if vertices.iter().any(|v| !v.is_finite()) {
        return Err(PolygonProblem::NonFinite);
    }
    let area = area_properties(vertices).area;
    let scale = vertices
        .iter()
        .map(|v| (*v - vertices[0]).length_squared())
        .fold(0.0, f64::max);
    if area.abs() <= 1e-12 * scale {
        return Err(PolygonProblem::ZeroArea);
    }
    if area < 0.0 {
        return Err(PolygonProblem::Clockwise);
    }
    for i in 0..n {
        let prev = vertices[(i + n - 1) % n];
        let here = vertices[i];
        let next = vertices[(i + 1) % n];
        let e_in = here - prev;
        let e_out = next - here;
        let turn = e_in.perp_dot(e_out);
        let tolerance = 1e-9 * e_in.length() * e_out.length();
        if turn.abs() <= tolerance {
            return Err(PolygonProblem::Collinear(i));
        }
        if turn < 0.0 {
            return Err(PolygonProblem::NonConvex(i));
        }
    }
    // Positive turns everywhere and positive area still allow a star that winds twice.
    let total_turn: f64 = (0..n)
        .map(|i| {
            let e_in = vertices[i] - vertices[(i + n - 1) % n];
            let e_out = vertices[(i + 1) % n] - vertices[i];
            e_in.perp_dot(e_out).atan2(e_in.dot(e_out))
        })
        .sum();
    if total_turn > 3.0 * std::f64::consts::PI {
        return Err(PolygonProblem::NonConvex(0));
    }
    Ok(())
}

/// The overlap region of two convex polygons (or of a polygon and a wall's half-plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// Area of the overlap region, m².
    pub area: f64,
    /// Centroid of the overlap region.
    pub centroid: DVec2,
    /// The two points where the boundaries cross, when there are at least two (with more than
    /// two, the pair farthest apart). `None` when one polygon lies inside the other.
    pub chord: Option<(DVec2, DVec2)>,
}

/// Which polygon an edge of the overlap region comes from.
#[derive(Clone, Copy, PartialEq, Eq)]
enum EdgeOwner {
    Subject,
    Clip,
}

/// Owners of the edges of an unclipped input polygon (as many as an overlap polygon can have).
const SUBJECT_EDGES: [EdgeOwner; CAP] = [EdgeOwner::Subject; CAP];

/// A polygon under construction whose vertices remember the owner of their outgoing edge.
struct TaggedPolygon {
    points: [DVec2; CAP],
    owners: [EdgeOwner; CAP],
    len: usize,
}

impl TaggedPolygon {
    fn empty() -> Self {
        Self {
            points: [DVec2::ZERO; CAP],
            owners: [EdgeOwner::Subject; CAP],
            len: 0,
        }
    }

    /// Area, centroid and the boundary-crossing chord of the finished overlap polygon.
    #[inline(always)]
    fn overlap(&self) -> Option<Overlap> {
        overlap_of(&self.points[..self.len], &self.owners[..self.len])
    }
}

/// Sutherland–Hodgman step: the part of the polygon (`points`, with the owner of each
/// vertex's outgoing edge in `owners`) on the left of the directed line through `origin` along
/// `direction`, written to `out`. Edges created along the line belong to the clip polygon.
/// Returns `false`, leaving `out` untouched, when every vertex is already on the left.
#[inline]
fn clip_by_line(
    points: &[DVec2],
    owners: &[EdgeOwner],
    origin: DVec2,
    direction: DVec2,
    out: &mut TaggedPolygon,
) -> bool {
    let side = |p: DVec2| direction.perp_dot(p - origin);
    if points.iter().all(|&p| side(p) >= 0.0) {
        return false;
    }
    let n = points.len();
    let mut len = 0;
    let mut push = |point: DVec2, owner: EdgeOwner| {
        // n + m is never exceeded for convex inputs; a degenerate extra vertex is dropped.
        if len < CAP {
            out.points[len] = point;
            out.owners[len] = owner;
            len += 1;
        }
    };
    let mut current = points[n - 1];
    let mut current_side = side(current);
    let mut current_owner = owners[n - 1];
    for k in 0..n {
        let next = points[k];
        let next_side = side(next);
        let crossing = || current + (next - current) * (current_side / (current_side - next_side));
        if current_side >= 0.0 {
            if next_side < 0.0 {
                // Leaving: the edge up to the exit point keeps its owner; the boundary then runs
                // along the clip line.
                push(crossing(), EdgeOwner::Clip);
            }
        } else if next_side >= 0.0 {
            // Entering: from the entry point the boundary follows the original edge.
            push(crossing(), current_owner);
        }
        if next_side >= 0.0 {
            push(next, owners[k]);
        }
        current = next;
        current_side = next_side;
        current_owner = owners[k];
    }
    out.len = len;
    true
}

/// Area, centroid and boundary-crossing chord of an overlap polygon whose vertices carry the
/// owner of their outgoing edge.
fn overlap_of(points: &[DVec2], owners: &[EdgeOwner]) -> Option<Overlap> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let (area, centroid) = area_centroid(points);
    if area <= 0.0 {
        return None;
    }
    // A vertex where the boundary switches from one polygon's edges to the other's is a point
    // where the two boundaries cross.
    let mut first_pair: [DVec2; 2] = [DVec2::ZERO; 2];
    let mut count = 0;
    let mut incoming = owners[n - 1];
    for k in 0..n {
        if incoming != owners[k] {
            if count < 2 {
                first_pair[count] = points[k];
            }
            count += 1;
        }
        incoming = owners[k];
    }
    let chord = match count {
        0 | 1 => None,
        2 => Some((first_pair[0], first_pair[1])),
        _ => {
            let crossings: Vec<DVec2> = (0..n)
                .filter(|&k| owners[(k + n - 1) % n] != owners[k])
                .map(|k| points[k])
                .collect();
            farthest_pair(&crossings)
        }
    };
    Some(Overlap {
        area,
        centroid,
        chord,
    })
}

fn farthest_pair(points: &[DVec2]) -> Option<(DVec2, DVec2)> {
    let mut best = None;
    let mut best_distance = -1.0;
    for (i, &p) in points.iter().enumerate() {
        for &q in &points[i + 1..] {
            let d = p.distance_squared(q);
            if d > best_distance {
                best_distance = d;
                best = Some((p, q));
            }
        }
    }
    best
}

/// Working memory for [`OverlapScratch::convex_overlap`]: two polygon buffers, set up once
/// and reused for every pair a thread examines.
pub struct OverlapScratch {
    buffers: [TaggedPolygon; 2],
}

impl Default for OverlapScratch {
    fn default() -> Self {
        Self {
            buffers: [TaggedPolygon::empty(), TaggedPolygon::empty()],
        }
    }
}

/// Where a clipping pass left its polygon.
enum Clipped {
    /// Less than a triangle is left.
    Empty,
    /// No line cut the polygon: it is the input, whole.
    Whole,
    /// In this buffer.
    Buffer(usize),
}

impl OverlapScratch {
    /// The overlap of two convex counter-clockwise polygons, or `None` if they do not overlap.
    ///
    /// Sutherland–Hodgman clipping of `subject` by every edge line of `clip`, starting with the
    /// two clip edges that face the subject: for separated polygons they usually leave nothing
    /// at once, and for shallow overlaps a small sliver for the other edges to trim.
    pub fn convex_overlap(&mut self, subject: &[DVec2], clip: &[DVec2]) -> Option<Overlap> {
        self.convex_overlap_and_points(subject, clip)
            .map(|(overlap, _)| overlap)
    }

    /// [`Self::convex_overlap`] and the overlap's vertices (counter-clockwise).
    #[inline(always)]
    pub fn convex_overlap_and_points<'a>(
        &'a mut self,
        subject: &'a [DVec2],
        clip: &[DVec2],
    ) -> Option<(Overlap, &'a [DVec2])> {
        self.overlap_of_means((subject, vertex_mean(subject)), (clip, vertex_mean(clip)))
    }

    /// [`Self::convex_overlap_and_points`] of `subject` and `clip`, each given with the mean of
    /// its vertices ([`vertex_mean`], which the world works out once per body and step).
    #[inline(always)]
    pub fn overlap_of_means<'a>(
        &'a mut self,
        (subject, subject_mean): (&'a [DVec2], DVec2),
        (clip, clip_mean): (&[DVec2], DVec2),
    ) -> Option<(Overlap, &'a [DVec2])> {
        let (points, owners) = match self.clip_by_edges_of(subject, clip, subject_mean - clip_mean)
        {
            Clipped::Empty => return None,
            // Never clipped: the subject lies wholly inside the clip polygon.
            Clipped::Whole => (subject, &SUBJECT_EDGES[..subject.len()]),
            Clipped::Buffer(c) => {
                let buffer = &self.buffers[c];
                (&buffer.points[..buffer.len], &buffer.owners[..buffer.len])
            }
        };
        overlap_of(points, owners).map(|o| (o, points))
    }

    /// The part of a convex counter-clockwise polygon on the left of every directed line
    /// `(origin, direction)` of `lines`, or `None` if less than a triangle is left.
    pub fn clip_by_lines<'a>(
        &'a mut self,
        polygon: &'a [DVec2],
        lines: &[(DVec2, DVec2)],
    ) -> Option<&'a [DVec2]> {
        let clipped = self.clip_by(polygon, lines.iter().copied());
        self.points_of(clipped, polygon)
    }

    /// The vertices a clipping pass of `input` left.
    fn points_of<'a>(&'a self, clipped: Clipped, input: &'a [DVec2]) -> Option<&'a [DVec2]> {
        match clipped {
            Clipped::Empty => None,
            Clipped::Whole => Some(input),
            Clipped::Buffer(c) => Some(&self.buffers[c].points[..self.buffers[c].len]),
        }
    }

    /// `subject` clipped by the edge lines of `clip`, from the first edge facing the subject,
    /// which lies `towards_subject` (the difference of their vertex means).
    #[inline(always)]
    fn clip_by_edges_of(
        &mut self,
        subject: &[DVec2],
        clip: &[DVec2],
        towards_subject: DVec2,
    ) -> Clipped {
        let m = clip.len();
        let mut k = first_facing_edge(clip, towards_subject);
        let lines = (0..m).map(move |_| {
            let origin = clip[k];
            k = if k + 1 == m { 0 } else { k + 1 };
            (origin, clip[k] - origin)
        });
        self.clip_by(subject, lines)
    }

    /// Sutherland–Hodgman: `polygon` clipped by each directed line in turn, ping-ponging
    /// between the two buffers; stops as soon as less than a triangle is left.
    #[inline(always)]
    fn clip_by(
        &mut self,
        polygon: &[DVec2],
        lines: impl Iterator<Item = (DVec2, DVec2)>,
    ) -> Clipped {
        let polygon_edges = &SUBJECT_EDGES[..polygon.len()];
        // Which buffer holds the polygon clipped so far (none: still the whole input).
        let mut current: Option<usize> = None;
        for (origin, direction) in lines {
            let target = current.map_or(0, |c| 1 - c);
            let [a, b] = &mut self.buffers;
            let (source, destination) = if target == 0 { (&*b, a) } else { (&*a, b) };
            let clipped = match current {
                None => clip_by_line(polygon, polygon_edges, origin, direction, destination),
                Some(_) => clip_by_line(
                    &source.points[..source.len],
                    &source.owners[..source.len],
                    origin,
                    direction,
                    destination,
                ),
            };
            if clipped {
                if destination.len < 3 {
                    return Clipped::Empty;
                }
                current = Some(target);
            }
        }
        current.map_or(Clipped::Whole, Clipped::Buffer)
    }
}

/// The overlap of two convex counter-clockwise polygons, or `None` if they do not overlap
/// (with fresh working memory; see [`OverlapScratch`] to reuse it).
pub fn convex_overlap(subject: &[DVec2], clip: &[DVec2]) -> Option<Overlap> {
    OverlapScratch::default().convex_overlap(subject, clip)
}

/// The mean of a polygon's vertices (not its centroid: a cheap point inside a convex polygon
/// that the clipping starts from).
pub fn vertex_mean(points: &[DVec2]) -> DVec2 {
    points.iter().copied().sum::<DVec2>() / points.len() as f64
}

/// The first of the two edges of a counter-clockwise polygon that meet at its support vertex
/// in `direction` (the vertex farthest along it): the edges that face that way.
fn first_facing_edge(polygon: &[DVec2], direction: DVec2) -> usize {
    let mut support = 0;
    let mut reach = f64::NEG_INFINITY;
    for (k, v) in polygon.iter().enumerate() {
        let d = v.dot(direction);
        if d > reach {
            reach = d;
            support = k;
        }
    }
    if support == 0 {
        polygon.len() - 1
    } else {
        support - 1
    }
}

/// The part of a convex polygon behind a wall: the half-plane (x − point)·normal ≤ 0, where
/// `normal` is the wall's unit normal pointing into the free side.
pub fn half_plane_overlap(polygon: &[DVec2], point: DVec2, normal: DVec2) -> Option<Overlap> {
    let edges = &SUBJECT_EDGES[..polygon.len()];
    let mut clipped = TaggedPolygon::empty();
    // The left of the direction (−n_y, n_x) is where (x − point)·normal ≤ 0.
    if clip_by_line(
        polygon,
        edges,
        point,
        DVec2::new(-normal.y, normal.x),
        &mut clipped,
    ) {
        clipped.overlap()
    } else {
        // Wholly behind the wall: the overlap is the polygon itself, with no chord.
        overlap_of(polygon, edges)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(center: DVec2, half: f64) -> Vec<DVec2> {
        vec![
            center + DVec2::new(-half, -half),
            center + DVec2::new(half, -half),
            center + DVec2::new(half, half),
            center + DVec2::new(-half, half),
        ]
    }

    #[test]
    fn unit_square_properties_match_closed_form() {
        // A square of side a has A = a², J = a⁴/6 about its centre.
        let p = area_properties(&square(DVec2::new(3.0, -2.0), 0.5));
        assert!((p.area - 1.0).abs() < 1e-14);
        assert!(p.centroid.distance(DVec2::new(3.0, -2.0)) < 1e-14);
        assert!((p.polar_moment - 1.0 / 6.0).abs() < 1e-14);
    }

    #[test]
    fn overlapping_squares_give_rectangle_and_vertical_chord() {
        // Two unit squares offset by 0.9 in x overlap in a 0.1 × 1 strip; the boundaries cross
        // at x = 0.4 on the top and bottom edges.
        let a = square(DVec2::ZERO, 0.5);
        let b = square(DVec2::new(0.9, 0.0), 0.5);
        let o = convex_overlap(&a, &b).expect("overlap");
        assert!((o.area - 0.1).abs() < 1e-12);
        let (s1, s2) = o.chord.expect("chord");
        assert!((s1.x - 0.4).abs() < 1e-12 && (s2.x - 0.4).abs() < 1e-12);
        assert!(((s1.y - s2.y).abs() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn separated_squares_do_not_overlap() {
        let a = square(DVec2::ZERO, 0.5);
        let b = square(DVec2::new(1.01, 0.0), 0.5);
        assert!(convex_overlap(&a, &b).is_none());
    }

    #[test]
    fn contained_polygon_has_no_chord() {
        let a = square(DVec2::ZERO, 0.5);
        let b = square(DVec2::ZERO, 0.1);
        let o = convex_overlap(&a, &b).expect("overlap");
        assert!((o.area - 0.04).abs() < 1e-12);
        assert!(o.chord.is_none());
    }

    #[test]
    fn half_plane_cut_of_a_square() {
        // The floor y = −0.4 under a unit square centred at the origin cuts a 1 × 0.1 strip.
        let o = half_plane_overlap(&square(DVec2::ZERO, 0.5), DVec2::new(0.0, -0.4), DVec2::Y)
            .expect("overlap");
        assert!((o.area - 0.1).abs() < 1e-12);
        assert!((o.centroid.y + 0.45).abs() < 1e-12);
        let (s1, s2) = o.chord.expect("chord");
        assert!((s1.y + 0.4).abs() < 1e-12 && (s2.y + 0.4).abs() < 1e-12);
    }

    #[test]
    fn polygon_problems_are_recognised() {
        let ccw = square(DVec2::ZERO, 1.0);
        assert_eq!(check_convex_polygon(&ccw), Ok(()));
        let mut cw = ccw.clone();
        cw.reverse();
        assert_eq!(check_convex_polygon(&cw), Err(PolygonProblem::Clockwise));
        let collinear = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(1.0, 1.0),
        ];
        assert_eq!(
            check_convex_polygon(&collinear),
            Err(PolygonProblem::Collinear(1))
        );
        let flat = vec![DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)];
        assert_eq!(check_convex_polygon(&flat), Err(PolygonProblem::ZeroArea));
        let dart = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(1.0, 0.5),
            DVec2::new(1.0, 2.0),
        ];
        assert_eq!(
            check_convex_polygon(&dart),
            Err(PolygonProblem::NonConvex(2))
        );
    }
}

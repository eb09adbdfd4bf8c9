//! Cutting a breakable base particle into convex sub-particles along predefined straight lines
//! (the paper's §3.2): *corner cracks*, chords that cut off one vertex, and *through-splits*,
//! chords across the body. The pieces are later joined by bonds at the midpoints of their
//! common edges, which [`shared_edges`] finds.
//!
//! A line splits a convex polygon into two convex polygons: the vertices on either side of
//! it, plus the two points where it crosses the boundary. Each crossing point is computed once
//! and given to both pieces, so the pieces meet exactly along the chord and their areas add up
//! to the polygon's to rounding (about 1e-16 relative). A vertex within a tiny distance of the
//! line (1e-9 of the base's size) counts as lying on it and goes to both pieces, so no piece
//! gets a crossing point that duplicates a vertex.

use glam::DVec2;
use serde::Deserialize;

use crate::scene::rng::Rng;
use crate::sim::geometry::{PolygonProblem, area_properties, check_convex_polygon};

/// How many candidate cuts [`cut_randomly`] tries for each new piece before it gives up.
const ATTEMPTS: usize = 20;

/// Lengths below this fraction of the base's size count as zero: a vertex this close to a
/// line lies on it, and edges this close to collinear are one line.
const RELATIVE_TOLERANCE: f64 = 1e-9;

/// Range of the fractions along the two edges where a through-split crosses them.
const THROUGH_FRACTIONS: (f64, f64) = (0.3, 0.7);

/// Parameters of random cutting ([`cut_randomly`]): the scene's `[cutting]` table, every key
/// optional (the defaults are [`CutSpec::default`]).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(default)]
pub struct CutSpec {
    /// Target number of pieces per base particle. A base that cannot be cut that often within
    /// the other limits ends with fewer; 0 or 1 leaves it whole.
    pub pieces: usize,
    /// No piece may be smaller than this fraction of the base's area.
    pub min_area_fraction: f64,
    /// Probability that a candidate cut is a corner crack rather than a through-split.
    /// Corner cracks are rejected more often (the corner they cut off is often below the
    /// minimum area), so the share of accepted cuts that are corner cracks is lower.
    pub corner_fraction: f64,
    /// Range of the fractions along the two edges at a vertex where a corner crack meets
    /// them, measured from the vertex. Small values cut off small tips, with short bonds.
    pub corner_size: [f64; 2],
}

impl Default for CutSpec {
    /// Three pieces, none below 8 % of the base, half the candidate cuts corner cracks,
    /// meeting the edges at 45–90 % of their length from the vertex (large corners).
    fn default() -> Self {
        Self {
            pieces: 3,
            min_area_fraction: 0.08,
            corner_fraction: 0.5,
            corner_size: [0.45, 0.9],
        }
    }
}

/// A common edge between two pieces: the segment where an edge of piece `a` and an edge of
/// piece `b` coincide (running in opposite directions), with positive length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SharedEdge {
    /// Index of the first piece (the smaller index).
    pub a: usize,
    /// Index of the second piece.
    pub b: usize,
    /// One end of the segment; `start` → `end` runs counter-clockwise around piece `a`.
    pub start: DVec2,
    /// The other end of the segment.
    pub end: DVec2,
}

impl SharedEdge {
    /// The midpoint of the segment (where the paper puts the bond).
    pub fn midpoint(&self) -> DVec2 {
        0.5 * (self.start + self.end)
    }

    /// The length of the segment (the bond length L_b).
    pub fn length(&self) -> f64 {
        self.start.distance(self.end)
    }

    /// The unit normal of the segment pointing out of piece `a` into piece `b`.
    pub fn normal_from_a(&self) -> DVec2 {
        // `a` lies on the left of start → end (counter-clockwise), so outward is the right.
        let d = (self.end - self.start).normalize();
        DVec2::new(d.y, -d.x)
    }
}

/// The result of cutting a base particle.
#[derive(Clone, Debug, PartialEq)]
pub struct Cutting {
    /// Convex counter-clockwise pieces whose union is the base and whose interiors are disjoint.
    pub pieces: Vec<Vec<DVec2>>,
    /// Every common edge between two pieces (see [`shared_edges`]).
    pub shared_edges: Vec<SharedEdge>,
}

impl Cutting {
    /// The base left whole: one piece and no shared edges.
    fn whole(base: &[DVec2]) -> Self {
        Self {
            pieces: vec![base.to_vec()],
            shared_edges: Vec::new(),
        }
    }

    /// The cutting of these pieces, with their shared edges.
    fn of(pieces: Vec<Vec<DVec2>>) -> Self {
        Self {
            shared_edges: shared_edges(&pieces),
            pieces,
        }
    }
}

/// Why [`cut_along`] refused its breakage lines. Lines are numbered from 0 in the order given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CutProblem {
    /// The base polygon is not a convex counter-clockwise polygon.
    #[error("the base polygon cannot be cut: {0}")]
    InvalidBase(PolygonProblem),
    /// The two points that define a line coincide.
    #[error("breakage line {line} is not a line: its two points {} and {} coincide", .points[0], .points[1])]
    DegenerateLine {
        /// Index of the line.
        line: usize,
        /// The two points given for it.
        points: [DVec2; 2],
    },
    /// The line does not cross the base's interior.
    #[error("breakage line {line} (through {} and {}) misses the body", .points[0], .points[1])]
    MissesBody {
        /// Index of the line.
        line: usize,
        /// The two points given for it.
        points: [DVec2; 2],
    },
    /// The line crosses the base only along earlier cuts, so it splits no piece.
    #[error(
        "breakage line {line} (through {} and {}) runs along earlier cuts and splits no piece",
        .points[0], .points[1]
    )]
    AlongEarlierCut {
        /// Index of the line.
        line: usize,
        /// The two points given for it.
        points: [DVec2; 2],
    },
    /// The line makes a piece smaller than the minimum area.
    #[error(
        "breakage line {line} (through {} and {}) makes a piece of area {area:.3e} m², below the minimum {minimum:.3e} m²",
        .points[0], .points[1]
    )]
    BelowMinimumArea {
        /// Index of the line.
        line: usize,
        /// The two points given for it.
        points: [DVec2; 2],
        /// Area of the offending piece.
        area: f64,
        /// The minimum area (the fraction times the base's area).
        minimum: f64,
    },
    /// The line makes a piece that is not a usable convex polygon (e.g. a vertex nearly on
    /// the line through its neighbours, or too many vertices).
    #[error(
        "breakage line {line} (through {} and {}) makes a degenerate piece: {problem}",
        .points[0], .points[1]
    )]
    DegeneratePiece {
        /// Index of the line.
        line: usize,
        /// The two points given for it.
        points: [DVec2; 2],
        /// What is wrong with the piece.
        problem: PolygonProblem,
    },
}

/// The kind of a cut made by [`cut_randomly`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum CutKind {
    Corner,
    Through,
}

impl CutKind {
    fn other(self) -> Self {
        match self {
            Self::Corner => Self::Through,
            Self::Through => Self::Corner,
        }
    }
}

/// Cuts a convex counter-clockwise `base` at random into about `spec.pieces` convex pieces.
///
/// Each cut splits the currently largest piece (only that piece; its neighbours keep their
/// long edges, which makes T-junctions) along a chord: with probability
/// `spec.corner_fraction` a corner crack (a through-split if no corner crack fits), from a
/// random vertex v to points at fractions in `spec.corner_size` (default 0.45–0.9) along its
/// two edges measured from v, otherwise a through-split across two
/// non-adjacent edges (any two edges of a triangle) at fractions 0.3–0.7 along them. A cut is
/// rejected, and another of the same kind drawn, when a piece would be below
/// `spec.min_area_fraction` of the base's area or fail [`check_convex_polygon`] (including its
/// vertex limit). After 20 rejections of each kind the cutting stops with the pieces it has. The same `rng` state gives
/// the same cutting.
pub fn cut_randomly(base: &[DVec2], spec: &CutSpec, rng: &mut Rng) -> Cutting {
    cut_randomly_traced(base, spec, rng).0
}

/// [`cut_randomly`], also returning the kind of each accepted cut.
fn cut_randomly_traced(base: &[DVec2], spec: &CutSpec, rng: &mut Rng) -> (Cutting, Vec<CutKind>) {
    let mut kinds = Vec::new();
    if spec.pieces <= 1 || base.len() < 3 {
        return (Cutting::whole(base), kinds);
    }
    let minimum = spec.min_area_fraction * area_properties(base).area;
    let tolerance = RELATIVE_TOLERANCE * size(base);
    let acceptable = |piece: &[DVec2]| {
        area_properties(piece).area >= minimum && check_convex_polygon(piece).is_ok()
    };
    let mut pieces = vec![base.to_vec()];
    'cuts: while pieces.len() < spec.pieces {
        let largest = largest_piece(&pieces);
        let preferred = if rng.unit() < spec.corner_fraction {
            CutKind::Corner
        } else {
            CutKind::Through
        };
        for kind in [preferred, preferred.other()] {
            for _ in 0..ATTEMPTS {
                let line = candidate_cut(&pieces[largest], kind, spec.corner_size, rng);
                let Some([left, right]) = split(&pieces[largest], line, tolerance) else {
                    continue;
                };
                if acceptable(&left) && acceptable(&right) {
                    pieces[largest] = left;
                    pieces.push(right);
                    kinds.push(kind);
                    continue 'cuts;
                }
            }
        }
        break;
    }
    (Cutting::of(pieces), kinds)
}

/// Index of the piece of largest area (the first of equals).
fn largest_piece(pieces: &[Vec<DVec2>]) -> usize {
    let mut best = 0;
    let mut best_area = f64::NEG_INFINITY;
    for (k, piece) in pieces.iter().enumerate() {
        let area = area_properties(piece).area;
        if area > best_area {
            best_area = area;
            best = k;
        }
    }
    best
}

/// A random cut of the given kind across `piece`, as two points on its boundary.
fn candidate_cut(
    piece: &[DVec2],
    kind: CutKind,
    [low, high]: [f64; 2],
    rng: &mut Rng,
) -> [DVec2; 2] {
    let n = piece.len();
    let vertex = |k: usize| piece[k % n];
    if kind == CutKind::Corner {
        let k = rng.range_inclusive(0, n - 1);
        let v = vertex(k);
        let previous = vertex(k + n - 1);
        let next = vertex(k + 1);
        let t1 = rng.range(low, high);
        let t2 = rng.range(low, high);
        [v + (previous - v) * t1, v + (next - v) * t2]
    } else {
        let i = rng.range_inclusive(0, n - 1);
        // Edge k runs from vertex k to vertex k + 1; edges i ± 1 are adjacent to edge i.
        let offset = if n >= 4 {
            rng.range_inclusive(2, n - 2)
        } else {
            rng.range_inclusive(1, n - 1)
        };
        let j = (i + offset) % n;
        let on_edge = |k: usize, t: f64| vertex(k) + (vertex(k + 1) - vertex(k)) * t;
        let t1 = rng.range(THROUGH_FRACTIONS.0, THROUGH_FRACTIONS.1);
        let t2 = rng.range(THROUGH_FRACTIONS.0, THROUGH_FRACTIONS.1);
        [on_edge(i, t1), on_edge(j, t2)]
    }
}

/// Cuts a convex counter-clockwise `base` along explicit breakage lines.
///
/// Each line is the infinite line through its two points. The lines are applied in order, and
/// each splits every current piece whose interior it crosses (so two crossing lines make four
/// pieces meeting at a point; to split only one piece, see [`split_convex`]). Refused, naming
/// the line, when a line misses the body or splits no piece, or makes a piece below
/// `min_area_fraction` of the base's area or one that fails [`check_convex_polygon`].
pub fn cut_along(
    base: &[DVec2],
    lines: &[[DVec2; 2]],
    min_area_fraction: f64,
) -> Result<Cutting, CutProblem> {
    check_convex_polygon(base).map_err(CutProblem::InvalidBase)?;
    let minimum = min_area_fraction * area_properties(base).area;
    let tolerance = RELATIVE_TOLERANCE * size(base);
    let mut pieces = vec![base.to_vec()];
    for (line, &points) in lines.iter().enumerate() {
        if points[0].distance(points[1]) <= tolerance {
            return Err(CutProblem::DegenerateLine { line, points });
        }
        let mut next = Vec::with_capacity(2 * pieces.len());
        let mut split_any = false;
        for piece in &pieces {
            let Some(halves) = split(piece, points, tolerance) else {
                next.push(piece.clone());
                continue;
            };
            for half in &halves {
                let area = area_properties(half).area;
                if area < minimum {
                    return Err(CutProblem::BelowMinimumArea {
                        line,
                        points,
                        area,
                        minimum,
                    });
                }
                if let Err(problem) = check_convex_polygon(half) {
                    return Err(CutProblem::DegeneratePiece {
                        line,
                        points,
                        problem,
                    });
                }
            }
            split_any = true;
            next.extend(halves);
        }
        if !split_any {
            return Err(if split(base, points, tolerance).is_none() {
                CutProblem::MissesBody { line, points }
            } else {
                CutProblem::AlongEarlierCut { line, points }
            });
        }
        pieces = next;
    }
    Ok(Cutting::of(pieces))
}

/// Splits a convex counter-clockwise polygon by the infinite line through `line[0]` and
/// `line[1]`: the piece on the left of the directed line, then the piece on its right, both
/// counter-clockwise. `None` when the line does not cross the polygon's interior (a vertex
/// within 1e-9 of the polygon's size of the line counts as on it).
///
/// The pieces are not checked: see [`check_convex_polygon`]. This is the step [`cut_along`]
/// applies to every piece a line crosses; applied to one piece of a cutting, it makes a
/// T-junction, after which [`shared_edges`] gives the new common edges.
pub fn split_convex(polygon: &[DVec2], line: [DVec2; 2]) -> Option<[Vec<DVec2>; 2]> {
    split(polygon, line, RELATIVE_TOLERANCE * size(polygon))
}

/// [`split_convex`] with an explicit distance `tolerance` for vertices on the line.
fn split(polygon: &[DVec2], line: [DVec2; 2], tolerance: f64) -> Option<[Vec<DVec2>; 2]> {
    let [origin, through] = line;
    let direction = through - origin;
    let length = direction.length();
    if polygon.len() < 3 || length == 0.0 {
        return None;
    }
    // Signed distance × length: positive on the left.
    let sides: Vec<f64> = polygon
        .iter()
        .map(|&v| direction.perp_dot(v - origin))
        .collect();
    let limit = tolerance * length;
    let class = |s: f64| {
        if s > limit {
            1
        } else if s < -limit {
            -1
        } else {
            0
        }
    };
    if !sides.iter().any(|&s| class(s) > 0) || !sides.iter().any(|&s| class(s) < 0) {
        return None;
    }
    let n = polygon.len();
    let mut left = Vec::with_capacity(n + 2);
    let mut right = Vec::with_capacity(n + 2);
    for i in 0..n {
        let j = (i + 1) % n;
        let (here, side) = (polygon[i], sides[i]);
        match class(side) {
            1 => left.push(here),
            -1 => right.push(here),
            _ => {
                left.push(here);
                right.push(here);
            }
        }
        if class(side) * class(sides[j]) < 0 {
            // The edge crosses the line strictly between its ends: one point for both pieces.
            let crossing = here + (polygon[j] - here) * (side / (side - sides[j]));
            left.push(crossing);
            right.push(crossing);
        }
    }
    Some([left, right])
}

/// Every common edge between two of `pieces` (convex, counter-clockwise, with disjoint
/// interiors).
///
/// For each pair a < b, each edge of a and edge of b that run in opposite directions on one
/// line (both ends of b's edge within 1e-9 of the pieces' overall size of a's edge line) and
/// overlap along more than that length give one [`SharedEdge`]: the overlap segment, with
/// vertex coordinates as its ends. An edge facing two shorter edges (a T-junction) gives two
/// shared edges; pieces touching only at a point share none.
pub fn shared_edges(pieces: &[Vec<DVec2>]) -> Vec<SharedEdge> {
    let all: Vec<DVec2> = pieces.iter().flatten().copied().collect();
    let tolerance = RELATIVE_TOLERANCE * size(&all);
    let mut shared = Vec::new();
    for (a, piece_a) in pieces.iter().enumerate() {
        for (b, piece_b) in pieces.iter().enumerate().skip(a + 1) {
            for (p0, p1) in edges(piece_a) {
                let length = p0.distance(p1);
                if length <= tolerance {
                    continue;
                }
                let along = (p1 - p0) / length;
                for (q0, q1) in edges(piece_b) {
                    if along.dot(q1 - q0) >= 0.0
                        || along.perp_dot(q0 - p0).abs() > tolerance
                        || along.perp_dot(q1 - p0).abs() > tolerance
                    {
                        continue;
                    }
                    // Positions along a's edge; b's edge runs backwards, from t0 down to t1.
                    let t0 = along.dot(q0 - p0);
                    let t1 = along.dot(q1 - p0);
                    let (low, start) = if t1 > 0.0 { (t1, q1) } else { (0.0, p0) };
                    let (high, end) = if t0 < length { (t0, q0) } else { (length, p1) };
                    if high - low > tolerance {
                        shared.push(SharedEdge { a, b, start, end });
                    }
                }
            }
        }
    }
    shared
}

/// The edges of a polygon as (start, end) pairs, the last one closing it.
fn edges(polygon: &[DVec2]) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
    let n = polygon.len();
    (0..n).map(move |k| (polygon[k], polygon[(k + 1) % n]))
}

/// The size of a point set: the diagonal of its bounding box.
fn size(points: &[DVec2]) -> f64 {
    let Some(&first) = points.first() else {
        return 0.0;
    };
    let (min, max) = points
        .iter()
        .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    min.distance(max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::generate::{PolygonShape, random_convex_polygon};

    /// Reports how often accepted random cuts are corner cracks (the rest are through-splits);
    /// checks only that both kinds occur.
    #[test]
    fn both_kinds_of_cut_occur() {
        let shape = PolygonShape {
            size: [0.05, 0.2],
            vertices: [5, 8],
            elongation: 0.4,
        };
        let mut rng = Rng::new(11);
        let (mut corner, mut through) = (0, 0);
        for _ in 0..1000 {
            let base = random_convex_polygon(&mut rng, &shape);
            let (_, kinds) = cut_randomly_traced(&base, &CutSpec::default(), &mut rng);
            corner += kinds.iter().filter(|&&k| k == CutKind::Corner).count();
            through += kinds.iter().filter(|&&k| k == CutKind::Through).count();
        }
        println!("accepted cuts: {corner} corner cracks, {through} through-splits");
        // corner_fraction = 0.5 asks for half; a corner crack that leaves a piece below the
        // minimum area falls back to a through-split, so somewhat fewer than half.
        let share = corner as f64 / (corner + through) as f64;
        assert!(
            (0.3..=0.55).contains(&share),
            "corner-crack share {share:.2}"
        );
    }
}

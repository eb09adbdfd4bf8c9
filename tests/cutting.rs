//! Cutting base particles into convex sub-particles: random corner cracks and through-splits,
//! explicit breakage lines, and the common edges where the bonds go.

use crumble::scene::cutting::{
    CutProblem, CutSpec, Cutting, SharedEdge, cut_along, cut_randomly, shared_edges, split_convex,
};
use crumble::scene::generate::{PolygonShape, random_convex_polygon};
use crumble::scene::rng::Rng;
use crumble::sim::geometry::{
    MAX_POLYGON_VERTICES, PolygonProblem, area_properties, check_convex_polygon, convex_overlap,
};
use glam::DVec2;

fn area(polygon: &[DVec2]) -> f64 {
    area_properties(polygon).area
}

fn edges(polygon: &[DVec2]) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
    let n = polygon.len();
    (0..n).map(move |k| (polygon[k], polygon[(k + 1) % n]))
}

/// Distance from `p` to the segment a–b.
fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    p.distance(a + d * t)
}

/// Distance from `p` to the boundary of a polygon.
fn boundary_distance(p: DVec2, polygon: &[DVec2]) -> f64 {
    edges(polygon)
        .map(|(a, b)| segment_distance(p, a, b))
        .fold(f64::INFINITY, f64::min)
}

/// Whether the segment p–q lies on one edge of the polygon (both ends within `tolerance`).
fn on_one_edge(p: DVec2, q: DVec2, polygon: &[DVec2], tolerance: f64) -> bool {
    edges(polygon).any(|(a, b)| {
        segment_distance(p, a, b) <= tolerance && segment_distance(q, a, b) <= tolerance
    })
}

/// How far `p` lies outside a convex counter-clockwise polygon (negative inside).
fn outside_by(p: DVec2, polygon: &[DVec2]) -> f64 {
    edges(polygon)
        .map(|(a, b)| -(b - a).normalize().perp_dot(p - a))
        .fold(f64::NEG_INFINITY, f64::max)
}

fn bounding_diagonal(polygon: &[DVec2]) -> f64 {
    let (lo, hi) = polygon.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    lo.distance(hi)
}

fn square(side: f64) -> Vec<DVec2> {
    vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(side, 0.0),
        DVec2::new(side, side),
        DVec2::new(0.0, side),
    ]
}

/// What [`check_cutting`] found beyond pass/fail.
struct CuttingReport {
    /// |Σ piece areas − base area| / base area.
    area_error: f64,
    /// Piece edges facing two or more shared edges (T-junctions).
    t_junctions: usize,
}

/// Checks one cutting of `base` (panicking with `context` on failure): every piece convex and
/// counter-clockwise, at least `min_area_fraction` of the base's area, inside the base
/// (within 1e-9 of its size); areas summing to the base's within 1e-12 relative; pairwise
/// overlaps below 1e-12 of the base's area; every shared edge on an edge of both its pieces
/// (ends and midpoint within 1e-9 of the base's size), of positive length, with its normal
/// pointing from a to b; and every piece edge either on the base boundary or covered exactly
/// (within 1e-9 of the size) by that piece's shared edges.
fn check_cutting(
    base: &[DVec2],
    cutting: &Cutting,
    min_area_fraction: f64,
    context: &str,
) -> CuttingReport {
    let base_area = area(base);
    let tolerance = 1e-9 * bounding_diagonal(base);
    let pieces = &cutting.pieces;
    for (k, piece) in pieces.iter().enumerate() {
        assert_eq!(
            check_convex_polygon(piece),
            Ok(()),
            "{context}: piece {k} {piece:?}"
        );
        assert!(
            area(piece) >= min_area_fraction * base_area,
            "{context}: piece {k} has area {:.3e}, below {min_area_fraction} × {base_area:.3e}",
            area(piece)
        );
        for &v in piece {
            assert!(
                outside_by(v, base) <= tolerance,
                "{context}: vertex {v} of piece {k} lies outside the base"
            );
        }
    }
    let total: f64 = pieces.iter().map(|p| area(p)).sum();
    let area_error = (total - base_area).abs() / base_area;
    assert!(
        area_error <= 1e-12,
        "{context}: areas sum to {total:.17e}, base {base_area:.17e}"
    );
    for i in 0..pieces.len() {
        for j in i + 1..pieces.len() {
            let overlap = convex_overlap(&pieces[i], &pieces[j]).map_or(0.0, |o| o.area);
            assert!(
                overlap < 1e-12 * base_area,
                "{context}: pieces {i} and {j} overlap by {overlap:.3e}"
            );
        }
    }
    for edge in &cutting.shared_edges {
        let SharedEdge { a, b, start, end } = *edge;
        assert!(a < b && b < pieces.len(), "{context}: {edge:?}");
        assert!(
            edge.length() > tolerance,
            "{context}: {edge:?} has no length"
        );
        for piece in [a, b] {
            assert!(
                on_one_edge(start, end, &pieces[piece], tolerance)
                    && boundary_distance(edge.midpoint(), &pieces[piece]) <= tolerance,
                "{context}: {edge:?} is not on an edge of piece {piece}"
            );
        }
        let normal = edge.normal_from_a();
        assert!((normal.length() - 1.0).abs() < 1e-12, "{context}: {edge:?}");
        assert!(normal.dot(end - start).abs() < 1e-12 * edge.length());
        let mid = edge.midpoint();
        assert!(
            normal.dot(area_properties(&pieces[b]).centroid - mid) > 0.0
                && normal.dot(area_properties(&pieces[a]).centroid - mid) < 0.0,
            "{context}: the normal of {edge:?} does not point from a to b"
        );
    }
    let mut t_junctions = 0;
    for (k, piece) in pieces.iter().enumerate() {
        for (p, q) in edges(piece) {
            let on_it: Vec<&SharedEdge> = cutting
                .shared_edges
                .iter()
                .filter(|e| {
                    (e.a == k || e.b == k)
                        && segment_distance(e.start, p, q) <= tolerance
                        && segment_distance(e.end, p, q) <= tolerance
                })
                .collect();
            let covered: f64 = on_it.iter().map(|e| e.length()).sum();
            if on_one_edge(p, q, base, tolerance) {
                assert!(
                    on_it.is_empty(),
                    "{context}: boundary edge {p}–{q} of piece {k} has shared edges"
                );
            } else {
                assert!(
                    (covered - p.distance(q)).abs() <= tolerance,
                    "{context}: inner edge {p}–{q} of piece {k} (length {:.6e}) is covered \
                     by shared edges of total length {covered:.6e}",
                    p.distance(q)
                );
                if on_it.len() >= 2 {
                    t_junctions += 1;
                }
            }
        }
    }
    CuttingReport {
        area_error,
        t_junctions,
    }
}

/// 1,000 random 5–8-gons (size 0.05–0.2, elongation 0.4) cut with the default spec: each
/// cutting passes [`check_cutting`] (convex CCW pieces of at least 8 % of the base's area,
/// areas summing to the base's within 1e-12 relative, overlaps below 1e-12 of the base's area,
/// shared edges exactly where pieces meet, within 1e-9 of the base's size). Also requires a
/// mean piece count of at least 2.9 and some T-junctions (so they are exercised), and reports
/// the piece-count distribution and the worst area error.
#[test]
fn random_cuttings_tile_their_base_with_convex_pieces() {
    let shape = PolygonShape {
        size: [0.05, 0.2],
        vertices: [5, 8],
        elongation: 0.4,
    };
    let spec = CutSpec::default();
    let mut rng = Rng::new(2024);
    let mut counts = [0usize; 8];
    let mut worst_area_error: f64 = 0.0;
    let mut t_junctions = 0;
    let mut shared_total = 0;
    for k in 0..1000 {
        let base = random_convex_polygon(&mut rng, &shape);
        let cutting = cut_randomly(&base, &spec, &mut rng);
        let report = check_cutting(
            &base,
            &cutting,
            spec.min_area_fraction,
            &format!("base {k}"),
        );
        worst_area_error = worst_area_error.max(report.area_error);
        t_junctions += report.t_junctions;
        shared_total += cutting.shared_edges.len();
        counts[cutting.pieces.len().min(7)] += 1;
    }
    let mean = counts
        .iter()
        .enumerate()
        .map(|(n, &c)| n * c)
        .sum::<usize>() as f64
        / 1000.0;
    println!(
        "piece counts (1..=4): {:?}, mean {mean:.3}; worst relative area error {worst_area_error:.2e}; \
         {shared_total} shared edges, {t_junctions} T-junctions",
        &counts[1..=4]
    );
    assert!(mean >= 2.9, "mean piece count {mean}");
    assert!(counts[4..].iter().all(|&c| c == 0), "more than 3 pieces");
    assert!(t_junctions > 0, "no T-junction in 1,000 cuttings");
}

/// The same seed gives the same cutting, and `pieces = 1` leaves the base whole with no
/// shared edges (exact equality).
#[test]
fn random_cutting_is_deterministic_and_one_piece_is_the_base() {
    let shape = PolygonShape {
        size: [0.05, 0.2],
        vertices: [5, 8],
        elongation: 0.4,
    };
    let base = random_convex_polygon(&mut Rng::new(7), &shape);
    let spec = CutSpec::default();
    let first = cut_randomly(&base, &spec, &mut Rng::new(99));
    let second = cut_randomly(&base, &spec, &mut Rng::new(99));
    assert_eq!(first, second);
    let whole = cut_randomly(&base, &CutSpec { pieces: 1, ..spec }, &mut Rng::new(99));
    assert_eq!(whole.pieces, vec![base]);
    assert!(whole.shared_edges.is_empty());
}

/// A vertical line through the middle of a unit square gives two halves of area 0.5 (within
/// 1e-15) and one shared edge from (0.5, 0) to (0.5, 1) (within 1e-15), whose normal points
/// from the left half (piece 0, left of the upward line) to the right half.
#[test]
fn a_line_through_the_middle_halves_a_square() {
    let base = square(1.0);
    let cutting = cut_along(
        &base,
        &[[DVec2::new(0.5, -1.0), DVec2::new(0.5, 2.0)]],
        0.08,
    )
    .expect("a valid cut");
    check_cutting(&base, &cutting, 0.08, "halved square");
    assert_eq!(cutting.pieces.len(), 2);
    for piece in &cutting.pieces {
        assert!((area(piece) - 0.5).abs() < 1e-15);
    }
    assert!(area_properties(&cutting.pieces[0]).centroid.x < 0.5);
    let [edge] = cutting.shared_edges[..] else {
        panic!("one shared edge expected: {:?}", cutting.shared_edges);
    };
    assert_eq!((edge.a, edge.b), (0, 1));
    assert!((edge.length() - 1.0).abs() < 1e-15);
    assert!(edge.midpoint().distance(DVec2::new(0.5, 0.5)) < 1e-15);
    let ends = [edge.start, edge.end];
    assert!(
        ends.iter()
            .any(|e| e.distance(DVec2::new(0.5, 0.0)) < 1e-15)
    );
    assert!(
        ends.iter()
            .any(|e| e.distance(DVec2::new(0.5, 1.0)) < 1e-15)
    );
    assert!(edge.normal_from_a().distance(DVec2::X) < 1e-15);
}

/// A T-junction: a unit square split by a vertical line, then only its left half split by a
/// horizontal line (with `split_convex`). The right half keeps one long edge facing the two
/// quarters and shares two edges, of length 0.5 with midpoints (0.5, 0.25) and (0.5, 0.75),
/// plus one between the quarters (all within 1e-15). Cutting with both lines by `cut_along`
/// instead splits both halves: four quarters, four shared edges, none between the diagonal
/// quarters that touch only at the centre.
#[test]
fn a_t_junction_gives_two_shared_edges() {
    let base = square(1.0);
    let vertical = [DVec2::new(0.5, -1.0), DVec2::new(0.5, 2.0)];
    let horizontal = [DVec2::new(-1.0, 0.5), DVec2::new(2.0, 0.5)];
    let [left, right] = split_convex(&base, vertical).expect("the vertical line cuts");
    let [top_left, bottom_left] = split_convex(&left, horizontal).expect("the horizontal cuts");
    assert_eq!(right.len(), 4, "the right half is not split: {right:?}");
    let pieces = vec![right, top_left, bottom_left];
    let cutting = Cutting {
        shared_edges: shared_edges(&pieces),
        pieces,
    };
    check_cutting(&base, &cutting, 0.08, "T-junction");
    assert_eq!(cutting.shared_edges.len(), 3, "{:?}", cutting.shared_edges);
    let mut of_right: Vec<&SharedEdge> = cutting
        .shared_edges
        .iter()
        .filter(|e| e.a == 0 || e.b == 0)
        .collect();
    of_right.sort_by(|p, q| p.midpoint().y.total_cmp(&q.midpoint().y));
    assert_eq!(of_right.len(), 2);
    for (edge, (y, other)) in of_right.iter().zip([(0.25, 2), (0.75, 1)]) {
        assert_eq!((edge.a, edge.b), (0, other));
        assert!((edge.length() - 0.5).abs() < 1e-15);
        assert!(edge.midpoint().distance(DVec2::new(0.5, y)) < 1e-15);
        assert!(edge.normal_from_a().distance(-DVec2::X) < 1e-15);
    }
    let quarters = cut_along(&base, &[vertical, horizontal], 0.08).expect("valid cuts");
    check_cutting(&base, &quarters, 0.08, "quarters");
    assert_eq!(quarters.pieces.len(), 4);
    assert_eq!(
        quarters.shared_edges.len(),
        4,
        "{:?}",
        quarters.shared_edges
    );
    for edge in &quarters.shared_edges {
        assert!((edge.length() - 0.5).abs() < 1e-15);
        let centroid = |k: usize| area_properties(&quarters.pieces[k]).centroid;
        let apart = centroid(edge.a) - centroid(edge.b);
        assert!(
            apart.x.abs() < 1e-12 || apart.y.abs() < 1e-12,
            "diagonal quarters share {edge:?}"
        );
    }
}

/// `cut_along` refuses, naming the line: a line missing the body (line 1, after a valid line
/// 0), a line along a side of the base, a line along an earlier cut, a sliver below the
/// minimum area (area 0.02 < 0.08, within 1e-12), a piece with too many vertices, and a line
/// whose two points coincide; each message says why.
#[test]
fn bad_breakage_lines_are_refused() {
    let base = square(1.0);
    let middle = [DVec2::new(0.5, -1.0), DVec2::new(0.5, 2.0)];
    let missing = [DVec2::new(-1.0, 2.0), DVec2::new(2.0, 2.5)];
    match cut_along(&base, &[middle, missing], 0.08) {
        Err(problem @ CutProblem::MissesBody { line: 1, .. }) => {
            assert!(problem.to_string().contains("line 1"), "{problem}");
            assert!(problem.to_string().contains("misses the body"), "{problem}");
        }
        other => panic!("expected MissesBody for line 1, got {other:?}"),
    }
    let along_side = [DVec2::new(1.0, -1.0), DVec2::new(1.0, 2.0)];
    assert!(matches!(
        cut_along(&base, &[along_side], 0.08),
        Err(CutProblem::MissesBody { line: 0, .. })
    ));
    match cut_along(&base, &[middle, middle], 0.08) {
        Err(problem @ CutProblem::AlongEarlierCut { line: 1, .. }) => {
            assert!(problem.to_string().contains("splits no piece"), "{problem}");
        }
        other => panic!("expected AlongEarlierCut for line 1, got {other:?}"),
    }
    let sliver = [DVec2::new(0.02, -1.0), DVec2::new(0.02, 2.0)];
    match cut_along(&base, &[sliver], 0.08) {
        Err(
            problem @ CutProblem::BelowMinimumArea {
                line: 0,
                area,
                minimum,
                ..
            },
        ) => {
            assert!((area - 0.02).abs() < 1e-12 && (minimum - 0.08).abs() < 1e-12);
            assert!(
                problem.to_string().contains("below the minimum"),
                "{problem}"
            );
        }
        other => panic!("expected BelowMinimumArea, got {other:?}"),
    }
    // Cutting one corner off a 32-gon leaves a 33-gon.
    let n = MAX_POLYGON_VERTICES;
    let round: Vec<DVec2> = (0..n)
        .map(|k| DVec2::from_angle(k as f64 * std::f64::consts::TAU / n as f64))
        .collect();
    let corner = [DVec2::new(0.999, -1.0), DVec2::new(0.999, 1.0)];
    match cut_along(&round, &[corner], 0.0) {
        Err(
            problem @ CutProblem::DegeneratePiece {
                line: 0,
                problem: PolygonProblem::TooManyVertices(33),
                ..
            },
        ) => assert!(
            problem.to_string().contains("degenerate piece"),
            "{problem}"
        ),
        other => panic!("expected DegeneratePiece, got {other:?}"),
    }
    let point = [DVec2::new(0.5, 0.5), DVec2::new(0.5, 0.5)];
    assert!(matches!(
        cut_along(&base, &[point], 0.08),
        Err(CutProblem::DegenerateLine { line: 0, .. })
    ));
}

/// `corner_size` sets where a corner crack meets the edges: with every cut a corner crack at
/// exactly 0.2 of each edge from the vertex, a unit square loses a right triangle with legs 0.2,
/// area 0.02 (within 1e-12), and the common edge has length 0.2·√2 (within 1e-12).
#[test]
fn corner_size_sets_the_size_of_the_cut_off_corner() {
    let spec = CutSpec {
        pieces: 2,
        min_area_fraction: 0.01,
        corner_fraction: 1.0,
        corner_size: [0.2, 0.2],
    };
    let cutting = cut_randomly(&square(1.0), &spec, &mut Rng::new(5));
    assert_eq!(cutting.pieces.len(), 2);
    let smallest = cutting
        .pieces
        .iter()
        .map(|p| area(p))
        .fold(f64::INFINITY, f64::min);
    assert!((smallest - 0.02).abs() < 1e-12, "corner area {smallest}");
    assert_eq!(cutting.shared_edges.len(), 1);
    let edge = cutting.shared_edges[0];
    let length = edge.start.distance(edge.end);
    assert!((length - 0.2 * 2f64.sqrt()).abs() < 1e-12, "edge {length}");
}

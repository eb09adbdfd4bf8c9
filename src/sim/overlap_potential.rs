//! The energy-conserving normal contact (`contact.law = "overlap-potential"`), after the
//! potential-field contact of Munjiza & Andrews and Feng & Owen's energy-based polygon
//! contact; derived in docs/contact-law.md.
//!
//! Each body carries a potential φ that is zero on its boundary and grows inwards: the polygon
//! is fanned into triangles (centroid, v_k, v_k+1), and on triangle k, φ = κ_k·d_k with d_k
//! the distance to edge k and κ_k = φ_c/h_k (h_k the centroid's distance to that edge), so φ is
//! continuous and equals φ_c at the centroid. The contact energy is
//! E = ∫_{A∩B} (φ_A + φ_B) dA, and its exact gradient is the force density on A,
//! ∇φ_A − ∇φ_B, over the overlap: F_A = Σ a_kl·(κ_k·n_k − κ_l·m_l) over the pieces
//! (A's triangle k) ∩ (B's triangle l) of area a_kl, with n_k, m_l the inward edge normals, and
//! the moment of the same density about A's centroid. B gets the opposite force on the same
//! line of action (the total moment of the density about any point vanishes). A wall is a
//! half-plane whose φ grows with the depth behind it at the rate κ_w.
//!
//! The stiffness is set so that a face contact of two bodies of mean edge length ℓ (or of a
//! body and a wall) over a face of length ℓ has the same δ at the same load as the
//! area-over-chord law: a face contact of depth δ over length L stores E = ½·L·(κ_A + κ_B)·δ²,
//! a spring L·(κ_A + κ_B), so κ = k_n/(2ℓ) on average: φ_c = k_n·h̄/(2ℓ̄) with h̄ and ℓ̄ the
//! body's mean h_k and edge length, and κ_w = k_n/(2ℓ̄).

use std::cell::RefCell;

use glam::DVec2;

use super::geometry::{OverlapScratch, area_centroid, half_plane_overlap};

/// The resultant of the potential contact force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PotentialForce {
    /// The force on body j (for a wall contact, on the body), N.
    pub force: DVec2,
    /// A point of its line of action: the one nearest the overlap's centroid, m.
    pub point: DVec2,
    /// The contact's energy E = ∫(φ_A + φ_B) dA, J.
    pub energy: f64,
}

/// A body's potential field, borrowed from [`Fields`]: its fan triangles and the slope κ_k
/// of φ on each.
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    center: DVec2,
    /// Triangle k is (center, vertex k, vertex k + 1).
    vertices: &'a [DVec2],
    /// Unit inward normal of edge k.
    inward: &'a [DVec2],
    /// κ_k = φ_c/h_k, N/m².
    slope: &'a [f64],
    /// κ_w = k_n/(2ℓ̄) of a wall against this body (ℓ̄ its mean edge length), N/m².
    wall_slope: f64,
}

/// The potential fields of a set of convex counter-clockwise polygons (a world's bodies in one
/// step), stored flat: polygon p's edge k at `start[p] + k`.
#[derive(Clone, Debug, Default)]
pub struct Fields {
    start: Vec<usize>,
    inward: Vec<DVec2>,
    slope: Vec<f64>,
    wall_slope: Vec<f64>,
}

impl Fields {
    /// The fields of `polygons` (each with its centroid), for the contact normal stiffness
    /// `normal_stiffness` (N/m).
    pub fn of<'a>(
        polygons: impl IntoIterator<Item = (&'a [DVec2], DVec2)>,
        normal_stiffness: f64,
    ) -> Self {
        let mut fields = Self::default();
        fields.refill(polygons, normal_stiffness);
        fields
    }

    /// Replaces the fields with those of `polygons`, keeping the memory.
    pub fn refill<'a>(
        &mut self,
        polygons: impl IntoIterator<Item = (&'a [DVec2], DVec2)>,
        normal_stiffness: f64,
    ) {
        self.start.clear();
        self.inward.clear();
        self.slope.clear();
        self.wall_slope.clear();
        self.start.push(0);
        for (polygon, center) in polygons {
            self.push(polygon, center, normal_stiffness);
        }
    }

    /// Appends the field of one polygon: the slopes are first its edges' heights h_k.
    fn push(&mut self, polygon: &[DVec2], center: DVec2, normal_stiffness: f64) {
        let len = polygon.len();
        let first = self.slope.len();
        let mut perimeter = 0.0;
        for k in 0..len {
            let a = polygon[k];
            let edge = polygon[if k + 1 == len { 0 } else { k + 1 }] - a;
            let length = edge.length();
            // Counter-clockwise: the interior is on the left, along perp().
            let inward = edge.perp() * length.recip();
            self.inward.push(inward);
            self.slope.push((center - a).dot(inward));
            perimeter += length;
        }
        let mean_edge = perimeter / len as f64;
        let heights = &mut self.slope[first..];
        let mean_height = heights.iter().sum::<f64>() / len as f64;
        let centre_potential = normal_stiffness * mean_height / (2.0 * mean_edge);
        for slope in heights {
            *slope = centre_potential / *slope;
        }
        self.wall_slope.push(normal_stiffness / (2.0 * mean_edge));
        self.start.push(self.slope.len());
    }

    /// The field of polygon `index`, whose vertices and centroid are `polygon` and `center`
    /// (as they were given).
    pub fn field<'a>(&'a self, index: usize, polygon: &'a [DVec2], center: DVec2) -> Field<'a> {
        let edges = self.start[index]..self.start[index + 1];
        Field {
            center,
            vertices: polygon,
            inward: &self.inward[edges.clone()],
            slope: &self.slope[edges],
            wall_slope: self.wall_slope[index],
        }
    }
}

impl Field<'_> {
    fn len(&self) -> usize {
        self.vertices.len()
    }

    fn triangle(&self, k: usize) -> [DVec2; 3] {
        [
            self.center,
            self.vertices[k],
            self.vertices[(k + 1) % self.len()],
        ]
    }

    /// The wedge of triangle k as the directed lines (origin, direction) it lies on the left
    /// of: the rays from the centroid through vertex k and back from vertex k + 1 (the third
    /// side is the polygon's own edge).
    fn wedge(&self, k: usize) -> [(DVec2, DVec2); 2] {
        let [center, from, to] = self.triangle(k);
        [(center, from - center), (to, center - to)]
    }

    /// φ at `point` of triangle k.
    fn potential(&self, k: usize, point: DVec2) -> f64 {
        self.slope[k] * (point - self.vertices[k]).dot(self.inward[k])
    }

    /// ∇φ on triangle k.
    fn gradient(&self, k: usize) -> DVec2 {
        self.inward[k] * self.slope[k]
    }
}

/// The slope κ (N/m²) of the potential of a convex counter-clockwise polygon with centroid
/// `center`, for the contact normal stiffness `normal_stiffness`, on the fan triangle of its
/// edge whose outward normal is nearest `outward`.
pub fn edge_slope(polygon: &[DVec2], center: DVec2, normal_stiffness: f64, outward: DVec2) -> f64 {
    let fields = Fields::of([(polygon, center)], normal_stiffness);
    let field = fields.field(0, polygon, center);
    (0..field.len())
        .min_by(|&a, &b| {
            field.inward[a]
                .dot(outward)
                .total_cmp(&field.inward[b].dot(outward))
        })
        .map_or(0.0, |k| field.slope[k])
}

/// Sums of the force density over the pieces of the overlap.
#[derive(Default)]
struct Resultant {
    /// Force on A, N.
    force: DVec2,
    /// Moment of the force density on A about the origin, N·m.
    moment: f64,
    energy: f64,
    area: f64,
    /// Σ area·centroid of the pieces.
    first_moment: DVec2,
}

impl Resultant {
    fn add(&mut self, area: f64, centroid: DVec2, density: DVec2, potential: f64) {
        self.force += density * area;
        self.moment += centroid.perp_dot(density) * area;
        self.energy += potential * area;
        self.area += area;
        self.first_moment += centroid * area;
    }

    /// The resultant force on A on the line of action nearest the overlap's centroid.
    fn on_a(&self) -> Option<PotentialForce> {
        let magnitude = self.force.length();
        if !(magnitude > 0.0 && self.area > 0.0) {
            return None;
        }
        let centroid = self.first_moment / self.area;
        let direction = self.force / magnitude;
        // The line of action is {p : p × F_A = M}; from the centroid g it lies at
        // p = g + u·perp(F̂) with u = (g × F_A − M)/|F_A|.
        let offset = (centroid.perp_dot(self.force) - self.moment) / magnitude;
        Some(PotentialForce {
            force: self.force,
            point: centroid + direction.perp() * offset,
            energy: self.energy,
        })
    }
}

/// The potential contact of the bodies of fields `a` and `b` whose overlap (the convex
/// intersection of their polygons, counter-clockwise) is `overlap`: the force on b, or `None`
/// if it is nothing.
///
/// The pieces (A's triangle k) ∩ (B's triangle l) are cut from the overlap O = A ∩ B: since O
/// lies in both polygons, O ∩ (triangle k) is O between the two rays from A's centroid through
/// vertices k and k + 1, and likewise in B. A shallow overlap meets one or two triangles of
/// each body, and the other wedges leave nothing after a clip of its few vertices.
pub fn between_bodies(overlap: &[DVec2], a: Field<'_>, b: Field<'_>) -> Option<PotentialForce> {
    SCRATCH.with_borrow_mut(|[in_a, in_b]| {
        let mut sum = Resultant::default();
        for k in 0..a.len() {
            let Some(piece_a) = in_a.clip_by_lines(overlap, &a.wedge(k)) else {
                continue;
            };
            for l in 0..b.len() {
                let Some(piece) = in_b.clip_by_lines(piece_a, &b.wedge(l)) else {
                    continue;
                };
                let (area, centroid) = area_centroid(piece);
                if area <= 0.0 {
                    continue;
                }
                let density = a.gradient(k) - b.gradient(l);
                let potential = a.potential(k, centroid) + b.potential(l, centroid);
                sum.add(area, centroid, density, potential);
            }
        }
        // B gets the opposite force on the same line.
        sum.on_a().map(|f| PotentialForce {
            force: -f.force,
            ..f
        })
    })
}

thread_local! {
    /// Working memory of [`between_bodies`], one set per thread: the overlap's part in one
    /// triangle of A, and that part's piece in one triangle of B.
    static SCRATCH: RefCell<[OverlapScratch; 2]> = RefCell::new(Default::default());
}

/// The potential contact between the body of field `body` and the wall through `wall_point`
/// with unit normal `wall_normal` (into the free side): the force on the body, or `None` if
/// it is wholly in front of the wall.
pub fn with_wall(body: Field<'_>, wall_point: DVec2, wall_normal: DVec2) -> Option<PotentialForce> {
    let wall_slope = body.wall_slope;
    let mut sum = Resultant::default();
    for k in 0..body.len() {
        let Some(piece) = half_plane_overlap(&body.triangle(k), wall_point, wall_normal) else {
            continue;
        };
        // ∇φ_wall = −κ_w·n: the density on the body is ∇φ_body − ∇φ_wall.
        let density = body.gradient(k) + wall_normal * wall_slope;
        let potential = body.potential(k, piece.centroid)
            + wall_slope * (wall_point - piece.centroid).dot(wall_normal);
        sum.add(piece.area, piece.centroid, density, potential);
    }
    sum.on_a()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geometry::convex_overlap;

    /// The resultant summed triangle by triangle, (A's triangle k) ∩ (B's triangle l) clipped
    /// from the triangles themselves: the definition the wedge decomposition must reproduce.
    fn by_triangles(
        (a, center_a): (&[DVec2], DVec2),
        (b, center_b): (&[DVec2], DVec2),
        normal_stiffness: f64,
    ) -> Option<PotentialForce> {
        let fields = Fields::of([(a, center_a), (b, center_b)], normal_stiffness);
        let (field_a, field_b) = (fields.field(0, a, center_a), fields.field(1, b, center_b));
        let mut sum = Resultant::default();
        for k in 0..field_a.len() {
            for l in 0..field_b.len() {
                let Some(piece) = convex_overlap(&field_a.triangle(k), &field_b.triangle(l)) else {
                    continue;
                };
                let density = field_a.gradient(k) - field_b.gradient(l);
                let potential =
                    field_a.potential(k, piece.centroid) + field_b.potential(l, piece.centroid);
                sum.add(piece.area, piece.centroid, density, potential);
            }
        }
        sum.on_a().map(|f| PotentialForce {
            force: -f.force,
            ..f
        })
    }

    /// The resultant by [`between_bodies`], from the overlap as the narrow phase clips it.
    fn by_wedges(
        (a, center_a): (&[DVec2], DVec2),
        (b, center_b): (&[DVec2], DVec2),
        normal_stiffness: f64,
    ) -> Option<PotentialForce> {
        let mut clipper = OverlapScratch::default();
        let (_, overlap) = clipper.convex_overlap_and_points(a, b)?;
        let fields = Fields::of([(a, center_a), (b, center_b)], normal_stiffness);
        between_bodies(
            overlap,
            fields.field(0, a, center_a),
            fields.field(1, b, center_b),
        )
    }

    /// A random convex polygon: `n` points in angular order on a circle of radius `size`
    /// about `center`, stretched along x by 0.5–1.5 (an affine map keeps it convex).
    fn polygon(seed: &mut u64, center: DVec2, size: f64, n: usize) -> Vec<DVec2> {
        let mut next = || {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (*seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (turn, stretch) = (next() * std::f64::consts::TAU, 0.5 + next());
        (0..n)
            .map(|k| {
                let angle = turn + std::f64::consts::TAU * (k as f64 + 0.6 * next()) / n as f64;
                let on_circle = DVec2::from_angle(angle) * size;
                center + DVec2::new(on_circle.x * stretch, on_circle.y)
            })
            .collect()
    }

    /// Cutting the pieces from the overlap, wedge by wedge, gives the force, its line and the
    /// energy of the triangle-by-triangle sum to 1e-9 of their scale, for 500 random pairs
    /// of 3- to 8-gons from grazing to deep overlaps (one inside the other among them).
    #[test]
    fn wedges_of_the_overlap_give_the_triangle_by_triangle_resultant() {
        let mut seed = 7;
        let mut compared = 0;
        for case in 0..500 {
            let n = 3 + case % 6;
            let m = 3 + (case / 6) % 6;
            let a = polygon(&mut seed, DVec2::ZERO, 1.0, n);
            let size_b = if case % 25 == 0 { 0.2 } else { 1.0 };
            let offset = DVec2::from_angle(case as f64) * (0.3 + 1.6 * (case % 10) as f64 / 10.0);
            let b = polygon(&mut seed, offset, size_b, m);
            let (ca, cb) = (area_centroid(&a).1, area_centroid(&b).1);
            let fast = by_wedges((&a, ca), (&b, cb), 1e6);
            let slow = by_triangles((&a, ca), (&b, cb), 1e6);
            match (fast, slow) {
                (Some(f), Some(s)) => {
                    let scale = s.force.length();
                    assert!(
                        (f.force - s.force).length() <= 1e-9 * scale,
                        "case {case}: force"
                    );
                    assert!(
                        (f.energy - s.energy).abs() <= 1e-9 * s.energy,
                        "case {case}"
                    );
                    // The same line of action: the points differ only along the force.
                    let across = (f.point - s.point).perp_dot(s.force / scale);
                    assert!(across.abs() <= 1e-9, "case {case}: line of action");
                    compared += 1;
                }
                (None, None) => {}
                (f, s) => panic!("case {case}: {f:?} against {s:?}"),
            }
        }
        assert!(compared > 200, "only {compared} overlapping pairs");
    }
}

//! The separating edge a candidate pair keeps from step to step: an edge of the clip polygon
//! that the whole subject lies beyond. While it still holds, the pair is known not to overlap
//! without clipping it; most pairs whose boxes overlap but whose polygons do not stay so for
//! many steps.
//!
//! Skipping the clipping changes nothing: whenever [`SeparatingEdge::holds`], the clipping of
//! [`OverlapScratch::convex_overlap`](super::geometry::OverlapScratch::convex_overlap) gives
//! `None` as well. That clipping cuts the subject by every edge line of the clip polygon in
//! turn, and every vertex it makes on the way lies on the subject (to within rounding, since
//! the subject is convex); so when it reaches this edge, every vertex is beyond the edge's
//! line and none is kept. The edge must hold with a margin far above that rounding
//! ([`MARGIN`]), and only the clip polygon's edges qualify: an edge of the subject that the
//! clip polygon lies beyond proves the same overlap empty, but the clipping's intermediate
//! polygons need not lie near the subject's side of it, so it could not be shown to agree.

use glam::DVec2;

/// How far beyond the edge's line every vertex must be, relative to the size of the numbers
/// involved: the side s = d⊥·(p − a) of a vertex p from the edge a → a + d must satisfy
/// s < −MARGIN·|d|_∞·(|a|_∞ + |p − a|_∞). The clipping's rounding moves a vertex by some
/// 1e-15 of its coordinates; this is a million times that.
pub const MARGIN: f64 = 1e-9;

/// What a pair knows of its separation: an edge of the clip polygon (its index, below
/// [`FIRST_WAIT`]: from vertex k to vertex k + 1) that the subject was found beyond; or that a
/// search found none, and how many more times the pair must be clipped apart before the next
/// search; or nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeparatingEdge(u8);

/// The first value that is not an edge: from it, the clippings apart to wait before the next
/// search (a polygon has at most 32 edges, `MAX_POLYGON_VERTICES`).
const FIRST_WAIT: u8 = 128;

/// Clippings apart between two searches that found no edge. A pair apart only across an edge
/// of the subject stays so for many steps; searching it at every step cost 1.5 % of a pile's
/// step (callgrind), and a pair that comes to lie beyond an edge of the clip polygon is found
/// this many steps late at most.
const SEARCH_EVERY: u8 = 8;

impl SeparatingEdge {
    /// Nothing known: search at the next clipping apart.
    pub const NONE: Self = Self(u8::MAX);

    /// The first edge of `clip` (counter-clockwise) that every vertex of `subject` lies beyond
    /// by the [`MARGIN`], or [`Self::NONE`].
    pub fn find(subject: &[DVec2], clip: &[DVec2]) -> Self {
        (0..clip.len().min(usize::from(FIRST_WAIT)))
            .find(|&k| beyond(subject, clip, k))
            .map_or(Self::NONE, |k| Self(k as u8))
    }

    /// What the pair knows after a clipping found that `subject` and `clip` do not overlap:
    /// the edge [`Self::find`] gives, looked for only every [`SEARCH_EVERY`] such clippings
    /// while the searches find none.
    pub fn after_clipped_apart(self, subject: &[DVec2], clip: &[DVec2]) -> Self {
        match self.0 {
            wait @ FIRST_WAIT..=254 if wait > FIRST_WAIT => Self(wait - 1),
            _ => match Self::find(subject, clip) {
                Self::NONE => Self(FIRST_WAIT + SEARCH_EVERY - 1),
                edge => edge,
            },
        }
    }

    /// Whether this is an edge of `clip` that every vertex of `subject` still lies beyond by
    /// the [`MARGIN`] (false when it is no edge, or one `clip` does not have). When it is, the
    /// two polygons do not overlap.
    #[inline]
    pub fn holds(self, subject: &[DVec2], clip: &[DVec2]) -> bool {
        let k = usize::from(self.0);
        k < clip.len() && beyond(subject, clip, k)
    }
}

/// Whether every vertex of `subject` lies beyond edge `k` of `clip` (on its right, the
/// outside of a counter-clockwise polygon) by the [`MARGIN`].
#[inline]
fn beyond(subject: &[DVec2], clip: &[DVec2], k: usize) -> bool {
    let a = clip[k];
    let d = clip[if k + 1 == clip.len() { 0 } else { k + 1 }] - a;
    let scale = MARGIN * d.abs().max_element();
    let reach = a.abs().max_element();
    subject.iter().all(|&p| {
        let r = p - a;
        d.perp_dot(r) < -scale * (reach + r.abs().max_element())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geometry::OverlapScratch;

    /// A small seeded generator of numbers in [0, 1) (splitmix64), so that the engine's tests
    /// need nothing from the scene layer.
    struct Unit(u64);

    impl Unit {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            (z ^ (z >> 31)) as f64 / 2f64.powi(64)
        }
    }

    /// A random convex polygon: 3–6 points at sorted random angles on an ellipse of semi-axes
    /// `size` and 0.4–1 × `size`, turned and placed at `center`.
    fn polygon(unit: &mut Unit, center: DVec2, size: f64) -> Vec<DVec2> {
        let n = 3 + (unit.next() * 4.0) as usize;
        let mut angles: Vec<f64> = (0..n)
            .map(|_| unit.next() * std::f64::consts::TAU)
            .collect();
        angles.sort_by(f64::total_cmp);
        let (a, b) = (size, size * (0.4 + 0.6 * unit.next()));
        let turn = DVec2::from_angle(unit.next() * std::f64::consts::TAU);
        angles
            .iter()
            .map(|&t| center + turn.rotate(DVec2::new(a * t.cos(), b * t.sin())))
            .collect()
    }

    /// Whether a polygon is counter-clockwise with every corner turning left clearly.
    fn strictly_convex(p: &[DVec2]) -> bool {
        let n = p.len();
        (0..n).all(|k| (p[(k + 1) % n] - p[k]).perp_dot(p[(k + 2) % n] - p[(k + 1) % n]) > 1e-12)
    }

    /// Asserts what the narrow phase relies on: an edge that holds means that the clipping
    /// finds no overlap. Returns whether one held.
    fn check(clipper: &mut OverlapScratch, subject: &[DVec2], clip: &[DVec2], what: &str) -> bool {
        let edge = SeparatingEdge::find(subject, clip);
        let held = edge.holds(subject, clip);
        assert_eq!(
            held,
            edge != SeparatingEdge::NONE,
            "{what}: a found edge must hold"
        );
        if held {
            let overlap = clipper.convex_overlap(subject, clip);
            assert!(
                overlap.is_none(),
                "{what}: edge {edge:?} holds, clipping gives {overlap:?}"
            );
        }
        held
    }

    /// In 20,000 random pairs of convex polygons (1 cm across, near the origin and 1–2 km
    /// from it), from far apart to deeply overlapping, and each separated pair moved on to
    /// 1e-6, 1e-9 and 1e-12 of its size from touching, to touching and just past it: an edge
    /// that holds always means that the clipping finds no overlap. And an edge is found for
    /// more than half of the separated pairs (so that `find` is not simply `NONE`).
    #[test]
    fn an_edge_that_holds_means_the_clipping_finds_no_overlap() {
        let mut unit = Unit(7);
        let mut clipper = OverlapScratch::default();
        let (mut held, mut separated) = (0, 0);
        for trial in 0..20_000 {
            let origin = DVec2::new(1e3, -2e3) * (trial % 3) as f64;
            let size = 0.01;
            let clip = polygon(&mut unit, origin, size);
            let direction = DVec2::from_angle(unit.next() * std::f64::consts::TAU);
            let center = origin + direction * 3.0 * size * unit.next();
            let subject = polygon(&mut unit, center, size);
            if !strictly_convex(&clip) || !strictly_convex(&subject) {
                continue;
            }
            separated += usize::from(clipper.convex_overlap(&subject, &clip).is_none());
            let what = format!("trial {trial}");
            if !check(&mut clipper, &subject, &clip, &what) {
                continue;
            }
            held += 1;
            // Move the subject towards the edge's line until its nearest vertex is `left`
            // of its size beyond it (negative: across it).
            let SeparatingEdge(k) = SeparatingEdge::find(&subject, &clip);
            let a = clip[usize::from(k)];
            let d = clip[(usize::from(k) + 1) % clip.len()] - a;
            let outward = DVec2::new(d.y, -d.x) / d.length();
            let gap = subject
                .iter()
                .map(|&p| (p - a).dot(outward))
                .fold(f64::INFINITY, f64::min);
            for left in [1e-6, 1e-9, 1e-12, 0.0, -1e-12] {
                let shift = outward * (left * size - gap);
                let moved: Vec<DVec2> = subject.iter().map(|&p| p + shift).collect();
                check(
                    &mut clipper,
                    &moved,
                    &clip,
                    &format!("{what}, {left} of its size away"),
                );
            }
        }
        assert!(
            held * 2 > separated,
            "edges held for {held} of {separated} separated pairs"
        );
    }

    /// An edge holds exactly while the subject is beyond it: two unit squares side by side
    /// with a gap of 0.1 are separated by the clip square's right edge (edge 1), and no longer
    /// once the subject has moved back to touch; `NONE` and an edge the clip polygon does not
    /// have never hold.
    #[test]
    fn an_edge_holds_while_the_subject_is_beyond_it() {
        let square = |x: f64| {
            vec![
                DVec2::new(x, 0.0),
                DVec2::new(x + 1.0, 0.0),
                DVec2::new(x + 1.0, 1.0),
                DVec2::new(x, 1.0),
            ]
        };
        let clip = square(0.0);
        let edge = SeparatingEdge::find(&square(1.1), &clip);
        assert_eq!(edge, SeparatingEdge(1));
        assert!(edge.holds(&square(1.1), &clip));
        assert!(!edge.holds(&square(1.0), &clip));
        assert_eq!(
            SeparatingEdge::find(&square(0.5), &clip),
            SeparatingEdge::NONE
        );
        assert!(!SeparatingEdge::NONE.holds(&square(5.0), &clip));
        assert!(!SeparatingEdge(4).holds(&square(5.0), &clip));
    }

    /// A pair clipped apart finds its edge at once; one apart only across an edge of the
    /// subject (no edge of the clip polygon has it beyond) searches again only every
    /// `SEARCH_EVERY` clippings apart, and never holds meanwhile.
    #[test]
    fn a_search_in_vain_waits_before_the_next() {
        let clip = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.5, 1.0),
        ];
        let beyond_clip = clip
            .iter()
            .map(|&p| p + DVec2::new(0.0, -1.5))
            .collect::<Vec<_>>();
        assert_eq!(
            SeparatingEdge::NONE.after_clipped_apart(&beyond_clip, &clip),
            SeparatingEdge(0)
        );
        // A triangle pointing down at the clip triangle's apex: apart across its own base.
        let above: Vec<DVec2> = [(0.5, 1.1), (1.5, 2.1), (-0.5, 2.1)]
            .map(|(x, y)| DVec2::new(x, y))
            .to_vec();
        assert_eq!(SeparatingEdge::find(&above, &clip), SeparatingEdge::NONE);
        let mut known = SeparatingEdge::NONE;
        let mut searches = 0;
        for _ in 0..3 * SEARCH_EVERY {
            let waiting = known.0 > FIRST_WAIT && known.0 != u8::MAX;
            known = known.after_clipped_apart(&above, &clip);
            searches += usize::from(!waiting);
            assert!(!known.holds(&above, &clip));
        }
        assert_eq!(searches, 3);
    }
}

//! Broad phase: the pairs of bodies whose bounding boxes overlap, found in O(N) with a uniform
//! grid, and a Verlet-style candidate list that is rebuilt only when some body has moved more
//! than half the skin margin since the last build.

use glam::DVec2;

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl Aabb {
    /// The box around `points` (which must not be empty).
    pub fn around(points: &[DVec2]) -> Self {
        let mut min = points[0];
        let mut max = points[0];
        for p in &points[1..] {
            min = min.min(*p);
            max = max.max(*p);
        }
        Self { min, max }
    }

    /// Whether two boxes overlap or touch.
    pub fn overlaps(&self, other: &Self) -> bool {
        self.min.x <= other.max.x
            && other.min.x <= self.max.x
            && self.min.y <= other.max.y
            && other.min.y <= self.max.y
    }

    /// The box grown by `margin` on every side.
    pub fn inflated(&self, margin: f64) -> Self {
        Self {
            min: self.min - DVec2::splat(margin),
            max: self.max + DVec2::splat(margin),
        }
    }
}

/// A uniform grid over a set of boxes; a box is listed in every cell it touches.
struct Grid {
    origin: DVec2,
    cell: f64,
    columns: usize,
    rows: usize,
    /// `cell_start[c]..cell_start[c + 1]` indexes `items` for cell c.
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn build(boxes: &[Aabb]) -> Self {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        let mut largest: f64 = 0.0;
        for b in boxes {
            lo = lo.min(b.min);
            hi = hi.max(b.max);
            largest = largest.max((b.max - b.min).max_element());
        }
        let extent = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        // Cells as large as the largest box, so a box touches at most 2 × 2 cells; coarser if
        // a far-flung body would otherwise make the grid much larger than the body count.
        let mut cell = largest.max(extent.max_element() * 1e-6);
        let cell_budget = (4 * boxes.len() + 16) as f64;
        if (extent.x / cell + 1.0) * (extent.y / cell + 1.0) > cell_budget {
            cell = (extent.x * extent.y / cell_budget).sqrt().max(cell);
            while (extent.x / cell + 1.0) * (extent.y / cell + 1.0) > cell_budget {
                cell *= 1.5;
            }
        }
        let columns = (extent.x / cell) as usize + 1;
        let rows = (extent.y / cell) as usize + 1;
        let mut grid = Self {
            origin: lo,
            cell,
            columns,
            rows,
            cell_start: vec![0; columns * rows + 1],
            items: Vec::new(),
        };
        grid.fill(boxes);
        grid
    }

    fn fill(&mut self, boxes: &[Aabb]) {
        let cells = self.columns * self.rows;
        let mut counts = vec![0u32; cells + 1];
        for b in boxes {
            let (c0, c1, r0, r1) = self.cell_range(b);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    counts[r * self.columns + c + 1] += 1;
                }
            }
        }
        for k in 0..cells {
            counts[k + 1] += counts[k];
        }
        self.cell_start = counts.clone();
        self.items = vec![0; counts[cells] as usize];
        let mut cursor = counts;
        for (index, b) in boxes.iter().enumerate() {
            let (c0, c1, r0, r1) = self.cell_range(b);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let slot = &mut cursor[r * self.columns + c];
                    self.items[*slot as usize] = index as u32;
                    *slot += 1;
                }
            }
        }
    }

    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let local = (p - self.origin) / self.cell;
        let column = (local.x.max(0.0) as usize).min(self.columns - 1);
        let row = (local.y.max(0.0) as usize).min(self.rows - 1);
        (column, row)
    }

    fn cell_range(&self, b: &Aabb) -> (usize, usize, usize, usize) {
        let (c0, r0) = self.cell_of(b.min);
        let (c1, r1) = self.cell_of(b.max);
        (c0, c1, r0, r1)
    }

    /// The pairs (i, j), i < j, whose boxes overlap, for one body i, sorted by j, appended to
    /// `out`. A pair is reported from one cell only: the cell holding the lower-left corner of
    /// the two boxes' intersection.
    fn pairs_of(&self, i: usize, boxes: &[Aabb], out: &mut Vec<(u32, u32)>) {
        let first = out.len();
        let bi = &boxes[i];
        let (c0, c1, r0, r1) = self.cell_range(bi);
        for r in r0..=r1 {
            for c in c0..=c1 {
                let cell = r * self.columns + c;
                let range = self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize;
                for &j in &self.items[range] {
                    let j = j as usize;
                    if j <= i || !bi.overlaps(&boxes[j]) {
                        continue;
                    }
                    let corner = bi.min.max(boxes[j].min);
                    if self.cell_of(corner) == (c, r) {
                        out.push((i as u32, j as u32));
                    }
                }
            }
        }
        out[first..].sort_unstable();
    }
}

/// Every pair (i, j), i < j, of overlapping boxes, sorted, found with a uniform grid in O(N).
pub fn overlapping_pairs(boxes: &[Aabb]) -> Vec<(u32, u32)> {
    if boxes.len() < 2 {
        return Vec::new();
    }
    let grid = Grid::build(boxes);
    // One thread takes the serial path below, so the tests on one thread cover it.
    #[cfg(feature = "parallel")]
    if super::threads::worth_splitting(boxes.len(), super::threads::PAIR_CHUNK) {
        use rayon::prelude::*;
        const CHUNK: usize = super::threads::PAIR_CHUNK;
        let chunks: Vec<Vec<(u32, u32)>> = (0..boxes.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|chunk| {
                let mut out = Vec::new();
                for i in chunk * CHUNK..((chunk + 1) * CHUNK).min(boxes.len()) {
                    grid.pairs_of(i, boxes, &mut out);
                }
                out
            })
            .collect();
        return chunks.concat();
    }
    let mut out = Vec::new();
    for i in 0..boxes.len() {
        grid.pairs_of(i, boxes, &mut out);
    }
    out
}

/// Candidate pairs for the narrow phase, kept from step to step (a Verlet list).
///
/// Pairs are collected with boxes inflated by half the skin `margin`, so a pair missing from
/// the list is more than `margin` apart. The list stays valid while no body has moved (centroid
/// displacement plus rotation × radius) more than `margin / 2` since it was built.
#[derive(Clone, Debug, Default)]
pub struct CandidatePairs {
    margin: f64,
    pairs: Vec<(u32, u32)>,
    reference: Vec<(DVec2, f64)>,
}

impl CandidatePairs {
    /// An empty list with skin `margin` (m); it is built on the first [`Self::update`].
    pub fn new(margin: f64) -> Self {
        Self {
            margin,
            ..Self::default()
        }
    }

    /// The current candidate pairs, sorted.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Whether the list no longer holds for body k at `pose` (position, angle) with `radius`:
    /// it has moved (centroid displacement plus rotation × radius) more than half the skin
    /// since the list was built, or the list was built for fewer bodies.
    pub fn moved_too_far(&self, k: usize, (x, angle): (DVec2, f64), radius: f64) -> bool {
        self.reference.get(k).is_none_or(|&(x0, angle0)| {
            x.distance(x0) + (angle - angle0).abs() * radius > 0.5 * self.margin
        })
    }

    /// Rebuilds the list if `moved_too_far` (some body has, [`Self::moved_too_far`]) or it was
    /// built for another number of bodies, and says whether it did. `poses[k]` is body k's
    /// (position, angle) and `boxes[k]` its current bounding box.
    pub fn update(
        &mut self,
        moved_too_far: bool,
        poses: impl ExactSizeIterator<Item = (DVec2, f64)>,
        boxes: &[Aabb],
    ) -> bool {
        if !moved_too_far && self.reference.len() == boxes.len() {
            return false;
        }
        let half = 0.5 * self.margin;
        let inflated: Vec<Aabb> = boxes.iter().map(|b| b.inflated(half)).collect();
        self.pairs = overlapping_pairs(&inflated);
        self.reference.clear();
        self.reference.extend(poses);
        true
    }
}

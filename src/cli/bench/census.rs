//! The narrow phase's census of a world: of the broad phase's candidate pairs, how many pass
//! the box test, how many of those overlap, and how many of the others lie beyond an edge of
//! the second polygon (the pairs whose clipping the narrow phase skips while that edge holds,
//! [`SeparatingEdge`]); and what clipping each kind costs, and checking the edge, timed in one
//! run.

use std::collections::HashSet;
use std::hint::black_box;
use std::time::Instant;

use glam::DVec2;

use super::ROUNDS;
use crate::sim::World;
use crate::sim::broadphase::Aabb;
use crate::sim::geometry::{OverlapScratch, vertex_mean};
use crate::sim::separation::SeparatingEdge;

/// Each round clips its pairs this many times over.
const PASSES: usize = 20;

/// What [`take`] counted and timed.
pub struct Census {
    /// Candidate pairs of the broad phase (Verlet list) not joined by an intact bond.
    pub candidates: usize,
    /// Of those, the pairs whose bounding boxes overlap (the narrow phase clips these).
    pub boxes_overlap: usize,
    /// Of those, the pairs whose polygons overlap.
    pub overlapping: usize,
    /// Of the pairs whose boxes overlap but whose polygons do not, those beyond an edge of
    /// the second polygon: the narrow phase keeps that edge and skips clipping them.
    pub beyond_an_edge: usize,
    /// Clipping one pair whose boxes overlap but whose polygons do not, ns.
    pub separated_nanos: f64,
    /// Clipping one pair that overlaps, ns.
    pub overlapping_nanos: f64,
    /// Clipping one pair beyond an edge (were it not skipped), ns.
    pub beyond_clip_nanos: f64,
    /// Checking that a pair is still beyond its kept edge, ns.
    pub beyond_check_nanos: f64,
}

impl Census {
    /// The pairs whose boxes overlap but whose polygons do not.
    pub fn separated(&self) -> usize {
        self.boxes_overlap - self.overlapping
    }

    /// µs per step spent clipping the separated pairs.
    pub fn separated_micros(&self) -> f64 {
        self.separated() as f64 * self.separated_nanos * 1e-3
    }

    /// µs per step spent clipping every pair whose boxes overlap.
    pub fn clipping_micros(&self) -> f64 {
        self.separated_micros() + self.overlapping as f64 * self.overlapping_nanos * 1e-3
    }

    /// µs per step that checking the kept edges instead of clipping the pairs beyond them
    /// saves.
    pub fn skip_saves_micros(&self) -> f64 {
        self.beyond_an_edge as f64 * (self.beyond_clip_nanos - self.beyond_check_nanos) * 1e-3
    }
}

/// Counts the pairs of `world` as its narrow phase would see them now, and times clipping
/// each kind on this thread.
pub fn take(world: &World) -> Census {
    let vertices: Vec<Vec<DVec2>> = (0..world.bodies().len())
        .map(|b| world.body_vertices(b))
        .collect();
    let boxes: Vec<Aabb> = vertices.iter().map(|v| Aabb::around(v)).collect();
    // As the narrow phase has them: each body's vertex mean, worked out once for all its pairs.
    let means: Vec<DVec2> = vertices.iter().map(|v| vertex_mean(v)).collect();
    let bonded: HashSet<(u32, u32)> = world
        .bonds()
        .iter()
        .filter(|b| b.is_intact())
        .map(|b| (b.i, b.j))
        .collect();
    let mut clipper = OverlapScratch::default();
    let (mut candidates, mut separated, mut overlapping, mut beyond) =
        (0, Vec::new(), Vec::new(), Vec::new());
    for &(i, j) in world.candidate_pairs() {
        if bonded.contains(&(i, j)) {
            continue;
        }
        candidates += 1;
        let (i, j) = (i as usize, j as usize);
        if !boxes[i].overlaps(&boxes[j]) {
            continue;
        }
        if clipper.convex_overlap(&vertices[i], &vertices[j]).is_some() {
            overlapping.push((i, j));
        } else {
            separated.push((i, j));
            let edge = SeparatingEdge::find(&vertices[i], &vertices[j]);
            if edge != SeparatingEdge::NONE {
                beyond.push((i, j, edge));
            }
        }
    }
    // ns per pair of PASSES passes over `count` pairs begun at `started`.
    let nanos = |count: usize, started: Instant| {
        started.elapsed().as_secs_f64() * 1e9 / (PASSES * count.max(1)) as f64
    };
    let mut clip_round = |pairs: &[(usize, usize)]| {
        let started = Instant::now();
        for _ in 0..PASSES {
            for &(i, j) in pairs {
                black_box(clipper.overlap_of_means(
                    (black_box(&vertices[i]), means[i]),
                    (&vertices[j], means[j]),
                ));
            }
        }
        nanos(pairs.len(), started)
    };
    let beyond_pairs: Vec<(usize, usize)> = beyond.iter().map(|&(i, j, _)| (i, j)).collect();
    let check_round = || {
        let started = Instant::now();
        for _ in 0..PASSES {
            for &(i, j, edge) in &beyond {
                black_box(black_box(edge).holds(black_box(&vertices[i]), &vertices[j]));
            }
        }
        nanos(beyond.len(), started)
    };
    let mut fastest = [f64::INFINITY; 4];
    for _ in 0..ROUNDS {
        let round = [
            clip_round(&separated),
            clip_round(&overlapping),
            clip_round(&beyond_pairs),
            check_round(),
        ];
        for (best, now) in fastest.iter_mut().zip(round) {
            *best = best.min(now);
        }
    }
    let [
        separated_nanos,
        overlapping_nanos,
        beyond_clip_nanos,
        beyond_check_nanos,
    ] = fastest;
    Census {
        candidates,
        boxes_overlap: separated.len() + overlapping.len(),
        overlapping: overlapping.len(),
        beyond_an_edge: beyond.len(),
        separated_nanos,
        overlapping_nanos,
        beyond_clip_nanos,
        beyond_check_nanos,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::bench::pile::settled_pile;

    /// The census of a small settled pile counts as the narrow phase does: its overlapping
    /// pairs are the world's body–body contacts (the same clipping decides both), none of its
    /// counts exceeds the one before, some separated pairs lie beyond an edge, and every kind
    /// of pair takes a positive time.
    #[test]
    fn census_counts_the_contacts_of_the_narrow_phase() {
        let (world, _) = settled_pile(150).expect("the pile settles");
        let census = take(&world);
        assert_eq!(census.overlapping, world.contacts().len());
        assert!(census.overlapping > 100, "{} contacts", census.overlapping);
        assert!(census.separated() > 0);
        assert!(census.beyond_an_edge > 0 && census.beyond_an_edge <= census.separated());
        assert!(census.boxes_overlap <= census.candidates);
        assert!(census.separated_nanos > 0.0 && census.overlapping_nanos > 0.0);
        assert!(census.beyond_clip_nanos > 0.0 && census.beyond_check_nanos > 0.0);
    }
}

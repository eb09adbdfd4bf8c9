//! Measures the narrow phase: Crumble's clipping in fixed buffers (`OverlapScratch`) against
//! parry2d-f64's `convex_polygons_intersection_points`, on the same shallow overlaps of random
//! 4–6-gons (the typical contact of a dense pile), and checks that the areas agree.
//!
//! `cargo run --release --features parry-comparison --example overlap_vs_parry [-- --report docs/narrow-phase.md]`
//! (parry2d-f64 is an optional dependency, behind the feature `parry-comparison`, for this
//! measurement only).

use std::time::Instant;

use crumble::scene::generate::{PolygonShape, random_convex_polygon};
use crumble::scene::rng::Rng;
use crumble::sim::geometry::{OverlapScratch, area_centroid};
use glam::DVec2;
use parry2d_f64::math::Vector as ParryVector;

fn main() {
    let shape = PolygonShape {
        size: [0.016, 0.022],
        vertices: [4, 6],
        elongation: 0.3,
    };
    let mut rng = Rng::new(7);
    let mut clipper = OverlapScratch::default();
    let mut pairs = Vec::new();
    while pairs.len() < 20_000 {
        let a = random_convex_polygon(&mut rng, &shape);
        let b0 = random_convex_polygon(&mut rng, &shape);
        let direction = DVec2::from_angle(rng.range(0.0, std::f64::consts::TAU));
        let distance = rng.range(0.012, 0.022);
        let b: Vec<DVec2> = b0.iter().map(|v| *v + direction * distance).collect();
        if let Some(o) = clipper.convex_overlap(&a, &b) {
            let small = area_centroid(&a).0.min(area_centroid(&b).0);
            if o.area < 0.05 * small {
                pairs.push((a, b));
            }
        }
    }
    let to_parry = |p: &[DVec2]| {
        p.iter()
            .map(|v| ParryVector::new(v.x, v.y))
            .collect::<Vec<_>>()
    };
    let parry_pairs: Vec<_> = pairs
        .iter()
        .map(|(a, b)| (to_parry(a), to_parry(b)))
        .collect();

    let repeats = 20;
    let started = Instant::now();
    let mut ours_total = 0.0;
    for _ in 0..repeats {
        for (a, b) in &pairs {
            ours_total += clipper.convex_overlap(a, b).map_or(0.0, |o| o.area);
        }
    }
    let ours = started.elapsed().as_secs_f64() / (repeats * pairs.len()) as f64;

    let started = Instant::now();
    let mut parry_total = 0.0;
    let mut points = Vec::new();
    for _ in 0..repeats {
        for (a, b) in &parry_pairs {
            points.clear();
            parry2d_f64::transformation::convex_polygons_intersection_points(a, b, &mut points);
            if points.len() >= 3 {
                let polygon: Vec<DVec2> = points.iter().map(|p| DVec2::new(p.x, p.y)).collect();
                parry_total += area_centroid(&polygon).0;
            }
        }
    }
    let parry = started.elapsed().as_secs_f64() / (repeats * pairs.len()) as f64;
    let line = format!(
        "{} shallow overlaps of random {}–{}-gons: Crumble clipping {:.1} ns/pair (area, centroid and crossing chord), parry2d-f64 convex_polygons_intersection_points {:.1} ns/pair (vertices only, area added); total areas agree to {:.1e} relative",
        pairs.len(),
        shape.vertices[0],
        shape.vertices[1],
        ours * 1e9,
        parry * 1e9,
        ((ours_total - parry_total) / ours_total).abs()
    );
    println!("{line}");
    let args: Vec<String> = std::env::args().collect();
    if let Some(path) = args
        .iter()
        .position(|a| a == "--report")
        .and_then(|k| args.get(k + 1))
    {
        let text = format!(
            "# Narrow phase: Crumble against parry2d-f64\n\n\
             Written by `cargo run --release --features parry-comparison --example overlap_vs_parry -- --report {path}`.\n\n\
             - {line}\n\n\
             Both are timed in the same run on the same pairs. parry's routine returns only the \
             vertices of the overlap; the engine also needs the two boundary-crossing points (the \
             chord), which the tagged clipping records as it goes. The engine keeps its own \
             clipping on the hot path; parry2d-f64 is an optional dependency (feature \
             `parry-comparison`) for this measurement only.\n"
        );
        std::fs::write(path, text).expect("write the report");
    }
}

//! Random convex polygons and their placement without overlap in a rectangle.

use std::f64::consts::TAU;

use glam::DVec2;

use super::rng::Rng;

/// Shape parameters of a random convex polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonShape {
    /// Range of the circumscribed diameter, m.
    pub size: [f64; 2],
    /// Range of the vertex count (inclusive).
    pub vertices: [usize; 2],
    /// Largest elongation e: the minor/major axis ratio is drawn from [1 − e, 1].
    pub elongation: f64,
}

/// A random convex polygon centred at the origin, counter-clockwise.
///
/// Its n vertices lie on an ellipse (a strictly convex curve, so the polygon is convex) at
/// angles θ_k = (k + u_k)·2π/n with u_k ∈ [−0.35, 0.35]: consecutive vertices are at least
/// 0.3·2π/n apart, so no vertex is nearly collinear with its neighbours. The ellipse's major
/// semi-axis is half the drawn size, and the whole is turned by a random angle.
pub fn random_convex_polygon(rng: &mut Rng, shape: &PolygonShape) -> Vec<DVec2> {
    let n = rng.range_inclusive(shape.vertices[0], shape.vertices[1]);
    let major = 0.5 * rng.range(shape.size[0], shape.size[1]);
    let minor = major * (1.0 - shape.elongation * rng.unit());
    let turn = DVec2::from_angle(rng.range(0.0, TAU));
    (0..n)
        .map(|k| {
            let theta = (k as f64 + rng.range(-0.35, 0.35)) * TAU / n as f64;
            turn.rotate(DVec2::new(major * theta.cos(), minor * theta.sin()))
        })
        .collect()
}

/// How many polygons of circumscribed diameter at most `largest` fit in the rectangle
/// [min, max] on the placement lattice (`usize::MAX` for a region too large to count).
pub fn lattice_capacity(min: DVec2, max: DVec2, largest: f64) -> usize {
    let extent = max - min;
    if largest <= 0.0 || extent.x < largest || extent.y < largest {
        return 0;
    }
    // Each saturates: a region of 1e308 m has more columns than a usize counts.
    let columns = (extent.x / largest).floor() as usize;
    let rows = (extent.y / largest).floor() as usize;
    columns.saturating_mul(rows)
}

/// `count` random convex polygons placed without overlap in [min, max].
///
/// Each lies in its own cell of a square lattice of pitch equal to the largest size (so no
/// two can touch), filled row by row from the bottom, jittered inside its cell by the room
/// its own size leaves. Returns `None` if they do not fit ([`lattice_capacity`]).
pub fn place_polygons(
    rng: &mut Rng,
    shape: &PolygonShape,
    count: usize,
    min: DVec2,
    max: DVec2,
) -> Option<Vec<Vec<DVec2>>> {
    let pitch = shape.size[1];
    if count > lattice_capacity(min, max, pitch) {
        return None;
    }
    let columns = ((max.x - min.x) / pitch).floor() as usize;
    let polygons = (0..count)
        .map(|k| {
            let cell_center = min
                + DVec2::new(
                    ((k % columns) as f64 + 0.5) * pitch,
                    ((k / columns) as f64 + 0.5) * pitch,
                );
            let polygon = random_convex_polygon(rng, shape);
            let reach = polygon.iter().map(|v| v.length()).fold(0.0, f64::max);
            let room = (0.5 * pitch - reach).max(0.0);
            let jitter = DVec2::new(rng.range(-room, room), rng.range(-room, room));
            polygon
                .into_iter()
                .map(|v| v + cell_center + jitter)
                .collect()
        })
        .collect();
    Some(polygons)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lattice_holds_its_whole_cells_and_a_huge_region_saturates() {
        let capacity = |max: [f64; 2], largest| lattice_capacity(DVec2::ZERO, max.into(), largest);
        assert_eq!(capacity([4.5, 4.5], 0.45), 100);
        assert_eq!(capacity([1.0, 0.3], 0.45), 0, "lower than one cell");
        // 1e308 / 0.45 columns and as many rows: the product wrapped to 1 before, and the
        // scene was refused as holding one polygon.
        assert_eq!(capacity([1e308, 1e308], 0.45), usize::MAX);
    }
}

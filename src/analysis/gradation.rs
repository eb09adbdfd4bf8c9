//! Gradation: the particle size distribution of an assembly and two breakage indices of
//! rockfill engineering, Marsal's B_g and Hardin's B_r (docs/ARCHITECTURE.md "Gradation").
//!
//! A particle is a cluster of sub-particles still joined by intact bonds; its size is the
//! equivalent diameter D = √(4A/π) of its area, and its share of the assembly's mass is its
//! share of the area (one density, one thickness).
//!
//! - **Marsal (1967)**: the sample is sieved on a series of sieves; B_g is the sum, over the
//!   sieves, of the positive differences between the initial and the current percentage retained
//!   on each. Our sieves are the series of openings 1 mm·√2ᵏ (k an integer: … 256, 362, 512 mm),
//!   whose ratio √2 is that of the fine standard series (ISO 565 R20/3 is close to it), from the
//!   first opening above the largest particle down to the first below the smallest.
//! - **Hardin (1985)**: a particle of size D > 0.074 mm (the silt limit) has the breakage
//!   potential b_p = log₁₀(D/0.074 mm). The potential of a gradation is
//!   B_p = ∫ b_p df = Σ w·b_p over particles of mass share w, the total breakage
//!   B_t = B_p(initial) − B_p(now), and the relative breakage B_r = B_t/B_p(initial) ∈ [0, 1].

use crate::sim::{Clusters, SubParticle};

/// Hardin's lower size limit (silt), m.
pub const HARDIN_CUTOFF: f64 = 0.074e-3;

/// The particles of an assembly by size: equivalent diameters and mass shares, sorted by size.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gradation {
    /// (equivalent diameter D, m; mass share), smallest first; the shares sum to 1.
    particles: Vec<(f64, f64)>,
}

impl Gradation {
    /// The gradation of the clusters of `bodies`.
    pub fn of(clusters: &Clusters, bodies: &[SubParticle]) -> Self {
        Self::from_areas(&clusters.areas(bodies))
    }

    /// The gradation of the base particles of `bodies`, each whole as it was built (the
    /// reference of [`BreakageIndices`]): the areas of the sub-particles summed by base particle.
    pub fn of_base_particles(bodies: &[SubParticle]) -> Self {
        let count = bodies
            .iter()
            .map(|b| b.base as usize + 1)
            .max()
            .unwrap_or(0);
        let mut areas = vec![0.0; count];
        for body in bodies {
            areas[body.base as usize] += body.area;
        }
        areas.retain(|&a| a > 0.0);
        Self::from_areas(&areas)
    }

    /// The gradation of particles with these areas, m².
    pub fn from_areas(areas: &[f64]) -> Self {
        let total: f64 = areas.iter().sum();
        let mut particles: Vec<(f64, f64)> = areas
            .iter()
            .map(|&a| (equivalent_diameter(a), a / total))
            .collect();
        particles.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { particles }
    }

    /// Number of particles.
    pub fn count(&self) -> usize {
        self.particles.len()
    }

    /// The largest equivalent diameter, m (0 without particles).
    pub fn largest(&self) -> f64 {
        self.particles.last().map_or(0.0, |p| p.0)
    }

    /// The smallest equivalent diameter, m (infinite without particles).
    pub fn smallest(&self) -> f64 {
        self.particles.first().map_or(f64::INFINITY, |p| p.0)
    }

    /// The gradation curve on `sieves`: (opening, m; % passing by mass) for each sieve,
    /// smallest opening first.
    pub fn curve(&self, sieves: &[f64]) -> Vec<(f64, f64)> {
        let mut curve: Vec<(f64, f64)> = sieves
            .iter()
            .map(|&d| (d, 100.0 * self.passing(d)))
            .collect();
        curve.sort_by(|a, b| a.0.total_cmp(&b.0));
        curve
    }

    /// The mass share of particles no larger than `size` (the fraction passing a sieve of
    /// that size), in [0, 1].
    pub fn passing(&self, size: f64) -> f64 {
        self.particles
            .iter()
            .take_while(|p| p.0 <= size)
            .map(|p| p.1)
            .sum::<f64>()
            + 0.0 // an empty sum of f64 is −0.0
    }

    /// The size below which a share `fraction` of the mass lies (D_10, D_50, …), m: the
    /// smallest particle size at which the passing share reaches `fraction`.
    pub fn size_at(&self, fraction: f64) -> f64 {
        let mut passing = 0.0;
        for &(size, share) in &self.particles {
            passing += share;
            if passing >= fraction {
                return size;
            }
        }
        self.largest()
    }

    /// The percentage retained on each of `sieves` (largest first): the mass share, in %, of
    /// particles no larger than the previous sieve and larger than this one (anything larger
    /// than the first sieve counts on the first).
    pub fn retained(&self, sieves: &[f64]) -> Vec<f64> {
        let mut retained = Vec::with_capacity(sieves.len());
        for (k, &sieve) in sieves.iter().enumerate() {
            let above = if k == 0 { f64::INFINITY } else { sieves[k - 1] };
            let share: f64 = self
                .particles
                .iter()
                .filter(|p| p.0 > sieve && p.0 <= above)
                .map(|p| p.1)
                .sum();
            retained.push(100.0 * share);
        }
        retained
    }

    /// Hardin's breakage potential B_p = Σ w·log₁₀(D/0.074 mm) over particles above the cutoff.
    pub fn hardin_potential(&self) -> f64 {
        self.particles
            .iter()
            .filter(|p| p.0 > HARDIN_CUTOFF)
            .map(|p| p.1 * (p.0 / HARDIN_CUTOFF).log10())
            .sum()
    }
}

/// The equivalent diameter of an area: the disc of the same area, √(4A/π), m.
pub fn equivalent_diameter(area: f64) -> f64 {
    (4.0 * area / std::f64::consts::PI).sqrt()
}

/// The sieve openings 1 mm·√2ᵏ from the first at or above `largest` down to the first at or
/// below `smallest` (m), largest first.
pub fn sieve_series(largest: f64, smallest: f64) -> Vec<f64> {
    let index = |size: f64| (2.0 * (size / 1e-3).log2()).ceil() as i32;
    let top = index(largest);
    let bottom = index(smallest) - 1;
    (bottom..=top)
        .rev()
        .map(|k| 1e-3 * 2f64.powf(0.5 * f64::from(k)))
        .collect()
}

/// The sieves on which to compare `gradations`: the series from the largest particle of any
/// of them down to the smallest of any (see [`sieve_series`]); none without particles.
pub fn sieves_for<'a>(gradations: impl IntoIterator<Item = &'a Gradation>) -> Vec<f64> {
    let (mut largest, mut smallest) = (0.0_f64, f64::INFINITY);
    for gradation in gradations {
        largest = largest.max(gradation.largest());
        smallest = smallest.min(gradation.smallest());
    }
    if largest > 0.0 {
        sieve_series(largest, smallest)
    } else {
        Vec::new()
    }
}

/// The breakage of a gradation relative to the initial one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BreakageIndices {
    /// Marsal's B_g, %: Σ over the sieves of the positive drops in % retained.
    pub marsal: f64,
    /// Hardin's relative breakage B_r = (B_p,initial − B_p,now)/B_p,initial.
    pub hardin: f64,
}

impl BreakageIndices {
    /// Marsal's and Hardin's indices of `now` against `initial`, on the sieves from the largest
    /// initial particle down to the smallest particle of either.
    pub fn between(initial: &Gradation, now: &Gradation) -> Self {
        let sieves = sieve_series(initial.largest(), initial.smallest().min(now.smallest()));
        let marsal = initial
            .retained(&sieves)
            .iter()
            .zip(now.retained(&sieves))
            .map(|(before, after)| (before - after).max(0.0))
            .sum();
        let potential = initial.hardin_potential();
        let hardin = if potential > 0.0 {
            (potential - now.hardin_potential()) / potential
        } else {
            0.0
        };
        Self { marsal, hardin }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc_area(d: f64) -> f64 {
        std::f64::consts::PI * d * d / 4.0
    }

    /// An unbroken assembly has no breakage: B_g = 0 and B_r = 0 exactly.
    #[test]
    fn no_breakage_gives_zero_indices() {
        let g = Gradation::from_areas(&[disc_area(0.4), disc_area(0.35), disc_area(0.45)]);
        let b = BreakageIndices::between(&g, &g);
        assert_eq!(b.marsal, 0.0);
        assert_eq!(b.hardin, 0.0);
    }

    /// One of two equal grains (D = 0.4 m) split into two halves of equal area (D = 0.4/√2 =
    /// 0.283 m). The 0.362 m sieve held all the mass and now holds half; the halves land on the
    /// 0.256 m sieve: B_g = 50 %. Hardin: B_p drops by ½·log₁₀(√2) (each half's potential is
    /// log₁₀(0.4/√2/0.074 mm)), so B_r = ½·log₁₀√2 / log₁₀(0.4 m/0.074 mm). Both within 1e-9.
    #[test]
    fn splitting_a_grain_in_two_matches_the_hand_computation() {
        let d = 0.4;
        let initial = Gradation::from_areas(&[disc_area(d), disc_area(d)]);
        let half = 0.5 * disc_area(d);
        let now = Gradation::from_areas(&[disc_area(d), half, half]);
        assert_eq!(now.count(), 3);
        assert!((equivalent_diameter(half) - d / 2f64.sqrt()).abs() < 1e-12);
        let b = BreakageIndices::between(&initial, &now);
        assert!((b.marsal - 50.0).abs() < 1e-9, "B_g = {}", b.marsal);
        let expected = 0.5 * 2f64.sqrt().log10() / (d / HARDIN_CUTOFF).log10();
        assert!((b.hardin - expected).abs() < 1e-12, "B_r = {}", b.hardin);
    }

    /// Passing shares and characteristic sizes: with grains of 0.1, 0.2 and 0.3 m (areas in the
    /// ratio 1:4:9), 1/14 of the mass passes 0.15 m, 5/14 passes 0.25 m, and D_50 = 0.3 m.
    #[test]
    fn passing_and_characteristic_sizes() {
        let g = Gradation::from_areas(&[disc_area(0.3), disc_area(0.1), disc_area(0.2)]);
        assert!((g.passing(0.15) - 1.0 / 14.0).abs() < 1e-12);
        assert!((g.passing(0.25) - 5.0 / 14.0).abs() < 1e-12);
        assert!((g.size_at(0.5) - 0.3).abs() < 1e-12);
        assert!((g.size_at(0.05) - 0.1).abs() < 1e-12);
        let sieves = sieve_series(0.4, 0.2);
        let expected = [0.512, 0.362, 0.256, 0.181];
        assert_eq!(sieves.len(), expected.len());
        for (s, e) in sieves.iter().zip(expected) {
            assert!((s - e).abs() < 1e-3, "{sieves:?}");
        }
    }
}

//! Analyses of an assembly (`docs/ARCHITECTURE.md`, "Measurements"): stress from contacts and
//! from walls, fabric and force anisotropies, the stress–force–fabric relation, roses, and the
//! coordination number —
//! checked on synthetic contact sets with known statistics, on an equilibrated DEM sample, and
//! on a hand-made configuration.
//!
//! The synthetic sets are drawn (with a seeded SplitMix64) from the Rothenburg–Bathurst
//! distributions, written out here independently of the library:
//! E(θ) = (1/2π)[1 + a cos 2(θ − θ_a)], f̄_n(θ) = f₀[1 + a_n cos 2(θ − θ_n)],
//! f̄_t(θ) = −f₀ a_t sin 2(θ − θ_t); each contact's f_n is its f̄_n(θ) times a factor uniform in
//! [0.5, 1.5], its f_t is f̄_t(θ) plus f₀ times a uniform in [−0.2, 0.2].

use std::collections::BTreeSet;
use std::f64::consts::{PI, TAU};

use crumble::analysis::fabric::normal_angle;
use crumble::analysis::stress::axis_angle;
use crumble::analysis::{
    ContactRecord, Coordination, Fabric, Tensor2, contact_records, love_stress, rose, sin_phi_sff,
};
use crumble::scene;
use crumble::scene::rng::Rng;
use crumble::sim::{
    Bond, BondModel, BondStiffness, BondStrength, ContactLaw, ContactPoint, Damping,
    FailureCriterion, NormalLaw, SubParticle, Wall, WallControl, WallSpan, World, WorldParams,
};
use glam::DVec2;

// ---------------------------------------------------------------------------------------------
// Synthetic contact sets
// ---------------------------------------------------------------------------------------------

/// The parameters of the Rothenburg–Bathurst distributions (angles in radians).
#[derive(Clone, Copy, Debug)]
struct Anisotropy {
    a: f64,
    theta_a: f64,
    a_n: f64,
    theta_n: f64,
    a_t: f64,
    theta_t: f64,
    f0: f64,
}

impl Anisotropy {
    /// All three anisotropies along one direction θ (degrees), f₀ = 1000 N.
    fn coaxial(a: f64, a_n: f64, a_t: f64, degrees: f64) -> Self {
        let theta = degrees.to_radians();
        Self {
            a,
            theta_a: theta,
            a_n,
            theta_n: theta,
            a_t,
            theta_t: theta,
            f0: 1000.0,
        }
    }
}

/// `count` contacts drawn from the distributions of `p`: directions over the whole circle by
/// rejection from E(θ), forces as in the module comment, unit branch vectors l = n.
fn synthetic_contacts(seed: u64, count: usize, p: &Anisotropy) -> Vec<ContactRecord> {
    let mut rng = Rng::new(seed);
    let mut records = Vec::with_capacity(count);
    while records.len() < count {
        let theta = rng.range(0.0, TAU);
        let density = 1.0 + p.a * (2.0 * (theta - p.theta_a)).cos();
        if rng.range(0.0, 1.0 + p.a) > density {
            continue;
        }
        let mean_fn = p.f0 * (1.0 + p.a_n * (2.0 * (theta - p.theta_n)).cos());
        let mean_ft = -p.f0 * p.a_t * (2.0 * (theta - p.theta_t)).sin();
        let normal = DVec2::from_angle(theta);
        let k = records.len() as i64;
        let f_n = mean_fn * rng.range(0.5, 1.5);
        let f_t = mean_ft + p.f0 * rng.range(-0.2, 0.2);
        records.push(contact_between_pair(k, normal, f_n, f_t));
    }
    records
}

/// The k-th synthetic contact, between bodies (and particles) 2k and 2k + 1, with normal n,
/// forces f_n, f_t and unit branch vector l = n.
fn contact_between_pair(k: i64, normal: DVec2, f_n: f64, f_t: f64) -> ContactRecord {
    ContactRecord {
        body_i: 2 * k,
        body_j: 2 * k + 1,
        particle_i: 2 * k,
        particle_j: 2 * k + 1,
        wall: -1,
        point: DVec2::ZERO,
        normal,
        f_n,
        f_t,
        branch: normal,
    }
}

/// The difference of two axis angles, folded onto [0, π/2], in degrees.
fn axis_error_degrees(measured: f64, expected: f64) -> f64 {
    let d = axis_angle(measured - expected);
    d.min(PI - d).to_degrees()
}

/// The naive normal-force anisotropy from plain contact averages, 2|⟨f_n e^{2iθ}⟩|/⟨f_n⟩, which
/// mixes the fabric into a_n: (a + a_n)/(1 + a·a_n/2) for coaxial anisotropies.
fn naive_normal_anisotropy(records: &[ContactRecord]) -> f64 {
    let (mut c, mut s, mut f) = (0.0, 0.0, 0.0);
    for r in records {
        let theta = normal_angle(r.normal);
        c += r.f_n * (2.0 * theta).cos();
        s += r.f_n * (2.0 * theta).sin();
        f += r.f_n;
    }
    2.0 * c.hypot(s) / f
}

// ---------------------------------------------------------------------------------------------
// 1. Fabric fits
// ---------------------------------------------------------------------------------------------

/// Fabric and force anisotropies are recovered from 100,000 synthetic contacts: a, a_n, a_t
/// within 0.02 and their directions within 2°, for two sets — all along the vertical
/// (a = 0.3, θ = 90°, a_n = 0.4, a_t = 0.15) and with three different directions (a = 0.2 at
/// 30°, a_n = 0.5 at 60°, a_t = 0.25 at 120°). The sampling error of a is 2√(1/2N) ≈ 0.0045,
/// of a_n and a_t (least squares on the force noise) about 0.002. A plain average of f_n over
/// contacts, which does not divide the contact density out, is off by more than 0.1 in a_n on
/// the first set (it returns (a + a_n)/(1 + a·a_n/2) ≈ 0.66), so the tolerance tells them apart.
/// Measured: set 1 a 0.2968, a_n 0.3979, a_t 0.1502, directions within 0.13°, f₀ +0.05 %
/// (naive a_n 0.657); set 2 a 0.2037, a_n 0.5000, a_t 0.2513, directions within 0.09°.
#[test]
fn fabric_fits_recover_known_anisotropies() {
    let sets = [
        (11, Anisotropy::coaxial(0.3, 0.4, 0.15, 90.0)),
        (
            12,
            Anisotropy {
                a: 0.2,
                theta_a: 30f64.to_radians(),
                a_n: 0.5,
                theta_n: 60f64.to_radians(),
                a_t: 0.25,
                theta_t: 120f64.to_radians(),
                f0: 250.0,
            },
        ),
    ];
    for (seed, p) in sets {
        let records = synthetic_contacts(seed, 100_000, &p);
        let fabric = Fabric::of(&records);
        println!(
            "{p:?}\n  -> {fabric:?}\n  naive a_n {}",
            naive_normal_anisotropy(&records)
        );
        assert_eq!(fabric.contacts, records.len());
        for (name, measured, expected) in [
            ("a", fabric.a, p.a),
            ("a_n", fabric.a_n, p.a_n),
            ("a_t", fabric.a_t, p.a_t),
        ] {
            assert!(
                (measured - expected).abs() < 0.02,
                "{name}: {measured} vs {expected}"
            );
        }
        for (name, measured, expected) in [
            ("theta_a", fabric.theta_a, p.theta_a),
            ("theta_n", fabric.theta_n, p.theta_n),
            ("theta_t", fabric.theta_t, p.theta_t),
        ] {
            let error = axis_error_degrees(measured, expected);
            assert!(error < 2.0, "{name}: {measured} vs {expected} ({error}°)");
        }
        assert!(
            (fabric.f0 - p.f0).abs() < 0.01 * p.f0,
            "f0 {} vs {}",
            fabric.f0,
            p.f0
        );
    }
    let first = synthetic_contacts(11, 100_000, &sets[0].1);
    assert!((naive_normal_anisotropy(&first) - 0.4).abs() > 0.1);
}

/// An isotropic set (a = a_n = a_t = 0, 50,000 contacts) gives a, a_n and a_t below 0.03. The
/// estimate of a from N isotropic normals is Rayleigh-distributed with σ = √(2/N) = 0.0063
/// (P(a > 0.03) ≈ 1e-5); a_n and a_t have σ ≈ 0.002.
#[test]
fn isotropic_contacts_have_no_anisotropy() {
    let records = synthetic_contacts(5, 50_000, &Anisotropy::coaxial(0.0, 0.0, 0.0, 0.0));
    let fabric = Fabric::of(&records);
    println!("{fabric:?}");
    assert!(fabric.a < 0.03, "a {}", fabric.a);
    assert!(fabric.a_n < 0.03, "a_n {}", fabric.a_n);
    assert!(fabric.a_t < 0.03, "a_t {}", fabric.a_t);
}

/// The rose of the first synthetic set (18 bins of 10°): the normal fractions sum to 1 and
/// follow the fitted 2E(θ)·Δθ within 0.003 (a bin holds ≈ 5,600 contacts: a count error of
/// ≈ 0.0008 in the fraction, and the bin averages the curve, 0.5 % off its amplitude); the mean
/// forces per bin follow f̄_n and f̄_t within 2 % of f₀ (force noise of a bin mean ≈ 0.4 % of
/// f₀ for f_n, so ≈ 1 % for the worst of 18 bins). Wall contacts are left out of the rose.
/// Measured: worst bin 0.0018 in fraction, 1.1 % in f_n, 0.35 % in f_t.
#[test]
fn rose_follows_its_fitted_curves() {
    let p = Anisotropy::coaxial(0.3, 0.4, 0.15, 90.0);
    let mut records = synthetic_contacts(11, 100_000, &p);
    // A wall contact that would dominate bin 0 if it were counted.
    records.push(ContactRecord {
        wall: 0,
        particle_j: -1,
        body_j: -1,
        f_n: 1e12,
        normal: DVec2::X,
        ..records[0]
    });
    let rose = rose(&records, 18);
    assert_eq!(rose.bin_centres.len(), 18);
    assert_eq!(rose.counts.iter().sum::<usize>(), 100_000);
    assert!((rose.normal_fraction.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..18 {
        let theta = rose.bin_centres[k];
        assert!((theta - (k as f64 + 0.5) * PI / 18.0).abs() < 1e-12);
        worst.0 = worst
            .0
            .max((rose.normal_fraction[k] - rose.fitted_normal_fraction(theta)).abs());
        worst.1 = worst
            .1
            .max((rose.mean_fn[k] - rose.fitted_mean_fn(theta)).abs() / p.f0);
        worst.2 = worst
            .2
            .max((rose.mean_ft[k] - rose.fitted_mean_ft(theta)).abs() / p.f0);
    }
    println!("worst fraction, f_n/f0, f_t/f0 errors: {worst:?}");
    assert!(worst.0 < 0.003 && worst.1 < 0.02 && worst.2 < 0.02);
    // The folded density integrates to 1 over [0, π).
    let integral: f64 = (0..1000)
        .map(|k| rose.fitted_normal_density((k as f64 + 0.5) * PI / 1000.0) * PI / 1000.0)
        .sum();
    assert!((integral - 1.0).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------------
// 2. Stress–force–fabric
// ---------------------------------------------------------------------------------------------

/// The paper's eq. 7 as it is printed, sin φ = (a + a_n + a_t)/(2 + a_n + a_t): one of the two
/// forms the test below tells apart from the library's [`sin_phi_sff`].
fn sin_phi_eq7_as_printed(a: f64, a_n: f64, a_t: f64) -> f64 {
    (a + a_n + a_t) / (2.0 + a_n + a_t)
}

/// The first-order stress–force–fabric relation, sin φ ≈ ½(a + a_n + a_t): the other form.
fn sin_phi_first_order(a: f64, a_n: f64, a_t: f64) -> f64 {
    0.5 * (a + a_n + a_t)
}

/// The stress–force–fabric relation: for contacts drawn from the RB distributions with one
/// branch length (l = n) and coaxial anisotropies, Love's stress σ = (1/V) Σ f ⊗ l tends to
/// m_v l₀ ∫ (f̄_n n⊗n + f̄_t t⊗n) E dθ, whose sin φ is exactly (a + a_n + a_t)/(2 + a·a_n).
/// With 100,000 contacts the sampled sin φ matches `sin_phi_sff` of the true anisotropies
/// within 0.005 (sampling error ≈ 0.002), and of the fitted ones likewise, and σ₁ lies along the
/// anisotropy direction (within 1°). For a = 0.3, a_n = 0.4, a_t = 0.15 the transcribed eq. 7
/// (0.333) and the additive ½Σ (0.425) are off by more than 0.02 — the test separates the three
/// forms; for small anisotropies (0.1, 0.08, 0.05) all three agree within 0.01.
/// Measured: Love 0.4019 against 0.4009 (fitted 0.4017), σ₁ at 89.9°; small set Love 0.1130
/// against 0.1145 (fitted 0.1131; eq. 7 0.1080, ½Σ 0.1150), σ₁ at 20.3° for 20°.
#[test]
fn love_stress_of_rb_contacts_obeys_the_stress_force_fabric_relation() {
    for (p, forms_differ) in [
        (Anisotropy::coaxial(0.3, 0.4, 0.15, 90.0), true),
        (Anisotropy::coaxial(0.1, 0.08, 0.05, 20.0), false),
    ] {
        let records = synthetic_contacts(21, 100_000, &p);
        let sigma = love_stress(&records, 1.0);
        let measured = sigma.sin_phi();
        let expected = sin_phi_sff(p.a, p.a_n, p.a_t);
        let fitted = Fabric::of(&records).sin_phi_sff(sigma.major_direction());
        let transcribed = sin_phi_eq7_as_printed(p.a, p.a_n, p.a_t);
        let additive = sin_phi_first_order(p.a, p.a_n, p.a_t);
        println!(
            "{p:?}: love {measured:.4}, sff {expected:.4}, fitted sff {fitted:.4}, eq7 {transcribed:.4}, half-sum {additive:.4}, direction {:.2}°",
            sigma.major_direction().to_degrees()
        );
        assert!((measured - expected).abs() < 0.005);
        assert!((fitted - measured).abs() < 0.005);
        assert!(axis_error_degrees(sigma.major_direction(), p.theta_a) < 1.0);
        if forms_differ {
            assert!((transcribed - measured).abs() > 0.02);
            assert!((additive - measured).abs() > 0.02);
        } else {
            assert!((transcribed - measured).abs() < 0.01);
            assert!((additive - measured).abs() < 0.01);
        }
    }
}

/// `count` isotropic contacts with the force spread of a granular packing: directions uniform,
/// f_n exponential with mean `f0` (coefficient of variation 1, as in force chains) and f_t
/// uniform in ±μ·f_n with μ = 0.5; unit branch vectors l = n.
fn isotropic_packing_contacts(seed: u64, count: usize, f0: f64) -> Vec<ContactRecord> {
    let mut rng = Rng::new(seed);
    (0..count as i64)
        .map(|k| {
            let normal = DVec2::from_angle(rng.range(0.0, TAU));
            let f_n = -f0 * rng.range(1e-12, 1.0).ln();
            contact_between_pair(k, normal, f_n, 0.5 * f_n * rng.range(-1.0, 1.0))
        })
        .collect()
}

/// On a small isotropic sample (400 contacts with a packing's force spread, a = a_n = a_t = 0)
/// the fits read noise: the amplitudes are positive whatever their directions, so sin φ_SFF of
/// the amplitudes sits above the measured (Love) sin φ, while the anisotropies projected on the
/// principal stress direction (a·cos 2(θ_a − θ_σ), likewise a_n and a_t, signed) track it.
/// Over 20 samples the projected estimate stays within 0.03 of the measured sin φ in every one,
/// and the amplitudes' estimate is more than 0.03 above it on average (the noise floor the
/// projection removes).
#[test]
fn projected_stress_force_fabric_has_no_noise_floor() {
    let (mut worst_projected, mut mean_floor) = (0.0f64, 0.0);
    let samples = 20;
    for seed in 0..samples {
        let records = isotropic_packing_contacts(100 + seed, 400, 1000.0);
        let sigma = love_stress(&records, 1.0);
        let fabric = Fabric::of(&records);
        let measured = sigma.sin_phi();
        let projected = fabric.sin_phi_sff(sigma.major_direction());
        let amplitudes = fabric.sin_phi_sff_amplitudes();
        println!(
            "seed {seed}: love {measured:.4}, projected {projected:.4}, amplitudes {amplitudes:.4}"
        );
        worst_projected = worst_projected.max((projected - measured).abs());
        mean_floor += (amplitudes - measured) / samples as f64;
    }
    println!(
        "worst |projected − love| {worst_projected:.4}, mean amplitudes − love {mean_floor:.4}"
    );
    assert!(worst_projected < 0.03, "projected: {worst_projected}");
    assert!(mean_floor > 0.03, "amplitudes' floor: {mean_floor}");
}

// ---------------------------------------------------------------------------------------------
// 3. Love stress against wall stress on an equilibrated sample
// ---------------------------------------------------------------------------------------------

/// 100 random polygons (no gravity) in a box of four frictionless walls; the top and right
/// walls are stress servos at 200 kPa, the bottom and left fixed.
const SERVO_BOX: &str = r#"
name = "love-box"
seed = 7
thickness = 1.0

[material]
density = 2500.0

[contact]
normal_stiffness = 2.0e7
tangential_stiffness = 2.0e7
friction = 0.5

[damping]
translational = 200.0
rotational = 200.0

[time]
dt_fraction = 0.25
steps = 1

[[walls]]
name = "bottom"
point = [0.0, 0.0]
normal = [0.0, 1.0]
span = ["left", "right"]

[[walls]]
name = "top"
point = [0.0, 0.24]
normal = [0.0, -1.0]
span = ["left", "right"]
servo = { target_stress = 2.0e5, gain = 2.0e-6, max_speed = 0.3 }

[[walls]]
name = "left"
point = [0.0, 0.0]
normal = [1.0, 0.0]
span = ["bottom", "top"]

[[walls]]
name = "right"
point = [0.24, 0.0]
normal = [-1.0, 0.0]
span = ["bottom", "top"]
servo = { target_stress = 2.0e5, gain = 2.0e-6, max_speed = 0.3 }

[[generate]]
count = 100
min = [0.0, 0.0]
max = [0.24, 0.24]
size = [0.016, 0.022]
vertices = [4, 6]
"#;

/// The boundary stress, computed here independently of the library as the check of Love's
/// formula: σ_ij = (1/V) Σ_{wall c} ½(f_i x_j + f_j x_i), f the force on the wall and x the
/// contact point (the mean-stress theorem applied to the tractions on the sample).
fn boundary_stress(records: &[ContactRecord], volume: f64) -> Tensor2 {
    records
        .iter()
        .filter(|r| r.is_wall())
        .map(|r| Tensor2::symmetric_outer(r.force(), r.point))
        .sum::<Tensor2>()
        / volume
}

/// The means of the normal stresses of opposite walls of `SERVO_BOX` (walls 0 bottom, 1 top,
/// 2 left, 3 right): (σ_yy, σ_xx), Pa.
fn box_wall_stresses(world: &World) -> (f64, f64) {
    let mean = |a: usize, b: usize| 0.5 * (world.wall_stress(a) + world.wall_stress(b));
    (mean(0, 1), mean(2, 3))
}

/// Love's stress with the wall contacts included equals the stress from the boundary for a
/// sample in equilibrium (the identity in `love_stress`'s documentation). The servos compact
/// the sample to within 5 % of 200 kPa, then the walls are held and damping brings it to rest
/// (the World's unbalanced-force ratio below 1e-4). Then Love's σ from `contact_records` and
/// the box volume equals the boundary stress (Σ over wall contacts of f ⊗ x) in every
/// component within 0.1 % of the mean stress — including σ_xy, which is not small: rigid walls
/// press unevenly — and its σ_xx, σ_yy equal the walls' normal stresses within 2 % (residual:
/// the unbalanced force, and the wall contact points ≈ δ/2 inside the walls, δ/H ≈ 1e-3).
/// The damping is heavy (200 /s) because with lighter damping (40 /s, or the paper's 75/450)
/// this compressed sample does not come to rest: its kinetic energy stays at 0.2–2 J for
/// tens of thousands of steps whatever dt (0.05–0.25 dt_crit).
/// Measured (55,500 steps, unbalanced-force ratio 9.9e-5): Love (177161, 196247, −27269) Pa
/// against boundary (177155, 196248, −27265) Pa — 3e-5 of the mean; walls σ_xx 176755,
/// σ_yy 195759 Pa (Love +0.23 %, +0.25 %).
#[test]
fn love_stress_equals_wall_stress_in_equilibrium() {
    let mut world = scene::from_toml("love-box", SERVO_BOX)
        .expect("valid scene")
        .world;
    let mut steps = 0;
    // Compaction: the servos close the box until both stresses are within 5 % of the target.
    loop {
        for _ in 0..500 {
            world.step().expect("stable");
        }
        steps += 500;
        let (syy, sxx) = box_wall_stresses(&world);
        if (syy / 2.0e5 - 1.0).abs() < 0.05 && (sxx / 2.0e5 - 1.0).abs() < 0.05 {
            break;
        }
        assert!(
            steps < 40_000,
            "compaction did not reach the target: {syy}, {sxx}"
        );
    }
    // Then the walls are held and damping brings the sample to rest.
    for wall in world.walls_mut() {
        wall.control = WallControl::Fixed;
    }
    while world.unbalanced_force_ratio() >= 1e-4 && steps < 80_000 {
        for _ in 0..500 {
            world.step().expect("stable");
        }
        steps += 500;
    }
    let ratio = world.unbalanced_force_ratio();
    let records = contact_records(&world);
    let volume =
        world.wall_loaded_length(0) * world.wall_loaded_length(2) * world.params().thickness;
    let love = love_stress(&records, volume);
    let boundary = boundary_stress(&records, volume);
    let (syy, sxx) = box_wall_stresses(&world);
    println!(
        "steps {steps}, unbalanced {ratio:.2e}, KE {:.3e} J\n  walls (σxx, σyy) = ({sxx:.1}, {syy:.1}) Pa\n  love {love:?}\n  boundary {boundary:?}",
        world.kinetic_energy()
    );
    assert!(ratio < 1e-4, "not in equilibrium: {ratio}");
    let p = love.mean();
    for (name, l, b) in [
        ("xx", love.xx, boundary.xx),
        ("yy", love.yy, boundary.yy),
        ("xy", love.xy, boundary.xy),
    ] {
        assert!((l - b).abs() < 1e-3 * p, "σ_{name}: love {l}, boundary {b}");
    }
    assert!(
        (love.xx / sxx - 1.0).abs() < 0.02,
        "σ_xx: love {}, walls {sxx}",
        love.xx
    );
    assert!(
        (love.yy / syy - 1.0).abs() < 0.02,
        "σ_yy: love {}, walls {syy}",
        love.yy
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Coordination and contact records on a hand-made configuration
// ---------------------------------------------------------------------------------------------

/// A unit square centred at (x, y).
fn unit_square(x: f64, y: f64, base: u32) -> SubParticle {
    let v = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
        .map(|(dx, dy)| DVec2::new(x + dx, y + dy));
    SubParticle::from_world_polygon(&v, 1.0, 1.0, base)
}

/// Unit squares overlapping by about 1 cm where they touch, one step taken so the World lists
/// its contacts. Bodies (index: name): 0 A, 1 B, 2 C mutually touching; 3 D touching A; 4 E
/// touching D only; 5 G alone; 6 H and 7 I touching each other and the floor wall; 8 J1, 9 K,
/// 10 J2, 11 J3 where J1–J2 and J2–J3 are bonded (particle J, whose J1 and J3 also overlap: an
/// internal contact) and K touches J2 and J3.
fn hand_made_world() -> World {
    let mut world = World::new(WorldParams {
        thickness: 1.0,
        gravity: DVec2::ZERO,
        contact: ContactLaw {
            law: NormalLaw::AreaOverChord,
            normal_stiffness: 1e5,
            tangential_stiffness: 1e5,
            friction: 0.5,
            point: ContactPoint::OverlapCentroid,
        },
        damping: Damping::default(),
        dt: 1.0,
    });
    let centres = [
        (0.0, 0.0),     // A
        (0.99, 0.1),    // B
        (0.5, 0.99),    // C
        (-0.99, -0.05), // D
        (-1.98, 0.05),  // E
        (10.0, 10.0),   // G
        (5.0, -2.51),   // H
        (5.99, -2.505), // I
        (20.0, 0.0),    // J1
        (21.49, 1.03),  // K
        (20.99, 0.05),  // J2
        (20.5, 0.99),   // J3
    ];
    for (k, &(x, y)) in centres.iter().enumerate() {
        world.add_body(unit_square(x, y, k as u32));
    }
    let stiffness = BondStiffness::for_length(1e5, 1.0, true, 1.0);
    for (i, j) in [(8u32, 10u32), (10, 11)] {
        let (bi, bj) = (&world.bodies()[i as usize], &world.bodies()[j as usize]);
        let normal = (bj.position - bi.position).normalize();
        let bond = Bond::new(
            (i, bi),
            (j, bj),
            0.5 * (bi.position + bj.position),
            normal,
            1.0,
            (stiffness, BondModel::BondOnly),
            (BondStrength::PAPER, FailureCriterion::CoulombCapped),
        );
        world.add_bond(bond);
    }
    world.add_wall(Wall::new(
        "floor",
        DVec2::new(0.0, -3.0),
        DVec2::Y,
        WallControl::Fixed,
        WallSpan::Fixed(10.0),
    ));
    let dt = 1e-3 * world.critical_time_step();
    world.set_dt(dt);
    world.step().expect("one step");
    world
}

/// Coordination on the hand-made configuration. 10 particles (J is three bonded bodies);
/// interparticle contacts AB, AC, BC, AD, DE, HI, J2K, J3K: N_c = 8, Z = 1.6 (the internal
/// contact J1–J3 and the two floor contacts are not counted). Rattlers: G (no contact), E (one),
/// and then D (only A left) — 3; H and I are not rattlers because their floor contacts count,
/// and J and K touch at two points. Without rattlers: 7 particles, 6 contacts, Z = 12/7. Exact.
#[test]
fn coordination_of_a_hand_made_configuration() {
    let world = hand_made_world();
    let pairs: BTreeSet<(u32, u32)> = world.contacts().iter().map(|c| (c.i, c.j)).collect();
    let expected: BTreeSet<(u32, u32)> = [
        (0, 1),
        (0, 2),
        (1, 2),
        (0, 3),
        (3, 4),
        (6, 7),
        (9, 10),
        (9, 11),
        (8, 11),
    ]
    .into_iter()
    .collect();
    assert_eq!(pairs, expected, "the configuration's body contacts");
    let walls: Vec<u32> = world.wall_contacts().iter().map(|c| c.i).collect();
    assert_eq!(walls, [6, 7]);
    assert_eq!(world.clusters().count(), 10);

    let c = Coordination::of(
        &contact_records(&world),
        world.clusters().count(),
        world.bodies().len(),
    );
    println!("{c:?}");
    assert_eq!(
        c,
        Coordination {
            particles: 10,
            contacts: 8,
            z: 1.6,
            rattlers: 3,
            particles_without_rattlers: 7,
            contacts_without_rattlers: 6,
            z_without_rattlers: 12.0 / 7.0,
            subparticles: 12,
            z_subparticle: 16.0 / 12.0,
        }
    );
}

/// Contact records follow their conventions on the hand-made configuration: interparticle
/// records have particle_i < particle_j (K–J2 and K–J3 are flipped, since K's body index is
/// below J2's and J3's but K's cluster label is above J's), the same f_n, f_t as the World's
/// contact, a force on j equal to the World's force on body_j, a normal from particle i
/// towards particle j, and a branch between the particles' mass centroids (J's is the mean of
/// its three equal squares); wall records have normal = −wall normal, branch to the contact
/// point, and a force equal to minus the World's force on the body. Exact to 1e-9.
#[test]
fn contact_records_are_oriented_between_particles() {
    let world = hand_made_world();
    let clusters = world.clusters();
    let records = contact_records(&world);
    assert_eq!(records.len(), 8 + 2);
    let j_centroid = (8..12)
        .filter(|&k| k != 9)
        .map(|k| world.bodies()[k].position)
        .sum::<DVec2>()
        / 3.0;
    let mut flipped = 0;
    for r in &records {
        let contact = if r.is_wall() {
            world
                .wall_contacts()
                .iter()
                .find(|c| i64::from(c.i) == r.body_i)
                .expect("its contact")
        } else {
            world
                .contacts()
                .iter()
                .find(|c| {
                    let pair = (i64::from(c.i), i64::from(c.j));
                    pair == (r.body_i, r.body_j) || pair == (r.body_j, r.body_i)
                })
                .expect("its contact")
        };
        assert_eq!(
            (r.f_n, r.f_t),
            (contact.normal_force, contact.tangential_force)
        );
        assert_eq!(r.point, contact.point);
        assert_eq!(r.particle_i, i64::from(clusters.label(r.body_i as usize)));
        if r.is_wall() {
            assert_eq!((r.particle_j, r.body_j, r.wall), (-1, -1, 0));
            assert!((r.normal + world.walls()[0].normal).length() < 1e-12);
            assert!((r.force() + contact.force()).length() < 1e-9 * contact.normal_force);
            let centroid = world.bodies()[r.body_i as usize].position;
            assert!((r.branch - (r.point - centroid)).length() < 1e-12);
            continue;
        }
        assert!(r.particle_i < r.particle_j);
        assert_eq!(r.particle_j, i64::from(clusters.label(r.body_j as usize)));
        assert_eq!(r.wall, -1);
        let force_on_body_j = if i64::from(contact.j) == r.body_j {
            contact.force()
        } else {
            flipped += 1;
            -contact.force()
        };
        assert!((r.force() - force_on_body_j).length() < 1e-9 * contact.normal_force);
        let centroid = |body: i64| {
            if (8..12).contains(&body) && body != 9 {
                j_centroid
            } else {
                world.bodies()[body as usize].position
            }
        };
        assert!((r.branch - (centroid(r.body_j) - centroid(r.body_i))).length() < 1e-12);
        assert!(r.normal.dot(r.branch) > 0.0);
    }
    assert_eq!(flipped, 2);
}

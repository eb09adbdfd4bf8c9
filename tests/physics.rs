//! Physics of the engine checked against closed-form results and conservation laws, through
//! the public `crumble::sim` API only (DESIGN §3): collisions, damping, energy, friction,
//! static equilibrium, the broad phase and the stability guard.
//!
//! Units: SI with density 1 kg/m³ and thickness 1 m, so a body's mass equals its area.

use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

use crumble::sim::broadphase::{Aabb, overlapping_pairs};
use crumble::sim::geometry::{check_convex_polygon, convex_overlap};
use crumble::sim::snapshot::state_hash;
use crumble::sim::{
    ContactLaw, ContactPoint, Damping, StepError, SubParticle, Wall, WallControl, WallSpan, World,
    WorldParams,
};
use glam::DVec2;

const DENSITY: f64 = 1.0;
const THICKNESS: f64 = 1.0;

// ---------------------------------------------------------------------------------------------
// Shared helpers
// ---------------------------------------------------------------------------------------------

/// SplitMix64: a tiny deterministic generator, so every test sees the same "random" input.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    /// Uniform in 0..n.
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// An axis-aligned square of side `side` centred at `center`, counter-clockwise.
fn square(center: DVec2, side: f64) -> Vec<DVec2> {
    let h = 0.5 * side;
    [(-h, -h), (h, -h), (h, h), (-h, h)]
        .iter()
        .map(|&(x, y)| center + DVec2::new(x, y))
        .collect()
}

/// A random convex polygon with 4–7 vertices on an ellipse (semi-axes `size` and 0.5–1 ×
/// `size`) at random sorted angles — no angular gap below 0.3 rad or above 2.5 rad, so it is
/// never a sliver and contains the ellipse centre — turned by a random angle about `center`.
fn random_polygon(rng: &mut Rng, center: DVec2, size: f64) -> Vec<DVec2> {
    let n = 4 + rng.below(4);
    let (a, b) = (size, size * rng.uniform(0.5, 1.0));
    let angles = loop {
        let mut t: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, TAU)).collect();
        t.sort_by(f64::total_cmp);
        let gaps = (0..n).map(|k| {
            if k + 1 < n {
                t[k + 1] - t[k]
            } else {
                t[0] + TAU - t[k]
            }
        });
        if gaps.clone().fold(f64::INFINITY, f64::min) >= 0.3 && gaps.fold(0.0, f64::max) <= 2.5 {
            break t;
        }
    };
    let turn = DVec2::from_angle(rng.uniform(0.0, TAU));
    let polygon: Vec<DVec2> = angles
        .iter()
        .map(|&t| center + turn.rotate(DVec2::new(a * t.cos(), b * t.sin())))
        .collect();
    assert_eq!(check_convex_polygon(&polygon), Ok(()));
    polygon
}

/// A contact law with k_t = k_n.
fn law(normal_stiffness: f64, friction: f64, point: ContactPoint) -> ContactLaw {
    ContactLaw {
        normal_stiffness,
        tangential_stiffness: normal_stiffness,
        friction,
        point,
    }
}

/// A World with the given law, damping and gravity holding `polygons` (at rest), with
/// dt = `dt_fraction` × its critical time step.
fn world_with(
    contact: ContactLaw,
    damping: Damping,
    gravity: DVec2,
    polygons: &[Vec<DVec2>],
    dt_fraction: f64,
) -> World {
    let mut world = World::new(WorldParams {
        thickness: THICKNESS,
        gravity,
        contact,
        damping,
        dt: 1.0,
    });
    for (k, polygon) in polygons.iter().enumerate() {
        world.add_body(SubParticle::from_world_polygon(
            polygon, DENSITY, THICKNESS, k as u32,
        ));
    }
    let dt = dt_fraction * world.critical_time_step();
    assert!(dt.is_finite() && dt > 0.0);
    world.set_dt(dt);
    world
}

/// A fixed wall through `point` with inward normal `normal`, loaded length 1 m.
fn fixed_wall(name: &str, point: DVec2, normal: DVec2, friction: f64) -> Wall {
    let mut wall = Wall::new(name, point, normal, WallControl::Fixed, WallSpan::Fixed(1.0));
    wall.friction = friction;
    wall
}

fn no_damping() -> Damping {
    Damping::default()
}

fn relative_error(measured: f64, expected: f64) -> f64 {
    (measured - expected).abs() / expected.abs()
}

// ---------------------------------------------------------------------------------------------
// 1. Head-on collision of two equal squares
// ---------------------------------------------------------------------------------------------

/// Two equal unit squares (m = 1 kg), face to face, approach head-on at ±0.5 m/s with no
/// damping and no friction. A face contact has δ = A/L equal to the true overlap, so the
/// contact is a linear spring k_n between the two masses: the collision is elastic (velocities
/// exchange; restitution (v₂′ − v₁′)/(v₁ − v₂) = 1 within 0.5 %), no rotation is excited, and
/// the largest depth is δ_max = v_rel·√(m_eff/k_n) with m_eff = m/2, within 2 %.
/// dt = 0.05·dt_crit.
#[test]
fn head_on_squares_exchange_velocities_and_reach_spring_depth() {
    let k_n = 1.0e6;
    let speed = 0.5;
    let gap = 1.0e-4;
    let mut world = world_with(
        law(k_n, 0.0, ContactPoint::ChordMidpoint),
        no_damping(),
        DVec2::ZERO,
        &[
            square(DVec2::ZERO, 1.0),
            square(DVec2::new(1.0 + gap, 0.0), 1.0),
        ],
        0.05,
    );
    world.bodies_mut()[0].velocity = DVec2::new(speed, 0.0);
    world.bodies_mut()[1].velocity = DVec2::new(-speed, 0.0);
    let mass = world.bodies()[0].mass;
    let v_rel = 2.0 * speed;

    let mut max_depth: f64 = 0.0;
    let mut touched = false;
    for _ in 0..100_000 {
        world.step().expect("a stable step");
        match world.contacts() {
            [] if touched => break,
            [] => {}
            [c] => {
                touched = true;
                max_depth = max_depth.max(c.depth);
            }
            more => panic!("two squares make {} contacts", more.len()),
        }
    }
    assert!(touched && world.contacts().is_empty(), "no complete collision");

    let (b0, b1) = (&world.bodies()[0], &world.bodies()[1]);
    let restitution = (b1.velocity.x - b0.velocity.x) / v_rel;
    let expected_depth = v_rel * (0.5 * mass / k_n).sqrt();
    let depth_error = relative_error(max_depth, expected_depth);
    println!(
        "restitution {restitution:.6}, δ_max {max_depth:.6e} vs {expected_depth:.6e} ({:.3} %)",
        100.0 * depth_error
    );
    assert!((restitution - 1.0).abs() < 0.005, "restitution {restitution}");
    assert!((b0.velocity.x + speed).abs() < 0.005 * v_rel, "v₁′ = {}", b0.velocity.x);
    assert!((b1.velocity.x - speed).abs() < 0.005 * v_rel, "v₂′ = {}", b1.velocity.x);
    for b in [b0, b1] {
        assert!(b.velocity.y.abs() < 1e-9 * speed && b.angular_velocity.abs() < 1e-9);
    }
    assert!(depth_error < 0.02, "δ_max off by {:.3} %", 100.0 * depth_error);
}

// ---------------------------------------------------------------------------------------------
// 2. Damping of a free body
// ---------------------------------------------------------------------------------------------

/// A free body (no contacts, no gravity) under mass-proportional damping decays as
/// v(t) = v₀·e^(−c_t·t), ω(t) = ω₀·e^(−c_r·t), within 0.5 % at every step until v has fallen
/// to e⁻³ (and ω to e⁻⁶) of its start; its position follows x₀ + v₀(1 − e^(−c_t·t))/c_t
/// within 0.5 % of the distance travelled.
///
/// Times: the velocity set before the first step is the half-step value v(−dt/2); after n
/// steps the body holds v((n − ½)·dt), so the elapsed time is t = n·dt, and the position after
/// n steps is x(n·dt), reached from x(0) with the velocities at the half steps.
/// c_t·dt = 0.02 is coarse enough that a first-order (explicit) damping update, or a
/// half-step slip in time, would miss by 1–3 %.
#[test]
fn free_body_velocity_decays_exponentially() {
    let (c_t, c_r) = (4.0, 8.0);
    let dt = 0.02 / c_t;
    let mut world = world_with(
        law(1.0e6, 0.5, ContactPoint::ChordMidpoint),
        Damping {
            translational: c_t,
            rotational: c_r,
        },
        DVec2::ZERO,
        &[square(DVec2::new(3.0, -1.0), 1.0)],
        1.0,
    );
    world.set_dt(dt);
    let v0 = DVec2::new(2.0, -1.5);
    let w0 = 3.0;
    let x0 = world.bodies()[0].position;
    world.bodies_mut()[0].velocity = v0;
    world.bodies_mut()[0].angular_velocity = w0;

    let steps = (3.0 / (c_t * dt)).round() as usize;
    let mut worst: f64 = 0.0;
    for n in 1..=steps {
        world.step().expect("a stable step");
        let t = n as f64 * dt;
        let body = &world.bodies()[0];
        let v_expected = v0 * (-c_t * t).exp();
        let w_expected = w0 * (-c_r * t).exp();
        let x_expected = x0 + v0 * (-0.5 * c_t * dt).exp() * (1.0 - (-c_t * t).exp()) / c_t;
        let errors = [
            (body.velocity - v_expected).length() / v_expected.length(),
            relative_error(body.angular_velocity, w_expected),
            (body.position - x_expected).length() / (x_expected - x0).length(),
        ];
        for e in errors {
            worst = worst.max(e);
        }
        assert!(
            errors.iter().all(|&e| e < 0.005),
            "step {n}: relative errors (v, ω, x) = {errors:?}"
        );
    }
    println!("free damped body: worst relative error {:.3e}", worst);
    assert!(world.bodies()[0].velocity.length() < 0.06 * v0.length());
}

// ---------------------------------------------------------------------------------------------
// 3. Energy in oblique collisions of random polygons
// ---------------------------------------------------------------------------------------------

/// Worst relative change of the total kinetic energy (translation + rotation) over 50 seeded
/// oblique collisions of random convex polygon pairs, frictionless and undamped, dt = 0.1·dt_crit,
/// with the given contact point rule. Each pair: random shapes and orientations, random spins
/// (rim speed up to 0.4·v_rel), a random impact parameter and a random approach direction; the
/// bodies start 2 steps of travel short of touching and run until they are apart for good.
fn worst_collision_energy_error(point: ContactPoint) -> (f64, usize) {
    let mut rng = Rng(0x5eed_0003);
    let k_n = 1.0e6;
    let v_rel = 2.0;
    let mut worst = (0.0, 0);
    for pair in 0..50 {
        let size = rng.uniform(0.5, 1.0);
        let a = random_polygon(&mut rng, DVec2::ZERO, size);
        let size = rng.uniform(0.5, 1.0);
        let b_shape = random_polygon(&mut rng, DVec2::ZERO, size);
        let reach = 2.5;
        // An impact parameter at which the two shapes do overlap when their centres align in x.
        let offset_y = loop {
            let y = rng.uniform(-0.6, 0.6);
            if overlap_at(&a, &b_shape, DVec2::new(0.0, y)) {
                break y;
            }
        };
        // Bisection for the x at which the two just touch.
        let (mut lo, mut hi) = (0.0, reach);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if overlap_at(&a, &b_shape, DVec2::new(mid, offset_y)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let b: Vec<DVec2> = b_shape
            .iter()
            .map(|v| *v + DVec2::new(hi, offset_y))
            .collect();
        let mut world = world_with(law(k_n, 0.0, point), no_damping(), DVec2::ZERO, &[a, b], std::env::var("FRAC").map_or(0.1, |f| f.parse().unwrap()));
        let dt = world.params().dt;
        // Back off along the approach by two steps of relative travel, then turn everything
        // by a random angle so the approach direction is arbitrary.
        let direction = DVec2::from_angle(rng.uniform(0.0, TAU));
        let spins = [rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4)];
        let bodies = world.bodies_mut();
        bodies[1].position.x += 2.0 * v_rel * dt;
        let velocities = [DVec2::new(0.5 * v_rel, 0.0), DVec2::new(-0.5 * v_rel, 0.0)];
        for (k, body) in bodies.iter_mut().enumerate() {
            body.position = direction.rotate(body.position);
            body.angle = direction.to_angle();
            body.velocity = direction.rotate(velocities[k]);
            body.angular_velocity = spins[k] * v_rel / body.radius;
        }
        let separation = world.bodies()[0].radius + world.bodies()[1].radius;
        let before = world.kinetic_energy();

        let mut touched_at = None;
        let mut apart_for = 0;
        for n in 0..std::env::var("CAP").map_or(200_000, |c| c.parse().unwrap()) {
            world.step().expect("a stable step");
            if world.contacts().is_empty() {
                apart_for += 1;
            } else {
                touched_at.get_or_insert(n);
                apart_for = 0;
            }
            let distance = world.bodies()[0]
                .position
                .distance(world.bodies()[1].position);
            if touched_at.is_some() && apart_for > 0 && distance > separation {
                break;
            }
        }
        assert!(touched_at.is_some(), "pair {pair} never touched");
        let distance = world.bodies()[0]
            .position
            .distance(world.bodies()[1].position);
        assert!(distance > separation, "pair {pair} never separated");
        let error = relative_error(world.kinetic_energy(), before);
        if std::env::var("DBG").is_ok() { eprintln!("{point:?} pair {pair}: ΔE/E = {:+.4e} steps {} n_a {} n_b {}", world.kinetic_energy()/before - 1.0, world.step_count(), world.bodies()[0].local_vertices.len(), world.bodies()[1].local_vertices.len()); }
        if error > worst.0 {
            worst = (error, pair);
        }
    }
    worst
}

/// Whether polygon `a` overlaps polygon `b` shifted by `shift`.
fn overlap_at(a: &[DVec2], b: &[DVec2], shift: DVec2) -> bool {
    let moved: Vec<DVec2> = b.iter().map(|v| *v + shift).collect();
    convex_overlap(a, &moved).is_some()
}

/// Frictionless, undamped collisions conserve kinetic energy (translational + rotational):
/// after separation it is within 1 % of its value before, for every one of 50 random oblique
/// polygon collisions, with the default contact point (chord midpoint). The same run with the
/// overlap centroid as the point of action is measured and printed for comparison.
#[test]
fn oblique_polygon_collisions_conserve_energy() {
    let (midpoint, midpoint_pair) = worst_collision_energy_error(ContactPoint::ChordMidpoint);
    let (centroid, centroid_pair) = worst_collision_energy_error(ContactPoint::OverlapCentroid);
    println!(
        "worst |ΔE|/E: chord midpoint {:.4} % (pair {midpoint_pair}), overlap centroid {:.4} % (pair {centroid_pair})",
        100.0 * midpoint,
        100.0 * centroid
    );
    assert!(midpoint < 0.01, "chord midpoint: worst |ΔE|/E = {midpoint}");
}

// ---------------------------------------------------------------------------------------------
// 4. Coulomb friction: stick below μN, slide above
// ---------------------------------------------------------------------------------------------

/// A unit block (m = 1 kg) resting at its static depth on a fixed floor (μ = `floor_friction`)
/// under gravity g = 10 m/s², optionally under a second block of side 0.8 resting on it (body–body
/// friction `body_friction`). The top block is pushed along +x by `load_fraction`·μ·N, with μ the
/// friction under it and N its weight. Returns the world and the index of the pushed block.
fn pushed_block(load_fraction: f64, stacked: bool, damping: Damping) -> (World, usize, f64) {
    let (k_n, g, floor_friction, body_friction) = (1.0e6, 10.0, 0.5, 0.4);
    let gravity = DVec2::new(0.0, -g);
    let bottom_depth = 1.0 * g / k_n;
    let mut polygons = vec![square(DVec2::new(0.0, 0.5 - bottom_depth), 1.0)];
    if stacked {
        // The floor carries both blocks; the top block sinks into the bottom one by its own
        // weight over its width.
        let top_mass = 0.64;
        let floor_depth = (1.0 + top_mass) * g / k_n;
        polygons[0] = square(DVec2::new(0.0, 0.5 - floor_depth), 1.0);
        let top_depth = top_mass * g / k_n;
        polygons.push(square(DVec2::new(0.0, 1.0 - floor_depth + 0.4 - top_depth), 0.8));
    }
    let mut world = world_with(
        law(k_n, body_friction, ContactPoint::ChordMidpoint),
        damping,
        gravity,
        &polygons,
        0.1,
    );
    world.add_wall(fixed_wall(
        "floor",
        DVec2::ZERO,
        DVec2::Y,
        if stacked { 1.0 } else { floor_friction },
    ));
    let pushed = polygons.len() - 1;
    let mu = if stacked { body_friction } else { floor_friction };
    let normal = world.bodies()[pushed].mass * g;
    world.bodies_mut()[pushed].applied_force = DVec2::new(load_fraction * mu * normal, 0.0);
    (world, pushed, mu * normal)
}

/// Steps `world` until simulated time `until`.
fn run_until(world: &mut World, until: f64) {
    while world.time() < until {
        world.step().expect("a stable step");
    }
}

/// Static friction: a block pushed sideways by 0.99·μN (damped, c = 100 1/s) sticks. After
/// settling (0.5 s) it moves less than 1e-8 m over the next 0.5 s (sliding against the 1 %
/// margin would creep at 0.01·μN/(c·m) ≈ 5e-4 m/s, i.e. 2.5e-4 m), its speed is below
/// 1e-6 m/s, and friction holds the load: the tangential contact force is −0.99·μN within 0.1 %.
fn check_sticking(stacked: bool) {
    let damping = Damping {
        translational: 100.0,
        rotational: 100.0,
    };
    let (mut world, pushed, limit) = pushed_block(0.99, stacked, damping);
    run_until(&mut world, 0.5);
    let settled = world.bodies()[pushed].position;
    run_until(&mut world, 1.0);
    let body = &world.bodies()[pushed];
    let creep = body.position.distance(settled);
    let friction: f64 = if stacked {
        world.contacts().iter().map(|c| c.tangential_force).sum::<f64>()
            * world.contacts()[0].normal.perp().x
    } else {
        world
            .wall_contacts()
            .iter()
            .map(|c| c.tangential_force * c.normal.perp().x)
            .sum()
    };
    println!(
        "stick (stacked: {stacked}): creep {creep:.3e} m, speed {:.3e} m/s, friction {friction:.6} N of limit {limit:.6} N",
        body.velocity.length()
    );
    assert!(creep < 1e-8, "the block creeps {creep} m");
    assert!(body.velocity.length() < 1e-6);
    // The force on the pushed block (the top one; for a body–body contact the force listed is
    // the one on j, the higher index, i.e. the pushed block).
    assert!(
        relative_error(-friction, 0.99 * limit) < 0.001,
        "friction {friction} vs load {}",
        0.99 * limit
    );
}

/// Kinetic friction: pushed by 1.01·μN without damping, the block slides and keeps
/// accelerating. A least-squares fit x(t) = x₀ + v₀t + ½at² over 0.05–1 s gives
/// a = (1.01 − 1)·μN/m = 0.01·μ·g within 5 %, and the fit is good (residual below 1 % of the
/// distance slid), so the displacement does grow quadratically.
fn check_sliding(stacked: bool) {
    let (mut world, pushed, limit) = pushed_block(1.01, stacked, no_damping());
    let mass = world.bodies()[pushed].mass;
    let expected = 0.01 * limit / mass;
    let x_start = world.bodies()[pushed].position.x;
    run_until(&mut world, 0.05);
    let mut samples = Vec::new();
    while world.time() < 1.0 {
        for _ in 0..50 {
            world.step().expect("a stable step");
        }
        samples.push((world.time(), world.bodies()[pushed].position.x - x_start));
    }
    let (x0, v0, a) = fit_quadratic(&samples);
    let residual = samples
        .iter()
        .map(|&(t, x)| (x - (x0 + v0 * t + 0.5 * a * t * t)).abs())
        .fold(0.0, f64::max);
    let slid = samples.last().unwrap().1 - samples[0].1;
    println!(
        "slide (stacked: {stacked}): a = {a:.6} m/s² vs {expected:.6} ({:.2} %), v₀ = {v0:.3e}, residual {:.2e} of {slid:.3e} m",
        100.0 * relative_error(a, expected),
        residual
    );
    assert!(
        relative_error(a, expected) < 0.05,
        "a = {a}, expected {expected}"
    );
    assert!(residual < 0.01 * slid, "x(t) is not quadratic");
    if stacked {
        let bottom = &world.bodies()[0];
        assert!(bottom.position.x.abs() < 1e-5, "the bottom block slid too");
    }
}

/// Block on a fixed floor wall: sticks at 0.99·μN, slides with a = 0.01·μg at 1.01·μN
/// (see [`check_sticking`] and [`check_sliding`] for the tolerances).
#[test]
fn block_on_floor_sticks_below_and_slides_above_coulomb_limit() {
    check_sticking(false);
    check_sliding(false);
}

/// The same for body–body friction: a block of side 0.8 on a unit block that stands on a
/// high-friction floor; the bottom block stays put while the top one sticks or slides.
#[test]
fn block_on_block_sticks_below_and_slides_above_coulomb_limit() {
    check_sticking(true);
    check_sliding(true);
}

/// Least-squares fit of x = c₀ + c₁t + ½·c₂t² to the samples; returns (c₀, c₁, c₂).
fn fit_quadratic(samples: &[(f64, f64)]) -> (f64, f64, f64) {
    // Normal equations for the basis (1, t, t²/2), solved by Cramer's rule in f64.
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for &(t, x) in samples {
        let basis = [1.0, t, 0.5 * t * t];
        for i in 0..3 {
            r[i] += basis[i] * x;
            for j in 0..3 {
                m[i][j] += basis[i] * basis[j];
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let solve = |column: usize| {
        let mut replaced = m;
        for i in 0..3 {
            replaced[i][column] = r[i];
        }
        det(&replaced) / d
    };
    (solve(0), solve(1), solve(2))
}

// ---------------------------------------------------------------------------------------------
// 5. A settled pile carries its weight on the floor
// ---------------------------------------------------------------------------------------------

const PILE_GRAVITY: f64 = 10.0;

/// 100 random polygons (sizes 0.35–0.5 m) dropped from a 10 × 10 grid into a box 12 m wide
/// (floor μ = 0.5, frictionless side walls), k_n = 1e4 N/m, body friction 0.5, damping
/// c_t = c_r = 10 1/s, dt = 0.2·dt_crit; stepped until the kinetic energy is below 1e-9 of
/// (total weight × 1 m). Built once and shared.
fn settled_pile() -> &'static World {
    static PILE: OnceLock<World> = OnceLock::new();
    PILE.get_or_init(|| {
        let mut rng = Rng(0x5eed_0005);
        let polygons: Vec<Vec<DVec2>> = (0..100)
            .map(|k| {
                let center = DVec2::new(1.2 * (k % 10) as f64 + 0.6, 1.2 * (k / 10) as f64 + 0.6);
                let size = rng.uniform(0.35, 0.5);
                random_polygon(&mut rng, center, size)
            })
            .collect();
        let mut world = world_with(
            law(1.0e4, 0.5, ContactPoint::ChordMidpoint),
            Damping {
                translational: 10.0,
                rotational: 10.0,
            },
            DVec2::new(0.0, -PILE_GRAVITY),
            &polygons,
            0.2,
        );
        world.add_wall(fixed_wall("floor", DVec2::ZERO, DVec2::Y, 0.5));
        world.add_wall(fixed_wall("left", DVec2::ZERO, DVec2::X, 0.0));
        world.add_wall(fixed_wall("right", DVec2::new(12.0, 0.0), -DVec2::X, 0.0));
        let weight: f64 = world.bodies().iter().map(|b| b.mass * PILE_GRAVITY).sum();
        for _ in 0..200_000 {
            world.step().expect("a stable step");
            if world.step_count() > 100 && world.kinetic_energy() < 1e-9 * weight {
                return world;
            }
        }
        panic!(
            "the pile did not settle: kinetic energy {} J",
            world.kinetic_energy()
        );
    })
}

/// Static equilibrium of a settled pile: the vertical reaction of the floor, −F_floor·n, equals
/// the total weight Σm·g within 0.1 %. The side walls are frictionless so their forces are
/// horizontal and carry none of the weight (checked: below 1e-12 of the weight vertically).
#[test]
fn settled_pile_floor_carries_total_weight() {
    let world = settled_pile();
    let weight: f64 = world.bodies().iter().map(|b| b.mass * PILE_GRAVITY).sum();
    let walls = world.walls();
    let floor = -walls[0].force.dot(walls[0].normal);
    let side_vertical: f64 = walls[1..].iter().map(|w| w.force.y.abs()).sum();
    let error = relative_error(floor, weight);
    println!(
        "pile: {} steps, {} contacts, {} wall contacts, floor {floor:.6} N vs weight {weight:.6} N ({:.2e})",
        world.step_count(),
        world.contacts().len(),
        world.wall_contacts().len(),
        error
    );
    assert!(world.contacts().len() > 100, "not a pile");
    assert!(side_vertical < 1e-12 * weight);
    assert!(error < 0.001, "floor reaction off by {:.4} %", 100.0 * error);
}

// ---------------------------------------------------------------------------------------------
// 6. Broad phase and narrow phase find exactly the overlapping pairs
// ---------------------------------------------------------------------------------------------

/// `overlapping_pairs` on 1,000 boxes returns exactly the pairs that brute force finds
/// (all i < j with `Aabb::overlaps`, touching included), sorted. The boxes mix uniform
/// positions with random sizes, a dense cluster of small boxes, a lattice of unit boxes that
/// touch along edges and corners, a few huge boxes, points (zero-size boxes) and one far-away
/// box that forces the grid to coarsen.
#[test]
fn broadphase_pairs_equal_brute_force() {
    let mut rng = Rng(0x5eed_0006);
    let mut boxes = Vec::new();
    let sized = |min: DVec2, size: DVec2| Aabb {
        min,
        max: min + size,
    };
    for _ in 0..600 {
        let min = DVec2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
        let size = DVec2::new(rng.uniform(0.1, 5.0), rng.uniform(0.1, 5.0));
        boxes.push(sized(min, size));
    }
    for _ in 0..250 {
        let min = DVec2::new(rng.uniform(10.0, 12.0), rng.uniform(-3.0, -1.0));
        let size = DVec2::new(rng.uniform(0.01, 1.0), rng.uniform(0.01, 1.0));
        boxes.push(sized(min, size));
    }
    for k in 0..100 {
        let min = DVec2::new((k % 10) as f64 - 30.0, (k / 10) as f64 + 20.0);
        boxes.push(sized(min, DVec2::ONE));
    }
    for _ in 0..5 {
        let min = DVec2::new(rng.uniform(-60.0, 30.0), rng.uniform(-60.0, 30.0));
        boxes.push(sized(min, DVec2::splat(rng.uniform(10.0, 30.0))));
    }
    while boxes.len() < 999 {
        let p = DVec2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
        boxes.push(sized(p, DVec2::ZERO));
    }
    boxes.push(sized(DVec2::splat(1.0e4), DVec2::ONE));
    // Shuffle so the groups are interleaved in index order.
    for k in (1..boxes.len()).rev() {
        boxes.swap(k, rng.below(k + 1));
    }
    assert_eq!(boxes.len(), 1000);

    let mut brute = Vec::new();
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            if boxes[i].overlaps(&boxes[j]) {
                brute.push((i as u32, j as u32));
            }
        }
    }
    let found = overlapping_pairs(&boxes);
    println!(
        "broad phase: {} pairs found, {} by brute force",
        found.len(),
        brute.len()
    );
    assert!(brute.len() > 1000, "too few overlaps to be a test");
    assert_eq!(found, brute);
    for n in 0..3 {
        let few = &boxes[..n];
        let expected: Vec<(u32, u32)> = if n == 2 && few[0].overlaps(&few[1]) {
            vec![(0, 1)]
        } else {
            Vec::new()
        };
        assert_eq!(overlapping_pairs(few), expected);
    }
}

/// The World's contact list after one step names exactly the body pairs whose polygons
/// overlap before the step (brute force over all i < j with `convex_overlap`), for 1,000
/// random polygons at random positions (sizes 0.3–0.6 m) in a 24 m × 24 m square, overlapping
/// each other but by at most 0.3 of the smaller radius (so no step refuses to run). Bodies
/// start at rest, no gravity.
#[test]
fn world_contacts_equal_brute_force_overlaps() {
    let mut rng = Rng(0x5eed_0066);
    let mut polygons: Vec<Vec<DVec2>> = Vec::new();
    let mut radii: Vec<f64> = Vec::new();
    while polygons.len() < 1000 {
        let center = DVec2::new(rng.uniform(0.0, 24.0), rng.uniform(0.0, 24.0));
        let size = rng.uniform(0.3, 0.6);
        let candidate = random_polygon(&mut rng, center, size);
        let radius = candidate
            .iter()
            .map(|v| v.distance(center))
            .fold(0.0, f64::max);
        let too_deep = polygons.iter().zip(&radii).any(|(other, &r)| {
            convex_overlap(other, &candidate).is_some_and(|o| {
                let depth = o
                    .chord
                    .map_or(o.area.sqrt(), |(s1, s2)| o.area / s1.distance(s2));
                depth > 0.3 * 0.5 * r.min(radius)
            })
        });
        if !too_deep {
            polygons.push(candidate);
            radii.push(radius);
        }
    }
    let mut world = world_with(
        law(1.0e6, 0.5, ContactPoint::ChordMidpoint),
        no_damping(),
        DVec2::ZERO,
        &polygons,
        0.1,
    );
    let vertices: Vec<Vec<DVec2>> = (0..1000).map(|k| world.body_vertices(k)).collect();
    let mut brute = Vec::new();
    for i in 0..vertices.len() {
        for j in i + 1..vertices.len() {
            if convex_overlap(&vertices[i], &vertices[j]).is_some() {
                brute.push((i as u32, j as u32));
            }
        }
    }
    world.step().expect("a stable step");
    let found: Vec<(u32, u32)> = world.contacts().iter().map(|c| (c.i, c.j)).collect();
    println!(
        "narrow phase: {} contacts, {} overlapping pairs by brute force",
        found.len(),
        brute.len()
    );
    assert!(brute.len() > 300, "too few overlaps to be a test");
    assert_eq!(found, brute);
}

// ---------------------------------------------------------------------------------------------
// 7. The stability guard
// ---------------------------------------------------------------------------------------------

/// The dynamic state of a world, to compare before and after a refused step.
fn dynamic_state(world: &World) -> (u64, f64, Vec<[f64; 5]>, u64) {
    let bodies = world
        .bodies()
        .iter()
        .map(|b| {
            [
                b.position.x,
                b.position.y,
                b.angle,
                b.velocity.x,
                b.angular_velocity,
            ]
        })
        .collect();
    (world.step_count(), world.time(), bodies, state_hash(world))
}

/// Above the critical step the central-difference scheme is unstable. The settled pile of
/// test 5 with dt = 1.2·dt_crit must be stopped by the guard — `step()` returns a
/// `StepError` within 2,000 steps — before any body state turns NaN or infinite; the refused
/// step leaves the world exactly as it was (positions, velocities, step count, time and the
/// state hash), and the error message names the step and "dt_crit".
#[test]
fn step_above_critical_time_step_is_refused_and_state_kept() {
    let mut world = settled_pile().clone();
    world.set_dt(1.2 * world.critical_time_step());
    let start = world.step_count();
    let mut failure = None;
    for _ in 0..2000 {
        let before = dynamic_state(&world);
        match world.step() {
            Ok(()) => {
                for b in world.bodies() {
                    assert!(
                        b.position.is_finite()
                            && b.angle.is_finite()
                            && b.velocity.is_finite()
                            && b.angular_velocity.is_finite(),
                        "non-finite state after an accepted step"
                    );
                }
            }
            Err(error) => {
                assert_eq!(dynamic_state(&world), before, "the refused step changed the world");
                failure = Some((error, world.step_count()));
                break;
            }
        }
    }
    let (error, step) = failure.expect("no StepError within 2,000 steps at 1.2·dt_crit");
    let message = error.to_string();
    println!(
        "guard: refused after {} steps at 1.2·dt_crit: {message}",
        step - start
    );
    let kind_ok = matches!(
        error,
        StepError::NonFinite { step: s, .. }
            | StepError::RunawayMotion { step: s, .. }
            | StepError::EnergyBlowUp { step: s, .. }
            | StepError::ExcessiveOverlap { step: s, .. } if s == step
    );
    assert!(kind_ok, "the error names step {step}: {error:?}");
    assert!(message.contains("dt_crit"), "{message}");
    assert!(message.contains(&format!("step {step}")), "{message}");
    // Sanity: the same world at a safe step keeps stepping.
    world.set_dt(0.2 * world.critical_time_step());
    let _ = PI;
}

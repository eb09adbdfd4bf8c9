//! Bonds between sub-particles: the three springs, the three failure criteria with the mode
//! recorded, energy conservation, rigid behaviour below strength, and no bonds without breakage.
//!
//! The failure tests drive two bonded squares kinematically (positions and angles set before
//! each step, velocities zero), so the bond sees exactly the relative displacement the test
//! imposes; the increments are small enough (≤ 0.1 % of the failure load per step) for the
//! 1 % tolerances.

use crumble::sim::{
    Bond, BondStiffness, BondStrength, BreakMode, ContactLaw, ContactPoint, Damping, SubParticle,
    World, WorldParams,
};
use glam::DVec2;

/// Side of the squares, m.
const SIDE: f64 = 0.1;
/// Out-of-plane thickness, m.
const THICKNESS: f64 = 0.1;
/// Bond normal stiffness K_n·L_b, N/m.
const K: f64 = 2.0e7;

fn params(dt: f64) -> WorldParams {
    WorldParams {
        thickness: THICKNESS,
        gravity: DVec2::ZERO,
        contact: ContactLaw {
            normal_stiffness: K,
            tangential_stiffness: K,
            friction: 0.0,
            point: ContactPoint::ChordMidpoint,
        },
        damping: Damping::default(),
        dt,
    }
}

fn square(x0: f64, base: u32) -> SubParticle {
    let v = [
        DVec2::new(x0, 0.0),
        DVec2::new(x0 + SIDE, 0.0),
        DVec2::new(x0 + SIDE, SIDE),
        DVec2::new(x0, SIDE),
    ];
    SubParticle::from_world_polygon(&v, 2500.0, THICKNESS, base)
}

/// Squares [−a, 0]×[0, a] (body 0) and [0, a]×[0, a] (body 1) joined at (0, a/2) by a bond of
/// length a with normal +x. Without `rotational`, no rotational spring.
fn bonded_pair(strength: BondStrength, rotational: bool) -> World {
    let mut world = World::new(params(1e-6));
    world.add_body(square(-SIDE, 0));
    world.add_body(square(0.0, 0));
    let stiffness = BondStiffness::for_length(K, 1.0, rotational, SIDE);
    let bond = Bond::new(
        (0, &world.bodies()[0]),
        (1, &world.bodies()[1]),
        DVec2::new(0.0, 0.5 * SIDE),
        DVec2::X,
        SIDE,
        stiffness,
        strength,
    );
    world.add_bond(bond);
    let dt = 0.1 * world.critical_time_step();
    world.set_dt(dt);
    world
}

/// Sets body 1's pose (body 0 stays put), velocities zero.
fn place(world: &mut World, offset: DVec2, angle: f64) {
    let rest = DVec2::new(0.5 * SIDE, 0.5 * SIDE);
    let bodies = world.bodies_mut();
    bodies[0].position = DVec2::new(-0.5 * SIDE, 0.5 * SIDE);
    bodies[0].angle = 0.0;
    // Turn body 1 about the bond point (0, a/2), then shift it.
    let pivot = DVec2::new(0.0, 0.5 * SIDE);
    bodies[1].position = pivot + DVec2::from_angle(angle).rotate(rest - pivot) + offset;
    bodies[1].angle = angle;
    for b in bodies.iter_mut() {
        b.velocity = DVec2::ZERO;
        b.angular_velocity = 0.0;
    }
}

/// Drives body 1 along `path(k)` (offset, angle) until the bond breaks; returns the load
/// (F_n, F_s, M) of the increment that broke it (taken from the imposed poses), the mode and
/// the stresses recorded in the break event.
fn drive_to_failure(
    world: &mut World,
    path: impl Fn(u64) -> (DVec2, f64),
) -> ((f64, f64, f64), BreakMode, [f64; 3]) {
    for k in 0..2_000_000u64 {
        let (offset, angle) = path(k);
        place(world, offset, angle);
        let load = world.bond_load(0);
        world.step().expect("stable");
        if let Some(event) = world.breaks().first() {
            let s = event.stresses;
            return (
                (load.normal_force, load.shear_force, load.moment),
                event.mode,
                [s.sigma, s.sigma_bending, s.tau],
            );
        }
    }
    panic!("the bond never broke");
}

fn within(value: f64, expected: f64, tolerance: f64) -> bool {
    ((value - expected) / expected).abs() <= tolerance
}

/// Pulled apart along the normal, the bond breaks in tension when F_n reaches σ_t·L_b·t
/// (within 1 %), and no other mode is reported.
#[test]
fn pulled_apart_breaks_in_tension_at_the_tensile_strength() {
    let strength = BondStrength::PAPER;
    let mut world = bonded_pair(strength, true);
    let failure_force = strength.tensile * SIDE * THICKNESS;
    let step = failure_force / K / 2000.0;
    let ((fn_, _, _), mode, [sigma, bending, _]) =
        drive_to_failure(&mut world, |k| (DVec2::new(step * k as f64, 0.0), 0.0));
    assert_eq!(mode, BreakMode::Tension);
    assert!(
        within(fn_, failure_force, 0.01),
        "F_n = {fn_} N, σ_t·L_b·t = {failure_force} N"
    );
    assert!(within(sigma, strength.tensile, 0.01) && bending.abs() < 1e-6 * strength.tensile);
    assert_eq!(world.breaks().len(), 1);
    assert!(world.bonds()[0].broken == Some(BreakMode::Tension));
}

/// Sheared along the edge with no normal stress, the bond breaks in shear at τ = c (within
/// 1 %); pressed together by σ_nc first, at τ = c + μ_b·σ_nc (two values of σ_nc, 1 %).
#[test]
fn shear_strength_is_coulomb_with_cohesion_and_friction() {
    let strength = BondStrength::PAPER;
    for sigma_nc in [0.0, 20.0e6, 60.0e6] {
        let mut world = bonded_pair(strength, true);
        let squeeze = sigma_nc * SIDE * THICKNESS / K;
        let expected = strength.cohesion + strength.friction * sigma_nc;
        let step = expected * SIDE * THICKNESS / K / 2000.0;
        let ((fn_, fs, _), mode, [_, _, tau]) =
            drive_to_failure(&mut world, |k| (DVec2::new(-squeeze, step * k as f64), 0.0));
        assert_eq!(mode, BreakMode::Shear, "σ_nc = {sigma_nc}");
        let tau_before = fs.abs() / (SIDE * THICKNESS);
        assert!(
            within(tau_before, expected, 0.01),
            "σ_nc = {sigma_nc}: τ = {tau_before}, c + μσ = {expected}"
        );
        assert!(within(tau, expected, 0.01));
        assert!(
            within(-fn_ / (SIDE * THICKNESS) + 1.0, sigma_nc + 1.0, 0.01),
            "the normal stress held"
        );
    }
}

/// Bent about the bond point, the bond breaks in tension at |M| = σ_t·L_b²·t/6 (within 1 %).
#[test]
fn pure_bending_breaks_in_tension_at_the_bending_strength() {
    let strength = BondStrength::PAPER;
    let mut world = bonded_pair(strength, true);
    let failure_moment = strength.tensile * SIDE * SIDE * THICKNESS / 6.0;
    let k_theta = K * SIDE * SIDE / 12.0;
    let step = failure_moment / k_theta / 2000.0;
    let ((_, _, moment), mode, [_, bending, _]) =
        drive_to_failure(&mut world, |k| (DVec2::ZERO, step * k as f64));
    assert_eq!(mode, BreakMode::Tension);
    assert!(
        within(moment.abs(), failure_moment, 0.01),
        "M = {moment}, σ_t·L²·t/6 = {failure_moment}"
    );
    assert!(within(bending, strength.tensile, 0.01));
}

/// Pressed together past σ_c, the bond breaks in compression (the shear criterion, lifted by
/// μ_b·σ_nc, is not reached; σ at failure within 1 % of −σ_c). While bonded, the two squares
/// overlap by millimetres yet make no contact; once the bond has broken they do.
#[test]
fn crushing_breaks_in_compression() {
    let strength = BondStrength::PAPER;
    let mut world = bonded_pair(strength, true);
    let step = strength.compressive * SIDE * THICKNESS / K / 2000.0;
    let (_, mode, [sigma, _, _]) =
        drive_to_failure(&mut world, |k| (DVec2::new(-step * k as f64, 0.0), 0.0));
    assert_eq!(mode, BreakMode::Compression);
    assert!(within(-sigma, strength.compressive, 0.01), "σ = {sigma}");
    let broke_at = world.breaks()[0].step;
    assert!(broke_at > 100, "the bond carried load for a while");
    // Pressed on after the break, the squares meet through an ordinary contact.
    place(&mut world, DVec2::new(-step * 2000.0, 0.0), 0.0);
    world.step().expect("stable");
    assert_eq!(
        world.contacts().len(),
        1,
        "broken: the squares now touch by contact"
    );
}

/// While the bond holds, the overlapping squares make no contact.
#[test]
fn bonded_pair_makes_no_contact() {
    let mut world = bonded_pair(BondStrength::PAPER, true);
    place(&mut world, DVec2::new(-0.002, 0.0), 0.0);
    world.step().expect("stable");
    assert!(world.contacts().is_empty());
    assert!(
        world.bond_load(0).normal_force < 0.0,
        "the bond is in compression"
    );
}

/// Clusters: two bonded squares are one particle of twice the area; broken, two particles.
#[test]
fn clusters_follow_the_intact_bonds() {
    let strength = BondStrength::PAPER;
    let mut world = bonded_pair(strength, true);
    let clusters = world.clusters();
    assert_eq!(clusters.count(), 1);
    let area = 2.0 * SIDE * SIDE;
    assert!(within(clusters.areas(world.bodies())[0], area, 1e-12));
    let step = strength.tensile * SIDE * THICKNESS / K / 500.0;
    drive_to_failure(&mut world, |k| (DVec2::new(step * k as f64, 0.0), 0.0));
    assert_eq!(world.clusters().count(), 2);
}

/// The criteria pick the mode with the largest stress/strength ratio when several are
/// exceeded at once, and clamp σ_nc to [−σ_t, σ_c] in the shear strength.
#[test]
fn governing_mode_is_the_largest_ratio() {
    use crumble::sim::bond::BondStresses;
    let s = BondStrength::PAPER;
    // Tension 2σ_t with τ = 1.5c: σ_nc = −2σ_t is clamped to −σ_t, so the shear strength is
    // c − μ_b·σ_t = 19 MPa and the shear ratio 5.9 beats the tension ratio 2.
    let tension_and_shear = BondStresses {
        sigma: 2.0 * s.tensile,
        sigma_bending: 0.0,
        tau: 1.5 * s.cohesion,
    };
    assert_eq!(s.failure(&tension_and_shear), Some(BreakMode::Shear));
    let u = s.utilisation(&tension_and_shear);
    assert!(within(
        u.shear,
        1.5 * s.cohesion / (s.cohesion - s.friction * s.tensile),
        1e-12
    ));
    let mostly_tension = BondStresses {
        sigma: 3.0 * s.tensile,
        sigma_bending: 0.0,
        tau: 0.1 * s.cohesion,
    };
    assert_eq!(s.failure(&mostly_tension), Some(BreakMode::Tension));
    let below = BondStresses {
        sigma: 0.5 * s.tensile,
        sigma_bending: 0.4 * s.tensile,
        tau: 0.1 * s.cohesion,
    };
    assert_eq!(s.failure(&below), None);
}

/// An undamped, frictionless bonded pair set vibrating in all three springs conserves
/// kinetic + bond energy within 0.5 % over 10,000 steps at dt = 0.1·dt_crit. The energy is the
/// leapfrog's own invariant, ½m·v(t−dt/2)·v(t+dt/2) + U(x(t)), which for linear springs is
/// conserved exactly; what drifts is the springs' geometric non-linearity.
#[test]
fn bonded_pair_conserves_energy() {
    let strength = BondStrength {
        tensile: 1e12,
        compressive: 1e13,
        cohesion: 1e12,
        friction: 0.0,
    };
    let mut world = bonded_pair(strength, true);
    {
        let bodies = world.bodies_mut();
        bodies[1].velocity = DVec2::new(0.05, -0.03);
        bodies[1].angular_velocity = 0.8;
        bodies[0].velocity = DVec2::new(-0.02, 0.01);
    }
    let mut energies = Vec::new();
    for _ in 0..10_000 {
        let before: Vec<(DVec2, f64)> = world
            .bodies()
            .iter()
            .map(|b| (b.velocity, b.angular_velocity))
            .collect();
        let potential = world.bond_energy();
        world.step().expect("stable");
        let kinetic: f64 = world
            .bodies()
            .iter()
            .zip(&before)
            .map(|(b, (v, w))| {
                0.5 * b.mass * b.velocity.dot(*v) + 0.5 * b.inertia * b.angular_velocity * w
            })
            .sum();
        energies.push(kinetic + potential);
    }
    assert!(world.breaks().is_empty());
    let e0 = energies[0];
    let worst = energies
        .iter()
        .map(|e| ((e - e0) / e0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.005, "energy drift {worst:.2e}");
    assert!(world.bond_energy() > 0.01 * e0, "the springs were loaded");
}

/// Below strength, a bonded pair driven by a constant force on one of its two pieces (so the
/// bond carries half the push and the moment it makes) moves like the same rectangle made
/// rigid and loaded by the same force at the same point: the bond's relative displacement
/// stays below 1e-3 of the particle size, and the centre of mass and the rotation follow the
/// rigid particle's within 1 %.
#[test]
fn intact_particle_moves_as_one_rigid_body() {
    let push = DVec2::new(400.0, 150.0);
    // Rigid: one rectangle [−a, a]×[0, a], the force moved to its centroid with its moment
    // (updated every step, as the point of application turns).
    let mut rigid = World::new(params(0.0));
    let rectangle = [
        DVec2::new(-SIDE, 0.0),
        DVec2::new(SIDE, 0.0),
        DVec2::new(SIDE, SIDE),
        DVec2::new(-SIDE, SIDE),
    ];
    rigid.add_body(SubParticle::from_world_polygon(
        &rectangle, 2500.0, THICKNESS, 0,
    ));
    // Breakable: the same rectangle as two bonded squares; the force on the left one.
    let mut bonded = bonded_pair(BondStrength::PAPER, true);
    let lever = bonded.bodies()[0].position - rigid.bodies()[0].position;
    rigid.bodies_mut()[0].applied_force = push;
    rigid.bodies_mut()[0].applied_torque = lever.perp_dot(push);
    bonded.bodies_mut()[0].applied_force = push;
    let dt = 0.2 * bonded.critical_time_step().min(rigid.critical_time_step());
    rigid.set_dt(dt);
    bonded.set_dt(dt);
    let centre = |w: &World| {
        let m: f64 = w.bodies().iter().map(|b| b.mass).sum();
        w.bodies()
            .iter()
            .map(|b| b.position * b.mass)
            .sum::<DVec2>()
            / m
    };
    let start = centre(&rigid);
    let mut worst_stretch: f64 = 0.0;
    for _ in 0..((0.05 / dt) as usize) {
        // The force's point of application turns with the rigid body.
        let turned = DVec2::from_angle(rigid.bodies()[0].angle).rotate(lever);
        rigid.bodies_mut()[0].applied_torque = turned.perp_dot(push);
        rigid.step().expect("stable");
        bonded.step().expect("stable");
        let load = bonded.bond_load(0);
        let k = &bonded.bonds()[0].stiffness;
        let stretch = (load.normal_force / k.normal).hypot(load.shear_force / k.shear);
        worst_stretch = worst_stretch.max(stretch);
    }
    assert!(bonded.breaks().is_empty());
    assert!(
        worst_stretch < 1e-3 * SIDE,
        "bond opened by {worst_stretch:.3e} m"
    );
    let travelled = centre(&rigid).distance(start);
    let gap = centre(&rigid).distance(centre(&bonded));
    assert!(travelled > 0.02, "the particle moved ({travelled} m)");
    assert!(
        gap < 0.01 * travelled,
        "rigid and bonded centres {gap:.3e} m apart after {travelled:.3} m"
    );
    let (turn_rigid, turn_bonded) = (rigid.bodies()[0].angle, bonded.bodies()[0].angle);
    assert!(
        turn_rigid.abs() > 0.05,
        "the push turned the particle ({turn_rigid} rad)"
    );
    assert!(
        (turn_rigid - turn_bonded).abs() < 0.01 * turn_rigid.abs(),
        "rotation {turn_rigid} vs {turn_bonded}"
    );
}

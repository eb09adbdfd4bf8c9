//! Bonds between sub-particles: the three springs, the three failure criteria with the mode
//! recorded, energy conservation, rigid behaviour below strength, and no bonds without breakage.
//!
//! The failure tests drive two bonded squares kinematically (positions and angles set before
//! each step, velocities zero), so the bond sees exactly the relative displacement the test
//! imposes; the increments are small enough (≤ 0.1 % of the failure load per step) for the
//! 1 % tolerances.

use crumble::sim::bond::BondLoad;
use crumble::sim::{
    Bond, BondModel, BondStiffness, BondStrength, BreakEvent, BreakMode, ContactLaw, ContactPoint,
    Damping, FailureCriterion, GlueStiffness, NormalLaw, ParallelBond, StepError, SubParticle,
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
            law: NormalLaw::AreaOverChord,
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
    let stiffness = BondStiffness::for_length(K, 1.0, rotational, SIDE);
    pair_joined_by(stiffness, BondModel::BondOnly, strength)
}

/// [`bonded_pair`] with a bond ten times the contact's stiffness, and that stiffness: with K
/// itself the bond would have to deform by more than a radius before it crushed or failed in
/// shear under σ_nc = 60 MPa, which the deformation guard refuses (as it would a contact that
/// deep).
fn stiff_bonded_pair(strength: BondStrength) -> (World, f64) {
    let stiff = 10.0 * K;
    let springs = BondStiffness::for_length(stiff, 1.0, true, SIDE);
    (
        pair_joined_by(springs, BondModel::BondOnly, strength),
        stiff,
    )
}

/// The two squares of [`bonded_pair`] joined by a bond with these springs and this model,
/// judged by `coulomb-capped`, at dt = 0.1·dt_crit.
fn pair_joined_by(stiffness: BondStiffness, model: BondModel, strength: BondStrength) -> World {
    pair_judged_by(
        stiffness,
        model,
        (strength, FailureCriterion::CoulombCapped),
    )
}

/// [`pair_joined_by`] with the bond judged by `criterion`.
fn pair_judged_by(
    stiffness: BondStiffness,
    model: BondModel,
    (strength, criterion): (BondStrength, FailureCriterion),
) -> World {
    let mut world = World::new(params(1e-6));
    world.add_body(square(-SIDE, 0));
    world.add_body(square(0.0, 0));
    let bond = Bond::new(
        (0, &world.bodies()[0]),
        (1, &world.bodies()[1]),
        DVec2::new(0.0, 0.5 * SIDE),
        DVec2::X,
        SIDE,
        (stiffness, model),
        (strength, criterion),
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
    let (load, event) = drive_until_break(world, path);
    let s = event.stresses;
    (
        (load.normal_force, load.shear_force, load.moment),
        event.mode,
        [s.sigma, s.sigma_bending, s.tau],
    )
}

/// Drives body 1 along `path(k)` until the bond breaks; the whole load of the increment that
/// broke it and the break event.
fn drive_until_break(
    world: &mut World,
    path: impl Fn(u64) -> (DVec2, f64),
) -> (BondLoad, BreakEvent) {
    for k in 0..2_000_000u64 {
        let (offset, angle) = path(k);
        place(world, offset, angle);
        let load = world.bond_load(0);
        world.step().expect("stable");
        if let Some(event) = world.breaks().first() {
            return (load, *event);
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
        let (mut world, stiff) = stiff_bonded_pair(strength);
        let squeeze = sigma_nc * SIDE * THICKNESS / stiff;
        let expected = strength.cohesion + strength.friction * sigma_nc;
        let step = expected * SIDE * THICKNESS / stiff / 2000.0;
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
    let (mut world, stiff) = stiff_bonded_pair(strength);
    let step = strength.compressive * SIDE * THICKNESS / stiff / 2000.0;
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
    let criterion = FailureCriterion::CoulombCapped;
    // Tension 2σ_t with τ = 1.5c: σ_nc = −2σ_t is clamped to −σ_t, so the shear strength is
    // c − μ_b·σ_t = 19 MPa and the shear ratio 5.9 beats the tension ratio 2.
    let tension_and_shear = BondStresses {
        sigma: 2.0 * s.tensile,
        sigma_bending: 0.0,
        tau: 1.5 * s.cohesion,
        ..BondStresses::default()
    };
    assert_eq!(
        criterion.failure(&s, &tension_and_shear),
        Some(BreakMode::Shear)
    );
    let u = criterion.utilisation(&s, &tension_and_shear);
    assert!(within(
        u.shear,
        1.5 * s.cohesion / (s.cohesion - s.friction * s.tensile),
        1e-12
    ));
    let mostly_tension = BondStresses {
        sigma: 3.0 * s.tensile,
        sigma_bending: 0.0,
        tau: 0.1 * s.cohesion,
        ..BondStresses::default()
    };
    assert_eq!(
        criterion.failure(&s, &mostly_tension),
        Some(BreakMode::Tension)
    );
    let below = BondStresses {
        sigma: 0.5 * s.tensile,
        sigma_bending: 0.4 * s.tensile,
        tau: 0.1 * s.cohesion,
        ..BondStresses::default()
    };
    assert_eq!(criterion.failure(&s, &below), None);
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

/// λ of the parallel-bond tests: the glue patch is a tenth of the edge.
const LAMBDA: f64 = 0.1;

/// The two squares joined by a parallel bond with patch fraction [`LAMBDA`] whose glue has the
/// bond-only springs (`glue_stiffness = "contact"`): normal K, shear K, K_θ = K·(λL)²/12; its
/// contact part has friction μ = `friction`.
fn parallel_pair(strength: BondStrength, friction: f64) -> World {
    parallel_pair_judged_by(strength, friction, FailureCriterion::CoulombCapped)
}

/// [`parallel_pair`] with its glue judged by `criterion`.
fn parallel_pair_judged_by(
    strength: BondStrength,
    friction: f64,
    criterion: FailureCriterion,
) -> World {
    let stiffness = BondStiffness::for_length(K, 1.0, true, LAMBDA * SIDE);
    pair_judged_by(stiffness, parallel(friction), (strength, criterion))
}

/// A parallel bond model of patch fraction [`LAMBDA`] and contact-part friction `friction`.
fn parallel(friction: f64) -> BondModel {
    BondModel::Parallel(ParallelBond {
        patch_fraction: LAMBDA,
        friction,
        slip: 0.0,
        end_stiffness: 0.5 * K,
    })
}

/// The area of the glue patch, λ·L·t, m².
fn patch_area() -> f64 {
    LAMBDA * SIDE * THICKNESS
}

/// Pure compression of a parallel bond is carried by its contact part: pressed by δ = 20 mm,
/// the two end springs (k_n/2 each) push back with k_n·δ (within 1 %) while the glue's normal
/// force and σ stay exactly 0 — though over the patch that load would exceed σ_c — and nothing
/// breaks.
#[test]
fn parallel_compression_is_carried_by_the_contact_part() {
    let mut world = parallel_pair(BondStrength::PAPER, 0.0);
    let squeeze = 0.02;
    for k in 0..=1000u64 {
        place(
            &mut world,
            DVec2::new(-squeeze * k as f64 / 1000.0, 0.0),
            0.0,
        );
        world.step().expect("stable");
    }
    let load = world.bond_load(0);
    let contact = load.contact.expect("a contact part");
    assert!(
        within(contact.normal_force, K * squeeze, 0.01),
        "F_c = {}",
        contact.normal_force
    );
    assert_eq!(load.normal_force, 0.0);
    assert_eq!(world.bond_stresses(0).sigma, 0.0);
    assert!(K * squeeze / patch_area() > BondStrength::PAPER.compressive);
    assert!(world.breaks().is_empty());
}

/// Pulled apart, a parallel bond breaks in tension when its glue force reaches σ_t·λ·L·t
/// (within 1 %), with the contact part open (no force).
#[test]
fn parallel_tension_fails_at_the_patch_strength() {
    let strength = BondStrength::PAPER;
    let mut world = parallel_pair(strength, 0.0);
    let failure_force = strength.tensile * patch_area();
    let step = failure_force / K / 2000.0;
    let (load, event) = drive_until_break(&mut world, |k| (DVec2::new(step * k as f64, 0.0), 0.0));
    assert_eq!(event.mode, BreakMode::Tension);
    assert!(
        within(load.normal_force, failure_force, 0.01),
        "F_g = {} N, σ_t·λ·L·t = {failure_force} N",
        load.normal_force
    );
    assert!(within(event.stresses.sigma, strength.tensile, 0.01));
    assert_eq!(load.contact.expect("a contact part").normal_force, 0.0);
}

/// Sheared under a normal load N, a parallel bond splits the shear between its contact part and
/// its glue by their stiffnesses (k_t and K_s, both K here), the contact part capped at μ·N.
/// The glue carries no compression, so its σ_nc = 0 and it fails in shear at τ = c, i.e. at a
/// glue force S_f = c·λ·L·t and a slip Δs_f = S_f/K_s. With μ·N < k_t·Δs_f the contact part
/// has slid by then and holds μ·N, so the shear load at failure is T_f = c·λ·L·t + μ·N. Each
/// within 1 %.
#[test]
fn parallel_shear_under_load_splits_between_contact_and_glue() {
    let strength = BondStrength::PAPER;
    let friction = 0.5;
    let mut world = parallel_pair(strength, friction);
    let normal_load = 50.0e3;
    let squeeze = normal_load / K;
    let glue_failure = strength.cohesion * patch_area();
    let slip_at_failure = glue_failure / K;
    assert!(
        friction * normal_load < K * slip_at_failure,
        "the contact part slides first"
    );
    let step = slip_at_failure / 2000.0;
    let (load, event) =
        drive_until_break(&mut world, |k| (DVec2::new(-squeeze, step * k as f64), 0.0));
    assert_eq!(event.mode, BreakMode::Shear);
    let contact = load.contact.expect("a contact part");
    assert!(within(contact.normal_force, normal_load, 0.01));
    assert!(within(
        contact.tangential_force.abs(),
        friction * normal_load,
        0.01
    ));
    assert!(within(load.shear_force.abs(), glue_failure, 0.01));
    assert!(within(event.stresses.tau, strength.cohesion, 0.01));
    let total = load.shear_force.abs() + contact.tangential_force.abs();
    let expected = glue_failure + friction * normal_load;
    assert!(
        within(total, expected, 0.01),
        "T_f = {total}, c·λLt + μN = {expected}"
    );
}

/// Under `coulomb-joint` the glue's Coulomb term takes the joint's normal stress, the contact
/// part's pressure on the edge p_c = N/(L·t) less the glue's own σ (0 here): sheared under the
/// normal load N of the test above, the glue fails in shear at τ = c + μ_b·p_c, a glue force
/// S_f = (c + μ_b·N/(L·t))·λ·L·t (within 1 %), 11 % above `coulomb-capped`'s c·λ·L·t on the same
/// path, and the break event records p_c (within 1 %).
#[test]
fn coulomb_joint_takes_the_contact_pressure_into_the_shear_strength() {
    let strength = BondStrength::PAPER;
    let friction = 0.5;
    let normal_load = 50.0e3;
    let squeeze = normal_load / K;
    let pressure = normal_load / (SIDE * THICKNESS);
    let mut glue_force_at_failure = Vec::new();
    for criterion in [
        FailureCriterion::CoulombCapped,
        FailureCriterion::CoulombJoint,
    ] {
        let mut world = parallel_pair_judged_by(strength, friction, criterion);
        let step = strength.cohesion * patch_area() / K / 2000.0;
        let (load, event) =
            drive_until_break(&mut world, |k| (DVec2::new(-squeeze, step * k as f64), 0.0));
        assert_eq!(event.mode, BreakMode::Shear, "{}", criterion.name());
        assert!(
            within(event.stresses.contact_pressure, pressure, 0.01),
            "p_c = {} Pa, N/(L·t) = {pressure} Pa",
            event.stresses.contact_pressure
        );
        glue_force_at_failure.push(load.shear_force.abs());
    }
    let capped = strength.cohesion * patch_area();
    let joint = (strength.cohesion + strength.friction * pressure) * patch_area();
    assert!(
        within(glue_force_at_failure[0], capped, 0.01),
        "coulomb-capped: S_f = {} N, c·λLt = {capped} N",
        glue_force_at_failure[0]
    );
    assert!(
        within(glue_force_at_failure[1], joint, 0.01),
        "coulomb-joint: S_f = {} N, (c + μ_b·p_c)·λLt = {joint} N",
        glue_force_at_failure[1]
    );
    assert!(joint > 1.1 * capped);
}

/// Bent about the bond point, a parallel bond's glue breaks in tension when its bending stress
/// 6|M|/((λL)²·t) reaches σ_t, i.e. at |M| = σ_t·(λL)²·t/6 (within 1 %).
#[test]
fn parallel_bending_fails_at_the_patch_section_moment() {
    let strength = BondStrength::PAPER;
    let mut world = parallel_pair(strength, 0.0);
    let width = LAMBDA * SIDE;
    let failure_moment = strength.tensile * width * width * THICKNESS / 6.0;
    let k_theta = K * width * width / 12.0;
    let step = failure_moment / k_theta / 2000.0;
    let (load, event) = drive_until_break(&mut world, |k| (DVec2::ZERO, step * k as f64));
    assert_eq!(event.mode, BreakMode::Tension);
    assert!(
        within(load.moment.abs(), failure_moment, 0.01),
        "M = {}, σ_t·(λL)²·t/6 = {failure_moment}",
        load.moment
    );
    assert!(within(event.stresses.sigma_bending, strength.tensile, 0.01));
}

/// Never-failing strength, for the dynamic tests.
const UNBREAKABLE: BondStrength = BondStrength {
    tensile: 1e12,
    compressive: 1e13,
    cohesion: 1e12,
    friction: 0.0,
};

/// Sets the two squares moving: body 1 towards body 0 and along the edge, with spin.
fn set_moving(world: &mut World) {
    let bodies = world.bodies_mut();
    bodies[1].velocity = DVec2::new(-0.05, 0.04);
    bodies[1].angular_velocity = 0.6;
    bodies[0].velocity = DVec2::new(0.02, -0.01);
}

/// The energy balance of an undamped parallel bond closes: set rattling (its end springs
/// closing and opening, its glue stretched and bent), first without friction (kinetic + elastic
/// conserved) and then with μ = 0.5 (the slip of the contact part dissipates), the ledger's
/// imbalance stays within 0.5 % of the energy over 10,000 steps at dt = 0.1·dt_crit.
#[test]
fn parallel_bond_energy_is_in_the_balance() {
    for friction in [0.0, 0.5] {
        let mut world = parallel_pair(UNBREAKABLE, friction);
        set_moving(&mut world);
        let mut worst: f64 = 0.0;
        for _ in 0..10_000 {
            world.step().expect("stable");
            worst = worst.max(world.energy_balance_error());
        }
        assert!(worst < 0.005, "μ = {friction}: imbalance {worst:.2e}");
        let ledger = world.energy();
        if friction > 0.0 {
            assert!(
                ledger.friction > 0.01 * ledger.input(),
                "the contact part slid"
            );
        } else {
            assert_eq!(ledger.friction, 0.0);
        }
        assert!(ledger.elastic > 0.0, "the springs were loaded");
    }
}

/// When the glue fails the pieces go on meeting through an ordinary contact, and the switch
/// injects no energy: an undamped, frictionless pair pressed together and sheared until its
/// glue fails in shear never has more kinetic + elastic energy after the break than just before
/// it (within 0.5 %), the ledger books the glue's energy as fracture and its balance stays
/// within 1 %, and the two squares are in ordinary contact after the break.
#[test]
fn glue_failure_hands_over_to_an_ordinary_contact_without_injecting_energy() {
    let weak_in_shear = BondStrength {
        cohesion: 1.0e6,
        ..UNBREAKABLE
    };
    let mut world = parallel_pair(weak_in_shear, 0.0);
    {
        let bodies = world.bodies_mut();
        bodies[1].velocity = DVec2::new(-0.5, 2.0);
    }
    let mechanical = |w: &World| w.kinetic_energy() + w.energy().elastic;
    let mut before = mechanical(&world);
    let mut worst_after: f64 = 0.0;
    let mut touching_after = false;
    let mut worst_imbalance: f64 = 0.0;
    for _ in 0..5_000 {
        let broken = !world.breaks().is_empty();
        if !broken {
            before = mechanical(&world);
        }
        world.step().expect("stable");
        worst_imbalance = worst_imbalance.max(world.energy_balance_error());
        if broken {
            worst_after = worst_after.max(mechanical(&world));
            touching_after |= !world.contacts().is_empty();
        }
    }
    let event = world.breaks().first().expect("the glue broke");
    assert_eq!(event.mode, BreakMode::Shear);
    assert!(touching_after, "the pieces met through an ordinary contact");
    assert!(
        worst_after <= before * 1.005,
        "after the break {worst_after:.4e} J, before {before:.4e} J"
    );
    assert!(world.energy().fracture > 0.0);
    assert!(worst_imbalance < 0.01, "imbalance {worst_imbalance:.2e}");
}

/// A bond far too soft for its load is stopped by the guard before its pieces pass through
/// each other: pulled apart by more than half a radius, the step fails with a message naming
/// the bond and its deformation, and the world keeps its state.
#[test]
fn overstretched_bond_stops_the_run_with_a_diagnosis() {
    let soft = BondStiffness::for_length(1.0, 1.0, true, LAMBDA * SIDE);
    let mut world = pair_joined_by(soft, parallel(0.0), UNBREAKABLE);
    let radius = world.bodies()[0].radius;
    place(&mut world, DVec2::new(0.6 * radius, 0.0), 0.0);
    let step_before = world.step_count();
    let error = world.step().expect_err("the guard stops it");
    assert!(matches!(
        error,
        StepError::BondOverstretched { bond: 0, .. }
    ));
    let message = error.to_string();
    assert!(
        message.contains("bond 0") && message.contains("Δn"),
        "{message}"
    );
    assert_eq!(world.step_count(), step_before);
}

/// The critical step of a parallel bond counts every spring of the element: translation
/// k = max(k_n + K_n, k_t + K_s), rotation K_θ = k_n·L²/4 (the two end springs at ±L/2) + the
/// glue's K_θ, in ω² = max(2k/m, 2(k·r² + K_θ)/I) (equal to 1e-12). A glue from the rock's
/// modulus (k̄ = E/(d_i + d_j) over the patch) is stiffer than the contact here, and lowers
/// dt_crit below the bond-only pair's.
#[test]
fn parallel_bond_critical_step_counts_glue_and_contact_part() {
    let modulus = 9.0e10;
    let distances = (0.5 * SIDE, 0.5 * SIDE);
    let width = LAMBDA * SIDE;
    let glue_normal = GlueStiffness::Modulus.normal_spring(K, modulus, width, THICKNESS, distances);
    assert!(within(
        glue_normal,
        modulus / SIDE * width * THICKNESS,
        1e-12
    ));
    let glue = BondStiffness::for_length(glue_normal, 1.0, true, width);
    let world = pair_joined_by(glue, parallel(0.0), BondStrength::PAPER);
    let body = &world.bodies()[0];
    let k = K + glue_normal;
    let k_theta = K * SIDE * SIDE / 4.0 + glue.rotational;
    let omega_squared =
        (2.0 * k / body.mass).max(2.0 * (k * body.radius * body.radius + k_theta) / body.inertia);
    let expected = 2.0 / omega_squared.sqrt();
    assert!(within(world.critical_time_step(), expected, 1e-12));
    let bond_only = bonded_pair(BondStrength::PAPER, true);
    assert!(world.critical_time_step() < 0.5 * bond_only.critical_time_step());
}

/// A square turned by 45° (a diamond, half-diagonal 0.03 m) whose lowest corner is at
/// `corner`.
fn diamond(corner: DVec2, base: u32) -> SubParticle {
    let h = 0.03;
    let c = corner + DVec2::new(0.0, h);
    let v = [
        c + DVec2::new(0.0, -h),
        c + DVec2::new(h, 0.0),
        c + DVec2::new(0.0, h),
        c + DVec2::new(-h, 0.0),
    ];
    SubParticle::from_world_polygon(&v, 2500.0, THICKNESS, base)
}

/// Wedging as `mode-study` measures it: a neighbour's corner pressed 1 mm into the top face of
/// the bonded pair 5 mm from the cut's upper end (0, a) wedges the bond (within 0.15 × a =
/// 15 mm of an end); the same corner at the middle of the face, 50 mm from the end, does not.
#[test]
fn a_corner_at_a_cut_end_wedges_the_bond_and_one_mid_face_does_not() {
    use crumble::analysis::wedging::wedged;
    for (x, expected) in [(0.005, true), (0.05, false)] {
        let mut world = bonded_pair(BondStrength::PAPER, true);
        world.add_body(diamond(DVec2::new(x, SIDE - 0.001), 2));
        world.step().expect("stable");
        assert_eq!(world.contacts().len(), 1, "the corner touches the pair");
        assert_eq!(wedged(&world, 0), expected, "corner at x = {x} m");
    }
}

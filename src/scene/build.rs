//! From a [`SceneSpec`] to a ready [`World`]: validation of every field (all problems at once),
//! then bodies, walls and the time step.

use glam::DVec2;

use super::cutting::{CutSpec, Cutting, cut_along, cut_randomly, shared_edges};
use super::generate::{PolygonShape, lattice_capacity, place_polygons};
use super::rng::Rng;
use super::source::{FieldPath, Problem, SceneError, SceneSource};
use super::spec::{BondModelSpec, DEFAULT_DT_FRACTION, GeneratorSpec, SceneSpec, WallSpec};
use super::start::{Origins, first_step};
use super::{EndCondition, Scene};
use crate::protocol::{BiaxialSpec, BoxWalls};
use crate::shown::number as shown;
use crate::sim::geometry::{
    MAX_POLYGON_VERTICES, area_properties, check_convex_polygon, convex_overlap,
};
use crate::sim::{
    Bond, BondModel, BondStiffness, BondStrength, FailureCriterion, GlueStiffness, ParallelBond,
    SubParticle, Wall, WallControl, WallSpan, World, WorldParams,
};

/// Collects problems found while checking a spec.
struct Checker<'s, 'a> {
    source: &'s SceneSource<'a>,
    problems: Vec<Problem>,
}

impl Checker<'_, '_> {
    fn report(&mut self, path: FieldPath, message: String) {
        self.problems.push(self.source.problem(path, message));
    }

    /// Requires `value` > 0 and finite.
    fn positive(&mut self, path: FieldPath, value: f64, what: &str) {
        if !(value.is_finite() && value > 0.0) {
            self.report(
                path,
                format!("{what} must be a positive number, got {}", shown(value)),
            );
        }
    }

    /// Requires `value` ≥ 0 and finite.
    fn non_negative(&mut self, path: FieldPath, value: f64, what: &str) {
        if !(value.is_finite() && value >= 0.0) {
            self.report(
                path,
                format!("{what} must be zero or positive, got {}", shown(value)),
            );
        }
    }

    /// Reports `message` at `path` when two keys that exclude each other are `both` given.
    fn not_both(&mut self, path: FieldPath, both: bool, message: &str) {
        if both {
            self.report(path, message.to_owned());
        }
    }

    /// Requires both components of `value` finite.
    fn finite_vector(&mut self, path: FieldPath, value: [f64; 2], what: &str) {
        if !value.iter().all(|c| c.is_finite()) {
            self.report(
                path,
                format!("{what} must have finite components, got {value:?}"),
            );
        }
    }
}

/// Builds the scene described by `spec` (read from `source`), or lists everything wrong:
/// the `problems` already found in the text (unknown keys) and all found here.
pub fn build(
    source: &SceneSource<'_>,
    spec: SceneSpec,
    problems: Vec<Problem>,
) -> Result<Scene, SceneError> {
    let mut spec = match spec.fidelity {
        Some(fidelity) => fidelity.apply(spec),
        None => spec,
    };
    let mut check = Checker { source, problems };
    check_globals(&mut check, &spec);
    check_walls(&mut check, &spec.walls);
    check_breakage(&mut check, &spec);
    check_biaxial(&mut check, &spec);
    // The `[cutting]` table is read only where there is breakage.
    let cuttable = !spec.material.breakage || check_cutting(&mut check, &spec.cutting);
    let polygons = collect_polygons(&mut check, &spec);
    let tables: Vec<FieldPath> = polygons.iter().map(|p| p.origin.clone()).collect();
    let particles = if cuttable {
        cut_particles(&mut check, &spec, polygons)
    } else {
        Vec::new()
    };
    if !check.problems.is_empty() {
        return Err(source.error(check.problems));
    }
    let (mut world, biaxial) = populate(&spec, particles);
    if let Err(message) = set_time_step(&mut world, &mut spec) {
        check.report(FieldPath::key("time").field("dt"), message);
        return Err(source.error(check.problems));
    }
    let origins = Origins {
        particles: &tables,
        biaxial_box: biaxial.is_some(),
    };
    let notes = match first_step(&world, &origins) {
        Ok(note) => note
            .map(|(path, message)| source.problem(path, message).located_in(source.origin()))
            .into_iter()
            .collect(),
        Err((path, message)) => {
            check.report(path, message);
            return Err(source.error(check.problems));
        }
    };
    let end = match (spec.time.steps, spec.time.duration) {
        (Some(steps), _) => Some(EndCondition::Steps(steps)),
        (None, Some(duration)) => Some(EndCondition::Duration(duration)),
        (None, None) => None,
    };
    Ok(Scene {
        name: spec
            .name
            .clone()
            .unwrap_or_else(|| source.origin().to_owned()),
        description: spec.description.clone().unwrap_or_default(),
        seed: spec.seed,
        output_every: spec.output.every,
        end,
        until_all_bonds_broken: spec.time.until_all_bonds_broken,
        biaxial,
        world,
        spec,
        notes,
    })
}

/// The world of a checked spec: its parameters, the bodies and bonds of its particles, the
/// biaxial box (with the test's parameters and the box's walls) and the scene's walls. Its time
/// step is not set yet.
fn populate(
    spec: &SceneSpec,
    particles: Vec<BaseParticle>,
) -> (World, Option<(BiaxialSpec, BoxWalls)>) {
    let params = WorldParams {
        thickness: spec.thickness,
        gravity: DVec2::from(spec.gravity.vector()),
        contact: spec.contact.contact_law(),
        damping: spec.damping,
        dt: 0.0,
    };
    let mut world = World::new(params);
    let rule = BondRule::of(spec);
    for (base, particle) in particles.into_iter().enumerate() {
        add_particle(
            &mut world,
            base as u32,
            particle,
            spec.material.density,
            &rule,
        );
    }
    let biaxial = spec
        .biaxial
        .as_ref()
        .map(|test| (test.clone(), make_box(&mut world, test)));
    for wall in &spec.walls {
        world.add_wall(make_wall(wall, &spec.walls));
    }
    (world, biaxial)
}

/// Sets the world's time step from `time.dt` or `time.dt_fraction` of the critical step, or
/// from the fidelity preset (which then stands in `spec.time` as the fraction it chose); the
/// error is the problem of a dt above the critical step.
fn set_time_step(world: &mut World, spec: &mut SceneSpec) -> Result<(), String> {
    let dt_crit = world.critical_time_step();
    if let Some(fidelity) = spec.fidelity {
        spec.time.dt_fraction = Some(fidelity.dt_fraction_for(&spec.time, dt_crit));
        spec.time.dt = None;
    }
    let dt = match (spec.time.dt, spec.time.dt_fraction) {
        (Some(dt), _) => dt,
        (None, fraction) => fraction.unwrap_or(DEFAULT_DT_FRACTION) * dt_crit,
    };
    if !(dt_crit.is_finite() && dt_crit > 0.0 && dt > 0.0) {
        return Err(format!(
            "the critical step dt_crit works out to {dt_crit:e} s and dt to {dt:e} s: no step can be \
             taken with springs this stiff for bodies this light: lower the contact's or the \
             bonds' stiffnesses (contact.normal_stiffness = {}, contact.tangential_stiffness = \
             {} N/m, and the bonds' from bonds.modulus or bonds.normal_stiffness) or raise \
             material.density (= {} kg/m³)",
            shown(spec.contact.normal_stiffness),
            shown(spec.contact.tangential_stiffness),
            shown(spec.material.density),
        ));
    }
    if dt > dt_crit {
        return Err(format!(
            "dt = {dt:.4e} s is {:.2} × the critical step dt_crit = {dt_crit:.4e} s (stiffest spring, lightest body); \
             central differences are unstable above it: use dt below {dt_crit:.4e} s, or dt_fraction",
            dt / dt_crit
        ));
    }
    world.set_dt(dt);
    Ok(())
}

fn check_globals(check: &mut Checker<'_, '_>, spec: &SceneSpec) {
    check.positive(FieldPath::key("thickness"), spec.thickness, "the thickness");
    check.finite_vector(FieldPath::key("gravity"), spec.gravity.vector(), "gravity");
    check.positive(
        FieldPath::key("material").field("density"),
        spec.material.density,
        "the density",
    );
    let contact = FieldPath::key("contact");
    check.positive(
        contact.field("normal_stiffness"),
        spec.contact.normal_stiffness,
        "the normal stiffness k_n",
    );
    check.positive(
        contact.field("tangential_stiffness"),
        spec.contact.tangential_stiffness,
        "the tangential stiffness k_t",
    );
    check.non_negative(
        contact.field("friction"),
        spec.contact.friction,
        "the friction coefficient μ",
    );
    let damping = FieldPath::key("damping");
    check.non_negative(
        damping.field("translational"),
        spec.damping.translational,
        "translational damping",
    );
    check.non_negative(
        damping.field("rotational"),
        spec.damping.rotational,
        "rotational damping",
    );

    let time = FieldPath::key("time");
    match (spec.time.dt, spec.time.dt_fraction) {
        (Some(_), Some(_)) => check.report(
            time.field("dt_fraction"),
            "give dt or dt_fraction, not both".to_owned(),
        ),
        (Some(dt), None) => check.positive(time.field("dt"), dt, "the time step dt"),
        (None, Some(fraction)) => {
            if !(fraction > 0.0 && fraction < 1.0) {
                check.report(
                    time.field("dt_fraction"),
                    format!("dt_fraction must lie strictly between 0 and 1 (a fraction of the critical step), got {}", shown(fraction)),
                );
            }
        }
        (None, None) => {}
    }
    if spec.time.steps == Some(0) {
        check.report(time.field("steps"), "steps must be at least 1".to_owned());
    }
    if let Some(duration) = spec.time.duration {
        check.positive(time.field("duration"), duration, "the duration");
    }
    if spec.output.every == 0 {
        check.report(
            FieldPath::key("output").field("every"),
            "output.every must be at least 1 step".to_owned(),
        );
    }
}

fn check_walls(check: &mut Checker<'_, '_>, walls: &[WallSpec]) {
    for (k, wall) in walls.iter().enumerate() {
        let path = FieldPath::key("walls").index(k);
        if walls[..k].iter().any(|w| w.name == wall.name) {
            check.report(
                path.field("name"),
                format!("another wall is already named {:?}", wall.name),
            );
        }
        check.finite_vector(path.field("point"), wall.point, "the point");
        let normal = DVec2::from(wall.normal);
        if !(normal.is_finite() && normal.length() > 0.0) {
            check.report(
                path.field("normal"),
                format!(
                    "the normal must be a non-zero vector, got {:?}",
                    wall.normal
                ),
            );
        }
        check.non_negative(
            path.field("friction"),
            wall.friction,
            "the wall friction coefficient",
        );
        if let Some(velocity) = wall.velocity {
            check.finite_vector(path.field("velocity"), velocity, "the velocity");
        }
        if let Some(length) = wall.length {
            check.positive(path.field("length"), length, "the loaded length");
        }
        for (second, both, message) in [
            (
                "servo",
                wall.velocity.is_some() && wall.servo.is_some(),
                "a wall has either a velocity or a servo, not both",
            ),
            (
                "span",
                wall.length.is_some() && wall.span.is_some(),
                "give length or span, not both",
            ),
        ] {
            check.not_both(path.field(second), both, message);
        }
        if let Some(servo) = &wall.servo {
            let servo_path = path.field("servo");
            check.non_negative(
                servo_path.field("target_stress"),
                servo.target_stress,
                "the target stress",
            );
            check.positive(servo_path.field("gain"), servo.gain, "the servo gain");
            check.positive(
                servo_path.field("max_speed"),
                servo.max_speed,
                "the servo's maximum speed",
            );
            if wall.length.is_none() && wall.span.is_none() {
                check.report(
                    servo_path,
                    "a servo wall needs its loaded length: `length = …` or `span = [\"wall a\", \"wall b\"]`".to_owned(),
                );
            }
        }
        if let Some(span) = &wall.span {
            for (s, name) in span.iter().enumerate() {
                if name == &wall.name || !walls.iter().any(|w| &w.name == name) {
                    check.report(
                        path.field("span").index(s),
                        format!(
                            "span must name two other walls; there is no other wall named {name:?}"
                        ),
                    );
                }
            }
        }
    }
}

/// How a base particle is to be divided into sub-particles.
enum Division {
    /// At random, by `[cutting]` (or not at all, without breakage).
    Random,
    /// Along explicit breakage lines, given at the path.
    Lines(Vec<[DVec2; 2]>, FieldPath),
    /// Into the sub-particles the scene lists.
    Pieces(Vec<Vec<DVec2>>),
}

/// A base particle as placed: its polygon, its initial motion and how it divides.
struct BasePolygon {
    /// The table that asked for it (`bodies[2]`, `generate[0]`).
    origin: FieldPath,
    vertices: Vec<DVec2>,
    velocity: DVec2,
    angular_velocity: f64,
    division: Division,
}

/// A base particle ready to become bodies: its pieces (one, without breakage), the edges they
/// share, and its motion.
struct BaseParticle {
    cutting: Cutting,
    velocity: DVec2,
    angular_velocity: f64,
}

fn check_breakage(check: &mut Checker<'_, '_>, spec: &SceneSpec) {
    let breakage = spec.material.breakage;
    if !breakage {
        if spec.time.until_all_bonds_broken {
            check.report(
                FieldPath::key("time").field("until_all_bonds_broken"),
                "there are no bonds to break: set material.breakage = true".to_owned(),
            );
        }
        for (k, body) in spec.bodies.iter().enumerate() {
            if body.cuts.is_some() {
                check.report(
                    FieldPath::key("bodies").index(k).field("cuts"),
                    "breakage lines need a breakable material: set material.breakage = true"
                        .to_owned(),
                );
            }
        }
        return;
    }
    let bonds = &spec.bonds;
    let path = FieldPath::key("bonds");
    check.positive(
        path.field("tensile_strength"),
        bonds.tensile_strength,
        "the tensile strength σ_t",
    );
    if !(bonds.compressive_strength > bonds.tensile_strength
        && bonds.compressive_strength.is_finite())
    {
        check.report(
            path.field("compressive_strength"),
            format!(
                "the compressive strength σ_c must exceed the tensile strength σ_t = {}, got {}",
                shown(bonds.tensile_strength),
                shown(bonds.compressive_strength)
            ),
        );
    }
    check.positive(path.field("cohesion"), bonds.cohesion, "the cohesion c");
    check.non_negative(
        path.field("friction"),
        bonds.friction,
        "the bond friction μ_b",
    );
    if let Some(k) = bonds.normal_stiffness {
        check.positive(
            path.field("normal_stiffness"),
            k,
            "the bond normal stiffness",
        );
    }
    if let Some(ratio) = bonds.shear_ratio {
        check.positive(
            path.field("shear_ratio"),
            ratio,
            "the bond shear ratio K_s/K_n",
        );
    }
    check_bond_model(check, bonds);
}

/// The most pieces a base particle is cut into: a finer division (a bonded assembly of many
/// small grains) is better made of as many base particles. Each of 100 bases cut into 256
/// takes about 10 ms.
const MAX_PIECES: usize = 256;

/// Checks the `[cutting]` table; whether it can be used to cut base particles (with
/// `min_area_fraction = 0` and many pieces the cutting would not end).
fn check_cutting(check: &mut Checker<'_, '_>, cutting: &CutSpec) -> bool {
    let before = check.problems.len();
    let path = FieldPath::key("cutting");
    if !(1..=MAX_PIECES).contains(&cutting.pieces) {
        check.report(
            path.field("pieces"),
            format!(
                "pieces must be from 1 to {MAX_PIECES}, got {}",
                cutting.pieces
            ),
        );
    }
    if !(cutting.min_area_fraction > 0.0 && cutting.min_area_fraction < 0.5) {
        check.report(
            path.field("min_area_fraction"),
            format!(
                "min_area_fraction must lie strictly between 0 and 0.5, got {}",
                shown(cutting.min_area_fraction)
            ),
        );
    }
    if !(0.0..=1.0).contains(&cutting.corner_fraction) {
        check.report(
            path.field("corner_fraction"),
            format!(
                "corner_fraction must lie in [0, 1], got {}",
                shown(cutting.corner_fraction)
            ),
        );
    }
    let [low, high] = cutting.corner_size;
    if !(low > 0.0 && low <= high && high < 1.0) {
        check.report(
            path.field("corner_size"),
            format!(
                "corner_size must be [low, high] with 0 < low ≤ high < 1, got [{}, {}]",
                shown(low),
                shown(high)
            ),
        );
    }
    check.problems.len() == before
}

/// Checks the bond model's keys: a parallel bond needs its patch fraction 0 < λ ≤ 1; the
/// parallel-only keys are refused for bond-only bonds; the modulus is positive.
fn check_bond_model(check: &mut Checker<'_, '_>, bonds: &super::spec::BondSpec) {
    let path = FieldPath::key("bonds");
    match (bonds.model, bonds.patch_fraction) {
        (BondModelSpec::Parallel, None) => check.report(
            path.field("model"),
            "model = \"parallel\" needs patch_fraction = λ, the glue patch's share of the edge (0 < λ ≤ 1; see docs/calibration.md)".to_owned(),
        ),
        (BondModelSpec::Parallel, Some(fraction)) => {
            if !(fraction > 0.0 && fraction <= 1.0) {
                check.report(
                    path.field("patch_fraction"),
                    format!("patch_fraction must lie in (0, 1], got {}", shown(fraction)),
                );
            }
        }
        (BondModelSpec::BondOnly, Some(_)) => check.report(
            path.field("patch_fraction"),
            "patch_fraction applies to model = \"parallel\" (a bond-only bond spans its whole edge)".to_owned(),
        ),
        (BondModelSpec::BondOnly, None) => {}
    }
    if bonds.model == BondModelSpec::BondOnly && bonds.glue_stiffness != GlueStiffness::default() {
        check.report(
            path.field("glue_stiffness"),
            "glue_stiffness applies to model = \"parallel\"".to_owned(),
        );
    }
    check.positive(path.field("modulus"), bonds.modulus, "the modulus E");
}

/// Cuts every base polygon into its sub-particles (with breakage on), reporting breakage
/// lines that cannot be used.
fn cut_particles(
    check: &mut Checker<'_, '_>,
    spec: &SceneSpec,
    polygons: Vec<BasePolygon>,
) -> Vec<BaseParticle> {
    let cut_spec = spec.cutting;
    // A stream of its own, so that switching breakage on does not move the grains.
    let mut rng = Rng::new(spec.seed ^ 0x5eed_c0ff_ee00_0001);
    let mut particles = Vec::with_capacity(polygons.len());
    for polygon in polygons {
        let cutting = match (polygon.division, spec.material.breakage) {
            (_, false) => Cutting {
                pieces: vec![polygon.vertices],
                shared_edges: Vec::new(),
            },
            (Division::Pieces(pieces), true) => Cutting {
                shared_edges: shared_edges(&pieces),
                pieces,
            },
            (Division::Lines(lines, path), true) => {
                match cut_along(&polygon.vertices, &lines, cut_spec.min_area_fraction) {
                    Ok(cutting) => cutting,
                    Err(problem) => {
                        check.report(path, problem.to_string());
                        continue;
                    }
                }
            }
            (Division::Random, true) => cut_randomly(&polygon.vertices, &cut_spec, &mut rng),
        };
        particles.push(BaseParticle {
            cutting,
            velocity: polygon.velocity,
            angular_velocity: polygon.angular_velocity,
        });
    }
    particles
}

/// How the scene makes the bond on an edge two pieces share: its springs, its model and its
/// failure criterion, from `[bonds]` (and the contact's k_n and k_t where it gives none).
struct BondRule {
    /// K_n·L_b of a bond-only bond, N/m.
    normal: f64,
    /// K_s/K_n.
    shear_ratio: f64,
    /// Whether bonds have a rotational spring.
    rotational: bool,
    /// bond-only, or parallel with its patch fraction λ.
    model: BondModelSpec,
    patch_fraction: f64,
    /// Where a parallel bond's glue gets its normal spring, and the modulus it may use, Pa.
    glue: GlueStiffness,
    modulus: f64,
    /// The grains' friction μ, for a parallel bond's contact part.
    friction: f64,
    /// Out-of-plane thickness, m.
    thickness: f64,
    strength: BondStrength,
    criterion: FailureCriterion,
}

impl BondRule {
    /// The rule of a (checked) scene.
    fn of(spec: &SceneSpec) -> Self {
        let bonds = &spec.bonds;
        Self {
            normal: bonds
                .normal_stiffness
                .unwrap_or(spec.contact.normal_stiffness),
            shear_ratio: bonds
                .shear_ratio
                .unwrap_or(spec.contact.tangential_stiffness / spec.contact.normal_stiffness),
            rotational: bonds.rotational,
            model: bonds.model,
            patch_fraction: bonds.patch_fraction.unwrap_or(1.0),
            glue: bonds.glue_stiffness,
            modulus: bonds.modulus,
            friction: spec.contact.friction,
            thickness: spec.thickness,
            strength: bonds.strength(),
            criterion: bonds.criterion,
        }
    }

    /// The bond on a shared edge of length `length` whose line lies `distances` from the two
    /// pieces' centroids: its springs (for a parallel bond, the glue's, over the patch λ·L) and
    /// its model (a parallel bond's contact part with end springs `end_stiffness`, N/m).
    fn springs(
        &self,
        length: f64,
        distances: (f64, f64),
        end_stiffness: f64,
    ) -> (BondStiffness, BondModel) {
        match self.model {
            BondModelSpec::BondOnly => (
                BondStiffness::for_length(self.normal, self.shear_ratio, self.rotational, length),
                BondModel::BondOnly,
            ),
            BondModelSpec::Parallel => {
                let width = self.patch_fraction * length;
                let normal = self.glue.normal_spring(
                    self.normal,
                    self.modulus,
                    width,
                    self.thickness,
                    distances,
                );
                (
                    BondStiffness::for_length(normal, self.shear_ratio, self.rotational, width),
                    BondModel::Parallel(ParallelBond {
                        patch_fraction: self.patch_fraction,
                        friction: self.friction,
                        slip: 0.0,
                        end_stiffness,
                    }),
                )
            }
        }
    }
}

/// Adds the bodies of one base particle (moving rigidly with its velocity and spin) and the
/// bonds on the edges its pieces share.
fn add_particle(
    world: &mut World,
    base: u32,
    particle: BaseParticle,
    density: f64,
    rule: &BondRule,
) {
    let thickness = world.params().thickness;
    let first = world.bodies().len();
    let pieces: Vec<SubParticle> = particle
        .cutting
        .pieces
        .iter()
        .map(|vertices| SubParticle::from_world_polygon(vertices, density, thickness, base))
        .collect();
    let total_mass: f64 = pieces.iter().map(|p| p.mass).sum();
    let centre = pieces.iter().map(|p| p.position * p.mass).sum::<DVec2>() / total_mass;
    for mut piece in pieces {
        piece.velocity =
            particle.velocity + particle.angular_velocity * (piece.position - centre).perp();
        piece.angular_velocity = particle.angular_velocity;
        world.add_body(piece);
    }
    for edge in &particle.cutting.shared_edges {
        // Bonds join bodies i < j with the normal from i to j.
        let (a, b) = ((first + edge.a) as u32, (first + edge.b) as u32);
        let (i, j, normal) = if a < b {
            (a, b, edge.normal_from_a())
        } else {
            (b, a, -edge.normal_from_a())
        };
        let (body_i, body_j) = (&world.bodies()[i as usize], &world.bodies()[j as usize]);
        let to_edge = |body: &SubParticle| (edge.midpoint() - body.position).dot(normal).abs();
        let (vertices_i, vertices_j) = (
            world.body_vertices(i as usize),
            world.body_vertices(j as usize),
        );
        let end_stiffness = world.params().contact.face_end_spring(
            (&vertices_i, body_i.position),
            (&vertices_j, body_j.position),
            normal,
            edge.length(),
        );
        let bond = Bond::new(
            (i, body_i),
            (j, body_j),
            edge.midpoint(),
            normal,
            edge.length(),
            rule.springs(
                edge.length(),
                (to_edge(body_i), to_edge(body_j)),
                end_stiffness,
            ),
            (rule.strength, rule.criterion),
        );
        world.add_bond(bond);
    }
}

/// Every polygon of the scene, explicit and generated, with its initial velocities.
fn collect_polygons(check: &mut Checker<'_, '_>, spec: &SceneSpec) -> Vec<BasePolygon> {
    let mut polygons = Vec::new();
    for (k, body) in spec.bodies.iter().enumerate() {
        let path = FieldPath::key("bodies").index(k);
        let to_points =
            |list: &Vec<[f64; 2]>| list.iter().map(|v| DVec2::from(*v)).collect::<Vec<DVec2>>();
        let (vertices, division) = match (&body.vertices, &body.pieces, &body.cuts) {
            (Some(vertices), None, cuts) => {
                let vertices = to_points(vertices);
                if let Err(problem) = check_convex_polygon(&vertices) {
                    check.report(path.field("vertices"), problem.to_string());
                }
                let division = match cuts {
                    Some(lines) => Division::Lines(
                        lines
                            .iter()
                            .map(|[p, q]| [DVec2::from(*p), DVec2::from(*q)])
                            .collect(),
                        path.field("cuts"),
                    ),
                    None => Division::Random,
                };
                (vertices, division)
            }
            (None, Some(pieces), None) => {
                let pieces: Vec<Vec<DVec2>> = pieces.iter().map(to_points).collect();
                check_pieces(check, &path.field("pieces"), &pieces);
                (Vec::new(), Division::Pieces(pieces))
            }
            _ => {
                check.report(
                    path.clone(),
                    "a body needs `vertices` (optionally with `cuts`) or `pieces`, not both"
                        .to_owned(),
                );
                (Vec::new(), Division::Random)
            }
        };
        check.finite_vector(path.field("velocity"), body.velocity, "the velocity");
        if !body.angular_velocity.is_finite() {
            check.report(
                path.field("angular_velocity"),
                "the angular velocity must be finite".to_owned(),
            );
        }
        polygons.push(BasePolygon {
            origin: path,
            vertices,
            velocity: DVec2::from(body.velocity),
            angular_velocity: body.angular_velocity,
            division,
        });
    }
    for (k, generator) in spec.generate.iter().enumerate() {
        let path = FieldPath::key("generate").index(k);
        if let Some(shape) = check_generator(check, &path, generator) {
            let mut rng = Rng::new(
                generator.seed.unwrap_or(spec.seed) ^ (k as u64).wrapping_mul(0x9e37_79b9),
            );
            let (min, max) = (DVec2::from(generator.min), DVec2::from(generator.max));
            match place_polygons(&mut rng, &shape, generator.count, min, max) {
                Some(placed) => polygons.extend(placed.into_iter().map(|vertices| BasePolygon {
                    origin: path.clone(),
                    vertices,
                    velocity: DVec2::ZERO,
                    angular_velocity: 0.0,
                    division: Division::Random,
                })),
                None => check.report(
                    path.field("count"),
                    format!(
                        "{} polygons of size up to {} m do not fit in the region: it holds {} without overlap",
                        generator.count,
                        shown(generator.size[1]),
                        lattice_capacity(min, max, generator.size[1])
                    ),
                ),
            }
        }
    }
    if spec.bodies.is_empty() && spec.generate.is_empty() {
        check.report(
            FieldPath::default(),
            "the scene has no bodies: add [[bodies]] or [[generate]]".to_owned(),
        );
    }
    polygons
}

/// Checks explicit sub-particles: each a convex polygon, no two overlapping, all joined into
/// one particle by shared edges.
fn check_pieces(check: &mut Checker<'_, '_>, path: &FieldPath, pieces: &[Vec<DVec2>]) {
    let mut valid = true;
    for (k, piece) in pieces.iter().enumerate() {
        if let Err(problem) = check_convex_polygon(piece) {
            check.report(path.index(k), problem.to_string());
            valid = false;
        }
    }
    if !valid || pieces.is_empty() {
        return;
    }
    for (a, p) in pieces.iter().enumerate() {
        for (b, q) in pieces.iter().enumerate().skip(a + 1) {
            if let Some(overlap) = convex_overlap(p, q)
                && overlap.area > 1e-9 * area_properties(p).area.min(area_properties(q).area)
            {
                check.report(
                    path.index(b),
                    format!("sub-particle {b} overlaps sub-particle {a}"),
                );
            }
        }
    }
    let clusters = crate::scene::cutting::shared_edges(pieces);
    let mut joined = vec![false; pieces.len()];
    joined[0] = true;
    for _ in 0..pieces.len() {
        for edge in &clusters {
            if joined[edge.a] || joined[edge.b] {
                joined[edge.a] = true;
                joined[edge.b] = true;
            }
        }
    }
    if let Some(k) = joined.iter().position(|j| !j) {
        check.report(
            path.index(k),
            format!("sub-particle {k} shares no edge with the rest of the particle"),
        );
    }
}

/// The most polygons one generator places: ten times the largest assembly measured
/// (`docs/scaling.md`: 100,000 sub-particles). 10⁸ of them took all of the memory they were
/// given (3 GB) before the scene could be refused.
const MAX_GENERATED_POLYGONS: usize = 1_000_000;

/// Checks a generator's fields; returns its polygon shape if they are usable.
fn check_generator(
    check: &mut Checker<'_, '_>,
    path: &FieldPath,
    generator: &GeneratorSpec,
) -> Option<PolygonShape> {
    let before = check.problems.len();
    if !(1..=MAX_GENERATED_POLYGONS).contains(&generator.count) {
        check.report(
            path.field("count"),
            format!(
                "count must be from 1 to {MAX_GENERATED_POLYGONS}, got {}",
                generator.count
            ),
        );
    }
    let (min, max) = (DVec2::from(generator.min), DVec2::from(generator.max));
    if !(min.is_finite() && max.is_finite() && min.x < max.x && min.y < max.y) {
        check.report(
            path.field("max"),
            format!(
                "the region must have min < max in x and y, got min {:?}, max {:?}",
                generator.min, generator.max
            ),
        );
    }
    let [small, large] = generator.size;
    if !(small.is_finite() && small > 0.0 && small <= large && large.is_finite()) {
        check.report(
            path.field("size"),
            format!(
                "size must be [smallest, largest] with 0 < smallest ≤ largest, got {:?}",
                generator.size
            ),
        );
    }
    let [fewest, most] = generator.vertices;
    if !(3 <= fewest && fewest <= most && most <= MAX_POLYGON_VERTICES) {
        check.report(
            path.field("vertices"),
            format!("vertices must be [fewest, most] with 3 ≤ fewest ≤ most ≤ {MAX_POLYGON_VERTICES}, got {:?}", generator.vertices),
        );
    }
    if !(0.0..1.0).contains(&generator.elongation) {
        check.report(
            path.field("elongation"),
            format!(
                "elongation must be in [0, 1), got {}",
                shown(generator.elongation)
            ),
        );
    }
    (check.problems.len() == before).then_some(PolygonShape {
        size: generator.size,
        vertices: generator.vertices,
        elongation: generator.elongation,
    })
}

/// Adds the four walls of a biaxial box [0, width] × [0, height] (bottom, top, left, right:
/// each loaded over the gap between the two walls across it) and returns their indices.
fn make_box(world: &mut World, spec: &BiaxialSpec) -> BoxWalls {
    let first = world.walls().len();
    let walls = BoxWalls {
        bottom: first,
        top: first + 1,
        left: first + 2,
        right: first + 3,
    };
    let (w, h) = (spec.width, spec.height);
    let platens = WallSpan::BetweenWalls(walls.left, walls.right);
    let lateral = WallSpan::BetweenWalls(walls.bottom, walls.top);
    for (name, point, normal, span) in [
        ("bottom", DVec2::ZERO, DVec2::Y, platens),
        ("top", DVec2::new(0.0, h), -DVec2::Y, platens),
        ("left", DVec2::ZERO, DVec2::X, lateral),
        ("right", DVec2::new(w, 0.0), -DVec2::X, lateral),
    ] {
        world.add_wall(Wall::new(name, point, normal, WallControl::Fixed, span));
    }
    walls
}

fn check_biaxial(check: &mut Checker<'_, '_>, spec: &SceneSpec) {
    let Some(b) = &spec.biaxial else {
        return;
    };
    let path = FieldPath::key("biaxial");
    check.positive(path.field("width"), b.width, "the box width");
    check.positive(path.field("height"), b.height, "the box height");
    check.positive(
        path.field("confining_stress"),
        b.confining_stress,
        "the confining stress σ₃",
    );
    check.positive(
        path.field("axial_strain_rate"),
        b.axial_strain_rate,
        "the axial strain rate",
    );
    if !(b.max_axial_strain > 0.0 && b.max_axial_strain < 1.0) {
        check.report(
            path.field("max_axial_strain"),
            format!(
                "max_axial_strain must lie in (0, 1), got {}",
                shown(b.max_axial_strain)
            ),
        );
    }
    check.positive(
        path.field("stress_tolerance"),
        b.stress_tolerance,
        "the stress tolerance",
    );
    check.positive(
        path.field("unbalanced_force_limit"),
        b.unbalanced_force_limit,
        "the unbalanced-force limit",
    );
    check.non_negative(
        path.field("compaction_friction"),
        b.compaction_friction,
        "the compaction friction",
    );
    if !(b.servo_factor > 0.0 && b.servo_factor <= 1.0) {
        check.report(
            path.field("servo_factor"),
            format!(
                "servo_factor must lie in (0, 1], got {}",
                shown(b.servo_factor)
            ),
        );
    }
    check.positive(
        path.field("servo_max_speed"),
        b.servo_max_speed,
        "the servo's maximum speed",
    );
    check.positive(
        path.field("max_stage_time"),
        b.max_stage_time,
        "a stage's time limit",
    );
    if !spec.walls.is_empty() {
        check.report(
            FieldPath::key("walls"),
            "a biaxial scene makes its own four walls: remove [[walls]]".to_owned(),
        );
    }
}

fn make_wall(spec: &WallSpec, all: &[WallSpec]) -> Wall {
    let control = match (&spec.velocity, &spec.servo) {
        (Some(v), _) => WallControl::Velocity(DVec2::from(*v)),
        (None, Some(servo)) => WallControl::Servo {
            target_stress: servo.target_stress,
            gain: servo.gain,
            max_speed: servo.max_speed,
        },
        (None, None) => WallControl::Fixed,
    };
    let index_of = |name: &str| {
        all.iter()
            .position(|w| w.name == name)
            .expect("span names were checked")
    };
    let span = match (&spec.span, spec.length) {
        (Some([a, b]), _) => WallSpan::BetweenWalls(index_of(a), index_of(b)),
        (None, Some(length)) => WallSpan::Fixed(length),
        (None, None) => WallSpan::Fixed(0.0),
    };
    let mut wall = Wall::new(
        spec.name.clone(),
        DVec2::from(spec.point),
        DVec2::from(spec.normal),
        control,
        span,
    );
    wall.friction = spec.friction;
    wall
}

//! Whether a built scene can take its first step: a body that starts deeper in a wall or in
//! another body than a step allows (more than half its radius, which stops the step as if the
//! contact were far too soft) is a problem of the scene, located at the body's table, with the
//! wall or the other body named; so is a body whose first step would fling it further than its
//! radius. Bodies that start in contact less deeply are noted: the step takes them, but their
//! contacts push them apart at once, which a scene rarely means.

use super::source::FieldPath;
use crate::sim::{StepError, World};

/// Where each of the world's bodies and walls was asked for in the scene.
pub(super) struct Origins<'a> {
    /// The table of each base particle (`bodies[2]`, `generate[0]`), by base particle.
    pub particles: &'a [FieldPath],
    /// Whether the first four walls are the biaxial box's (then the scene's `walls` follow).
    pub biaxial_box: bool,
}

impl Origins<'_> {
    /// The table of body `body` of `world`.
    fn of_body(&self, world: &World, body: usize) -> FieldPath {
        let base = world.bodies()[body].base as usize;
        self.particles.get(base).cloned().unwrap_or_default()
    }

    /// The table of the world's wall `wall` (the box's walls are `biaxial`'s).
    fn of_wall(&self, wall: usize) -> FieldPath {
        let box_walls = if self.biaxial_box { 4 } else { 0 };
        if wall < box_walls {
            FieldPath::key("biaxial")
        } else {
            FieldPath::key("walls").index(wall - box_walls)
        }
    }
}

/// Where body `body` of `world` is, as a problem says it (`at [0.0500, 0.1000] m`).
fn position_of(world: &World, body: usize) -> String {
    let at = world.bodies()[body].position;
    format!("at [{:.4}, {:.4}] m", at.x, at.y)
}

/// Body `body` of `world` starting `depth` deep in its wall `wall`, as a problem or a note
/// says it.
fn into_wall(world: &World, origins: &Origins<'_>, body: usize, wall: usize, depth: f64) -> String {
    format!(
        "body {body} ({}) starts {depth:.3e} m into the wall \"{}\" (of {})",
        position_of(world, body),
        world.walls()[wall].name,
        origins.of_wall(wall)
    )
}

/// Body `i` of `world` starting `depth` deep in body `j`, as a problem or a note says it.
fn into_body(world: &World, origins: &Origins<'_>, (i, j): (usize, usize), depth: f64) -> String {
    format!(
        "body {i} ({}) starts overlapping body {j} of {} ({}) by {depth:.3e} m",
        position_of(world, i),
        origins.of_body(world, j),
        position_of(world, j)
    )
}

/// What the first step of `world`, taken on a copy, says of where its bodies start: the first
/// body that starts too deep in a wall or in another body, as a problem of the scene (its place
/// and words); otherwise a note of the contacts the bodies start in, if they start in any.
pub(super) fn first_step(
    world: &World,
    origins: &Origins<'_>,
) -> Result<Option<(FieldPath, String)>, (FieldPath, String)> {
    let mut trial = world.clone();
    match trial.step() {
        Ok(()) => Ok(in_contact_at_the_start(world, &trial, origins)),
        Err(error) => too_deep(world, origins, error).map_or(Ok(None), Err),
    }
}

/// The problem of a first step that failed with `error`, if a body started too deep or too
/// fast.
fn too_deep(world: &World, origins: &Origins<'_>, error: StepError) -> Option<(FieldPath, String)> {
    match error {
        StepError::WallOverlap {
            body,
            wall_index,
            depth,
            radius,
            ..
        } => Some((
            origins.of_body(world, body),
            format!(
                "{}, more than half its radius {radius:.3e} m, which stops the first step: place \
                 the bodies clear of the walls",
                into_wall(world, origins, body, wall_index, depth)
            ),
        )),
        StepError::ExcessiveOverlap {
            body_i,
            body_j,
            depth,
            radius,
            ..
        } => Some((
            origins.of_body(world, body_i),
            format!(
                "{}, more than half the smaller radius {radius:.3e} m, which stops the first \
                 step: place the bodies apart",
                into_body(world, origins, (body_i, body_j), depth)
            ),
        )),
        StepError::RunawayMotion {
            body,
            travel,
            radius,
            time_step,
            ..
        } => {
            let start = &world.bodies()[body];
            Some((
                origins.of_body(world, body),
                format!(
                    "body {body} ({}) would move {travel:.3e} m in the first step, {:.1e} times \
                     its radius {radius:.3e} m, which stops it: its starting velocity {} m/s and \
                     spin {} rad/s are far too fast for dt = {:.4e} s",
                    position_of(world, body),
                    travel / radius,
                    crate::shown::point(start.velocity),
                    crate::shown::number(start.angular_velocity),
                    time_step.dt
                ),
            ))
        }
        // Any other failure is the run's to diagnose, step by step.
        _ => None,
    }
}

/// The note of the contacts that `trial` (`world` after its first step) made at the start:
/// the first wall contact, else the first contact between bodies, and how many there are.
fn in_contact_at_the_start(
    world: &World,
    trial: &World,
    origins: &Origins<'_>,
) -> Option<(FieldPath, String)> {
    let radius = |body: u32| world.bodies()[body as usize].radius;
    let (path, start) = if let Some(c) = trial.wall_contacts().first() {
        let (body, wall) = (c.i as usize, c.j as usize);
        let share = 100.0 * c.depth / radius(c.i);
        let into = into_wall(world, origins, body, wall, c.depth);
        (
            origins.of_body(world, body),
            format!("{into}, {share:.0}% of its radius"),
        )
    } else {
        let c = trial.contacts().first()?;
        let share = 100.0 * c.depth / radius(c.i).min(radius(c.j));
        let into = into_body(world, origins, (c.i as usize, c.j as usize), c.depth);
        let start = format!("{into}, {share:.0}% of the smaller radius");
        (origins.of_body(world, c.i as usize), start)
    };
    let all = trial.wall_contacts().len() + trial.contacts().len();
    let others = if all > 1 {
        format!(" ({} in all)", crate::shown::count(all, "contact"))
    } else {
        String::new()
    };
    Some((
        path,
        format!(
            "{start}{others}: a contact at the start pushes its bodies apart at once; place them \
             clear if that is not meant"
        ),
    ))
}

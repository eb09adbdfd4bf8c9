//! Whether a built scene can take its first step: a body that starts deeper in a wall or in
//! another body than a step allows (more than half its radius, which stops the step as if the
//! contact were far too soft) is a problem of the scene, located at the body's table, with the
//! wall or the other body named.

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

/// The first body that starts too deep in a wall or in another body, as a problem of the
/// scene (its place and words), found by taking the first step on a copy of `world`.
pub(super) fn too_deep_at_the_start(
    world: &World,
    origins: &Origins<'_>,
) -> Option<(FieldPath, String)> {
    let mut trial = world.clone();
    match trial.step() {
        Err(StepError::WallOverlap {
            body,
            wall,
            wall_index,
            depth,
            radius,
            ..
        }) => Some((
            origins.of_body(world, body),
            format!(
                "body {body} ({}) starts {depth:.3e} m into the wall \"{wall}\" (of {}), more than \
                 half its radius {radius:.3e} m, which stops the first step: place the bodies \
                 clear of the walls",
                position_of(world, body),
                origins.of_wall(wall_index)
            ),
        )),
        Err(StepError::ExcessiveOverlap {
            body_i,
            body_j,
            depth,
            radius,
            ..
        }) => Some((
            origins.of_body(world, body_i),
            format!(
                "body {body_i} ({}) starts overlapping body {body_j} of {} ({}) by {depth:.3e} m, more \
                 than half the smaller radius {radius:.3e} m, which stops the first step: place \
                 the bodies apart",
                position_of(world, body_i),
                origins.of_body(world, body_j),
                position_of(world, body_j)
            ),
        )),
        // Any other failure is the run's to diagnose, step by step.
        _ => None,
    }
}

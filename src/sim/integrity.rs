//! What a world read from a file (a checkpoint, `export::checkpoint`) must hold before the
//! engine steps it: every index it keeps names a body, wall or bond that exists, every body is
//! a polygon with a positive, finite mass and inertia, the contacts are in the order the
//! narrow phase merges them in, the parameters have the signs a scene file is held to
//! (`scene::build`: positive stiffnesses, thickness and time step, friction and damping zero
//! or more) and every wall's normal is a unit vector. A world the engine built always holds
//! these; a damaged or hand-edited file may not, and would otherwise panic in the middle of a
//! step. (Sizes are the engine's to judge: a time step above the limit or a body flying away
//! stops the run with its own diagnosis.)

use super::{Contact, World};

/// Whether `world` holds together; the first fault found, naming the item, if not.
pub fn check(world: &World) -> Result<(), String> {
    parameters(world)?;
    let bodies = world.bodies().len();
    let walls = world.walls().len();
    let body = |what: &str, index: usize| {
        if index < bodies {
            Ok(())
        } else {
            Err(format!(
                "{what} names body {index}, but the world has {bodies} bodies"
            ))
        }
    };
    for (k, b) in world.bodies().iter().enumerate() {
        let vertices = b.local_vertices.len();
        if vertices < 3 {
            let noun = if vertices == 1 { "vertex" } else { "vertices" };
            return Err(format!(
                "body {k} has {vertices} {noun}; a polygon has at least 3"
            ));
        }
        for (name, value) in [
            ("mass", b.mass),
            ("inertia", b.inertia),
            ("radius", b.radius),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "body {k} has the {name} {value}; it must be positive"
                ));
            }
        }
        // Base particles are numbered as the bodies they were cut into are, from 0.
        if b.base as usize >= bodies {
            return Err(format!(
                "body {k}'s base particle is {}, but the world has {bodies} bodies",
                b.base
            ));
        }
    }
    for (k, bond) in world.bonds().iter().enumerate() {
        let what = format!("bond {k}");
        body(&what, bond.i as usize)?;
        body(&what, bond.j as usize)?;
        if bond.i == bond.j {
            return Err(format!("{what} joins body {} to itself", bond.i));
        }
    }
    pairs_in_order("contact", world.contacts(), |c| {
        body("a contact", c.i as usize)?;
        body("a contact", c.j as usize)
    })?;
    pairs_in_order("wall contact", world.wall_contacts(), |c| {
        body("a wall contact", c.i as usize)?;
        if (c.j as usize) < walls {
            Ok(())
        } else {
            Err(format!(
                "a wall contact names wall {}, but the world has {walls} walls",
                c.j
            ))
        }
    })?;
    let bonds = world.bonds().len();
    if let Some((k, event)) = world
        .breaks()
        .iter()
        .enumerate()
        .find(|(_, event)| event.bond >= bonds)
    {
        return Err(format!(
            "failure {k} names bond {}, but the world has {bonds} bonds",
            event.bond
        ));
    }
    Ok(())
}

/// Whether the world's parameters and walls have the signs a scene file is held to.
fn parameters(world: &World) -> Result<(), String> {
    let params = world.params();
    let law = &params.contact;
    let positive = [
        ("thickness", params.thickness),
        ("time step dt", params.dt),
        ("normal stiffness k_n", law.normal_stiffness),
        ("tangential stiffness k_t", law.tangential_stiffness),
    ];
    let non_negative = [
        ("friction coefficient μ", law.friction),
        ("translational damping", params.damping.translational),
        ("rotational damping", params.damping.rotational),
    ];
    for (name, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(format!("the {name} is {value}; it must be positive"));
        }
    }
    for (name, value) in non_negative {
        if !(value.is_finite() && value >= 0.0) {
            return Err(format!(
                "the {name} is {value}; it must be zero or positive"
            ));
        }
    }
    for (k, wall) in world.walls().iter().enumerate() {
        if (wall.normal.length() - 1.0).abs() > 1e-9 {
            return Err(format!(
                "wall {k} ({}) has the normal {}; it must be a unit vector",
                wall.name, wall.normal
            ));
        }
        if !(wall.friction.is_finite() && wall.friction >= 0.0) {
            return Err(format!(
                "wall {k} ({}) has the friction coefficient {}; it must be zero or positive",
                wall.name, wall.friction
            ));
        }
    }
    Ok(())
}

/// Checks each of `contacts` (called `what`) with `check`, and that their pairs increase
/// strictly, as the narrow phase and the wall contacts make them.
fn pairs_in_order(
    what: &str,
    contacts: &[Contact],
    check: impl Fn(&Contact) -> Result<(), String>,
) -> Result<(), String> {
    for (k, contact) in contacts.iter().enumerate() {
        check(contact).map_err(|e| format!("{what} {k}: {e}"))?;
        if k > 0 && contacts[k - 1].key() >= contact.key() {
            return Err(format!(
                "{what} {k} (bodies {}, {}) is out of order: the {what}s are kept sorted by pair",
                contact.i, contact.j
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;
    use crate::simulation::Simulation;

    /// paper-b-small after 2000 steps: bodies, bonds, walls and contacts of both kinds.
    fn world() -> World {
        let mut simulation = Simulation::new(&scene::load("paper-b-small").unwrap());
        for _ in 0..2000 {
            simulation.advance().unwrap();
        }
        let world = &simulation.world;
        assert!(world.contacts().len() > 1 && !world.wall_contacts().is_empty());
        simulation.world
    }

    #[test]
    fn a_world_the_engine_made_holds_together() {
        assert_eq!(check(&world()), Ok(()));
    }

    /// An edit of a world's saved form.
    type Edit = fn(&mut serde_json::Value);

    #[test]
    fn an_index_past_the_end_or_a_degenerate_body_is_named() {
        let cases: [(&str, Edit); 11] = [
            ("bond 0 names body 9999, but the world has", |w| {
                w["bonds"][0]["i"] = 9999.into();
            }),
            ("bond 0 joins body", |w| {
                w["bonds"][0]["j"] = w["bonds"][0]["i"].clone()
            }),
            ("contact 0: a contact names body 9999", |w| {
                w["contacts"][0]["j"] = 9999.into();
            }),
            ("wall contact 0: a wall contact names wall 7", |w| {
                w["wall_contacts"][0]["j"] = 7.into();
            }),
            ("contact 1 (bodies", |w| {
                w["contacts"].as_array_mut().unwrap().swap(0, 1);
            }),
            ("body 0 has 2 vertices", |w| {
                w["bodies"][0]["local_vertices"]
                    .as_array_mut()
                    .unwrap()
                    .truncate(2);
            }),
            ("body 1 has the mass 0", |w| {
                w["bodies"][1]["mass"] = 0.0.into()
            }),
            ("body 2's base particle is 4000", |w| {
                w["bodies"][2]["base"] = 4000.into()
            }),
            ("the normal stiffness k_n is -1", |w| {
                w["params"]["contact"]["normal_stiffness"] = (-1.0).into()
            }),
            ("the rotational damping is -2", |w| {
                w["params"]["damping"]["rotational"] = (-2.0).into()
            }),
            ("wall 0 (bottom) has the normal [0, 0]", |w| {
                w["walls"][0]["normal"] = serde_json::json!([0.0, 0.0]);
            }),
        ];
        // Each fault is made in the saved form of one world, as a damaged or hand-edited
        // checkpoint would hold it.
        let saved = serde_json::to_value(world()).unwrap();
        for (words, edit) in cases {
            let mut value = saved.clone();
            edit(&mut value);
            let damaged: World = serde_json::from_value(value).unwrap();
            let fault = check(&damaged).expect_err(words);
            assert!(fault.contains(words), "{fault:?} does not say {words:?}");
        }
    }
}

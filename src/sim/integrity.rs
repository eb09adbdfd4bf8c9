//! What a world read from a file (a checkpoint, `export::checkpoint`) must hold before the
//! engine steps it: every index it keeps names a body, wall or bond that exists, every body is
//! a counter-clockwise polygon of at most [`MAX_POLYGON_VERTICES`] vertices within its radius
//! with a positive, finite mass and inertia, the contacts are in the order the narrow phase merges
//! them in, the parameters and every bond's springs and strengths have the signs a scene file
//! is held to (`scene::build`: positive stiffnesses, strengths, thickness and time step, a
//! compressive strength above the tensile one, a glue patch of 0 < λ ≤ 1, friction and damping
//! zero or more), every wall's span names walls that exist and its control is one a scene could
//! give it, and every wall's and bond's normal is a unit vector. A world the engine built
//! always holds these; a damaged or hand-edited file may not, and would otherwise panic in the
//! middle of a step. (Sizes are the engine's to judge: a time step above the limit or a body
//! flying away stops the run with its own diagnosis.)

use glam::DVec2;

use super::geometry::{MAX_POLYGON_VERTICES, area_properties};
use super::{Bond, BondModel, Contact, Wall, WallControl, WallSpan, World};
use crate::shown;
use Sign::{NonNegative, Positive};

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
        let owner = format!("body {k}'s");
        require(
            &owner,
            &[
                ("mass", b.mass, Positive),
                ("inertia", b.inertia, Positive),
                ("radius", b.radius, Positive),
                ("area", b.area, Positive),
            ],
        )?;
        polygon(&owner, &b.local_vertices, b.radius)?;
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
        bond_springs_and_strengths(&format!("{what}'s"), bond)?;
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

/// The sign a value read from a file must have.
#[derive(Clone, Copy)]
enum Sign {
    /// Finite and above zero.
    Positive,
    /// Finite and zero or above.
    NonNegative,
}

/// Whether each `(name, value, sign)` of `owner` (`"the"`, `"bond 3's"`) has its sign; the
/// first that does not, named, if one does not.
fn require(owner: &str, values: &[(&str, f64, Sign)]) -> Result<(), String> {
    for &(name, value, sign) in values {
        let (holds, rule) = match sign {
            Positive => (value > 0.0, "positive"),
            NonNegative => (value >= 0.0, "zero or positive"),
        };
        if !(holds && value.is_finite()) {
            return Err(format!(
                "{owner} {name} is {}; it must be {rule}",
                shown::number(value)
            ));
        }
    }
    Ok(())
}

/// Whether `normal` (`owner`'s `name`) is a unit vector.
fn unit(owner: &str, name: &str, normal: DVec2) -> Result<(), String> {
    let off = (normal.length() - 1.0).abs();
    if off.is_nan() || off > 1e-9 {
        return Err(format!(
            "{owner} {name} is {}; it must be a unit vector",
            shown::point(normal)
        ));
    }
    Ok(())
}

/// Whether `vertices` (`owner`'s, about its centroid) make a polygon the engine can clip: 3 to
/// [`MAX_POLYGON_VERTICES`] vertices within the body's `radius` (which the broad phase bounds
/// it by: a vertex beyond it would touch unseen) running counter-clockwise around a positive
/// area.
fn polygon(owner: &str, vertices: &[DVec2], radius: f64) -> Result<(), String> {
    let n = vertices.len();
    if !(3..=MAX_POLYGON_VERTICES).contains(&n) {
        return Err(format!(
            "{owner} polygon has {n} vertices; it must have 3 to {MAX_POLYGON_VERTICES}"
        ));
    }
    // The radius is the farthest vertex's distance, worked out from the same numbers.
    if let Some((k, v)) = vertices
        .iter()
        .enumerate()
        .find(|(_, v)| v.length().is_nan() || v.length() > radius)
    {
        return Err(format!(
            "{owner} vertex {k} at {} lies beyond its radius {} from its centroid",
            shown::point(*v),
            shown::number(radius)
        ));
    }
    let area = area_properties(vertices).area;
    if area.is_nan() || area <= 0.0 {
        return Err(format!(
            "{owner} polygon has the area {}; its vertices must run counter-clockwise \
             around a positive area",
            shown::number(area)
        ));
    }
    Ok(())
}

/// Whether `bond` (called `owner`) has the springs, strengths and geometry a scene's bonds
/// are built with.
fn bond_springs_and_strengths(owner: &str, bond: &Bond) -> Result<(), String> {
    let (stiffness, strength) = (&bond.stiffness, &bond.strength);
    require(
        owner,
        &[
            ("normal spring", stiffness.normal, Positive),
            ("shear spring", stiffness.shear, Positive),
            ("rotational spring", stiffness.rotational, NonNegative),
            ("tensile strength σ_t", strength.tensile, Positive),
            ("compressive strength σ_c", strength.compressive, Positive),
            ("cohesion c", strength.cohesion, Positive),
            ("friction μ_b", strength.friction, NonNegative),
            ("edge length L_b", bond.length, Positive),
        ],
    )?;
    if strength.compressive <= strength.tensile {
        return Err(format!(
            "{owner} compressive strength σ_c is {}; it must exceed its tensile strength σ_t = {}",
            shown::number(strength.compressive),
            shown::number(strength.tensile)
        ));
    }
    unit(owner, "normal", bond.normal_i)?;
    let finite = [bond.anchor_i, bond.anchor_j].iter().all(|a| a.is_finite())
        && bond.reference_angle.is_finite();
    if !finite {
        return Err(format!(
            "{owner} anchor points and reference angle must be finite numbers"
        ));
    }
    if let BondModel::Parallel(parallel) = &bond.model {
        require(
            owner,
            &[
                ("patch fraction λ", parallel.patch_fraction, Positive),
                ("contact part's friction μ", parallel.friction, NonNegative),
                (
                    "contact part's end spring",
                    parallel.end_stiffness,
                    Positive,
                ),
            ],
        )?;
        if parallel.patch_fraction > 1.0 {
            return Err(format!(
                "{owner} patch fraction λ is {}; it must lie in (0, 1]",
                shown::number(parallel.patch_fraction)
            ));
        }
        if !parallel.slip.is_finite() {
            return Err(format!(
                "{owner} contact part's slip is {}",
                shown::number(parallel.slip)
            ));
        }
    }
    Ok(())
}

/// Whether the world's parameters and walls have the signs a scene file is held to.
fn parameters(world: &World) -> Result<(), String> {
    let params = world.params();
    let law = &params.contact;
    require(
        "the",
        &[
            ("thickness", params.thickness, Positive),
            ("time step dt", params.dt, Positive),
            ("normal stiffness k_n", law.normal_stiffness, Positive),
            (
                "tangential stiffness k_t",
                law.tangential_stiffness,
                Positive,
            ),
            ("friction coefficient μ", law.friction, NonNegative),
            (
                "translational damping",
                params.damping.translational,
                NonNegative,
            ),
            ("rotational damping", params.damping.rotational, NonNegative),
        ],
    )?;
    for (k, wall) in world.walls().iter().enumerate() {
        let owner = format!("wall {k} ({})'s", wall.name);
        unit(&owner, "normal", wall.normal)?;
        require(
            &owner,
            &[("friction coefficient", wall.friction, NonNegative)],
        )?;
        wall_motion(&owner, wall, world.walls().len())?;
    }
    Ok(())
}

/// Whether `wall` (called `owner`, one of `walls` walls) is where a wall can be, spans what
/// exists and is moved by a control a scene could give it: a finite velocity, or a servo of
/// finite target with a positive gain and speed limit.
fn wall_motion(owner: &str, wall: &Wall, walls: usize) -> Result<(), String> {
    let finite = [wall.point, wall.velocity, wall.force]
        .iter()
        .all(|v| v.is_finite())
        && wall.displacement.is_finite();
    if !finite {
        return Err(format!(
            "{owner} point, velocity, force and displacement must be finite numbers"
        ));
    }
    match wall.span {
        WallSpan::Fixed(length) => require(owner, &[("loaded length", length, NonNegative)])?,
        WallSpan::BetweenWalls(a, b) => {
            if let Some(&missing) = [a, b].iter().find(|&&w| w >= walls) {
                return Err(format!(
                    "{owner} span names wall {missing}, but the world has {walls} walls"
                ));
            }
        }
    }
    match wall.control {
        WallControl::Fixed => Ok(()),
        WallControl::Velocity(velocity) if velocity.is_finite() => Ok(()),
        WallControl::Velocity(velocity) => Err(format!(
            "{owner} control velocity is {}; it must be finite",
            shown::point(velocity)
        )),
        WallControl::Servo {
            target_stress,
            gain,
            max_speed,
        } => {
            if !target_stress.is_finite() {
                return Err(format!(
                    "{owner} servo's target stress is {}; it must be finite",
                    shown::number(target_stress)
                ));
            }
            require(
                owner,
                &[
                    ("servo gain", gain, Positive),
                    ("servo speed limit", max_speed, Positive),
                ],
            )
        }
    }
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

    /// Each fault a damaged checkpoint can hold that would otherwise panic a step (an index
    /// past the end, a polygon of more vertices than the clipping holds, a bond whose tensile
    /// strength is not below its compressive one, a wall spanning a wall that does not exist, a
    /// servo of negative speed limit) or make nonsense of it (a clockwise body, a glue patch
    /// wider than its edge) is refused with the item and the value named, an extreme value in
    /// exponent form (`-1e300`, not three hundred digits).
    #[test]
    fn an_index_past_the_end_a_degenerate_body_or_an_impossible_bond_is_named() {
        let cases: [(&str, Edit); 21] = [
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
            ("body 0's polygon has 2 vertices", |w| {
                w["bodies"][0]["local_vertices"]
                    .as_array_mut()
                    .unwrap()
                    .truncate(2);
            }),
            (
                "body 0's polygon has 40 vertices; it must have 3 to 32",
                |w| {
                    let many: Vec<_> = (0..40)
                        .map(|k| {
                            let angle = f64::from(k) * std::f64::consts::TAU / 40.0;
                            serde_json::json!([0.01 * angle.cos(), 0.01 * angle.sin()])
                        })
                        .collect();
                    w["bodies"][0]["local_vertices"] = many.into();
                },
            ),
            (
                "body 2's vertex 1 at [0, -1e300] lies beyond its radius",
                |w| {
                    w["bodies"][2]["local_vertices"][1] = serde_json::json!([0.0, -1e300]);
                },
            ),
            ("body 3's polygon has the area -", |w| {
                w["bodies"][3]["local_vertices"]
                    .as_array_mut()
                    .unwrap()
                    .reverse();
            }),
            (
                "bond 1's tensile strength σ_t is -1000; it must be positive",
                |w| {
                    w["bonds"][1]["strength"]["tensile"] = (-1000.0).into();
                },
            ),
            (
                "bond 2's compressive strength σ_c is 1; it must exceed",
                |w| {
                    w["bonds"][2]["strength"]["compressive"] = 1.0.into();
                },
            ),
            (
                "bond 0's patch fraction λ is 2; it must lie in (0, 1]",
                |w| {
                    w["bonds"][0]["model"]["Parallel"]["patch_fraction"] = 2.0.into();
                },
            ),
            ("bond 0's shear spring is 0; it must be positive", |w| {
                w["bonds"][0]["stiffness"]["shear"] = 0.0.into();
            }),
            ("bond 3's normal is [1, 1]; it must be a unit vector", |w| {
                w["bonds"][3]["normal_i"] = serde_json::json!([1.0, 1.0]);
            }),
            (
                "wall 0 (bottom)'s span names wall 99, but the world has 4 walls",
                |w| {
                    w["walls"][0]["span"] = serde_json::json!({"BetweenWalls": [99, 3]});
                },
            ),
            (
                "wall 1 (top)'s servo speed limit is -1; it must be positive",
                |w| {
                    w["walls"][1]["control"] = serde_json::json!(
                        {"Servo": {"target_stress": 1e6, "gain": 1e-6, "max_speed": -1.0}}
                    );
                },
            ),
            ("body 1's mass is 0; it must be positive", |w| {
                w["bodies"][1]["mass"] = 0.0.into()
            }),
            ("body 2's base particle is 4000", |w| {
                w["bodies"][2]["base"] = 4000.into()
            }),
            (
                "the normal stiffness k_n is -1e300; it must be positive",
                |w| w["params"]["contact"]["normal_stiffness"] = (-1e300).into(),
            ),
            ("the rotational damping is -2", |w| {
                w["params"]["damping"]["rotational"] = (-2.0).into()
            }),
            ("wall 0 (bottom)'s normal is [0, 0]", |w| {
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

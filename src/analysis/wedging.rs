//! Wedging at a bond's cut ends: whether a neighbour presses on one of the two bonded pieces
//! next to an end of their common edge, where a corner would pry the cut open. `mode-study`
//! asks it of every bond as it fails, to test wedging as the cause of tension failures.

use crate::sim::World;

/// How near a cut end a neighbour's contact must be to count as wedging it, as a share of the
/// bond's edge length.
pub const WEDGE_REACH: f64 = 0.15;

/// Whether bond `index` of `world` is wedged: a contact of one of its two pieces with another
/// body (a neighbour's corner or face; bonded pieces make no contacts) lies within
/// [`WEDGE_REACH`] of the edge's length from one of the common edge's two ends.
pub fn wedged(world: &World, index: usize) -> bool {
    let bond = &world.bonds()[index];
    let ends = world.bond_edge(index, 1.0);
    let reach = WEDGE_REACH * bond.length;
    world.contacts().iter().any(|c| {
        let touches = [c.i, c.j].iter().any(|&b| b == bond.i || b == bond.j);
        touches && (c.point.distance(ends.0) <= reach || c.point.distance(ends.1) <= reach)
    })
}

//! What a run records at each output step: the table of history columns of its protocol
//! ([`columns`]) and one row of it measured now ([`measure`]). Also the world's own quantities
//! ([`WorldSample`]), the columns that every table may share, and the table of a scene without
//! a protocol ([`world_columns`]).

use glam::DVec2;

use super::biaxial::{self, BiaxialSample};
use super::column::{Column, ColumnInfo, infos, row_of};
use super::stress::{ContactRecord, contact_records};
use crate::protocol::Protocol;
use crate::sim::{BreakMode, World};

/// Name of the step column.
pub const STEP: &str = "step";
/// Name of the simulated-time column.
pub const TIME: &str = "time";
/// Name of the kinetic-energy column.
pub const KINETIC_ENERGY: &str = "kinetic_energy";
/// Name of the body–body contact count column.
pub const CONTACTS: &str = "contacts";
/// Name of the body–wall contact count column.
pub const WALL_CONTACTS: &str = "wall_contacts";
/// Name of the time-step column.
pub const DT: &str = "dt";
/// Name of the bond count column.
pub const BONDS_TOTAL: &str = "bonds_total";
/// Name of the intact-bond count column.
pub const BONDS_INTACT: &str = "bonds_intact";
/// Name of the particle (cluster) count column.
pub const PARTICLES: &str = "particles";
/// The quantity of each wall's normal-stress column, `wall_<name>_stress`.
pub const WALL_STRESS: &str = "stress";

/// The name of the column of bonds broken in `mode`: `broken_tension`, `broken_compression`,
/// `broken_shear`.
pub fn broken_name(mode: BreakMode) -> String {
    format!("broken_{}", mode.name())
}

/// The name of the column of `quantity` of the wall named `wall`: `wall_<wall>_<quantity>`.
pub fn wall_column_name(wall: &str, quantity: &str) -> String {
    format!("wall_{wall}_{quantity}")
}

/// The history columns of a run driven by `protocol`: its table (the world's own for
/// [`Protocol::Free`]).
pub fn columns(protocol: &Protocol, world: &World) -> Vec<ColumnInfo> {
    match protocol {
        Protocol::Free => infos(&world_columns(world)),
        Protocol::Biaxial(_) => infos(&biaxial::columns()),
    }
}

/// The row of [`columns`] measured on `world` now, and the contact records it was measured
/// from (for a contacts dump).
pub fn measure(protocol: &Protocol, world: &World) -> (Vec<f64>, Vec<ContactRecord>) {
    match protocol {
        Protocol::Free => (
            row_of(&world_columns(world), &WorldSample::of(world)),
            contact_records(world),
        ),
        Protocol::Biaxial(test) => {
            let (sample, records) = BiaxialSample::measure(world, test);
            (row_of(&biaxial::columns(), &sample), records)
        }
    }
}

/// One wall's quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSample {
    /// Force the bodies put on the wall, N.
    pub force: DVec2,
    /// Its normal stress, Pa (compression positive, [`World::wall_stress`]).
    pub stress: f64,
    /// Its travel along its normal since the start, m.
    pub displacement: f64,
}

/// The world's own quantities at one step.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldSample {
    /// Steps taken.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Kinetic energy of the bodies, J.
    pub kinetic_energy: f64,
    /// Body–body contacts.
    pub contacts: usize,
    /// Body–wall contacts.
    pub wall_contacts: usize,
    /// Time step, s.
    pub dt: f64,
    /// Each wall's quantities, in the World's order.
    pub walls: Vec<WallSample>,
    /// Bonds, intact and broken.
    pub bonds: usize,
    /// Intact bonds.
    pub bonds_intact: usize,
    /// Broken bonds by mode, in the order of [`BreakMode::ALL`].
    pub broken: [usize; 3],
    /// Particles: clusters of bodies still joined by intact bonds.
    pub particles: usize,
}

impl WorldSample {
    /// The quantities of `world` now.
    pub fn of(world: &World) -> Self {
        let bonds = world.bonds();
        Self {
            step: world.step_count(),
            time: world.time(),
            kinetic_energy: world.kinetic_energy(),
            contacts: world.contacts().len(),
            wall_contacts: world.wall_contacts().len(),
            dt: world.params().dt,
            walls: (0..world.walls().len())
                .map(|index| {
                    let wall = &world.walls()[index];
                    WallSample {
                        force: wall.force,
                        stress: world.wall_stress(index),
                        displacement: wall.displacement,
                    }
                })
                .collect(),
            bonds: bonds.len(),
            bonds_intact: bonds.iter().filter(|b| b.is_intact()).count(),
            broken: BreakMode::ALL
                .map(|mode| bonds.iter().filter(|b| b.broken == Some(mode)).count()),
            particles: world.clusters().count(),
        }
    }

    /// Bonds broken in `mode`.
    pub fn broken_in(&self, mode: BreakMode) -> usize {
        BreakMode::ALL
            .iter()
            .position(|&m| m == mode)
            .map_or(0, |k| self.broken[k])
    }
}

/// A sample that holds the world's own quantities, so that its table can have the columns
/// below.
pub trait WithWorld {
    /// The world's quantities.
    fn world(&self) -> &WorldSample;
}

impl WithWorld for WorldSample {
    fn world(&self) -> &WorldSample {
        self
    }
}

/// The step column.
pub fn step<S: WithWorld>() -> Column<S> {
    Column::new(STEP, "", "steps taken", |s| s.world().step as f64)
}

/// The simulated-time column.
pub fn time<S: WithWorld>() -> Column<S> {
    Column::new(TIME, "s", "simulated time", |s| s.world().time)
}

/// The kinetic-energy column.
pub fn kinetic_energy<S: WithWorld>() -> Column<S> {
    Column::new(KINETIC_ENERGY, "J", "kinetic energy of the bodies", |s| {
        s.world().kinetic_energy
    })
}

/// The time-step column.
pub fn dt<S: WithWorld>() -> Column<S> {
    Column::new(DT, "s", "the time step", |s| s.world().dt)
}

/// The bond count column.
pub fn bonds_total<S: WithWorld>() -> Column<S> {
    Column::new(BONDS_TOTAL, "", "bonds, intact and broken", |s| {
        s.world().bonds as f64
    })
}

/// The particle count column.
pub fn particles<S: WithWorld>() -> Column<S> {
    Column::new(
        PARTICLES,
        "",
        "particles: clusters of sub-particles still joined by intact bonds",
        |s| s.world().particles as f64,
    )
}

/// The columns of broken bonds, one per failure mode, in the order of [`BreakMode::ALL`].
pub fn broken<S: WithWorld>() -> [Column<S>; 3] {
    BreakMode::ALL.map(|mode| {
        Column::of_mode(
            mode,
            broken_name(mode),
            "",
            format!("bonds broken in {} so far", mode.name()),
            |s: &S, mode| s.world().broken_in(mode) as f64,
        )
    })
}

/// The history columns of a scene without a protocol: `step, time, kinetic_energy, contacts,
/// wall_contacts, dt`, each wall's force, stress and travel, and, with bonds, the bond and
/// particle counts.
pub fn world_columns(world: &World) -> Vec<Column<WorldSample>> {
    let mut columns: Vec<Column<WorldSample>> = vec![
        step(),
        time(),
        kinetic_energy(),
        Column::new(CONTACTS, "", "body–body contacts", |s| s.contacts as f64),
        Column::new(WALL_CONTACTS, "", "body–wall contacts", |s| {
            s.wall_contacts as f64
        }),
        dt(),
    ];
    for (index, wall) in world.walls().iter().enumerate() {
        let name = |quantity: &str| wall_column_name(&wall.name, quantity);
        let about = |what: &str| format!("{what} of wall {}", wall.name);
        let of_wall: [Column<WorldSample>; 4] = [
            Column::of_wall(
                index,
                name("force_x"),
                "N",
                about("x force of the grains on the wall"),
                |s, k| s.walls[k].force.x,
            ),
            Column::of_wall(
                index,
                name("force_y"),
                "N",
                about("y force of the grains on the wall"),
                |s, k| s.walls[k].force.y,
            ),
            Column::of_wall(
                index,
                name(WALL_STRESS),
                "Pa",
                about("normal stress (compression positive)"),
                |s, k| s.walls[k].stress,
            ),
            Column::of_wall(
                index,
                name("displacement"),
                "m",
                about("travel along the normal"),
                |s, k| s.walls[k].displacement,
            ),
        ];
        columns.extend(of_wall);
    }
    if !world.bonds().is_empty() {
        columns.push(bonds_total());
        columns.push(Column::new(BONDS_INTACT, "", "intact bonds", |s| {
            s.bonds_intact as f64
        }));
        columns.extend(broken());
        columns.push(particles());
    }
    columns
}

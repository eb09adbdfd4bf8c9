//! ParaView files: VTK XML PolyData (`.vtp`, ASCII) of a world and a `.pvd` collection over
//! time.
//!
//! - [`write_particles`]: one polygon cell per sub-particle (points at z = 0), with the cell
//!   data `body`, `base_particle`, `cluster` (the particle: bodies still joined by intact
//!   bonds), `intact_bonds`, `broken_bonds`, `bond_state` (see [`BondState`]),
//!   `max_utilisation` (the largest stress/strength ratio of its intact bonds, 0 without
//!   any) and `velocity` (m/s, 3 components);
//! - [`write_links`]: one line cell per intact bond (centroid to centroid), contact between
//!   bodies (centroid to centroid) and wall contact (centroid to contact point), with `kind`
//!   (see [`LinkKind`]), `normal_force` (N; compression positive for contacts, tension
//!   positive for bonds, as the engine reports them), `tangential_force` (N) and
//!   `utilisation` (bonds; 0 for contacts);
//! - [`write_collection`]: the `.pvd` listing each step's files with its time, in order.
//!
//! [`VtkSeries`] writes both files of a step into a folder and keeps the `.pvd` up to date.

use std::fmt::Display;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use glam::DVec2;

use super::to_file;
use crate::sim::World;

/// The bond state of a sub-particle, the `bond_state` cell value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BondState {
    /// 0: it has no bonds (a rigid particle, or a scene without breakage).
    Unbonded = 0,
    /// 1: all its bonds are intact.
    Intact = 1,
    /// 2: some of its bonds are broken.
    Cracked = 2,
    /// 3: all its bonds are broken (a free fragment).
    Detached = 3,
}

impl BondState {
    /// The state of a body with `intact` intact and `broken` broken bonds.
    pub fn of(intact: usize, broken: usize) -> Self {
        match (intact, broken) {
            (0, 0) => Self::Unbonded,
            (_, 0) => Self::Intact,
            (0, _) => Self::Detached,
            _ => Self::Cracked,
        }
    }
}

/// What a line of the links file stands for, the `kind` cell value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkKind {
    /// 0: an intact bond.
    Bond = 0,
    /// 1: a contact between two bodies.
    Contact = 1,
    /// 2: a contact between a body and a wall.
    WallContact = 2,
}

/// A `<DataArray>` of cell values: its name, VTK type, components and values.
struct CellArray {
    name: &'static str,
    vtk_type: &'static str,
    components: usize,
    values: Vec<String>,
}

impl CellArray {
    /// An array of one component.
    fn scalars<T: Display>(
        name: &'static str,
        vtk_type: &'static str,
        values: impl IntoIterator<Item = T>,
    ) -> Self {
        Self {
            name,
            vtk_type,
            components: 1,
            values: values.into_iter().map(|v| v.to_string()).collect(),
        }
    }
}

/// The per-body bond counts and largest utilisation of the intact bonds.
struct BodyBonds {
    intact: Vec<usize>,
    broken: Vec<usize>,
    max_utilisation: Vec<f64>,
}

/// Counts each body's intact and broken bonds and its intact bonds' largest utilisation.
fn body_bonds(world: &World) -> BodyBonds {
    let n = world.bodies().len();
    let mut bonds = BodyBonds {
        intact: vec![0; n],
        broken: vec![0; n],
        max_utilisation: vec![0.0; n],
    };
    for (k, bond) in world.bonds().iter().enumerate() {
        let ends = [bond.i as usize, bond.j as usize];
        if bond.is_intact() {
            let (_, u) = bond.utilisation(&world.bond_stresses(k)).governing();
            for b in ends {
                bonds.intact[b] += 1;
                bonds.max_utilisation[b] = bonds.max_utilisation[b].max(u);
            }
        } else {
            for b in ends {
                bonds.broken[b] += 1;
            }
        }
    }
    bonds
}

/// The kind of cells of a PolyData file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cells {
    /// Polygons.
    Polys,
    /// Lines.
    Lines,
}

/// Writes a PolyData file: `points`, then the `cells` as runs of point indices ending at each
/// offset, then the cell data.
fn write_poly_data(
    w: &mut impl Write,
    points: &[DVec2],
    cells: Cells,
    offsets: &[usize],
    arrays: &[CellArray],
) -> io::Result<()> {
    let (count_attribute, element) = match cells {
        Cells::Lines => ("NumberOfLines", "Lines"),
        Cells::Polys => ("NumberOfPolys", "Polys"),
    };
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    )?;
    writeln!(w, "<PolyData>")?;
    writeln!(
        w,
        r#"<Piece NumberOfPoints="{}" {count_attribute}="{}">"#,
        points.len(),
        offsets.len()
    )?;
    writeln!(w, "<Points>")?;
    writeln!(
        w,
        r#"<DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">"#
    )?;
    for p in points {
        writeln!(w, "{} {} 0", p.x, p.y)?;
    }
    writeln!(w, "</DataArray>\n</Points>")?;
    writeln!(w, "<{element}>")?;
    writeln!(
        w,
        r#"<DataArray type="Int64" Name="connectivity" format="ascii">"#
    )?;
    let total = offsets.last().copied().unwrap_or(0);
    for k in 0..total {
        write!(w, "{k} ")?;
    }
    writeln!(w, "\n</DataArray>")?;
    writeln!(
        w,
        r#"<DataArray type="Int64" Name="offsets" format="ascii">"#
    )?;
    for offset in offsets {
        write!(w, "{offset} ")?;
    }
    writeln!(w, "\n</DataArray>")?;
    writeln!(w, "</{element}>")?;
    writeln!(w, "<CellData>")?;
    for array in arrays {
        writeln!(
            w,
            r#"<DataArray type="{}" Name="{}" NumberOfComponents="{}" format="ascii">"#,
            array.vtk_type, array.name, array.components
        )?;
        for value in &array.values {
            write!(w, "{value} ")?;
        }
        writeln!(w, "\n</DataArray>")?;
    }
    writeln!(w, "</CellData>")?;
    writeln!(w, "</Piece>\n</PolyData>\n</VTKFile>")
}

/// Writes the sub-particles of `world` as polygon cells with their cell data (module docs).
pub fn write_particles(w: &mut impl Write, world: &World) -> io::Result<()> {
    let clusters = world.clusters();
    let bonds = body_bonds(world);
    let mut points = Vec::new();
    let mut offsets = Vec::with_capacity(world.bodies().len());
    for body in world.bodies() {
        body.world_vertices_into(&mut points);
        offsets.push(points.len());
    }
    let bodies = world.bodies();
    let n = bodies.len();
    let arrays = [
        CellArray::scalars("body", "Int64", 0..n),
        CellArray::scalars("base_particle", "Int64", bodies.iter().map(|b| b.base)),
        CellArray::scalars("cluster", "Int64", (0..n).map(|k| clusters.label(k))),
        CellArray::scalars("intact_bonds", "Int32", bonds.intact.iter()),
        CellArray::scalars("broken_bonds", "Int32", bonds.broken.iter()),
        CellArray::scalars(
            "bond_state",
            "Int32",
            (0..n).map(|k| BondState::of(bonds.intact[k], bonds.broken[k]) as i32),
        ),
        CellArray::scalars("max_utilisation", "Float64", bonds.max_utilisation.iter()),
        CellArray {
            name: "velocity",
            vtk_type: "Float64",
            components: 3,
            values: bodies
                .iter()
                .map(|b| format!("{} {} 0", b.velocity.x, b.velocity.y))
                .collect(),
        },
    ];
    write_poly_data(w, &points, Cells::Polys, &offsets, &arrays)
}

/// Writes the intact bonds, contacts and wall contacts of `world` as line cells with their
/// forces (module docs).
pub fn write_links(w: &mut impl Write, world: &World) -> io::Result<()> {
    let bodies = world.bodies();
    let centroid = |k: u32| bodies[k as usize].position;
    let mut points = Vec::new();
    let mut kinds = Vec::new();
    let mut normal = Vec::new();
    let mut tangential = Vec::new();
    let mut utilisation = Vec::new();
    for (k, bond) in world.bonds().iter().enumerate() {
        if !bond.is_intact() {
            continue;
        }
        let load = world.bond_load(k);
        let (_, u) = bond.utilisation(&world.bond_stresses(k)).governing();
        points.extend([centroid(bond.i), centroid(bond.j)]);
        kinds.push(LinkKind::Bond as i32);
        normal.push(load.normal_force);
        tangential.push(load.shear_force);
        utilisation.push(u);
    }
    let contacts = world
        .contacts()
        .iter()
        .map(|c| (c, centroid(c.j), LinkKind::Contact))
        .chain(
            world
                .wall_contacts()
                .iter()
                .map(|c| (c, c.point, LinkKind::WallContact)),
        );
    for (contact, end, kind) in contacts {
        points.extend([centroid(contact.i), end]);
        kinds.push(kind as i32);
        normal.push(contact.normal_force);
        tangential.push(contact.tangential_force);
        utilisation.push(0.0);
    }
    let offsets: Vec<usize> = (1..=kinds.len()).map(|k| 2 * k).collect();
    let arrays = [
        CellArray::scalars("kind", "Int32", kinds),
        CellArray::scalars("normal_force", "Float64", normal),
        CellArray::scalars("tangential_force", "Float64", tangential),
        CellArray::scalars("utilisation", "Float64", utilisation),
    ];
    write_poly_data(w, &points, Cells::Lines, &offsets, &arrays)
}

/// One data set of a `.pvd` collection: its time, its part (0 particles, 1 links) and its
/// file, relative to the `.pvd`.
#[derive(Clone, Debug, PartialEq)]
pub struct DataSet {
    /// Simulated time, s.
    pub time: f64,
    /// The part number.
    pub part: u32,
    /// The file name, relative to the collection.
    pub file: String,
}

/// Writes a `.pvd` collection of `data_sets`, in the order given.
pub fn write_collection(w: &mut impl Write, data_sets: &[DataSet]) -> io::Result<()> {
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(w, "<Collection>")?;
    for data_set in data_sets {
        writeln!(
            w,
            r#"<DataSet timestep="{}" group="" part="{}" file="{}"/>"#,
            data_set.time,
            data_set.part,
            super::svg_doc::escape(&data_set.file)
        )?;
    }
    writeln!(w, "</Collection>\n</VTKFile>")
}

/// The data sets a `.pvd` collection written by [`write_collection`] lists, in order (a line
/// that does not read as one is left out).
fn read_collection(text: &str) -> Vec<DataSet> {
    let attribute = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
        let length = line[start..].find('"')?;
        Some(line[start..start + length].to_owned())
    };
    text.lines()
        .filter(|line| line.starts_with("<DataSet "))
        .filter_map(|line| {
            Some(DataSet {
                time: attribute(line, "timestep")?.parse().ok()?,
                part: attribute(line, "part")?.parse().ok()?,
                file: attribute(line, "file")?,
            })
        })
        .collect()
}

/// The step of a series' file (`particles-<step>.vtp`, `links-<step>.vtp`).
fn step_of(file: &str) -> Option<u64> {
    super::step_in_name(file, "particles-", ".vtp")
        .or_else(|| super::step_in_name(file, "links-", ".vtp"))
}

/// A time series of VTK files in one folder: `particles-<step>.vtp` and `links-<step>.vtp`
/// for each step written, and `crumble.pvd` listing them all (rewritten after each step, so
/// that it is whole even if the run stops).
#[derive(Clone, Debug)]
pub struct VtkSeries {
    folder: PathBuf,
    data_sets: Vec<DataSet>,
}

impl VtkSeries {
    /// The name of the collection file.
    pub const COLLECTION: &'static str = "crumble.pvd";

    /// A series in `folder` (created if missing) that goes on from step `from_step`: the data
    /// sets its collection already lists of earlier steps are kept (a run resumed into its own
    /// folder), those of later steps dropped.
    pub fn new(folder: &Path, from_step: u64) -> Result<Self, String> {
        super::create_folder(folder)?;
        let listed = std::fs::read_to_string(folder.join(Self::COLLECTION))
            .map(|text| read_collection(&text))
            .unwrap_or_default();
        Ok(Self {
            folder: folder.to_owned(),
            data_sets: listed
                .into_iter()
                .filter(|set| step_of(&set.file).is_some_and(|step| step < from_step))
                .collect(),
        })
    }

    /// Writes the particles and links of `world` at its step and the updated collection.
    pub fn write(&mut self, world: &World) -> Result<(), String> {
        let step = world.step_count();
        let particles = format!("particles-{step}.vtp");
        let links = format!("links-{step}.vtp");
        to_file(&self.folder.join(&particles), |w| write_particles(w, world))?;
        to_file(&self.folder.join(&links), |w| write_links(w, world))?;
        for (part, file) in [particles, links].into_iter().enumerate() {
            self.data_sets.push(DataSet {
                time: world.time(),
                part: part as u32,
                file,
            });
        }
        to_file(&self.folder.join(Self::COLLECTION), |w| {
            write_collection(w, &self.data_sets)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bond_states_follow_the_counts() {
        assert_eq!(BondState::of(0, 0), BondState::Unbonded);
        assert_eq!(BondState::of(3, 0), BondState::Intact);
        assert_eq!(BondState::of(2, 1), BondState::Cracked);
        assert_eq!(BondState::of(0, 2), BondState::Detached);
    }
}

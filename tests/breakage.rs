//! Breakable particles in whole scenes: no bonds without breakage, the crushing and Brazilian
//! presets, the breakage columns and files, and the validation of strengths.

use std::process::Command;

use crumble::scene::{self, presets};
use crumble::sim::{BreakMode, World, snapshot};

fn preset(name: &str) -> scene::Scene {
    let p = presets::find(name).expect("preset");
    scene::from_toml(name, p.text).expect("valid preset")
}

/// Runs a scene to its end (or until every bond has broken, if it says so).
fn run_to_end(scene: &mut scene::Scene) {
    let steps = scene.end.expect("an end").steps(scene.world.params().dt);
    for _ in 0..steps {
        scene.world.step().expect("stable");
        if scene.until_all_bonds_broken && scene.world.bonds().iter().all(|b| !b.is_intact()) {
            break;
        }
    }
}

/// A small pile of generated grains: `breakage` on or off, and with or without the bond and
/// cutting tables.
fn grains(breakage: Option<bool>, tables: bool) -> World {
    let mut text = String::from(
        "seed = 3\ngravity = true\n[time]\ndt_fraction = 0.25\n\
         [[walls]]\nname = \"floor\"\npoint = [0, 0]\nnormal = [0, 1]\n\
         [[generate]]\ncount = 40\nmin = [0, 0]\nmax = [0.2, 0.25]\nsize = [0.02, 0.03]\n",
    );
    if let Some(on) = breakage {
        text.push_str(&format!("[material]\nbreakage = {on}\n"));
    }
    if tables {
        text.push_str("[bonds]\ntensile_strength = 1e6\n[cutting]\npieces = 4\n");
    }
    scene::from_toml("grains", &text).expect("valid").world
}

/// With breakage off the World holds no bonds at all, and steps exactly as a scene that never
/// mentioned bonds (same state hash after 2,000 steps); with it on, the same grains are cut into
/// bonded sub-particles, and placed where the rigid ones were.
#[test]
fn breakage_off_means_no_bonds_and_the_rigid_path() {
    let mut off = grains(Some(false), true);
    let mut plain = grains(None, false);
    assert!(off.bonds().is_empty());
    assert_eq!(off.bodies().len(), 40);
    for _ in 0..2000 {
        off.step().expect("stable");
        plain.step().expect("stable");
    }
    assert_eq!(snapshot::state_hash(&off), snapshot::state_hash(&plain));
    assert!(!off.contacts().is_empty() || !off.wall_contacts().is_empty());

    let on = grains(Some(true), true);
    assert!(on.bodies().len() > 40 && !on.bonds().is_empty());
    assert_eq!(
        on.clusters().count(),
        40,
        "every base particle starts as one cluster"
    );
    let rigid = grains(Some(false), true);
    let total = |w: &World| w.bodies().iter().map(|b| b.area).sum::<f64>();
    assert!((total(&on) - total(&rigid)).abs() < 1e-12 * total(&rigid));
}

/// `crush-single` ends with every bond broken, in at least two modes; the particle count goes
/// from 1 to the number of sub-particles.
#[test]
fn crush_single_breaks_completely_in_several_modes() {
    let mut scene = preset("crush-single");
    assert_eq!(scene.world.clusters().count(), 1);
    run_to_end(&mut scene);
    let world = &scene.world;
    assert!(
        world.bonds().iter().all(|b| !b.is_intact()),
        "bonds left intact"
    );
    let modes: std::collections::HashSet<BreakMode> =
        world.breaks().iter().map(|e| e.mode).collect();
    assert!(modes.len() >= 2, "modes {modes:?}");
    assert_eq!(world.breaks().len(), world.bonds().len());
    assert_eq!(world.clusters().count(), world.bodies().len());
}

/// `brazilian` breaks first in tension, at the bond on the loaded (vertical) diameter: the
/// bond point within a tenth of the radius of the axis.
#[test]
fn brazilian_disc_splits_first_in_tension_on_the_loaded_diameter() {
    let mut scene = preset("brazilian");
    run_to_end(&mut scene);
    let world = &scene.world;
    let first = world.breaks().first().expect("the disc broke");
    assert_eq!(first.mode, BreakMode::Tension);
    let bond = &world.bonds()[first.bond];
    let body = &world.bodies()[bond.i as usize];
    // The bond point as placed (the disc has not turned): centroid + anchor.
    let point = body.position + glam::DVec2::from_angle(body.angle).rotate(bond.anchor_i);
    assert!(
        point.x.abs() < 0.005,
        "first break at {point:?}, off the loaded diameter x = 0"
    );
    assert!(
        (first.stresses.sigma - 35.0e6).abs() < 0.01 * 35.0e6,
        "σ at failure {}",
        first.stresses.sigma
    );
}

/// A run of a breakable scene writes `breaks.csv` with the named columns, one row per failure,
/// and the breakage columns of `history.csv` count the same failures.
#[test]
fn run_writes_breaks_and_breakage_columns() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("crush-run");
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args(["run", "crush-single", "--out", out.to_str().expect("utf-8")])
        .status()
        .expect("runs");
    assert!(status.success());
    let breaks = std::fs::read_to_string(out.join("breaks.csv")).expect("breaks.csv");
    let mut lines = breaks.lines();
    assert_eq!(
        lines.next(),
        Some("step,time,stage,bond,base_particle,mode,sigma,sigma_bending,tau")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(!rows.is_empty());
    assert!(
        rows.iter()
            .all(|r| r.len() == 9 && ["tension", "compression", "shear"].contains(&r[5]))
    );
    let history = std::fs::read_to_string(out.join("history.csv")).expect("history.csv");
    let header: Vec<&str> = history.lines().next().expect("header").split(',').collect();
    let last: Vec<f64> = history
        .lines()
        .last()
        .expect("row")
        .split(',')
        .map(|v| v.parse().expect("number"))
        .collect();
    let column = |name: &str| last[header.iter().position(|c| *c == name).expect(name)];
    let broken = column("broken_tension") + column("broken_compression") + column("broken_shear");
    assert_eq!(broken as usize, rows.len());
    assert_eq!(column("bonds_intact"), 0.0);
    let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary");
    assert!(
        summary.contains("\"stopped\": \"all bonds broken\""),
        "{summary}"
    );
}

/// Bond strengths are validated (σ_t > 0, σ_c > σ_t, c > 0, μ_b ≥ 0), and breakage-only keys
/// are refused on a rigid material, each at its line.
#[test]
fn bond_strengths_and_breakage_keys_are_validated() {
    let body = "[[bodies]]\nvertices = [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]]\n";
    let text = format!(
        "[material]\nbreakage = true\n[bonds]\ntensile_strength = 0\ncompressive_strength = -1\ncohesion = 0\nfriction = -0.5\n{body}"
    );
    let error = scene::from_toml("t.toml", &text).expect_err("invalid");
    let at = |path: &str, line: usize| {
        error
            .problems
            .iter()
            .any(|p| p.path.to_string() == path && p.location.map(|l| l.0) == Some(line))
    };
    assert!(at("bonds.tensile_strength", 4), "{error}");
    assert!(at("bonds.compressive_strength", 5), "{error}");
    assert!(at("bonds.cohesion", 6), "{error}");
    assert!(at("bonds.friction", 7), "{error}");

    let rigid =
        format!("{body}cuts = [[[0.05, 0], [0.05, 0.1]]]\n[time]\nuntil_all_bonds_broken = true\n");
    let error = scene::from_toml("r.toml", &rigid).expect_err("invalid");
    let text = error.to_string();
    assert!(
        text.contains("bodies[0].cuts") && text.contains("breakage = true"),
        "{text}"
    );
    assert!(text.contains("time.until_all_bonds_broken"), "{text}");

    let overlapping = "[material]\nbreakage = true\n[[bodies]]\npieces = [\n  [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]],\n  [[0.05, 0], [0.15, 0], [0.15, 0.1], [0.05, 0.1]],\n]\n";
    let error = scene::from_toml("o.toml", overlapping).expect_err("invalid");
    assert!(
        error
            .to_string()
            .contains("sub-particle 1 overlaps sub-particle 0"),
        "{error}"
    );
}

//! The biaxial protocol on the small test-A sample: stages in order, each ended by its measured
//! criteria (wall stresses and the unbalanced force at both transitions), σ₃ held during shear,
//! and the shear run to its strain.

use crumble::protocol::{Biaxial, Stage};
use crumble::scene;

/// One sample of a running test.
struct Sample {
    stage: Stage,
    axial_strain: f64,
    volumetric_strain: f64,
    axial_stress: f64,
    lateral_stress: f64,
}

/// The state of the world at a stage transition: the stage left, the step, the four wall
/// stresses (bottom, top, left, right) and the unbalanced-force ratio.
struct Transition {
    from: Stage,
    step: u64,
    wall_stresses: [f64; 4],
    unbalanced_force: f64,
}

/// A finished test, its samples every 50 steps, and its stage transitions.
type Run = (Biaxial, Vec<Sample>, Vec<Transition>);

/// Runs `paper-a-small` to the end of its test.
fn run_paper_a_small() -> Run {
    let mut scene = scene::load("paper-a-small").expect("preset");
    let (spec, walls) = scene.biaxial.clone().expect("a biaxial scene");
    let world = &mut scene.world;
    let mut test = Biaxial::new(world, spec, walls);
    let mut samples = Vec::new();
    let mut transitions = Vec::new();
    for _ in 0..200_000 {
        let before = test.stage();
        test.update(world)
            .expect("the stage ends within its time limit");
        if test.stage() != before {
            // The world as the criteria saw it: update takes no step.
            transitions.push(Transition {
                from: before,
                step: world.step_count(),
                wall_stresses: [walls.bottom, walls.top, walls.left, walls.right]
                    .map(|k| world.wall_stress(k)),
                unbalanced_force: world.unbalanced_force_ratio(),
            });
        }
        if test.stage() == Stage::Done {
            break;
        }
        world.step().expect("stable");
        if world.step_count().is_multiple_of(50) {
            let (axial_stress, lateral_stress) = test.wall_stresses(world);
            samples.push(Sample {
                stage: test.stage(),
                axial_strain: test.axial_strain(world),
                volumetric_strain: test.volumetric_strain(world),
                axial_stress,
                lateral_stress,
            });
        }
    }
    (test, samples, transitions)
}

/// The stages come in order; compaction and confinement each end only after their
/// `min_stage_steps` and when all four wall stresses are within `stress_tolerance` (1 %) of σ₃
/// and the unbalanced-force ratio is below `unbalanced_force_limit` (both checked at each of
/// the two transitions, on the world the criteria saw); during shear the lateral stress
/// averages σ₃ within 2 % and at least 98 % of the samples are within 2 % (measured: 466 of
/// 469; the worst, 5.2 % off, comes at a sudden collapse of the 100-grain sample, faster than a
/// servo can follow); the test ends at 15 % axial strain. (Whether the sample dilates is a
/// question for the paper comparison: this small one does not reliably.)
#[test]
fn biaxial_test_runs_its_stages_on_their_criteria() {
    let (test, samples, transitions) = run_paper_a_small();
    let stages: Vec<Stage> = test.spans().iter().map(|s| s.stage).collect();
    assert_eq!(
        stages,
        [
            Stage::Compaction,
            Stage::Confinement,
            Stage::Shear,
            Stage::Done
        ]
    );
    let spec = test.spec();
    let sigma3 = spec.confining_stress;
    let from: Vec<Stage> = transitions.iter().map(|t| t.from).collect();
    assert_eq!(from, [Stage::Compaction, Stage::Confinement, Stage::Shear]);
    for (t, span) in transitions.iter().zip(test.spans()).take(2) {
        println!(
            "{} → next at step {}: wall stresses {:?} Pa, unbalanced-force ratio {:.2e}",
            t.from.name(),
            t.step,
            t.wall_stresses,
            t.unbalanced_force
        );
        assert!(
            t.step >= span.start + spec.min_stage_steps,
            "{} ended at step {} after starting at {}",
            t.from.name(),
            t.step,
            span.start
        );
        for s in t.wall_stresses {
            assert!(
                (s - sigma3).abs() <= spec.stress_tolerance * sigma3,
                "wall stress {s:.4e} at the end of {}",
                t.from.name()
            );
        }
        assert!(
            t.unbalanced_force < spec.unbalanced_force_limit,
            "unbalanced-force ratio {:.3e} at the end of {}",
            t.unbalanced_force,
            t.from.name()
        );
    }
    let shear: Vec<&Sample> = samples.iter().filter(|s| s.stage == Stage::Shear).collect();
    assert!(shear.len() > 50);
    let mean_lateral = shear.iter().map(|s| s.lateral_stress).sum::<f64>() / shear.len() as f64;
    let worst = shear
        .iter()
        .map(|s| (s.lateral_stress - sigma3).abs() / sigma3)
        .fold(0.0, f64::max);
    let within = shear
        .iter()
        .filter(|s| (s.lateral_stress - sigma3).abs() <= 0.02 * sigma3)
        .count();
    println!(
        "lateral stress during shear: mean {mean_lateral:.4e} Pa, worst deviation {:.1} %, {within} of {} samples within 2 %",
        100.0 * worst,
        shear.len()
    );
    assert!(
        within as f64 >= 0.98 * shear.len() as f64,
        "only {within} of {} samples within 2 % of σ₃",
        shear.len()
    );
    assert!(
        (mean_lateral - sigma3).abs() <= 0.02 * sigma3,
        "mean lateral stress {mean_lateral:.4e}"
    );
    let last = shear.last().expect("samples");
    assert!(
        last.axial_strain >= 0.149,
        "axial strain at the end {}",
        last.axial_strain
    );
    println!(
        "volumetric strain at the end: {:.4}",
        last.volumetric_strain
    );
    let peak = shear
        .iter()
        .map(|s| (s.axial_stress - s.lateral_stress) / (s.axial_stress + s.lateral_stress))
        .fold(f64::NEG_INFINITY, f64::max);
    println!("peak sin φ from wall stresses: {peak:.3}");
    assert!(
        peak > 0.3,
        "the sample carried a deviatoric load (peak sin φ {peak:.3})"
    );
}

/// `crumble run` on a biaxial scene writes `history.csv` with exactly the biaxial columns,
/// every value a finite number (the stage a name), the stages in order and ending in `done`;
/// `summary.json` has the peak sin φ and the stages.
#[test]
fn biaxial_run_writes_the_named_columns_without_nan() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("paper-a-small");
    let _ = std::fs::remove_dir_all(&out);
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args([
            "run",
            "paper-a-small",
            "--out",
            out.to_str().expect("utf-8"),
            "--contacts-every",
            "5000",
        ])
        .status()
        .expect("runs");
    assert!(status.success());
    let history = std::fs::read_to_string(out.join("history.csv")).expect("history.csv");
    let mut lines = history.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let table: Vec<String> = crumble::analysis::biaxial::columns()
        .iter()
        .map(|c| c.info.name.to_string())
        .collect();
    assert_eq!(header, table);
    let mut stages = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len());
        for (name, cell) in header.iter().zip(&cells) {
            if *name == "stage" {
                stages.push(cell.to_string());
            } else {
                let value: f64 = cell.parse().unwrap_or_else(|_| panic!("{name} = {cell}"));
                assert!(value.is_finite(), "{name} = {cell}");
            }
        }
    }
    stages.dedup();
    assert_eq!(stages, ["compaction", "confinement", "shear", "done"]);
    assert!(out.join("contacts").join("contacts-5000.csv").exists());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["stopped"], "done");
    assert!(summary["peak_sin_phi"].as_f64().expect("peak") > 0.3);
    assert_eq!(summary["stages"].as_array().expect("stages").len(), 4);
}

/// The contacts dump is enough to recompute the contact stress of the history: the rows
/// written for a sheared sample, read back and summed by Love's formula over the box volume,
/// give σ_xx, σ_yy, σ_xy within 1e-9 relative.
#[test]
fn contacts_dump_recomputes_the_history_stress() {
    use crumble::analysis::biaxial::{self, BiaxialSample};
    use crumble::export::csv::write_contacts;
    let mut scene = scene::load("paper-a-small").expect("preset");
    let (spec, walls) = scene.biaxial.clone().expect("biaxial");
    let world = &mut scene.world;
    let mut test = Biaxial::new(world, spec, walls);
    while !(test.stage() == Stage::Shear && test.axial_strain(world) > 0.02) {
        test.update(world)
            .expect("the stage ends within its time limit");
        world.step().expect("stable");
    }
    let (sample, records) = BiaxialSample::measure(world, &test);
    let mut text = Vec::new();
    write_contacts(&mut text, &records).expect("written");
    let text = String::from_utf8(text).expect("utf-8");
    let volume = test.volume(world);
    let (mut xx, mut yy, mut xy, mut yx) = (0.0, 0.0, 0.0, 0.0);
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().expect("number"))
            .collect();
        let (nx, ny, f_n, f_t, lx, ly) = (v[6], v[7], v[8], v[9], v[10], v[11]);
        let (fx, fy) = (f_n * nx - f_t * ny, f_n * ny + f_t * nx);
        xx += fx * lx;
        yy += fy * ly;
        xy += fx * ly;
        yx += fy * lx;
    }
    // The history's values of these columns: the table's, read from the sample.
    let table = biaxial::columns();
    let column = |name: &str| {
        let column = table.iter().find(|c| c.info.name == name).expect(name);
        column.value(&sample)
    };
    let recomputed = [xx / volume, yy / volume, 0.5 * (xy + yx) / volume];
    let history = [
        column(biaxial::SIGMA_XX),
        column(biaxial::SIGMA_YY),
        column(biaxial::SIGMA_XY),
    ];
    let scale = history[0].abs().max(history[1].abs());
    for (r, h) in recomputed.iter().zip(history) {
        assert!(
            (r - h).abs() <= 1e-9 * scale,
            "recomputed {r} vs history {h}"
        );
    }
}

/// A biaxial run saved part-way (world and protocol) and resumed ends in the same state, bit
/// for bit, as the run that never stopped.
#[test]
fn biaxial_checkpoint_resumes_bit_for_bit() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("biaxial-resume");
    let _ = std::fs::remove_dir_all(&dir);
    let path = |name: &str| dir.join(name).to_str().expect("utf-8").to_owned();
    let crumble = |args: &[&str]| {
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_crumble"))
            .args(args)
            .status()
            .expect("runs");
        assert!(status.success(), "{args:?}");
    };
    crumble(&[
        "run",
        "paper-a-small",
        "--steps",
        "3000",
        "--out",
        &path("full"),
    ]);
    crumble(&[
        "run",
        "paper-a-small",
        "--steps",
        "1700",
        "--out",
        &path("a"),
        "--save",
        &path("ckpt.json"),
    ]);
    crumble(&[
        "run",
        "paper-a-small",
        "--steps",
        "1300",
        "--out",
        &path("b"),
        "--resume",
        &path("ckpt.json"),
    ]);
    let summary = |folder: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.join(folder).join("summary.json")).expect("summary");
        serde_json::from_str(&text).expect("json")
    };
    assert_eq!(summary("b")["steps"], 3000);
    assert_eq!(summary("full")["state_hash"], summary("b")["state_hash"]);
    assert_eq!(summary("full")["stages"], summary("b")["stages"]);
}

/// Test B breaks as the paper says it does before shear (`paper-b-small`, the calibrated
/// parallel bond): run with `crumble run` for 8,000 steps, past the start of shear (about
/// step 6,000). At the history's first row in shear at least 20 % of the bonds have broken (the
/// calibration aims at 48 %; the bond-only model breaks none), shear failures outnumber tension
/// failures, and compression failures are at most 5 % of the breaks. Every history value is
/// finite, and `summary.json` holds the gradation at the base, at the end of compaction and
/// confinement and at the end of the run, with finite breakage indices that grow from 0.
#[test]
fn paper_b_small_breaks_in_shear_mode_before_shear_with_next_to_no_compression() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("paper-b-small");
    let _ = std::fs::remove_dir_all(&out);
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args(["run", "paper-b-small", "--steps", "8000", "--out"])
        .arg(&out)
        .status()
        .expect("runs");
    assert!(status.success());
    let history = std::fs::read_to_string(out.join("history.csv")).expect("history.csv");
    let mut lines = history.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for row in &rows {
        for (name, cell) in header.iter().zip(row) {
            if *name != "stage" {
                let value: f64 = cell.parse().unwrap_or_else(|_| panic!("{name} = {cell}"));
                assert!(value.is_finite(), "{name} = {cell}");
            }
        }
    }
    let start = rows
        .iter()
        .find(|r| r[column("stage")] == "shear")
        .expect("shear reached within 8,000 steps");
    let value = |name: &str| -> f64 { start[column(name)].parse().expect("number") };
    let (tension, compression, shear) = (
        value("broken_tension"),
        value("broken_compression"),
        value("broken_shear"),
    );
    let broken = tension + compression + shear;
    let bonds = value("bonds_total");
    println!("at the start of shear: {tension} / {compression} / {shear} of {bonds} bonds");
    assert!(broken >= 0.2 * bonds, "{broken} of {bonds} broken");
    assert!(shear > tension, "shear {shear}, tension {tension}");
    assert!(
        compression <= 0.05 * broken,
        "compression {compression} of {broken}"
    );
    assert!(value("breakage_marsal") > 0.0 && value("breakage_hardin") > 0.0);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    let states = summary["gradation"]["states"]
        .as_array()
        .expect("gradation");
    let at: Vec<&str> = states
        .iter()
        .map(|s| s["at"].as_str().expect("at"))
        .collect();
    assert_eq!(
        at,
        [
            "base particles",
            "end of compaction",
            "end of confinement",
            "end of run"
        ]
    );
    let hardin: Vec<f64> = states
        .iter()
        .map(|s| s["breakage_hardin"].as_f64().expect("finite"))
        .collect();
    assert_eq!(hardin[0], 0.0);
    assert!(hardin.windows(2).all(|w| w[1] >= w[0]), "{hardin:?}");
}

/// Test A's grains are rigid: `paper-a-small` allocates no bond, and none breaks in 3,000 steps.
#[test]
fn paper_a_small_has_no_bonds_and_does_not_break() {
    let scene = scene::load("paper-a-small").expect("preset");
    assert!(scene.world.bonds().is_empty());
    let mut simulation = crumble::simulation::Simulation::new(&scene);
    for _ in 0..3_000 {
        simulation.advance().expect("stable");
    }
    assert!(simulation.world.breaks().is_empty());
    assert_eq!(
        simulation.world.clusters().count(),
        scene.world.bodies().len()
    );
}

/// A stage that cannot end stops the run at its time limit, with the diagnosis, and keeps
/// stopping there: on `paper-a-small` with an unbalanced-force limit no sample reaches
/// (1e-12), compaction stops at the first step whose duration (steps × dt) reaches
/// `max_stage_time` = 60·dt, naming the limit and the failing criterion, and a second
/// `advance` takes no step.
#[test]
fn a_stage_that_cannot_end_stops_at_its_time_limit() {
    use crumble::simulation::{RunError, Simulation};
    let mut scene = scene::load("paper-a-small").expect("preset");
    let dt = scene.world.params().dt;
    let (spec, _) = scene.biaxial.as_mut().expect("a biaxial scene");
    spec.unbalanced_force_limit = 1e-12;
    spec.max_stage_time = 60.0 * dt;
    let mut simulation = Simulation::new(&scene);
    let error = loop {
        if let Err(error) = simulation.advance() {
            break error;
        }
        assert!(simulation.world.step_count() <= 61, "no stop at the limit");
    };
    let RunError::Stalled(stall) = &error else {
        panic!("not a stall: {error}");
    };
    let steps = simulation.world.step_count();
    assert!(steps as f64 * dt >= 60.0 * dt && (steps - 1) as f64 * dt < 60.0 * dt);
    assert_eq!(stall.stage, Stage::Compaction);
    assert_eq!(stall.steps, steps);
    assert_eq!(stall.limit, Some(60.0 * dt));
    assert!(stall.unbalanced_force > stall.unbalanced_force_limit);
    let message = error.to_string();
    assert!(message.contains("biaxial.max_stage_time"), "{message}");
    assert!(message.contains("unbalanced-force ratio"), "{message}");
    assert_eq!(simulation.advance(), Err(error));
    assert_eq!(simulation.world.step_count(), steps);
}

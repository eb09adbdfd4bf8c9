//! `crumble trade-study`: speed against accuracy, measured. A biaxial scene is run once as a
//! fine reference (dt = 0.1 × dt_crit, the scene's own other knobs), then once per variant
//! with one knob changed from the reference — the time step, the axial strain rate, the
//! contact law and point, the damping, the output interval, the particle count, the bond
//! model — and each run is timed and compared with the reference: sin φ along ε_a, the peak,
//! ε_v at the end, broken bonds by mode, Z and the energy balance. The report
//! (`docs/speed-accuracy.md`) holds the table, a Pareto plot of error against wall time and
//! the inertial number of every strain rate.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::batch::{Test, run_to_end_with};
use super::run::load_with_overrides;
use crate::analysis::biaxial::{COORDINATION, SIN_PHI, VOLUMETRIC_STRAIN};
use crate::analysis::record::ENERGY_BALANCE_ERROR;
use crate::export::svg::{Point, scatter_plot};
use crate::protocol::Stage;
use crate::scene::Scene;
use crate::scene::fidelity::Fidelity;

/// The reference's time step, as a fraction of the a-priori dt_crit.
const REFERENCE_DT_FRACTION: &str = "0.1";
/// The time steps the study tries, as fractions of the a-priori dt_crit: from half the
/// reference's (whose difference from the reference is the reference's own error) to near the
/// limit.
const DT_FRACTIONS: [&str; 5] = ["0.05", "0.2", "0.4", "0.6", "0.9"];
/// The end of the quasi-static regime: inertial number I = ε̇·d·√(ρ/σ₃) below this.
const QUASI_STATIC_INERTIAL_NUMBER: f64 = 1e-3;

/// One run of the study: which knob, its value and the overrides on top of the reference's.
#[derive(Clone, Debug)]
pub struct Variant {
    /// The knob changed.
    pub knob: &'static str,
    /// Its value, as the report prints it.
    pub value: String,
    /// What it changes, after the reference's overrides (or on the scene itself).
    pub set: Vec<Change>,
    /// Whether it runs on the scene as a user has it rather than on top of the reference's
    /// time step: a fidelity preset, which sets its own time step and, for draft, weighs it
    /// against the scene's.
    pub on_the_scene: bool,
    /// Whether it sets the reference's own knobs again (the `accurate` preset): the same run,
    /// whose wall time shows how much the machine's speed moved during the study.
    pub repeats_reference: bool,
}

/// One change of a variant.
#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    /// A `--set` override, `key=value`.
    Set(String),
    /// Both damping coefficients times this factor.
    ScaleDamping(f64),
    /// The biaxial box and the generator's region times this factor.
    ScaleBox(f64),
}

/// The variants of a scene's study: one knob at a time, from the reference. `bonded`: the
/// scene has bonds (the bond model is then a knob too). The strain rates are multiples of
/// `rate` (the scene's own).
pub fn variants(rate: f64, bonded: bool) -> Vec<Variant> {
    let variant = |knob: &'static str, value: String, set: Vec<String>| Variant {
        knob,
        value,
        set: set.into_iter().map(Change::Set).collect(),
        on_the_scene: false,
        repeats_reference: false,
    };
    let mut list = Vec::new();
    for fraction in DT_FRACTIONS {
        list.push(variant(
            "dt / dt_crit",
            fraction.to_owned(),
            vec![format!("time.dt_fraction={fraction}")],
        ));
    }
    for factor in [0.25, 2.0, 5.0, 10.0, 25.0] {
        let value = rate * factor;
        list.push(variant(
            "axial strain rate (1/s)",
            format!("{value}"),
            vec![format!("biaxial.axial_strain_rate={value}")],
        ));
    }
    list.push(variant(
        "contact law",
        "overlap-potential".to_owned(),
        vec!["contact.law=\"overlap-potential\"".to_owned()],
    ));
    list.push(variant(
        "contact point",
        "chord-midpoint".to_owned(),
        vec!["contact.point=\"chord-midpoint\"".to_owned()],
    ));
    for factor in [0.5, 2.0] {
        list.push(Variant {
            set: vec![Change::ScaleDamping(factor)],
            ..variant("damping (× the scene's)", format!("{factor}"), Vec::new())
        });
    }
    for every in [10, 1000] {
        list.push(variant(
            "output interval (steps)",
            format!("{every}"),
            vec![format!("output.every={every}")],
        ));
    }
    for count in [50, 200] {
        list.push(Variant {
            set: vec![
                Change::Set(format!("generate[0].count={count}")),
                // The box grows with the count (its area per grain a fifth larger than
                // the scene's), with room to place the grains in a small box too.
                Change::ScaleBox(1.2 * (count as f64 / 100.0).sqrt()),
            ],
            ..variant("particle count", format!("{count}"), Vec::new())
        });
    }
    for fidelity in Fidelity::ALL {
        list.push(Variant {
            repeats_reference: fidelity.dt_fraction().to_string() == REFERENCE_DT_FRACTION
                && fidelity.strain_rate_factor() == 1.0,
            on_the_scene: true,
            ..variant(
                "fidelity preset",
                fidelity.name().to_owned(),
                vec![format!("fidelity=\"{}\"", fidelity.name())],
            )
        });
    }
    if bonded {
        list.push(variant(
            "bond model",
            "bond-only".to_owned(),
            vec!["bonds.model=\"bond-only\"".to_owned()],
        ));
    }
    list
}

/// A finished run: its test and how long it took.
struct Timed {
    test: Test,
    seconds: f64,
    steps: f64,
}

/// The errors of a run against the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Errors {
    /// max |Δ sin φ| over the common range of ε_a in shear.
    pub sin_phi_max: f64,
    /// mean |Δ sin φ| over it.
    pub sin_phi_mean: f64,
    /// |Δ peak sin φ|.
    pub peak: f64,
    /// |Δ ε_v| at the end.
    pub volumetric: f64,
    /// |Δ broken bonds| by mode at the end, in the order of [`crate::sim::BreakMode::ALL`].
    pub broken: [f64; 3],
    /// |Δ Z| at the end.
    pub coordination: f64,
}

/// `values` (ascending x) linearly interpolated at x; `None` outside its range.
fn interpolate(values: &[(f64, f64)], x: f64) -> Option<f64> {
    let k = values.partition_point(|p| p.0 < x);
    if k == 0 || k == values.len() {
        return values.get(k).filter(|p| p.0 == x).map(|p| p.1);
    }
    let (a, b) = (values[k - 1], values[k]);
    let t = if b.0 > a.0 {
        (x - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    Some(a.1 + t * (b.1 - a.1))
}

/// The last value of a column.
fn last(test: &Test, name: &str) -> f64 {
    test.history
        .column(name)
        .and_then(|c| c.last().copied())
        .unwrap_or(f64::NAN)
}

/// The errors of `run` against `reference`.
pub fn errors(run: &Test, reference: &Test) -> Errors {
    let reference_curve = reference.shear_series(SIN_PHI);
    let run_curve = run.shear_series(SIN_PHI);
    let differences: Vec<f64> = reference_curve
        .iter()
        .filter_map(|&(strain, value)| interpolate(&run_curve, strain).map(|v| (v - value).abs()))
        .collect();
    let peak = |test: &Test| test.largest_in(&[Stage::Shear], SIN_PHI);
    let broken = |test: &Test| test.broken_at_end_of(Stage::Shear);
    let (run_broken, reference_broken) = (broken(run), broken(reference));
    Errors {
        sin_phi_max: differences.iter().copied().fold(0.0, f64::max),
        sin_phi_mean: differences.iter().sum::<f64>() / differences.len().max(1) as f64,
        peak: (peak(run) - peak(reference)).abs(),
        volumetric: (last(run, VOLUMETRIC_STRAIN) - last(reference, VOLUMETRIC_STRAIN)).abs(),
        broken: std::array::from_fn(|k| (run_broken[k] - reference_broken[k]).abs()),
        coordination: (last(run, COORDINATION) - last(reference, COORDINATION)).abs(),
    }
}

/// The inertial number I = ε̇·d·√(ρ/σ₃) of a biaxial scene at strain rate `rate`, with d the
/// mean equivalent diameter √(4A/π) of its base particles.
pub fn inertial_number(scene: &Scene, rate: f64) -> f64 {
    let mut areas: Vec<f64> = Vec::new();
    for body in scene.world.bodies() {
        let base = body.base as usize;
        if areas.len() <= base {
            areas.resize(base + 1, 0.0);
        }
        areas[base] += body.area;
    }
    let diameters: Vec<f64> = areas
        .iter()
        .filter(|a| **a > 0.0)
        .map(|a| (4.0 * a / std::f64::consts::PI).sqrt())
        .collect();
    let d = diameters.iter().sum::<f64>() / diameters.len().max(1) as f64;
    let sigma3 = scene
        .biaxial
        .as_ref()
        .map_or(f64::NAN, |(spec, _)| spec.confining_stress);
    rate * d * (scene.spec.material.density / sigma3).sqrt()
}

/// The changes of a variant as `--set` overrides on `scene`.
fn expanded(scene: &Scene, changes: &[Change]) -> Vec<String> {
    let mut out = Vec::new();
    for change in changes {
        match change {
            Change::Set(item) => out.push(item.clone()),
            Change::ScaleDamping(f) => {
                let d = scene.spec.damping;
                out.push(format!("damping.translational={}", d.translational * f));
                out.push(format!("damping.rotational={}", d.rotational * f));
            }
            Change::ScaleBox(f) => {
                if let Some((spec, _)) = &scene.biaxial {
                    out.push(format!("biaxial.width={}", spec.width * f));
                    out.push(format!("biaxial.height={}", spec.height * f));
                }
                if let Some(generator) = scene.spec.generate.first() {
                    out.push(format!(
                        "generate[0].max=[{}, {}]",
                        generator.max[0] * f,
                        generator.max[1] * f
                    ));
                }
            }
        }
    }
    out
}

/// What the run of preset `preset` that repeats the reference (`seconds` against the
/// reference's) says about the machine's speed during the study.
fn repeat_line(preset: &str, seconds: f64, reference_seconds: f64) -> String {
    format!(
        "\nThe `{preset}` preset sets the reference's own knobs: the same run again, {seconds:.1} s \
         against the reference's {reference_seconds:.1} s ({:.2}×). That is how far this \
         machine's speed moved between two runs of this invocation; read every speed-up above \
         with it in mind.\n",
        seconds / reference_seconds
    )
}

/// A value cell for a variant run on the scene itself: `value` and the time step and strain
/// rate that `scene_name` with `set` takes (just `value` if the scene does not build).
fn knobs_taken(scene_name: &str, value: &str, set: &[String]) -> String {
    load_with_overrides(scene_name, set).map_or(value.to_owned(), |scene| {
        let rate = scene
            .biaxial
            .as_ref()
            .map_or(0.0, |(b, _)| b.axial_strain_rate);
        format!(
            "{value} (dt = {:.2} × dt_crit, ε̇ = {rate} /s)",
            scene.world.dt_fraction()
        )
    })
}

/// A variant may take this many times the reference's steps: the slowest variant, a quarter
/// of the strain rate, takes four times the reference's shear and the same compaction and
/// confinement, so under four times in all. A run whose compaction never ends is then
/// reported, not waited for.
const STEP_CAP_FACTOR: f64 = 5.0;

/// Runs `scene_name` with `set` to the end of its test, or fails after `max_steps` steps.
fn timed(scene_name: &str, set: &[String], max_steps: u64) -> Result<Timed, String> {
    let scene = load_with_overrides(scene_name, set)?;
    let started = Instant::now();
    let test = run_to_end_with(&scene, max_steps, None)?;
    let seconds = started.elapsed().as_secs_f64();
    let steps = test
        .history
        .column(crate::analysis::record::STEP)
        .and_then(|c| c.last().copied())
        .unwrap_or(0.0);
    Ok(Timed {
        test,
        seconds,
        steps,
    })
}

/// Writes the report `OUT.md` (`text` and the plot's link) and the Pareto plot `OUT/pareto.svg`.
fn write_report(out: &Path, text: &str, points: &[Point]) -> Result<(), String> {
    let plot = out.join("pareto.svg");
    scatter_plot(
        &plot,
        "|Δ peak sin φ| against wall time, every variant",
        ("wall time of the run (s)", "|Δ peak sin φ|"),
        points,
    )?;
    let folder = out
        .file_name()
        .map_or(String::new(), |f| f.to_string_lossy().into_owned());
    let report = out.with_extension("md");
    let text = format!("{text}\n![|Δ peak sin φ| against wall time]({folder}/pareto.svg)\n");
    crate::export::write_file(&report, text)?;
    say!("wrote {} and {}", report.display(), plot.display());
    Ok(())
}

/// `crumble trade-study`: the study of each scene, the report and its Pareto plot in `out`.
pub fn run(scenes: &[String], out: &Path) -> Result<(), String> {
    crate::export::make_room_for(&out.with_extension("md"), "the report")?;
    crate::export::create_folder(out)?;
    let mut text = format!(
        "# Speed against accuracy\n\n\
         Written by `cargo run --release -- trade-study --scenes {} --out {}`. For each \
         scene a fine reference runs the whole biaxial test at dt = 0.1 × dt_crit (a-priori) \
         with the scene's other knobs; each variant changes one knob from it, except the \
         fidelity presets, which run on the scene itself (each sets its own time step; the \
         value gives the step and strain rate the scene took). Errors are \
         against the reference: sin φ (from the contacts) along ε_a in shear (max and mean of \
         |Δ| on the reference's points), the peak, ε_v and the coordination number Z at the \
         end, and broken bonds by mode at the end; the energy balance error is the run's own. \
         Wall times are of one run each, one after the other, in this invocation.\n",
        scenes.join(","),
        out.display(),
    );
    let mut points: Vec<Point> = Vec::new();
    for scene_name in scenes {
        let base = load_with_overrides(scene_name, &[])?;
        let rate = base
            .biaxial
            .as_ref()
            .map(|(spec, _)| spec.axial_strain_rate)
            .ok_or_else(|| format!("{scene_name}: the study needs a [biaxial] scene"))?;
        let bonded = !base.world.bonds().is_empty();
        let reference_set = vec![format!("time.dt_fraction={REFERENCE_DT_FRACTION}")];
        say!("{scene_name}: reference");
        let reference = timed(scene_name, &reference_set, u64::MAX)?;
        let cap = (STEP_CAP_FACTOR * reference.steps) as u64;
        let _ = write!(
            text,
            "\n## {scene_name}\n\n\
             Reference: {:.0} steps in {:.1} s ({:.0} steps/s); peak sin φ {:.3}; energy \
             balance error {:.2} %.\n\n\
             | knob | value | wall time (s) | steps/s | speed-up | max \\|Δ sin φ\\| | mean \\|Δ sin φ\\| | \\|Δ peak sin φ\\| | \\|Δ ε_v\\| end | \\|Δ broken\\| (tension / shear / compression) | \\|Δ Z\\| | energy balance error |\n\
             | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |\n",
            reference.steps,
            reference.seconds,
            reference.steps / reference.seconds,
            reference.test.largest_in(&[Stage::Shear], SIN_PHI),
            100.0 * last(&reference.test, ENERGY_BALANCE_ERROR),
        );
        let mut rates = String::new();
        let mut repeat = String::new();
        for variant in variants(rate, bonded) {
            let mut set = if variant.on_the_scene {
                Vec::new()
            } else {
                reference_set.clone()
            };
            set.extend(expanded(&base, &variant.set));
            let value = if variant.on_the_scene {
                knobs_taken(scene_name, &variant.value, &set)
            } else {
                variant.value.clone()
            };
            say!("{scene_name}: {} = {value}", variant.knob);
            let row = match timed(scene_name, &set, cap) {
                Ok(run) => {
                    let e = errors(&run.test, &reference.test);
                    if variant.repeats_reference && run.steps == reference.steps {
                        repeat = repeat_line(&variant.value, run.seconds, reference.seconds);
                    }
                    points.push((
                        format!("{} {}", variant.knob, variant.value),
                        run.seconds,
                        e.peak,
                    ));
                    format!(
                        "{:.1} | {:.0} | {:.2} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {:.3} | {:.2} %",
                        run.seconds,
                        run.steps / run.seconds,
                        reference.seconds / run.seconds,
                        e.sin_phi_max,
                        e.sin_phi_mean,
                        e.peak,
                        e.volumetric,
                        e.broken.map(|b| format!("{b:.0}")).join(" / "),
                        e.coordination,
                        100.0 * last(&run.test, ENERGY_BALANCE_ERROR),
                    )
                }
                Err(message) => {
                    // One table row: the message's lines joined, its bars escaped.
                    let message = message.lines().map(str::trim).collect::<Vec<_>>().join(" ");
                    format!("failed: {} | | | | | | | | |", message.replace('|', "\\|"))
                }
            };
            let _ = writeln!(text, "| {} | {value} | {row} |", variant.knob);
            if variant.knob.starts_with("axial strain rate") {
                let value: f64 = variant.value.parse().unwrap_or(f64::NAN);
                let number = inertial_number(&base, value);
                let _ = writeln!(
                    rates,
                    "| {value} | {number:.2e} | {} |",
                    if number < QUASI_STATIC_INERTIAL_NUMBER {
                        "quasi-static"
                    } else {
                        "inertial"
                    }
                );
            }
        }
        text.push_str(&repeat);
        text.push_str(&finer_line());
        let own = inertial_number(&base, rate);
        let _ = write!(
            text,
            "\nInertial number I = ε̇·d·√(ρ/σ₃) (d the mean equivalent diameter of the base \
             particles); the quasi-static regime ends at I = {QUASI_STATIC_INERTIAL_NUMBER:.0e}. \
             The reference's rate {rate} /s gives I = {own:.2e}.\n\n\
             | ε̇ (1/s) | I | regime |\n| ---: | ---: | --- |\n{rates}"
        );
        // Written after every scene, so that a long study keeps what it has finished.
        write_report(out, &text, &points)?;
    }
    Ok(())
}

/// What the time steps finer than the reference's measure, for the report.
fn finer_line() -> String {
    let reference: f64 = REFERENCE_DT_FRACTION.parse().unwrap_or(f64::NAN);
    let finer: Vec<&str> = DT_FRACTIONS
        .into_iter()
        .filter(|f| f.parse::<f64>().is_ok_and(|f| f < reference))
        .collect();
    if finer.is_empty() {
        return String::new();
    }
    format!(
        "\nThe time step {} × dt_crit is finer than the reference's {REFERENCE_DT_FRACTION}: its \
         row is the reference's own error from its time step.\n",
        finer.join(" and ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Linear interpolation: exact at the points, linear between, nothing outside.
    #[test]
    fn interpolate_is_linear_inside_and_none_outside() {
        let curve = [(0.0, 1.0), (1.0, 3.0), (3.0, 7.0)];
        assert_eq!(interpolate(&curve, 0.0), Some(1.0));
        assert_eq!(interpolate(&curve, 0.5), Some(2.0));
        assert_eq!(interpolate(&curve, 2.0), Some(5.0));
        assert_eq!(interpolate(&curve, 3.0), Some(7.0));
        assert_eq!(interpolate(&curve, -0.1), None);
        assert_eq!(interpolate(&curve, 3.1), None);
    }

    /// Every knob the study promises is varied (and the fidelity presets), the bond model only
    /// for a bonded scene, the strain rates span 0.25× to 25× the scene's, and the time steps
    /// 0.05 to 0.9 × dt_crit.
    #[test]
    fn variants_cover_every_knob_once_each() {
        let knobs = |bonded| {
            let mut k: Vec<&str> = variants(0.02, bonded).iter().map(|v| v.knob).collect();
            k.dedup();
            k
        };
        assert_eq!(knobs(false).len(), 8);
        assert_eq!(knobs(true).len(), 9);
        assert!(knobs(true).contains(&"bond model"));
        let rates: Vec<f64> = variants(0.02, false)
            .iter()
            .filter(|v| v.knob.starts_with("axial strain rate"))
            .map(|v| v.value.parse().unwrap())
            .collect();
        assert_eq!(rates.first(), Some(&0.005));
        assert_eq!(rates.last(), Some(&0.5));
        // The time steps bracket the reference's: from half of it (the reference's own error)
        // to 0.9 × dt_crit.
        let steps: Vec<f64> = variants(0.02, false)
            .iter()
            .filter(|v| v.knob == "dt / dt_crit")
            .map(|v| v.value.parse().unwrap())
            .collect();
        let reference: f64 = REFERENCE_DT_FRACTION.parse().unwrap();
        assert_eq!(steps.first(), Some(&(reference / 2.0)));
        assert_eq!(steps.last(), Some(&0.9));
        assert!(finer_line().contains("0.05 × dt_crit is finer"));
        // Only the accurate preset (dt = 0.1 dt_crit at the scene's rate) repeats the
        // reference's run.
        let repeats: Vec<String> = variants(0.02, true)
            .into_iter()
            .filter(|v| v.repeats_reference)
            .map(|v| format!("{} {}", v.knob, v.value))
            .collect();
        assert_eq!(repeats, ["fidelity preset accurate"]);
        // Only the presets run on the scene itself rather than on the reference's step.
        assert!(
            variants(0.02, true)
                .iter()
                .all(|v| v.on_the_scene == (v.knob == "fidelity preset"))
        );
    }

    /// A preset's value cell gives the step and strain rate the scene took: draft keeps
    /// paper-b-small's own 0.8 × dt_crit (above its 0.6) and scales 0.02 /s by 2.5; balanced
    /// takes 0.5 at the scene's rate.
    #[test]
    fn a_presets_value_gives_the_step_and_rate_the_scene_took() {
        let taken =
            |name: &str| knobs_taken("paper-b-small", name, &[format!("fidelity=\"{name}\"")]);
        assert_eq!(taken("draft"), "draft (dt = 0.80 × dt_crit, ε̇ = 0.05 /s)");
        assert_eq!(
            taken("balanced"),
            "balanced (dt = 0.50 × dt_crit, ε̇ = 0.02 /s)"
        );
    }

    /// The repeat's line gives both times and their ratio.
    #[test]
    fn the_repeat_line_gives_the_ratio_of_the_two_runs() {
        let line = repeat_line("accurate", 181.6, 111.4);
        assert!(
            line.contains("181.6 s against the reference's 111.4 s (1.63×)"),
            "{line}"
        );
    }
}

//! `crumble compare-paper`: runs the paper's tests A and B, plots them against each other and
//! checks the paper's statements (§5–§6) on the results.

use std::fmt::Write as _;
use std::path::Path;

use crate::analysis::History;
use crate::export::svg::line_plot;
use crate::protocol::Stage;
use crate::scene;
use crate::simulation::Simulation;

/// The horizontal axis of every plot.
const AXIAL_STRAIN_LABEL: &str = "axial strain ε_a";

/// One finished test: its name and its history.
pub struct Test {
    /// The scene's name.
    pub name: String,
    /// Its history, one row per output step.
    pub history: History,
}

impl Test {
    /// Column `name` over the shear stage, paired with the axial strain.
    pub fn shear_series(&self, name: &str) -> Vec<(f64, f64)> {
        let strain = self.history.column("axial_strain").unwrap_or_default();
        let values = self.history.column(name).unwrap_or_default();
        (0..strain.len())
            .filter(|&k| self.history.stage(k) == Some(Stage::Shear))
            .map(|k| (strain[k], values[k]))
            .collect()
    }

    /// Column `name` on the last row of a stage.
    pub fn at_end_of(&self, stage: Stage, name: &str) -> Option<f64> {
        let values = self.history.column(name)?;
        (0..values.len())
            .rev()
            .find(|&k| self.history.stage(k) == Some(stage))
            .map(|k| values[k])
    }
}

/// Runs `paper-a` and `paper-b` (or their small variants) side by side, writes the SVG plots
/// into `out` and the comparison table to `report`.
pub fn run(out: &Path, report: &Path, small: bool) -> Result<(), String> {
    let suffix = if small { "-small" } else { "" };
    let names = [format!("paper-a{suffix}"), format!("paper-b{suffix}")];
    let scenes = names
        .iter()
        .map(|name| scene::load(name).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let mut tests = run_all(&scenes)?;
    let b = tests.pop().ok_or("no test B")?;
    let a = tests.pop().ok_or("no test A")?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let plots: [(&str, &str, &str); 7] = [
        ("sin-phi", "sin_phi", "sin φ mobilised"),
        (
            "volumetric-strain",
            "volumetric_strain",
            "volumetric strain (contraction +)",
        ),
        ("coordination", "coordination", "coordination number"),
        ("anisotropy-a", "a", "contact-normal anisotropy a"),
        ("anisotropy-an", "a_n", "normal-force anisotropy aₙ"),
        ("anisotropy-at", "a_t", "tangential-force anisotropy aₜ"),
        (
            "stress-force-fabric",
            "sin_phi_sff",
            "sin φ: measured and stress–force–fabric",
        ),
    ];
    for (file, column, title) in plots {
        let mut series = vec![
            (format!("A: {column}"), a.shear_series(column)),
            (format!("B: {column}"), b.shear_series(column)),
        ];
        if column == "sin_phi_sff" {
            series.push(("A: sin_phi".to_owned(), a.shear_series("sin_phi")));
            series.push(("B: sin_phi".to_owned(), b.shear_series("sin_phi")));
        }
        line_plot(
            &out.join(format!("{file}.svg")),
            title,
            AXIAL_STRAIN_LABEL,
            &series,
        )?;
    }
    let breakage: Vec<(String, Vec<(f64, f64)>)> =
        ["broken_tension", "broken_compression", "broken_shear"]
            .iter()
            .map(|c| (format!("B: {c} (% of bonds)"), percent_of_bonds(&b, c)))
            .collect();
    line_plot(
        &out.join("breakage.svg"),
        "broken bonds by mode, % of all bonds",
        AXIAL_STRAIN_LABEL,
        &breakage,
    )?;
    let text = comparison(&a, &b, out, report);
    std::fs::write(report, text).map_err(|e| format!("{}: {e}", report.display()))
}

/// Runs every scene to the end of its test, each on its own thread; the tests in order.
pub fn run_all(scenes: &[scene::Scene]) -> Result<Vec<Test>, String> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|scene| scope.spawn(move || run_to_end(scene)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a run panicked".to_owned()))
            })
            .collect()
    })
}

/// Runs a biaxial scene until its test is done.
fn run_to_end(scene: &scene::Scene) -> Result<Test, String> {
    let mut simulation = Simulation::new(scene);
    while !simulation.finished() {
        simulation
            .advance()
            .map_err(|e| format!("{}: {e}", scene.name))?;
    }
    Ok(Test {
        name: scene.name.clone(),
        history: simulation.history,
    })
}

fn percent_of_bonds(test: &Test, column: &str) -> Vec<(f64, f64)> {
    let total = test.shear_series("bonds_total");
    test.shear_series(column)
        .into_iter()
        .zip(total)
        .map(|((e, n), (_, all))| (e, if all > 0.0 { 100.0 * n / all } else { 0.0 }))
        .collect()
}

/// A statement of the paper, what we measured, and whether they agree.
struct Check {
    statement: &'static str,
    measured: String,
    verdict: Option<bool>,
    reason: String,
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

fn peak(series: &[(f64, f64)]) -> (f64, f64) {
    series
        .iter()
        .copied()
        .fold((0.0, f64::NEG_INFINITY), |best, p| {
            if p.1 > best.1 { p } else { best }
        })
}

/// Mean of the last third of a series (the plateau).
fn plateau(series: &[(f64, f64)]) -> f64 {
    mean(series[2 * series.len() / 3..].iter().map(|p| p.1))
}

/// Checks the paper's statements on the two histories and writes the Markdown report.
fn comparison(a: &Test, b: &Test, plots: &Path, report: &Path) -> String {
    let (a_sin, b_sin) = (a.shear_series("sin_phi"), b.shear_series("sin_phi"));
    let (a_peak_strain, a_peak) = peak(&a_sin);
    let b_plateau = plateau(&b_sin);
    let (_, b_peak) = peak(&b_sin);
    let ev_end = |t: &Test| {
        t.at_end_of(Stage::Shear, "volumetric_strain")
            .unwrap_or(f64::NAN)
    };
    let z_start = |t: &Test| {
        t.shear_series("coordination")
            .first()
            .map_or(f64::NAN, |p| p.1)
    };
    let z_end = |t: &Test| {
        t.at_end_of(Stage::Shear, "coordination")
            .unwrap_or(f64::NAN)
    };
    let broken = |t: &Test, stage: Stage, column: &str| t.at_end_of(stage, column).unwrap_or(0.0);
    let total_broken = |stage: Stage| {
        ["broken_tension", "broken_compression", "broken_shear"]
            .iter()
            .map(|c| broken(b, stage, c))
            .sum::<f64>()
    };
    let all_broken = total_broken(Stage::Shear);
    let no_breakage = "no bond of B broke: bond section stresses stay of the order of σ₃, far below σ_t = 35 MPa (see below)";
    let utilisation = |stage: Stage| {
        let values = b.history.column("bond_utilisation_max").unwrap_or_default();
        (0..values.len())
            .filter(|&k| b.history.stage(k) == Some(stage))
            .map(|k| values[k])
            .fold(0.0, f64::max)
    };
    let (in_confinement, in_shear) = (
        utilisation(Stage::Compaction).max(utilisation(Stage::Confinement)),
        utilisation(Stage::Shear),
    );
    let sff = |t: &Test| {
        let measured = t.shear_series("sin_phi");
        let estimate = t.shear_series("sin_phi_sff");
        mean(
            measured
                .iter()
                .zip(&estimate)
                .filter(|(m, _)| m.0 > 0.01)
                .map(|(m, e)| (m.1 - e.1).abs()),
        )
    };
    let mean_of = |t: &Test, column: &str| mean(t.shear_series(column).iter().map(|p| p.1));
    let mut checks = vec![
        Check {
            statement: "Test A: sin φ rises quickly to a peak of about 0.6 (0.50–0.70)",
            measured: format!("peak {a_peak:.3} at ε_a = {:.1} %", 100.0 * a_peak_strain),
            verdict: Some((0.5..=0.7).contains(&a_peak)),
            reason: format!("the peak comes at ε_a = {:.1} %; whether that is \"quickly\" is for the plot", 100.0 * a_peak_strain),
        },
        Check {
            statement: "Test B: sin φ rises gradually to a plateau just under 0.5, at least 0.05 below A's peak",
            measured: format!("B peak {b_peak:.3}, plateau (last third of shear) {b_plateau:.3}; A peak − B plateau = {:.3}", a_peak - b_plateau),
            verdict: Some(a_peak - b_plateau >= 0.05),
            reason: if all_broken == 0.0 { format!("B is softer (its particles are bonded clusters) but {no_breakage}") } else { String::new() },
        },
        Check {
            statement: "A dilates more than B (ε_v at the end of shear lower for A, contraction positive)",
            measured: format!("ε_v end: A {:.4}, B {:.4}", ev_end(a), ev_end(b)),
            verdict: Some(ev_end(a) < ev_end(b)),
            reason: String::new(),
        },
        Check {
            statement: "Coordination number lower in B than in A at the start of shear (about ¾)",
            measured: format!("Z at start of shear: A {:.2}, B {:.2}", z_start(a), z_start(b)),
            verdict: Some(z_start(b) < z_start(a)),
            reason: "Z counts contacts between particles (clusters); a B particle touches its neighbours through several sub-particles, so each neighbour counts several times".to_owned(),
        },
        Check {
            statement: "A's coordination number falls during shear",
            measured: format!("A: Z {:.2} → {:.2}", z_start(a), z_end(a)),
            verdict: Some(z_end(a) < z_start(a)),
            reason: String::new(),
        },
        Check {
            statement: "B's coordination number stays about constant or grows during shear",
            measured: format!("B: Z {:.2} → {:.2}", z_start(b), z_end(b)),
            verdict: Some(z_end(b) >= 0.95 * z_start(b)),
            reason: String::new(),
        },
        Check {
            statement: "Anisotropies a, aₙ, aₜ smaller in B than in A",
            measured: format!(
                "means over shear — a: A {:.3}, B {:.3}; aₙ: A {:.3}, B {:.3}; aₜ: A {:.3}, B {:.3}",
                mean_of(a, "a"), mean_of(b, "a"), mean_of(a, "a_n"), mean_of(b, "a_n"), mean_of(a, "a_t"), mean_of(b, "a_t")
            ),
            verdict: Some(["a", "a_n", "a_t"].iter().all(|c| mean_of(b, c) < mean_of(a, c))),
            reason: String::new(),
        },
        Check {
            statement: "The stress–force–fabric estimate tracks the measured sin φ (mean \\|difference\\| ≤ 0.05 for ε_a > 1 %), both tests",
            measured: format!("mean \\|sin φ − sin φ_SFF\\|: A {:.3}, B {:.3}", sff(a), sff(b)),
            verdict: Some(sff(a) <= 0.05 && sff(b) <= 0.05),
            reason: String::new(),
        },
    ];
    let breakage_statements = [
        "Next to no compression failures (≤ 5 % of broken bonds)",
        "Shear failures dominate during confinement",
        "Tension failures grow through shear",
        "The breakage rate is highest early",
    ];
    if all_broken == 0.0 {
        for statement in breakage_statements {
            checks.push(Check {
                statement,
                measured: "0 broken bonds".to_owned(),
                verdict: None,
                reason: no_breakage.to_owned(),
            });
        }
    } else {
        let compression = broken(b, Stage::Shear, "broken_compression");
        let confinement_shear = broken(b, Stage::Confinement, "broken_shear");
        let confinement_all = total_broken(Stage::Confinement);
        let tension = b.shear_series("broken_tension");
        let total = b.shear_series("bonds_total");
        let rate = |from: usize, to: usize| {
            let sum = |k: usize| {
                ["broken_tension", "broken_compression", "broken_shear"]
                    .iter()
                    .map(|c| b.shear_series(c).get(k).map_or(0.0, |p| p.1))
                    .sum::<f64>()
            };
            sum(to.min(total.len().saturating_sub(1))) - sum(from)
        };
        let n = total.len();
        checks.push(Check {
            statement: breakage_statements[0],
            measured: format!(
                "{compression} of {all_broken} ({:.1} %)",
                100.0 * compression / all_broken
            ),
            verdict: Some(compression <= 0.05 * all_broken),
            reason: String::new(),
        });
        checks.push(Check {
            statement: breakage_statements[1],
            measured: format!(
                "shear {confinement_shear} of {confinement_all} broken by the end of confinement"
            ),
            verdict: Some(confinement_all > 0.0 && 2.0 * confinement_shear > confinement_all),
            reason: String::new(),
        });
        checks.push(Check {
            statement: breakage_statements[2],
            measured: format!(
                "tension {} at the start of shear → {} at the end",
                tension.first().map_or(0.0, |p| p.1),
                tension.last().map_or(0.0, |p| p.1)
            ),
            verdict: Some(
                tension.last().map_or(0.0, |p| p.1) > tension.first().map_or(0.0, |p| p.1),
            ),
            reason: String::new(),
        });
        checks.push(Check {
            statement: breakage_statements[3],
            measured: format!(
                "breaks in the first / last third of shear: {} / {}",
                rate(0, n / 3),
                rate(2 * n / 3, n - 1)
            ),
            verdict: Some(rate(0, n / 3) > rate(2 * n / 3, n - 1)),
            reason: String::new(),
        });
    }
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# The paper's biaxial tests: our results beside its statements\n"
    );
    let _ = writeln!(
        text,
        "Written by `cargo run --release -- compare-paper --out {} --report {}` from the presets `{}` and `{}`. \
         The plots (against the axial strain, shear stage) are in `{}/`.\n",
        plots.display(),
        report.display(),
        a.name,
        b.name,
        plots.display()
    );
    let _ = writeln!(
        text,
        "| statement (paper §5–§6) | measured | verdict | reason |"
    );
    let _ = writeln!(text, "| --- | --- | --- | --- |");
    for c in &checks {
        let verdict = match c.verdict {
            Some(true) => "agrees",
            Some(false) => "disagrees",
            None => "not testable",
        };
        let _ = writeln!(
            text,
            "| {} | {} | {verdict} | {} |",
            c.statement, c.measured, c.reason
        );
    }
    let _ = writeln!(
        text,
        "\n## Why B does not break\n\n\
         A bond carries the contact forces of its sub-particles across a whole common edge, so its \
         section stresses σ = F_n/(L_b·t), σ_b = 6|M|/(L_b²·t), τ = |F_s|/(L_b·t) are of the order \
         of the confining stress: in `{}` the largest stress/strength ratio of any bond (column \
         `bond_utilisation_max`) was {in_confinement:.3} up to the end of confinement and \
         {in_shear:.3} during shear, with the strengths of Table 2 (σ_t = 35, σ_c = 350, \
         c = 75 MPa). The paper reports most of its breakage during \
         confinement at 2 MPa, which needs ratios above 1. The ratio does not depend on the grain \
         size or the thickness (both the contact forces and the bond sections scale with d·t), \
         and shorter bonds do not change it much (corner cracks cutting off tips with \
         `[cutting] corner_size = [0.12, 0.3]` raised the largest ratio only to 0.17 in \
         confinement, and needed a 5× smaller time step than the paper's). `crumble strength-study` (docs/strength-study.md) divides all strengths \
         by a factor: breakage in confinement starts near a factor of 16, and even at 32 the \
         failures are mostly tension and next to no shear, while the paper's confinement breakage \
         is mostly shear. So the paper's bond stresses are defined differently from DESIGN §3 \
         (Table 2 lists a modulus E among the breakage parameters, which suggests stresses from \
         bond deformation), and its definition is in the cited thesis, not in the paper. Until \
         that is settled, B differs from A only in that its particles are bonded clusters \
         (slightly softer), and the breakage statements cannot be tested.\n\n\
         ## Coordination number\n\n\
         Z = 2·N_c/N_p counts contacts between different particles (clusters of sub-particles). A \
         particle of B meets a neighbour through several sub-particles, each a contact, so B's Z \
         is higher than A's; the paper's three quarters suggests it counted differently (e.g. one \
         contact per pair of particles).\n",
        b.name
    );
    text
}

//! `crumble compare-paper`: runs the paper's tests A and B, plots them against each other and
//! checks the paper's statements (§5–§6) on the results.
//!
//! Everything the report says of the runs is computed from that invocation's histories: each
//! measured value, each verdict and each reason. The statements quote the paper; the criteria
//! that turn a statement into a verdict are the constants below, and the statement's text
//! shows them.

use std::fmt::Write as _;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

use super::batch::{Test, run_each, state_flag, stop_tests_on_ctrl_c, stopped_by_ctrl_c};
use crate::analysis::biaxial::{
    A, A_N, A_T, BOND_UTILISATION_MAX, COORDINATION, COORDINATION_SUBPARTICLE, SIN_PHI,
    SIN_PHI_SFF, VOLUMETRIC_STRAIN,
};
use crate::analysis::gradation::sieves_for;
use crate::analysis::record::{BONDS_TOTAL, broken_name};
use crate::export::csv::write_history;
use crate::export::svg::{Series, line_plot};
use crate::export::{create_folder, make_room_for, to_file, write_file};
use crate::protocol::Stage;
use crate::scene;
use crate::sim::BreakMode;

/// The horizontal axis of every plot.
const AXIAL_STRAIN_LABEL: &str = "axial strain ε_a";

/// The range of A's peak sin φ that counts as the paper's "about 0.6".
const A_PEAK: RangeInclusive<f64> = 0.5..=0.7;
/// How far B's plateau must lie below A's peak.
const PLATEAU_GAP: f64 = 0.05;
/// The share of its value at the start of shear that B's coordination number keeps at least,
/// for "about constant".
const KEPT_COORDINATION: f64 = 0.95;
/// The largest mean |sin φ − sin φ_SFF| for "tracks".
const SFF_TOLERANCE: f64 = 0.05;
/// The stress–force–fabric comparison starts at this axial strain (the first rows of shear
/// are transient).
const SFF_FROM_STRAIN: f64 = 0.01;
/// The largest share of the broken bonds that are compression failures, for "next to none".
const COMPRESSION_SHARE: f64 = 0.05;
/// "Tension failures grow through shear": by at least this share of all bonds (the paper's grow
/// from about 13 % to just under 40 % of them).
const TENSION_GROWTH: f64 = 0.05;
/// The paper's ratio of B's coordination number to A's ("about ¾"), which picks the
/// definition of Z that its numbers fit.
const PAPER_Z_RATIO: f64 = 0.75;

/// What `compare-paper` was asked for.
#[derive(Clone, Debug)]
pub struct Options {
    /// Folder for the plots.
    pub out: PathBuf,
    /// The comparison table.
    pub report: PathBuf,
    /// The small, fast variants of the two tests.
    pub small: bool,
    /// A folder for each test's history (`<scene>.csv`), if wanted.
    pub histories: Option<PathBuf>,
    /// A folder keeping each test's state, to go on from after Ctrl-C, if wanted
    /// ([`super::batch::run_kept`]).
    pub state: Option<PathBuf>,
}

/// Runs `paper-a` and `paper-b` (or their small variants) side by side, writes the SVG plots
/// into `out`, the comparison table to `report` and, if asked, the histories.
pub fn run(options: &Options) -> Result<(), String> {
    make_room_for(&options.report, "the report")?;
    create_folder(&options.out)?;
    if let Some(folder) = &options.histories {
        create_folder(folder)?;
    }
    let state = options.state.as_deref();
    // Before the state folder is made: once it is there, Ctrl-C keeps the tests' states.
    stop_tests_on_ctrl_c(state);
    if let Some(folder) = state {
        create_folder(folder)?;
    }
    let suffix = if options.small { "-small" } else { "" };
    let names = [format!("paper-a{suffix}"), format!("paper-b{suffix}")];
    let scenes = names
        .iter()
        .map(|name| scene::load(name).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let tests = run_each(&scenes, state);
    if let Some(stopped) = stopped_by_ctrl_c(
        state,
        ["test A", "test B"]
            .map(String::from)
            .into_iter()
            .zip(&tests),
    ) {
        return Err(stopped);
    }
    let mut tests = tests.into_iter().collect::<Result<Vec<_>, _>>()?;
    let b = tests.pop().ok_or("no test B")?;
    let a = tests.pop().ok_or("no test A")?;
    if let Some(folder) = &options.histories {
        for test in [&a, &b] {
            let path = folder.join(format!("{}.csv", test.name));
            to_file(&path, |w| write_history(w, &test.history))?;
        }
    }
    plots(&a, &b, &options.out)?;
    let text = report(&a, &b, options);
    write_file(&options.report, text)
}

/// Writes the plots of the shear stage of both tests into `out`.
fn plots(a: &Test, b: &Test, out: &Path) -> Result<(), String> {
    let plots: [(&str, &str, &str); 8] = [
        ("sin-phi", SIN_PHI, "sin φ mobilised"),
        (
            "volumetric-strain",
            VOLUMETRIC_STRAIN,
            "volumetric strain (contraction +)",
        ),
        (
            "coordination",
            COORDINATION,
            "coordination number (per particle)",
        ),
        (
            "coordination-subparticle",
            COORDINATION_SUBPARTICLE,
            "coordination number (per sub-particle)",
        ),
        ("anisotropy-a", A, "contact-normal anisotropy a"),
        ("anisotropy-an", A_N, "normal-force anisotropy aₙ"),
        ("anisotropy-at", A_T, "tangential-force anisotropy aₜ"),
        (
            "stress-force-fabric",
            SIN_PHI_SFF,
            "sin φ: measured and stress–force–fabric",
        ),
    ];
    for (file, column, title) in plots {
        let mut series: Vec<Series> = vec![
            (format!("A: {column}"), a.shear_series(column)),
            (format!("B: {column}"), b.shear_series(column)),
        ];
        if column == SIN_PHI_SFF {
            series.push((format!("A: {SIN_PHI}"), a.shear_series(SIN_PHI)));
            series.push((format!("B: {SIN_PHI}"), b.shear_series(SIN_PHI)));
        }
        line_plot(
            &out.join(format!("{file}.svg")),
            title,
            AXIAL_STRAIN_LABEL,
            &series,
        )?;
    }
    let breakage: Vec<Series> = BreakMode::ALL
        .iter()
        .map(|&mode| {
            let column = broken_name(mode);
            let label = format!("B: {column} (% of bonds)");
            (label, percent_of_bonds(b, &column))
        })
        .collect();
    line_plot(
        &out.join("breakage.svg"),
        "broken bonds by mode, % of all bonds",
        AXIAL_STRAIN_LABEL,
        &breakage,
    )?;
    gradation_plot(b, &out.join("gradation.svg"))
}

/// B's gradation curves (% passing against the sieve opening, mm) of the base particles, at
/// the end of each stage and at the end of the run.
fn gradation_plot(b: &Test, path: &Path) -> Result<(), String> {
    let sieves = sieves_for(b.gradations.iter().map(|(_, g)| g));
    let series: Vec<Series> = b
        .gradations
        .iter()
        .map(|(when, g)| {
            let curve = g
                .curve(&sieves)
                .iter()
                .map(|&(d, p)| (1e3 * d, p))
                .collect();
            (format!("B: {when}"), curve)
        })
        .collect();
    line_plot(
        path,
        "gradation of B's particles: % passing (by mass)",
        "sieve opening, mm",
        &series,
    )
}

/// Column `column` over shear as a percentage of the bonds.
fn percent_of_bonds(test: &Test, column: &str) -> Vec<(f64, f64)> {
    let total = test.shear_series(BONDS_TOTAL);
    test.shear_series(column)
        .into_iter()
        .zip(total)
        .map(|((e, n), (_, all))| (e, if all > 0.0 { 100.0 * n / all } else { 0.0 }))
        .collect()
}

/// A statement of the paper, what we measured, and whether they agree (`None`: the runs
/// cannot tell), with the reason where there is more to say.
struct Check {
    statement: String,
    measured: String,
    verdict: Option<bool>,
    reason: String,
}

impl Check {
    fn new(statement: impl Into<String>, measured: String, verdict: Option<bool>) -> Self {
        Self {
            statement: statement.into(),
            measured,
            verdict,
            reason: String::new(),
        }
    }

    fn because(mut self, reason: String) -> Self {
        self.reason = reason;
        self
    }
}

/// The mean of `values` (NaN for none).
fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// The point of `series` with the largest value, (x, y).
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

/// The first x at which `series` reaches `fraction` of its peak value.
fn strain_to_reach(series: &[(f64, f64)], fraction: f64) -> f64 {
    let (_, top) = peak(series);
    series
        .iter()
        .find(|p| p.1 >= fraction * top)
        .map_or(f64::NAN, |p| p.0)
}

/// Every bond of `test` broken by the end of `stage`, all modes.
fn broken_by(test: &Test, stage: Stage) -> f64 {
    test.broken_at_end_of(stage).iter().sum()
}

/// The statements on sin φ: A's peak and B's plateau below it.
fn strength_checks(a: &Test, b: &Test) -> [Check; 2] {
    let (a_sin, b_sin) = (a.shear_series(SIN_PHI), b.shear_series(SIN_PHI));
    let (a_peak_strain, a_peak) = peak(&a_sin);
    let (_, b_peak) = peak(&b_sin);
    let b_plateau = plateau(&b_sin);
    let rise = |series: &[(f64, f64)]| 100.0 * strain_to_reach(series, 0.9);
    let broken = broken_by(b, Stage::Shear);
    let about_b = if broken == 0.0 {
        format!(
            "no bond of B broke, so its particles stayed bonded clusters throughout; \
             sin φ reached 90 % of its peak at ε_a = {:.1} % in A and {:.1} % in B",
            rise(&a_sin),
            rise(&b_sin)
        )
    } else {
        format!(
            "{broken:.0} bonds of B ({:.1} %) broke by the end of shear; sin φ reached 90 % \
             of its peak at ε_a = {:.1} % in A and {:.1} % in B",
            100.0 * broken / b.bonds().max(1.0),
            rise(&a_sin),
            rise(&b_sin)
        )
    };
    [
        Check::new(
            format!(
                "Test A: sin φ rises quickly to a peak of about 0.6 ({:.2}–{:.2})",
                A_PEAK.start(),
                A_PEAK.end()
            ),
            format!("peak {a_peak:.3} at ε_a = {:.1} %", 100.0 * a_peak_strain),
            Some(A_PEAK.contains(&a_peak)),
        )
        .because(format!(
            "the peak comes at ε_a = {:.1} %; whether that is \"quickly\" is for the plot",
            100.0 * a_peak_strain
        )),
        Check::new(
            format!(
                "Test B: sin φ rises gradually to a plateau just under 0.5, at least \
                 {PLATEAU_GAP} below A's peak"
            ),
            format!(
                "B peak {b_peak:.3}, plateau (last third of shear) {b_plateau:.3}; A peak − B \
                 plateau = {:.3}",
                a_peak - b_plateau
            ),
            Some(a_peak - b_plateau >= PLATEAU_GAP),
        )
        .because(about_b),
    ]
}

/// The statements on dilatancy and the coordination number.
fn structure_checks(a: &Test, b: &Test) -> [Check; 4] {
    let ev_end = |t: &Test| {
        t.at_end_of(Stage::Shear, VOLUMETRIC_STRAIN)
            .unwrap_or(f64::NAN)
    };
    // The paper's numbers (B about ¾ of A) pick the definition: per particle or per
    // sub-particle, whichever B/A at the start of shear lies closer to ¾.
    let start_of =
        |t: &Test, column: &str| t.shear_series(column).first().map_or(f64::NAN, |p| p.1);
    let ratio_of = |column: &str| start_of(b, column) / start_of(a, column);
    let (z_column, z_other) = if (ratio_of(COORDINATION_SUBPARTICLE) - PAPER_Z_RATIO).abs()
        < (ratio_of(COORDINATION) - PAPER_Z_RATIO).abs()
    {
        (COORDINATION_SUBPARTICLE, COORDINATION)
    } else {
        (COORDINATION, COORDINATION_SUBPARTICLE)
    };
    let definition = format!(
        "Z as `{z_column}`: B/A at the start of shear is {:.2} counted that way and {:.2} as          `{z_other}`, and the paper's is about {PAPER_Z_RATIO}",
        ratio_of(z_column),
        ratio_of(z_other)
    );
    let z_start = |t: &Test| start_of(t, z_column);
    let z_end = |t: &Test| t.at_end_of(Stage::Shear, z_column).unwrap_or(f64::NAN);
    let counted_by_pairs = match (a.pairs_at_shear_start, b.pairs_at_shear_start) {
        (Some(pa), Some(pb)) => format!(
            "a particle touches each neighbour at {:.2} contacts on average in A and {:.2} in \
             B; counting one contact per pair of touching particles, Z is A {:.2}, B {:.2} \
             (B/A = {:.2})",
            pa.contacts_per_pair(),
            pb.contacts_per_pair(),
            pa.z_of_pairs(),
            pb.z_of_pairs(),
            pb.z_of_pairs() / pa.z_of_pairs()
        ),
        _ => String::new(),
    };
    let counted_by_pairs = format!("{definition}; {counted_by_pairs}");
    [
        Check::new(
            "A dilates more than B (ε_v at the end of shear lower for A, contraction positive)",
            format!("ε_v end: A {:.4}, B {:.4}", ev_end(a), ev_end(b)),
            Some(ev_end(a) < ev_end(b)),
        ),
        Check::new(
            "Coordination number lower in B than in A at the start of shear (about ¾)",
            format!(
                "Z at start of shear: A {:.2}, B {:.2} (B/A = {:.2})",
                z_start(a),
                z_start(b),
                z_start(b) / z_start(a)
            ),
            Some(z_start(b) < z_start(a)),
        )
        .because(counted_by_pairs),
        Check::new(
            "A's coordination number falls during shear",
            format!("A: Z {:.2} → {:.2} (`{z_column}`)", z_start(a), z_end(a)),
            Some(z_end(a) < z_start(a)),
        ),
        Check::new(
            format!(
                "B's coordination number stays about constant or grows during shear (at least \
                 {KEPT_COORDINATION} of its start)"
            ),
            format!("B: Z {:.2} → {:.2} (`{z_column}`)", z_start(b), z_end(b)),
            Some(z_end(b) >= KEPT_COORDINATION * z_start(b)),
        ),
    ]
}

/// The statements on the anisotropies and the stress–force–fabric relation.
fn fabric_checks(a: &Test, b: &Test) -> [Check; 2] {
    let mean_of = |t: &Test, column: &str| mean(t.shear_series(column).iter().map(|p| p.1));
    let sff = |t: &Test| {
        let measured = t.shear_series(SIN_PHI);
        let estimate = t.shear_series(SIN_PHI_SFF);
        mean(
            measured
                .iter()
                .zip(&estimate)
                .filter(|(m, _)| m.0 > SFF_FROM_STRAIN)
                .map(|(m, e)| (m.1 - e.1).abs()),
        )
    };
    let anisotropies = [(A, "a"), (A_N, "aₙ"), (A_T, "aₜ")];
    let means: Vec<String> = anisotropies
        .iter()
        .map(|&(column, symbol)| {
            format!(
                "{symbol}: A {:.3}, B {:.3}",
                mean_of(a, column),
                mean_of(b, column)
            )
        })
        .collect();
    let not_smaller: Vec<String> = anisotropies
        .iter()
        .filter(|&&(c, _)| mean_of(b, c) >= mean_of(a, c))
        .map(|&(c, symbol)| format!("{symbol} (B/A = {:.2})", mean_of(b, c) / mean_of(a, c)))
        .collect();
    let anisotropy_check = Check::new(
        "Anisotropies a, aₙ, aₜ smaller in B than in A",
        format!("means over shear — {}", means.join("; ")),
        Some(not_smaller.is_empty()),
    );
    [
        if not_smaller.is_empty() {
            anisotropy_check
        } else {
            anisotropy_check.because(format!("not smaller in B: {}", not_smaller.join(", ")))
        },
        Check::new(
            format!(
                "The stress–force–fabric estimate tracks the measured sin φ (mean \\|difference\\| \
                 ≤ {SFF_TOLERANCE} for ε_a > {} %), both tests",
                100.0 * SFF_FROM_STRAIN
            ),
            format!(
                "mean \\|sin φ − sin φ_SFF\\|: A {:.3}, B {:.3}",
                sff(a),
                sff(b)
            ),
            Some(sff(a) <= SFF_TOLERANCE && sff(b) <= SFF_TOLERANCE),
        ),
    ]
}

/// The largest bond utilisation of `test` up to the end of confinement and during shear.
fn utilisation(test: &Test) -> (f64, f64) {
    (
        test.largest_in(
            &[Stage::Compaction, Stage::Confinement],
            BOND_UTILISATION_MAX,
        ),
        test.largest_in(&[Stage::Shear], BOND_UTILISATION_MAX),
    )
}

/// The statements on B's breakage (not testable when no bond broke).
fn breakage_checks(b: &Test) -> Vec<Check> {
    let statements = [
        format!(
            "Next to no compression failures (at most {:.0} % of broken bonds)",
            100.0 * COMPRESSION_SHARE
        ),
        "Shear failures dominate during confinement".to_owned(),
        format!(
            "Tension failures grow through shear (by at least {:.0} % of the bonds)",
            100.0 * TENSION_GROWTH
        ),
        "The breakage rate is highest early".to_owned(),
    ];
    let all_broken = broken_by(b, Stage::Shear);
    if all_broken == 0.0 {
        let (in_confinement, in_shear) = utilisation(b);
        let reason = format!(
            "no bond of B broke: the largest stress/strength ratio of any bond was \
             {in_confinement:.3} up to the end of confinement and {in_shear:.3} during shear \
             (a bond breaks above 1)"
        );
        return statements
            .into_iter()
            .map(|s| Check::new(s, "0 broken bonds".to_owned(), None).because(reason.clone()))
            .collect();
    }
    let bonds = b.bonds();
    let [_, compression, _] = b.broken_at_end_of(Stage::Shear);
    let [_, _, confinement_shear] = b.broken_at_end_of(Stage::Confinement);
    let confinement_all = broken_by(b, Stage::Confinement);
    let tension = b.shear_series(&broken_name(BreakMode::Tension));
    let (tension_start, tension_end) = (
        tension.first().map_or(0.0, |p| p.1),
        tension.last().map_or(0.0, |p| p.1),
    );
    // Bonds broken in shear between two of its rows.
    let all: Vec<f64> = {
        let by_mode: Vec<Vec<(f64, f64)>> = BreakMode::ALL
            .iter()
            .map(|&m| b.shear_series(&broken_name(m)))
            .collect();
        (0..tension.len())
            .map(|k| by_mode.iter().map(|s| s[k].1).sum())
            .collect()
    };
    let n = all.len();
    let between = |from: usize, to: usize| match n {
        0 => 0.0,
        _ => all[to.min(n - 1)] - all[from.min(n - 1)],
    };
    let (early, late) = (between(0, n / 3), between(2 * n / 3, n - 1));
    let [
        compression_statement,
        confinement_statement,
        tension_statement,
        rate_statement,
    ] = statements;
    vec![
        Check::new(
            compression_statement,
            format!(
                "{compression:.0} of {all_broken:.0} ({:.1} %)",
                100.0 * compression / all_broken
            ),
            Some(compression <= COMPRESSION_SHARE * all_broken),
        ),
        Check::new(
            confinement_statement,
            format!(
                "shear {confinement_shear:.0} of {confinement_all:.0} broken by the end of \
                 confinement"
            ),
            (confinement_all > 0.0).then_some(2.0 * confinement_shear > confinement_all),
        )
        .because(if confinement_all > 0.0 {
            String::new()
        } else {
            "no bond broke before shear".to_owned()
        }),
        Check::new(
            tension_statement,
            format!(
                "tension {tension_start:.0} at the start of shear → {tension_end:.0} at the end \
                 (+{:.1} % of the {bonds:.0} bonds)",
                100.0 * (tension_end - tension_start) / bonds.max(1.0)
            ),
            Some(tension_end - tension_start >= TENSION_GROWTH * bonds),
        ),
        Check::new(
            rate_statement,
            format!("breaks in the first / last third of shear: {early:.0} / {late:.0}"),
            (n > 0 && early + late > 0.0).then_some(early > late),
        ),
    ]
}

/// The Markdown report: how it was made, the table of statements, and notes computed from
/// the runs.
fn report(a: &Test, b: &Test, options: &Options) -> String {
    let mut checks = Vec::new();
    checks.extend(strength_checks(a, b));
    checks.extend(structure_checks(a, b));
    checks.extend(fabric_checks(a, b));
    checks.extend(breakage_checks(b));
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# The paper's biaxial tests: our results beside its statements\n"
    );
    let _ = writeln!(
        text,
        "Written by `cargo run --release -- compare-paper{} --out {} --report {}{}` from the \
         presets `{}` and `{}`. The plots (against the axial strain, shear stage) are in `{}/`. \
         Every measured value, verdict and reason below is computed from the histories of that \
         run.\n",
        if options.small { " --small" } else { "" },
        options.out.display(),
        options.report.display(),
        state_flag(options.state.as_deref()),
        a.name,
        b.name,
        options.out.display()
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
    text.push_str(&breakage_note(b));
    text
}

/// What the report says of B's breakage beside the table: the breaks by stage and mode, or,
/// when no bond broke, how close the bonds came and with which strengths.
fn breakage_note(b: &Test) -> String {
    let bonds = b.bonds().max(1.0);
    if broken_by(b, Stage::Shear) == 0.0 {
        let (in_confinement, in_shear) = utilisation(b);
        let s = &b.strength;
        return format!(
            "\n## Why B does not break\n\n\
             No bond of `{}` broke. The largest ratio of a bond's stress to its strength over all \
             bonds and all three criteria (column `{BOND_UTILISATION_MAX}`) was \
             {in_confinement:.3} up to the end of confinement and {in_shear:.3} during shear, \
             with the scene's strengths σ_t = {} MPa, σ_c = {} MPa, c = {} MPa and μ_b = {}; a \
             bond breaks when a ratio exceeds 1. `crumble strength-study` \
             (docs/strength-study.md) runs a test with its strengths divided by factors.\n",
            b.name,
            s.tensile / 1e6,
            s.compressive / 1e6,
            s.cohesion / 1e6,
            s.friction
        );
    }
    let mut text = format!(
        "\n## Breakage of B\n\n\
         Broken bonds of `{}` by mode, count (percent of its {bonds:.0} bonds):\n\n\
         | at the end of | tension | compression | shear |\n| --- | --- | --- | --- |\n",
        b.name
    );
    for stage in [Stage::Compaction, Stage::Confinement, Stage::Shear] {
        let cells: Vec<String> = b
            .broken_at_end_of(stage)
            .iter()
            .map(|n| format!("{n:.0} ({:.1} %)", 100.0 * n / bonds))
            .collect();
        let _ = writeln!(text, "| {} | {} |", stage.name(), cells.join(" | "));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::History;
    use crate::analysis::biaxial::AXIAL_STRAIN;
    use crate::analysis::column::ColumnInfo;
    use crate::analysis::history::STAGE;
    use crate::sim::BondStrength;

    /// A test whose history has the stage, axial strain, bond count, broken bonds by mode and
    /// bond utilisation, one row per entry of `rows`: (stage, ε_a, [tension, compression,
    /// shear], utilisation), with 100 bonds.
    fn test_of(rows: &[(Stage, f64, [f64; 3], f64)]) -> Test {
        let names = [
            STAGE.to_owned(),
            AXIAL_STRAIN.to_owned(),
            BONDS_TOTAL.to_owned(),
            broken_name(BreakMode::Tension),
            broken_name(BreakMode::Compression),
            broken_name(BreakMode::Shear),
            BOND_UTILISATION_MAX.to_owned(),
        ];
        let rows = rows
            .iter()
            .map(|&(stage, strain, [t, c, s], utilisation)| {
                let row = vec![stage as u8 as f64, strain, 100.0, t, c, s, utilisation];
                (stage, row)
            })
            .collect();
        test_with(&names, rows)
    }

    /// A test whose history has the columns `names` and the rows `rows` (stage, values).
    fn test_with(names: &[impl AsRef<str>], rows: Vec<(Stage, Vec<f64>)>) -> Test {
        let columns = names
            .iter()
            .map(|name| ColumnInfo {
                name: name.as_ref().to_owned().into(),
                unit: "",
                doc: "".into(),
            })
            .collect();
        let mut history = History::new(columns);
        for (stage, row) in rows {
            history.push(row, Some(stage));
        }
        Test {
            name: "synthetic".to_owned(),
            strength: BondStrength::PAPER,
            history,
            pairs_at_shear_start: None,
            gradations: Vec::new(),
            failures: Vec::new(),
        }
    }

    /// A test whose shear stage has two history rows with these mean anisotropies a, aₙ, aₜ
    /// (and sin φ equal to its estimate).
    fn fabric_test([a, a_n, a_t]: [f64; 3]) -> Test {
        let names = [STAGE, AXIAL_STRAIN, A, A_N, A_T, SIN_PHI, SIN_PHI_SFF];
        let rows = [0.0, 0.1]
            .map(|strain| {
                let row = vec![Stage::Shear as u8 as f64, strain, a, a_n, a_t, 0.5, 0.5];
                (Stage::Shear, row)
            })
            .to_vec();
        test_with(&names, rows)
    }

    /// The anisotropy statement agrees only when all three are smaller in B; when it does not,
    /// the reason names each one that is not, with its ratio B/A.
    #[test]
    fn anisotropy_reason_names_what_is_not_smaller() {
        let a = fabric_test([0.1, 0.5, 0.3]);
        let smaller = fabric_checks(&a, &fabric_test([0.05, 0.4, 0.2]));
        assert_eq!(smaller[0].verdict, Some(true));
        assert!(smaller[0].reason.is_empty(), "{}", smaller[0].reason);
        let mixed = fabric_checks(&a, &fabric_test([0.14, 0.4, 0.36]));
        assert_eq!(mixed[0].verdict, Some(false));
        assert_eq!(
            mixed[0].reason,
            "not smaller in B: a (B/A = 1.40), aₜ (B/A = 1.20)"
        );
    }

    fn verdicts(checks: &[Check]) -> Vec<Option<bool>> {
        checks.iter().map(|c| c.verdict).collect()
    }

    /// Without a broken bond, the four breakage statements are not testable, and the reason
    /// gives the largest utilisation before and during shear.
    #[test]
    fn breakage_without_breaks_is_not_testable_and_says_how_close_the_bonds_came() {
        let b = test_of(&[
            (Stage::Compaction, 0.0, [0.0; 3], 0.05),
            (Stage::Confinement, 0.0, [0.0; 3], 0.125),
            (Stage::Shear, 0.0, [0.0; 3], 0.2),
            (Stage::Shear, 0.1, [0.0; 3], 0.375),
        ]);
        let checks = breakage_checks(&b);
        assert_eq!(verdicts(&checks), [None; 4]);
        assert!(checks[0].reason.contains("0.125"), "{}", checks[0].reason);
        assert!(checks[0].reason.contains("0.375"), "{}", checks[0].reason);
        assert!(breakage_note(&b).contains("Why B does not break"));
    }

    /// With breaks, each verdict follows the counts: 1 compression failure of 20 (5 %: next to
    /// none), shear 3 of 4 broken by the end of confinement (dominant), tension 1 → 15 of 100 bonds
    /// (growing), and 12 of the 16 breaks in shear in its first third (highest early). With
    /// the counts the other way, each verdict turns.
    #[test]
    fn breakage_verdicts_follow_the_counts() {
        let shear = |strain: f64, counts: [f64; 3]| (Stage::Shear, strain, counts, 0.5);
        let b = test_of(&[
            (Stage::Compaction, 0.0, [0.0; 3], 0.5),
            (Stage::Confinement, 0.0, [1.0, 0.0, 3.0], 0.5),
            shear(0.0, [1.0, 0.0, 3.0]),
            shear(0.05, [13.0, 0.0, 3.0]),
            shear(0.1, [14.0, 0.0, 3.0]),
            shear(0.15, [15.0, 1.0, 4.0]),
        ]);
        assert_eq!(verdicts(&breakage_checks(&b)), [Some(true); 4]);
        assert!(breakage_note(&b).contains("| shear | 15 (15.0 %) | 1 (1.0 %) | 4 (4.0 %) |"));

        let b = test_of(&[
            (Stage::Compaction, 0.0, [0.0; 3], 0.5),
            (Stage::Confinement, 0.0, [3.0, 0.0, 1.0], 0.5),
            shear(0.0, [3.0, 0.0, 1.0]),
            shear(0.05, [3.0, 1.0, 1.0]),
            shear(0.1, [3.0, 2.0, 1.0]),
            shear(0.15, [3.0, 12.0, 1.0]),
        ]);
        assert_eq!(verdicts(&breakage_checks(&b)), [Some(false); 4]);
    }

    /// Bonds broken only in shear leave "shear failures dominate during confinement" not
    /// testable.
    #[test]
    fn no_breaks_before_shear_leave_the_confinement_statement_open() {
        let b = test_of(&[
            (Stage::Confinement, 0.0, [0.0; 3], 0.5),
            (Stage::Shear, 0.0, [0.0; 3], 0.5),
            (Stage::Shear, 0.15, [2.0, 0.0, 0.0], 0.5),
        ]);
        let checks = breakage_checks(&b);
        assert_eq!(checks[1].verdict, None);
        assert_eq!(checks[1].reason, "no bond broke before shear");
    }
}

//! `crumble mode-study`: why tension failures do not grow through shear. A breakable biaxial
//! scene is run to the end of its test as it is and with one model choice changed at a time
//! (the cut pattern, the size of the pieces, the glue's width and stiffness), and the mix of
//! failure modes by stage is tabulated, with how close each shear failure came to failing in
//! tension (the mode attribution) and whether its glue was in tension at all.
//!
//! Every figure of the report comes from the runs of that invocation.

use std::fmt::Write as _;
use std::path::Path;

use super::batch::{
    Failure, Test, each_on_its_thread, run_kept, state_flag, stop_tests_on_ctrl_c,
    stopped_by_ctrl_c,
};
use crate::analysis::biaxial::SIN_PHI;
use crate::analysis::wedging::WEDGE_REACH;
use crate::protocol::Stage;
use crate::scene::{self, FieldPath, Scene, overrides};
use crate::sim::{BreakMode, FailureCriterion};

/// A tension utilisation at or above this, at a shear failure, makes it a near tie between the
/// two modes.
const NEAR_TIE: f64 = 0.8;

/// A run not over after this many steps is reported as such (a sample whose loose fragments
/// keep compaction from ending): about four times the steps of `paper-b-small`'s whole test.
const MAX_STEPS: u64 = 300_000;

/// One change of the scene: its name, what it tests, and the fields it sets.
struct Variant {
    name: String,
    tests: &'static str,
    set: Vec<(FieldPath, toml::Value)>,
}

/// The field `table.field`.
fn field(table: &str, field: &str) -> FieldPath {
    FieldPath::key(table).field(field)
}

/// The scene as it is, then each change of one model choice.
fn variants(base: &Scene) -> Vec<Variant> {
    let lambda = base.spec.bonds.patch_fraction;
    let pieces = base.spec.cutting.pieces as i64;
    let mut list = vec![
        Variant {
            name: "as the scene is".to_owned(),
            tests: "the reference",
            set: Vec::new(),
        },
        Variant {
            name: "through-splits only (`cutting.corner_fraction = 0`)".to_owned(),
            tests: "cut pattern: long cuts across the grain, loaded like a Brazilian disc",
            set: vec![(field("cutting", "corner_fraction"), toml::Value::Float(0.0))],
        },
        Variant {
            name: "corner cracks only (`cutting.corner_fraction = 1`)".to_owned(),
            tests: "cut pattern: short cuts that chip corners off",
            set: vec![(field("cutting", "corner_fraction"), toml::Value::Float(1.0))],
        },
        Variant {
            name: format!("larger pieces (`cutting.pieces = {}`)", (pieces - 1).max(2)),
            tests: "sub-particle size",
            set: vec![(
                field("cutting", "pieces"),
                toml::Value::Integer((pieces - 1).max(2)),
            )],
        },
        Variant {
            name: format!("smaller pieces (`cutting.pieces = {}`)", pieces + 1),
            tests: "sub-particle size",
            set: vec![(field("cutting", "pieces"), toml::Value::Integer(pieces + 1))],
        },
    ];
    if let Some(lambda) = lambda {
        list.push(Variant {
            name: format!(
                "a wider glue patch (`bonds.patch_fraction = {}`)",
                2.0 * lambda
            ),
            tests: "how much of the edge the glue holds, against its bending stress",
            set: vec![(
                field("bonds", "patch_fraction"),
                toml::Value::Float(2.0 * lambda),
            )],
        });
        list.push(Variant {
            name: "glue of the rock's modulus (`bonds.glue_stiffness = \"modulus\"`)".to_owned(),
            tests: "the glue's stiffness, hence its share of the edge's load",
            set: vec![(
                field("bonds", "glue_stiffness"),
                toml::Value::String("modulus".to_owned()),
            )],
        });
        list.push(Variant {
            name: "the joint's normal stress in the Coulomb term (`bonds.criterion = \"coulomb-joint\"`)"
                .to_owned(),
            tests: "σ_nc of the shear criterion: the glue's own, or with the contact part's pressure on the edge",
            set: vec![(
                field("bonds", "criterion"),
                toml::Value::String(FailureCriterion::CoulombJoint.name().to_owned()),
            )],
        });
    }
    list
}

/// Runs `scene_name` and each variant to the end of its test (each on its own thread) and
/// writes the report to `report`; with a folder `state`, each run keeps its state there
/// ([`run_kept`]).
pub fn run(scene_name: &str, report: &Path, state: Option<&Path>) -> Result<(), String> {
    let (origin, text) = scene::read(scene_name).map_err(|e| e.to_string())?;
    let base = scene::from_toml(&origin, &text).map_err(|e| e.to_string())?;
    if base.world.bonds().is_empty() || base.biaxial.is_none() {
        return Err(format!(
            "{scene_name}: the mode study needs a breakable biaxial scene (bonds and [biaxial])"
        ));
    }
    crate::export::make_room_for(report, "the report")?;
    // Before the state folder is made: once it is there, Ctrl-C keeps the tests' states.
    stop_tests_on_ctrl_c(state);
    if let Some(folder) = state {
        crate::export::create_folder(folder)?;
    }
    let variants = variants(&base);
    let scenes: Vec<Result<Scene, String>> = variants
        .iter()
        .map(|v| {
            let changed = overrides::apply(&text, &v.set)?;
            scene::from_toml(&format!("{origin} ({})", v.name), &changed).map_err(|e| e.to_string())
        })
        .collect();
    let tests = each_on_its_thread(
        scenes
            .iter()
            .map(|scene| {
                move || {
                    scene
                        .as_ref()
                        .map_err(Clone::clone)
                        .and_then(|s| run_kept(s, MAX_STEPS, state))
                }
            })
            .collect(),
    );
    let labels = variants.iter().map(|v| v.name.clone());
    if let Some(stopped) = stopped_by_ctrl_c(state, labels.zip(&tests)) {
        return Err(stopped);
    }
    let text = write_report(scene_name, (report, state), &variants, &tests);
    crate::export::write_file(report, text)
}

/// Counts of failures by mode (in the order of [`BreakMode::ALL`]) among `failures`.
fn by_mode<'a>(failures: impl Iterator<Item = &'a Failure>) -> [usize; 3] {
    let mut counts = [0; 3];
    for f in failures {
        let k = BreakMode::ALL
            .iter()
            .position(|&m| m == f.mode)
            .unwrap_or(0);
        counts[k] += 1;
    }
    counts
}

/// `counts` as percentages of `bonds`, "T / C / S".
fn shares(counts: [usize; 3], bonds: f64) -> String {
    counts
        .map(|n| format!("{:.1}", 100.0 * n as f64 / bonds.max(1.0)))
        .join(" / ")
}

/// A share in % with one decimal, or "–" of nothing.
fn share_of(part: usize, whole: usize) -> String {
    if whole == 0 {
        "–".to_owned()
    } else {
        format!("{:.0} %", 100.0 * part as f64 / whole as f64)
    }
}

/// What the shear-stage failures of all runs, pooled (`[wedged, of which in tension, others, of
/// which in tension]`), say of wedging as the cause of tension failures.
fn wedging_verdict([wedged, wedged_tension, free, free_tension]: [usize; 4]) -> String {
    let rate = |part: usize, whole: usize| part as f64 / whole.max(1) as f64;
    let (with, without) = (rate(wedged_tension, wedged), rate(free_tension, free));
    let verdict = if wedged == 0 || free == 0 {
        "too few of one kind to compare"
    } else if with > without {
        "wedged bonds fail in tension more often: wedging opens cuts"
    } else {
        "wedged bonds fail in tension no more often than the others: wedging is not what \
         keeps tension failures from growing, or what would make them grow"
    };
    format!(
        "Wedging, all runs pooled: {wedged} of {} shear-stage failures were wedged; {:.1} % of \
         them failed in tension, against {:.1} % of the {free} others: {verdict}.",
        wedged + free,
        100.0 * with,
        100.0 * without,
    )
}

/// The Markdown report.
fn write_report(
    scene_name: &str,
    (report, state): (&Path, Option<&Path>),
    variants: &[Variant],
    tests: &[Result<Test, String>],
) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Failure modes of `{scene_name}` under one change at a time\n\n\
         Written by `cargo run --release -- mode-study --scene {scene_name} --report {}{}`. \
         Each row runs the whole test (compaction, confinement, shear) of the scene with the \
         one change named. Failures are percentages of all the sample's bonds, as tension / \
         compression / shear; \"in shear\" counts the failures during the shear stage only. \
         The paper (Fig. 5 as its text reads): about 13 / 0 / 35 at the start of shear, tension \
         growing to just under 40 by the end. Of the shear-stage failures in the shear mode: \
         the share whose tension utilisation (σ + σ_b)/σ_t was at least {NEAR_TIE} when they \
         failed (a near tie that the attribution, the larger ratio, gave to shear), and the share \
         whose glue was not pulled at all (σ ≤ 0: the pieces slid along the cut). Wedging: of all \
         the shear-stage failures, the share with a neighbour's contact on one of the two pieces \
         within {WEDGE_REACH} of the edge's length from a cut end (where a corner would pry the \
         cut open), and how many of those wedged failures, and of the others, were in tension: \
         were wedging what opens the cuts, the wedged ones would fail in tension more often.\n",
        report.display(),
        state_flag(state)
    );
    let _ = writeln!(
        text,
        "| change | tests | bonds | end of confinement | in shear | end of shear | \
         shear failures in shear: tension ≥ {NEAR_TIE} / σ ≤ 0 | \
         failures in shear: wedged; tension of the wedged / of the others | peak sin φ |"
    );
    let _ = writeln!(
        text,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    // The tension failures during shear of each run that finished, as a share of its bonds.
    let mut tension_in_shear: Vec<(&str, f64)> = Vec::new();
    // Shear-stage failures of all runs: [wedged, of which in tension, others, of which in
    // tension].
    let mut pooled = [0usize; 4];
    for (variant, test) in variants.iter().zip(tests) {
        let test = match test {
            Ok(test) => test,
            Err(e) => {
                let _ = writeln!(
                    text,
                    "| {} | {} | the run failed: {} | | | | | | |",
                    variant.name,
                    variant.tests,
                    e.replace('|', "/").replace('\n', " ")
                );
                continue;
            }
        };
        let bonds = test.bonds();
        let before_shear = test
            .failures
            .iter()
            .filter(|f| f.stage != Some(Stage::Shear));
        let in_shear: Vec<&Failure> = test
            .failures
            .iter()
            .filter(|f| f.stage == Some(Stage::Shear))
            .collect();
        let shear_mode: Vec<&&Failure> = in_shear
            .iter()
            .filter(|f| f.mode == BreakMode::Shear)
            .collect();
        let near_tie = shear_mode
            .iter()
            .filter(|f| f.utilisation.tension >= NEAR_TIE)
            .count();
        let unpulled = shear_mode
            .iter()
            .filter(|f| f.stresses.sigma <= 0.0)
            .count();
        let (wedged, free): (Vec<&Failure>, Vec<&Failure>) =
            in_shear.iter().partition(|f| f.wedged);
        let in_tension = |failures: &[&Failure]| {
            failures
                .iter()
                .filter(|f| f.mode == BreakMode::Tension)
                .count()
        };
        let wedging = format!(
            "{}; {} / {}",
            share_of(wedged.len(), in_shear.len()),
            share_of(in_tension(&wedged), wedged.len()),
            share_of(in_tension(&free), free.len())
        );
        for (k, n) in [
            wedged.len(),
            in_tension(&wedged),
            free.len(),
            in_tension(&free),
        ]
        .into_iter()
        .enumerate()
        {
            pooled[k] += n;
        }
        let in_shear_by_mode = by_mode(in_shear.iter().copied());
        tension_in_shear.push((&variant.name, in_shear_by_mode[0] as f64 / bonds.max(1.0)));
        let peak = test
            .shear_series(SIN_PHI)
            .iter()
            .map(|&(_, s)| s)
            .fold(f64::NAN, f64::max);
        let _ = writeln!(
            text,
            "| {} | {} | {bonds:.0} | {} | {} | {} | {} / {} | {wedging} | {peak:.3} |",
            variant.name,
            variant.tests,
            shares(by_mode(before_shear), bonds),
            shares(in_shear_by_mode, bonds),
            shares(by_mode(test.failures.iter()), bonds),
            share_of(near_tie, shear_mode.len()),
            share_of(unpulled, shear_mode.len()),
        );
    }
    if let Some((reference, others)) = tension_in_shear.split_first() {
        let best = others.iter().max_by(|a, b| a.1.total_cmp(&b.1));
        let _ = writeln!(
            text,
            "\nTension failures during shear: {:.1} % of the bonds {}{}.",
            100.0 * reference.1,
            reference.0,
            best.map_or(String::new(), |(name, share)| format!(
                "; the most of any change, {:.1} %, with {name}",
                100.0 * share
            ))
        );
    }
    let _ = writeln!(text, "\n{}", wedging_verdict(pooled));
    text
}

#[cfg(test)]
mod tests {
    use super::wedging_verdict;

    /// The verdict follows the two tension rates: 5 of 10 wedged against 1 of 10 others says
    /// wedging opens cuts; 1 of 10 against 5 of 10 says it does not; no wedged failure at all
    /// says nothing.
    #[test]
    fn the_wedging_verdict_compares_the_tension_rates() {
        assert!(wedging_verdict([10, 5, 10, 1]).contains("wedging opens cuts"));
        let not = wedging_verdict([10, 1, 10, 5]);
        assert!(not.contains("no more often"), "{not}");
        assert!(not.contains("10.0 % of them") && not.contains("50.0 % of the 10 others"));
        assert!(wedging_verdict([0, 0, 10, 5]).contains("too few"));
    }
}

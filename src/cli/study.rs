//! `crumble strength-study`: how much of a breakable biaxial test breaks, and how, when every
//! bond strength of its scene is divided by a factor.
//!
//! Dividing σ_t, σ_c and c by one factor keeps the shape of the failure envelope (μ_b is a
//! ratio and stays); it is the same as raising every bond stress by that factor, so it asks
//! how far the paper's bond stresses would have to exceed ours for its breakage to appear.

use std::fmt::Write as _;
use std::path::Path;

use super::batch::{Test, run_each, state_flag, stop_tests_on_ctrl_c, stopped_by_ctrl_c};
use crate::analysis::biaxial::{SIN_PHI, VOLUMETRIC_STRAIN};
use crate::protocol::Stage;
use crate::scene::spec::BondSpec;
use crate::scene::{self, FieldPath, Scene, overrides};

/// The strengths the study divides, with their fields of `[bonds]`: the scene's own σ_t, σ_c
/// and c (Table 2's unless the scene sets them).
fn strengths(bonds: &BondSpec) -> [(&'static str, f64); 3] {
    [
        ("tensile_strength", bonds.tensile_strength),
        ("compressive_strength", bonds.compressive_strength),
        ("cohesion", bonds.cohesion),
    ]
}

/// Runs `scene_name` once per factor in `factors` (in parallel) with its bond strengths
/// divided by the factor, and writes the table of breakage by stage and mode to `report`; with
/// a folder `state`, each run keeps its state there ([`super::batch::run_kept`]).
pub fn run(
    scene_name: &str,
    factors: &[f64],
    report: &Path,
    state: Option<&Path>,
) -> Result<(), String> {
    if factors.is_empty() || factors.iter().any(|f| !(f.is_finite() && *f >= 1.0)) {
        return Err("--factors must be numbers ≥ 1, e.g. 1,8,16,32".to_owned());
    }
    if let Some(twice) = factors
        .iter()
        .enumerate()
        .find_map(|(k, f)| factors[..k].contains(f).then_some(f))
    {
        return Err(format!("--factors lists {twice} twice"));
    }
    crate::export::make_room_for(report, "the report")?;
    // Before the state folder is made: once it is there, Ctrl-C keeps the tests' states.
    stop_tests_on_ctrl_c(state);
    if let Some(folder) = state {
        crate::export::create_folder(folder)?;
    }
    let (origin, text) = scene::read(scene_name).map_err(|e| e.to_string())?;
    let base = scene::from_toml(&origin, &text).map_err(|e| e.to_string())?;
    if base.world.bonds().is_empty() {
        return Err(format!("{scene_name}: the scene has no bonds to weaken"));
    }
    let bonds = &base.spec.bonds;
    let scenes = factors
        .iter()
        .map(|&factor| {
            let assignments: Vec<(FieldPath, toml::Value)> = strengths(bonds)
                .iter()
                .map(|&(key, strength)| {
                    let path = FieldPath::key("bonds").field(key);
                    (path, toml::Value::Float(strength / factor))
                })
                .collect();
            let text = overrides::apply(&text, &assignments)?;
            scene::from_toml(&format!("{origin} / {factor}"), &text).map_err(|e| e.to_string())
        })
        .collect::<Result<Vec<_>, String>>()?;
    let tests = run_each(&scenes, state);
    let labels = factors.iter().map(|f| format!("factor {f}"));
    if let Some(stopped) = stopped_by_ctrl_c(state, labels.zip(&tests)) {
        return Err(stopped);
    }
    let text = table(&base, scene_name, factors, &tests, (report, state));
    crate::export::write_file(report, text)
}

/// The Markdown report: how it was made, then one row per factor (a run that stopped early
/// says so in its row, and its diagnosis follows the table).
fn table(
    base: &Scene,
    scene_name: &str,
    factors: &[f64],
    tests: &[Result<Test, String>],
    (report, state): (&Path, Option<&Path>),
) -> String {
    let factor_list: Vec<String> = factors.iter().map(|f| format!("{f}")).collect();
    let strength = base.spec.bonds.strength();
    let end_of_shear = base.biaxial.as_ref().map_or(String::new(), |(test, _)| {
        format!(" (ε_a = {:.1} %)", 100.0 * test.max_axial_strain)
    });
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Breakage of `{scene_name}` with the bond strengths divided by a factor\n\n\
         Written by `cargo run --release -- strength-study --scene {scene_name} --factors {} \
         --report {}{}`. Each run divides the scene's σ_t = {} MPa, σ_c = {} MPa and c = {} MPa \
         by the factor (μ_b = {} stays), which is the same as multiplying every bond stress by \
         it. Counts are broken bonds (percent of all bonds) at the end of confinement \
         (compaction included) and at the end of shear{end_of_shear}. The paper's statements \
         on breakage are checked in docs/paper-comparison.md (`crumble compare-paper`).\n",
        factor_list.join(","),
        report.display(),
        state_flag(state),
        strength.tensile / 1e6,
        strength.compressive / 1e6,
        strength.cohesion / 1e6,
        strength.friction,
    );
    let _ = writeln!(
        text,
        "| factor | σ_t, MPa | bonds | confinement: tension / compression / shear | end of shear: tension / compression / shear | peak sin φ | ε_v at end |"
    );
    let _ = writeln!(text, "| --- | --- | --- | --- | --- | --- | --- |");
    let mut stopped = Vec::new();
    for (factor, test) in factors.iter().zip(tests) {
        let test = match test {
            Ok(test) => test,
            Err(why) => {
                let _ = writeln!(
                    text,
                    "| {factor} | {:.3} | | stopped before the end of its test (below) | | | |",
                    base.spec.bonds.strength().tensile / factor / 1e6
                );
                stopped.push(format!("- factor {factor}: {why}"));
                continue;
            }
        };
        let bonds = test.bonds();
        let percent = |counts: [f64; 3]| {
            counts
                .map(|n| format!("{n:.0} ({:.1} %)", 100.0 * n / bonds.max(1.0)))
                .join(" / ")
        };
        let shear = test.shear_series(SIN_PHI);
        let peak = shear.iter().map(|&(_, s)| s).fold(f64::NAN, f64::max);
        let volumetric = test
            .at_end_of(Stage::Shear, VOLUMETRIC_STRAIN)
            .unwrap_or(f64::NAN);
        let _ = writeln!(
            text,
            "| {factor} | {:.3} | {bonds:.0} | {} | {} | {peak:.3} | {volumetric:.4} |",
            test.strength.tensile / 1e6,
            percent(test.broken_at_end_of(Stage::Confinement)),
            percent(test.broken_at_end_of(Stage::Shear)),
        );
    }
    if !stopped.is_empty() {
        let _ = writeln!(
            text,
            "\nRuns that stopped before the end of their test, with the engine's diagnosis:\n\n{}",
            stopped.join("\n")
        );
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run that stopped early has its row, with its σ_t, and its diagnosis after the table,
    /// instead of failing the whole study (a weakened sample can vibrate for ever in
    /// compaction).
    #[test]
    fn a_run_that_stopped_is_a_row_and_its_diagnosis_follows_the_table() {
        let base = scene::load("paper-b-small").expect("preset");
        let why = "paper-b-small: compaction has lasted 30 s without ending";
        let text = table(
            &base,
            "paper-b-small",
            &[32.0],
            &[Err(why.to_owned())],
            (Path::new("report.md"), None),
        );
        let tensile = base.spec.bonds.strength().tensile / 32.0 / 1e6;
        assert!(
            text.contains(&format!(
                "| 32 | {tensile:.3} | | stopped before the end of its test (below) |"
            )),
            "{text}"
        );
        assert!(text.ends_with(&format!("- factor 32: {why}\n")), "{text}");
    }
}

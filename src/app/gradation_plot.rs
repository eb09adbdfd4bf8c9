//! The gradation plot of the Plots panel, the rockfill engineer's view of breakage: the
//! particles' % passing (by mass) against the sieve opening, on a logarithmic axis, for the
//! base particles, at the end of each stage the run went through and now, with Marsal's B_g
//! and Hardin's B_r now (`analysis::gradation`).
//!
//! Offered for scenes with bonds (a scene of rigid grains keeps its gradation). Built only while
//! shown, and again only when the state on screen changes (a new run or step). Its legend is in
//! the corner it hides least of, as the other plots' ([`legend_corner`]), and in their text
//! style (`plots::legend_in`).

use egui_plot::{Line, Plot, PlotPoint, log_grid_spacer};

use super::plots;
use crate::analysis::gradation::{BreakageIndices, sieves_for};
use crate::draw::plot::{Corner, legend_corner};
use crate::simulation::Simulation;

/// The title above the plot.
pub const TITLE: &str = "gradation (% passing)";

/// The curves built for one state on screen.
#[derive(Clone, Debug)]
struct Curves {
    /// The state: run and step ([`super::panel::View::run`]).
    state: (u64, u64),
    /// One line per moment: its label and points (log₁₀ of the opening in mm, % passing).
    lines: Vec<(String, Vec<PlotPoint>)>,
    /// The breakage indices now, against the base particles.
    now: BreakageIndices,
    /// Where the legend hides the least of the curves.
    legend: Corner,
}

/// The gradation plot and the curves it keeps.
#[derive(Clone, Debug, Default)]
pub struct GradationPlot {
    curves: Option<Curves>,
}

impl GradationPlot {
    /// Whether `simulation` has a gradation that can change: its scene has bonds.
    pub fn offered(simulation: &Simulation) -> bool {
        !simulation.world.bonds().is_empty()
    }

    /// Draws the plot of `simulation`, which is state `state` (run, step), building its curves
    /// if that state is new.
    pub fn show(&mut self, ui: &mut egui::Ui, simulation: &Simulation, state: (u64, u64)) {
        let curves = self.curves_of(simulation, state);
        ui.label(format!(
            "{TITLE}: B_g = {:.1} %, B_r = {:.3}",
            curves.now.marsal, curves.now.hardin
        ))
        .on_hover_text(
            "B_g: Marsal's breakage factor (the drops in % retained, summed over the sieves); \
             B_r: Hardin's relative breakage (the loss of breakage potential), both against the \
             base particles",
        );
        Plot::new("gradation")
            .x_axis_label("sieve opening (mm)")
            .x_grid_spacer(log_grid_spacer(10))
            .x_axis_formatter(|mark, _| format!("{}", 10f64.powf(mark.value)))
            .include_y(0.0)
            .include_y(100.0)
            .legend(plots::legend_in(ui, curves.legend))
            .show(ui, |plot| {
                for (label, points) in &curves.lines {
                    plot.line(Line::new(label.as_str(), points.as_slice()));
                }
            });
    }

    /// The curves of state `state`, built now if the kept ones are of another.
    fn curves_of(&mut self, simulation: &Simulation, state: (u64, u64)) -> &Curves {
        if self.curves.as_ref().is_none_or(|c| c.state != state) {
            self.curves = Some(Self::build(simulation, state));
        }
        self.curves.as_ref().expect("built above")
    }

    /// The curves of `simulation` now.
    fn build(simulation: &Simulation, state: (u64, u64)) -> Curves {
        let states = simulation.gradation_states("now");
        let sieves = sieves_for(states.iter().map(|s| &s.gradation));
        let lines: Vec<(String, Vec<PlotPoint>)> = states
            .iter()
            .map(|s| {
                let points = s
                    .gradation
                    .curve(&sieves)
                    .iter()
                    .map(|&(opening, passing)| PlotPoint::new((1e3 * opening).log10(), passing))
                    .collect();
                (s.label.clone(), points)
            })
            .collect();
        let initial = &states[0].gradation;
        let current = &states
            .last()
            .expect("the base particles at least")
            .gradation;
        let points = lines.iter().flat_map(|(_, points)| points);
        let legend = legend_corner(points.map(|p| [p.x, p.y]));
        Curves {
            state,
            legend,
            lines,
            now: BreakageIndices::between(initial, current),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    /// The default scene's plot at step 0 has the base particles and now, both the same curve
    /// (nothing has broken): B_g = 0 and B_r = 0, and its curves rise to 100 % passing. A scene
    /// without bonds is not offered the plot.
    #[test]
    fn gradation_plot_of_an_unbroken_sample_has_no_breakage() {
        let simulation = Simulation::new(&scene::load("paper-b-small").expect("preset"));
        assert!(GradationPlot::offered(&simulation));
        let mut plot = GradationPlot::default();
        let curves = plot.curves_of(&simulation, (0, 0));
        assert_eq!(curves.lines.len(), 2);
        assert_eq!(curves.lines[0].1, curves.lines[1].1);
        assert_eq!((curves.now.marsal, curves.now.hardin), (0.0, 0.0));
        let last = curves.lines[0].1.last().expect("points");
        assert!((last.y - 100.0).abs() < 1e-9, "{}", last.y);
        let rigid = Simulation::new(&scene::load("paper-a-small").expect("preset"));
        assert!(!GradationPlot::offered(&rigid));
    }

    /// Once the crushed particle has split the curve of now lies on or above the base
    /// particles' (more fine mass passes), above it somewhere, and both indices are positive;
    /// the kept curves are rebuilt for the new step.
    #[test]
    fn gradation_plot_rebuilds_for_a_new_step_and_shows_breakage() {
        let mut simulation = Simulation::new(&scene::load("crush-single").expect("preset"));
        let mut plot = GradationPlot::default();
        assert_eq!(plot.curves_of(&simulation, (0, 0)).now.hardin, 0.0);
        while simulation.world.clusters().count() < 2 {
            assert!(!simulation.finished(), "the particle never split");
            simulation.advance().expect("stable");
        }
        let step = simulation.world.step_count();
        let curves = plot.curves_of(&simulation, (0, step));
        assert!(curves.now.marsal > 0.0 && curves.now.hardin > 0.0);
        let (base, now) = (&curves.lines[0].1, &curves.lines.last().expect("now").1);
        assert!(base.iter().zip(now).all(|(b, n)| n.y >= b.y - 1e-9));
        assert!(base.iter().zip(now).any(|(b, n)| n.y > b.y + 1e-9));
    }
}

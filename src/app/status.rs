//! The status bar: stage, step, time, strains, stresses, speed and the time-step margin.

use super::FrameStats;
use super::run_control::RunMode;
use super::runner::RunStatus;
use crate::simulation::Simulation;

/// One line of figures about the run: the simulation's speed (steps/s) and the frame rate
/// (fps) are measured apart, on the thread that steps and on the one that draws.
pub fn show(ui: &mut egui::Ui, simulation: &Simulation, status: &RunStatus, stats: &FrameStats) {
    let world = &simulation.world;
    ui.horizontal_wrapped(|ui| {
        let mode = match status.mode {
            RunMode::Paused => "paused".to_owned(),
            RunMode::Running => "running".to_owned(),
            RunMode::Stepping(n) => format!("{n} steps to go"),
        };
        ui.label(mode);
        ui.separator();
        if let Some(stage) = simulation.stage() {
            ui.label(format!("stage: {}", stage.name()));
            ui.separator();
        }
        ui.label(format!("step {}", world.step_count()));
        ui.label(format!("t = {:.4} s", world.time()));
        if let Some(protocol) = simulation.protocol.biaxial() {
            let (sigma_yy, sigma_xx) = protocol.wall_stresses(world);
            let (sigma_1, sigma_3) = (sigma_yy.max(sigma_xx), sigma_yy.min(sigma_xx));
            let sin_phi = if sigma_1 + sigma_3 > 0.0 {
                (sigma_1 - sigma_3) / (sigma_1 + sigma_3)
            } else {
                0.0
            };
            ui.separator();
            ui.label(format!(
                "εa = {:.3} %",
                100.0 * protocol.axial_strain(world)
            ));
            ui.label(format!(
                "σ₁ = {:.3} MPa, σ₃ = {:.3} MPa",
                sigma_1 * 1e-6,
                sigma_3 * 1e-6
            ));
            ui.label(format!("sin φ = {sin_phi:.3}"));
        }
        ui.separator();
        // Before the first contact or bond there is no spring, and no limit to be near.
        let limit = world.stability_limit();
        ui.label(match limit.body {
            Some(_) => format!("dt/dt_crit = {:.2}", world.params().dt / limit.time_step),
            None => "dt/dt_crit: no springs yet".to_owned(),
        });
        if let Some(frames) = status.recorded {
            ui.separator();
            ui.colored_label(
                egui::Color32::from_rgb(230, 60, 60),
                format!("REC {frames} frames"),
            );
        }
        if world.step_count() == 0 && status.mode == RunMode::Paused {
            ui.separator();
            ui.strong("press Space to run");
        }
        // The measured rates last: their width varies from frame to frame and machine to
        // machine, and moves nothing after them.
        ui.separator();
        ui.label(format!("{:.0} steps/s", status.steps_per_second));
        ui.label(format!("{:.0} fps", stats.fps()));
        if let Some(cpu_ms) = stats.cpu_ms {
            ui.label(format!("frame CPU {cpu_ms:.1} ms"));
        }
    });
}

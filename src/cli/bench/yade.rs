//! YADE, timed on the same machine in the same run as Crumble (`crumble bench pile --yade`):
//! its discs settled in a box by the script `assets/bench/yade_discs.py`, then timed on one
//! thread. Needs the `yade` program (Debian's `yade` package).

use std::process::Command;

/// The script, as the report names it.
pub const SCRIPT_NAME: &str = "assets/bench/yade_discs.py";
/// The script's text.
const SCRIPT: &str = include_str!("../../../assets/bench/yade_discs.py");

/// What YADE measured.
pub struct YadeTiming {
    /// YADE's version (e.g. `2023.02a`).
    pub version: String,
    /// Discs in its box.
    pub bodies: usize,
    /// Steps it took to settle.
    pub settle_steps: u64,
    /// Steps timed.
    pub steps: u64,
    /// Real contacts when timing began.
    pub contacts: usize,
    /// Time per step, µs.
    pub micros_per_step: f64,
}

/// Runs YADE on `bodies` discs and times `steps` steps; the error says why it could not.
pub fn time_discs(bodies: usize, steps: u64) -> Result<YadeTiming, String> {
    let version = Command::new("yade")
        .arg("--version")
        .output()
        .map_err(|e| {
            format!("`yade` could not be started ({e}); install it with `apt-get install yade`")
        })?;
    let version = String::from_utf8_lossy(&version.stdout)
        .lines()
        .chain(String::from_utf8_lossy(&version.stderr).lines())
        .find(|l| l.contains("version"))
        .map_or_else(
            || "(version unknown)".to_owned(),
            |l| {
                l.trim()
                    .trim_start_matches("Yade version:")
                    .trim()
                    .to_owned()
            },
        );
    let script = std::env::temp_dir().join(format!("crumble-yade-discs-{}.py", std::process::id()));
    std::fs::write(&script, SCRIPT).map_err(|e| format!("{}: {e}", script.display()))?;
    let output = Command::new("yade")
        .args(["-j1", "-n", "-x"])
        .arg(&script)
        .args([bodies.to_string(), steps.to_string()])
        .output();
    let _ = std::fs::remove_file(&script);
    let output = output.map_err(|e| format!("`yade` failed to run: {e}"))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout
        .lines()
        .find(|l| l.starts_with("CRUMBLE-YADE"))
        .ok_or_else(|| {
            format!(
                "YADE printed no timing (exit status {}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            )
        })?;
    let field = |name: &str| -> Result<&str, String> {
        line.split_whitespace()
            .find_map(|w| w.strip_prefix(name).and_then(|w| w.strip_prefix('=')))
            .ok_or_else(|| format!("YADE's line lacks {name}: {line}"))
    };
    let number = |name: &str| -> Result<f64, String> {
        field(name)?
            .parse::<f64>()
            .map_err(|e| format!("YADE's {name}: {e}"))
    };
    Ok(YadeTiming {
        version,
        bodies: number("bodies")? as usize,
        settle_steps: number("settle_steps")? as u64,
        steps: number("steps")? as u64,
        contacts: number("contacts")? as usize,
        micros_per_step: number("us_per_step")?,
    })
}

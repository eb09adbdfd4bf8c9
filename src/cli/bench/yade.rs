//! YADE, timed on the same machine in the same run as Crumble (`crumble bench pile --yade`):
//! its discs settled in a box by the script `assets/bench/yade_discs.py`, then timed on one
//! thread in rounds that take turns with Crumble's own ([`SettledDiscs::time_round`]), so that a
//! slow spell of the machine falls on both alike. Needs the `yade` program (Debian's `yade`
//! package).

use std::io::{BufRead, BufReader, Lines, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

/// The script, as the report names it.
pub const SCRIPT_NAME: &str = "assets/bench/yade_discs.py";
/// The script's text.
const SCRIPT: &str = include_str!("../../../assets/bench/yade_discs.py");

/// A YADE process whose discs have settled, waiting (idle) to time a round of steps.
pub struct SettledDiscs {
    /// YADE's version (e.g. `2023.02a`).
    pub version: String,
    /// Discs in its box.
    pub bodies: usize,
    /// Steps it took to settle.
    pub settle_steps: u64,
    /// Steps each round times.
    pub steps: u64,
    /// Real contacts when timing began.
    pub contacts: usize,
    child: Child,
    requests: ChildStdin,
    lines: Lines<BufReader<ChildStdout>>,
    script: PathBuf,
}

impl SettledDiscs {
    /// Starts YADE on `bodies` discs that will time `steps` steps a round, and waits until
    /// they have settled; the error says why it could not.
    pub fn start(bodies: usize, steps: u64) -> Result<Self, String> {
        let version = version()?;
        let script =
            std::env::temp_dir().join(format!("crumble-yade-discs-{}.py", std::process::id()));
        crate::export::write_file(&script, SCRIPT)?;
        let spawned = Command::new("yade")
            .args(["-j1", "-n", "-x"])
            .arg(&script)
            .args([bodies.to_string(), steps.to_string()])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn();
        let mut child = match spawned {
            Ok(child) => child,
            Err(e) => {
                let _ = std::fs::remove_file(&script);
                return Err(format!("`yade` failed to run: {e}"));
            }
        };
        let (Some(requests), Some(output)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            let _ = std::fs::remove_file(&script);
            return Err("`yade` ran without its pipes".to_owned());
        };
        let mut discs = Self {
            version,
            bodies: 0,
            settle_steps: 0,
            steps,
            contacts: 0,
            child,
            requests,
            lines: BufReader::new(output).lines(),
            script,
        };
        let line = discs.line("CRUMBLE-YADE-SETTLED")?;
        discs.bodies = number(&line, "bodies")? as usize;
        discs.settle_steps = number(&line, "settle_steps")? as u64;
        discs.contacts = number(&line, "contacts")? as usize;
        Ok(discs)
    }

    /// Has YADE time one round of its steps now; µs per step.
    pub fn time_round(&mut self) -> Result<f64, String> {
        writeln!(self.requests, "time")
            .and_then(|()| self.requests.flush())
            .map_err(|e| format!("YADE stopped listening: {e}"))?;
        let line = self.line("CRUMBLE-YADE-ROUND")?;
        number(&line, "us_per_step")
    }

    /// The next line YADE prints that starts with `tag`.
    fn line(&mut self, tag: &str) -> Result<String, String> {
        for line in self.lines.by_ref() {
            let line = line.map_err(|e| format!("reading YADE's output: {e}"))?;
            if line.starts_with(tag) {
                return Ok(line);
            }
        }
        let status = self
            .child
            .wait()
            .map_or_else(|e| e.to_string(), |s| s.to_string());
        Err(format!("YADE ended ({status}) before printing {tag}"))
    }
}

impl Drop for SettledDiscs {
    /// Tells YADE to end (any line but `time`), and waits for it.
    fn drop(&mut self) {
        let _ = writeln!(self.requests, "end").and_then(|()| self.requests.flush());
        let _ = self.child.wait();
        let _ = std::fs::remove_file(&self.script);
    }
}

/// YADE's version, from `yade --version`; the error says how to install it.
fn version() -> Result<String, String> {
    let output = Command::new("yade")
        .arg("--version")
        .output()
        .map_err(|e| {
            format!("`yade` could not be started ({e}); install it with `apt-get install yade`")
        })?;
    Ok(String::from_utf8_lossy(&output.stdout)
        .lines()
        .chain(String::from_utf8_lossy(&output.stderr).lines())
        .find(|l| l.contains("version"))
        .map_or_else(
            || "(version unknown)".to_owned(),
            |l| {
                l.trim()
                    .trim_start_matches("Yade version:")
                    .trim()
                    .to_owned()
            },
        ))
}

/// The number after `name=` in one of the script's lines.
fn number(line: &str, name: &str) -> Result<f64, String> {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(name).and_then(|w| w.strip_prefix('=')))
        .ok_or_else(|| format!("YADE's line lacks {name}: {line}"))?
        .parse::<f64>()
        .map_err(|e| format!("YADE's {name}: {e}"))
}

//! `crumble run … --video FILE.mp4`: the run's frames piped, in order, to `ffmpeg` (Debian's
//! `ffmpeg` package), which encodes them as H.264. The program is `ffmpeg` on the `PATH`, or
//! the one the environment variable [`FFMPEG_VARIABLE`] names.

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The environment variable that names the ffmpeg program to run instead of `ffmpeg`.
pub const FFMPEG_VARIABLE: &str = "CRUMBLE_FFMPEG";

/// Frames per second of the video.
pub const FRAME_RATE: u32 = 30;

/// The ffmpeg program to run.
fn ffmpeg() -> PathBuf {
    std::env::var_os(FFMPEG_VARIABLE).map_or_else(|| PathBuf::from("ffmpeg"), PathBuf::from)
}

/// Why `program` (the ffmpeg to run) did not start, with `then`: what became of the run's
/// frames. Not found, the error says how to install it.
fn not_started(program: &Path, e: &std::io::Error, then: &str) -> String {
    match e.kind() {
        ErrorKind::NotFound => format!(
            "--video: cannot find `{}`: install ffmpeg (on Debian or Ubuntu: `apt-get install \
             ffmpeg`) or name the program in {FFMPEG_VARIABLE}; {then}",
            program.display()
        ),
        _ => format!("--video: cannot run `{}`: {e}; {then}", program.display()),
    }
}

/// Whether ffmpeg runs (`ffmpeg -version`), asked before a run that ends in a video: a missing
/// ffmpeg fails the run at once, not after it has drawn its frames.
pub fn check() -> Result<(), String> {
    let program = ffmpeg();
    let status = Command::new(&program)
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map_err(|e| not_started(&program, &e, "nothing was run"))?;
    if !status.success() {
        return Err(format!(
            "--video: `{} -version` failed ({status}): is it ffmpeg? nothing was run",
            program.display()
        ));
    }
    Ok(())
}

/// Encodes the PNG `frames` (in order) into `video` with ffmpeg ([`check`]ed before the run).
/// A failure says that the frames are kept.
pub fn encode(frames: &[PathBuf], video: &Path) -> Result<(), String> {
    let program = ffmpeg();
    let kept = match frames.first().and_then(|f| f.parent()) {
        Some(folder) => format!(
            "the {} frames are kept in {}",
            frames.len(),
            folder.display()
        ),
        None => "no frames were written".to_owned(),
    };
    let mut child = Command::new(&program)
        .args(["-y", "-loglevel", "error", "-f", "image2pipe", "-framerate"])
        .arg(FRAME_RATE.to_string())
        .args(["-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
        // H.264 in yuv420p needs even sides.
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .arg(video)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| not_started(&program, &e, &kept))?;
    let mut stdin = child.stdin.take().expect("stdin was piped");
    let mut piped = Ok(());
    for frame in frames {
        let bytes = std::fs::read(frame).map_err(|e| format!("{}: {e}", frame.display()))?;
        if let Err(e) = stdin.write_all(&bytes) {
            piped = Err(e);
            break;
        }
    }
    drop(stdin);
    let output = child
        .wait_with_output()
        .map_err(|e| format!("--video: ffmpeg did not finish: {e}; {kept}"))?;
    if !output.status.success() || piped.is_err() {
        return Err(format!(
            "--video: ffmpeg failed ({}): {}; {kept}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        ));
    }
    Ok(())
}

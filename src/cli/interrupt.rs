//! Ctrl-C during `crumble run` and the commands that run tests to their end (the studies,
//! `compare-paper`, `calibrate`), and SIGTERM (a cluster's scheduler sends it at a job's time
//! limit) or SIGHUP (a closed terminal) the same: the first stops the runs after the step
//! they are taking, keeping their states to go on from (a run as a run that failed stops, a
//! test in its `--state` folder), and a local `sweep` starts no more runs and waits for those
//! under way; a second ends the program at once.

use std::sync::atomic::{AtomicBool, Ordering};

/// The signals [`catch`] catches, as messages name them (SIGHUP too, unnamed).
pub const SIGNALS: &str = "Ctrl-C or SIGTERM";

/// Whether one of the signals has come since [`catch`].
static PRESSED: AtomicBool = AtomicBool::new(false);

/// The exit status of a program that a second signal ended (128 + SIGINT, as a shell reports
/// it).
const QUIT_AT_ONCE: i32 = 130;

/// Catches Ctrl-C (SIGINT), SIGTERM and SIGHUP for the rest of the program: the first is
/// noted ([`pressed`]) and said on the terminal with `what_happens`, the second ends the
/// program. Where a handler cannot be set (one already is), Ctrl-C keeps its meaning.
pub fn catch(what_happens: String) {
    let _ = ctrlc::set_handler(move || {
        if PRESSED.swap(true, Ordering::SeqCst) {
            std::process::exit(QUIT_AT_ONCE);
        }
        eprintln!("\n{SIGNALS}: {what_happens} (a second one quits at once)");
    });
}

/// Whether Ctrl-C (or SIGTERM, SIGHUP) has come since [`catch`].
pub fn pressed() -> bool {
    PRESSED.load(Ordering::Relaxed)
}

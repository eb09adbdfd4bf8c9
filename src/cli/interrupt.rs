//! Ctrl-C during `crumble run` and the commands that run tests to their end (the studies,
//! `compare-paper`, `calibrate`): the first press stops the runs after the step they are
//! taking, keeping their states to go on from (a run as a run that failed stops, a test in its
//! `--state` folder), and a local `sweep` starts no more runs and waits for those under way; a
//! second press ends the program at once.

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether Ctrl-C has been pressed since [`catch`].
static PRESSED: AtomicBool = AtomicBool::new(false);

/// The exit status of a program that a second Ctrl-C ended (128 + SIGINT, as a shell reports
/// it).
const QUIT_AT_ONCE: i32 = 130;

/// Catches Ctrl-C (SIGINT) for the rest of the program: the first press is noted
/// ([`pressed`]) and said on the terminal as "Ctrl-C: " and `what_happens`, the second ends the
/// program. Where a handler cannot be set (one already is), Ctrl-C keeps its meaning.
pub fn catch(what_happens: String) {
    let _ = ctrlc::set_handler(move || {
        if PRESSED.swap(true, Ordering::SeqCst) {
            std::process::exit(QUIT_AT_ONCE);
        }
        eprintln!("\nCtrl-C: {what_happens} (Ctrl-C again quits at once)");
    });
}

/// Whether Ctrl-C has been pressed since [`catch`].
pub fn pressed() -> bool {
    PRESSED.load(Ordering::Relaxed)
}

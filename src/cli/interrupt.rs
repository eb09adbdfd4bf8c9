//! Ctrl-C during `crumble run`: the first press stops the run after the step it is taking, as a
//! run that failed stops (its outputs written, its state kept as a checkpoint to resume from);
//! a second press ends the program at once.

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether Ctrl-C has been pressed since [`catch`].
static PRESSED: AtomicBool = AtomicBool::new(false);

/// The exit status of a program that a second Ctrl-C ended (128 + SIGINT, as a shell reports
/// it).
const QUIT_AT_ONCE: i32 = 130;

/// Catches Ctrl-C (SIGINT) for the rest of the program: the first press is noted
/// ([`pressed`]) and said on the terminal, the second ends the program. Where a handler cannot
/// be set (one already is), Ctrl-C keeps its meaning.
pub fn catch() {
    let _ = ctrlc::set_handler(|| {
        if PRESSED.swap(true, Ordering::SeqCst) {
            std::process::exit(QUIT_AT_ONCE);
        }
        eprintln!(
            "\nCtrl-C: the run stops after this step and keeps its state (Ctrl-C again quits at \
             once)"
        );
    });
}

/// Whether Ctrl-C has been pressed since [`catch`].
pub fn pressed() -> bool {
    PRESSED.load(Ordering::Relaxed)
}

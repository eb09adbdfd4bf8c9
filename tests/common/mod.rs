//! What the tests that run the `crumble` binary share.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the binary with `args` and waits for it.
pub fn crumble(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crumble"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Bytes a program printed, as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts that a command succeeded and said `words` on its standard error; returns what it
/// said there.
pub fn succeeded_saying(out: &Output, words: &str) -> String {
    let said = text(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(said.contains(words), "no {words:?} in: {said}");
    said
}

/// A fresh folder for one test's outputs.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

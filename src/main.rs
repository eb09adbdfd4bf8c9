//! The `crumble` program: the viewer, or with a subcommand a headless tool (`crumble --help`).
//! Entry points only: the command line is `crumble::cli`, the viewer `crumble::app`.

#[cfg(not(feature = "gui"))]
use clap::CommandFactory;
use clap::Parser;
use crumble::cli::{Cli, execute};

fn main() -> std::process::ExitCode {
    let args = Cli::parse();
    let Some(command) = args.command else {
        return viewer();
    };
    match execute(command) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// No subcommand: the viewer on the default scene (or, in a build without it, the help).
#[cfg(feature = "gui")]
fn viewer() -> std::process::ExitCode {
    let session = crumble::app::session::Session::default_scene();
    match crumble::app::native::run(session, None) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {}", crumble::app::native::window_error(&error));
            std::process::ExitCode::FAILURE
        }
    }
}

/// No subcommand in a build without the viewer: the help.
#[cfg(not(feature = "gui"))]
fn viewer() -> std::process::ExitCode {
    let _ = Cli::command().print_help();
    std::process::ExitCode::SUCCESS
}

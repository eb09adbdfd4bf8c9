//! The `crumble` program: with a subcommand, a headless tool (see `crumble --help`).

mod bench;
mod cli;
mod compare;
mod summary;

use clap::{CommandFactory, Parser};

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    let Some(command) = args.command else {
        // The viewer arrives with the viewer issue; until then, show what there is.
        let _ = cli::Cli::command().print_help();
        return std::process::ExitCode::SUCCESS;
    };
    match cli::execute(command) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}

//! `speechface`: the command-line front-end of the host tools. It parses the command line and
//! runs the command ([`speechface_host::cli`]); an error is printed as `error: MESSAGE` and
//! exits with status 1.

use std::process::ExitCode;

use clap::Parser;
use speechface_host::cli::{self, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli::run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

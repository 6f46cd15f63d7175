use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    nodal::cli::run(nodal::cli::Cli::parse())
}

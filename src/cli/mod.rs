//! The `nodal` command line. Each subcommand lives in its own module; what they share
//! (opening inputs, printing diagnostics, applying a scene) is in [`io`] and [`scene`].
//!
//! Exit statuses are part of the interface, so that scripts can tell outcomes apart:
//! see [`exit`].

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod cat;
pub mod check;
pub mod inspect;
pub mod io;
pub mod render;
pub mod scene;
pub mod shade;

/// Exit statuses of every subcommand.
pub mod exit {
    /// Everything went through without an error-level diagnostic.
    pub const OK: u8 = 0;
    /// At least one error was reported (bad input, unreadable file, failed write).
    pub const ERRORS: u8 = 1;
    /// The command line itself was wrong (clap uses the same status).
    pub const USAGE: u8 = 2;
}

/// Nodal reads Nodal Scene Interface (NSI) streams: ASCII, or gzip-compressed ASCII.
///
/// A FILE of `-` is standard input. Diagnostics go to standard error, one per line, as
/// `file:line:col: level: message`.
///
/// Exit status: 0 success, 1 errors were reported, 2 usage error.
#[derive(Parser, Debug)]
#[command(name = "nodal", version, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    Cat(cat::Args),
    Check(check::Args),
    Inspect(inspect::Args),
    Render(render::Args),
    Shade(shade::Args),
}

/// Runs a parsed command line and returns the process's exit status.
pub fn run(cli: Cli) -> ExitCode {
    ExitCode::from(match cli.command {
        Command::Cat(a) => cat::run(&a),
        Command::Check(a) => check::run(&a),
        Command::Inspect(a) => inspect::run(&a),
        Command::Render(a) => render::run(&a),
        Command::Shade(a) => shade::run(&a),
    })
}

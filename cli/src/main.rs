//! `delaystab`: the command line. Parses arguments, calls the library, prints.
//! Numerics never live here.

mod bode_cmd;
mod cli;
mod designer_cmd;
mod locus_cmd;
mod loop_args;
mod paths;
mod pid_cmd;
mod plot_cmd;
mod region_cmd;
mod robust_cmd;
mod sweep_cmd;
mod text;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::run()
}

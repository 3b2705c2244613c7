//! `veer`: parses the command line and hands over to the library.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use clap::Parser;

fn main() {
    std::process::exit(veer::cli::run(veer::cli::Cli::parse().command_or_serve()));
}

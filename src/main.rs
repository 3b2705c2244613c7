//! `veer`: parses the command line and hands over to the library.
use clap::Parser;

fn main() {
    std::process::exit(veer::cli::run(veer::cli::Cli::parse()));
}

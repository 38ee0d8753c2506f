//! The `quicksand` command line: the argument parsing and each command live in [`cli`].

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}

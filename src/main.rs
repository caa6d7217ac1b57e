//! The `pmm` command line: the commands and their dispatch are in `cli/command.rs`,
//! each command in `cli/<command>.rs`; the work is done by the library (`pmm`).

mod cli;

fn main() -> std::process::ExitCode {
    cli::command::main()
}

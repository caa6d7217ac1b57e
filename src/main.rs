//! The `pmm` command line: the commands and their dispatch are in `cli/command.rs`,
//! each command in `cli/<command>.rs`; the work is done by the library (`pmm`).

mod cli;

fn main() -> std::process::ExitCode {
    // A closed pipe (`pmm … | head`) ends the process quietly, as it does other Unix
    // tools, instead of a panic at the next print: Rust ignores SIGPIPE by default.
    #[cfg(unix)]
    // SAFETY: called first, before any thread starts; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    cli::command::main()
}

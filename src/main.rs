//! The `trajswarm` command line.

fn main() -> std::process::ExitCode {
    trajswarm::cli::main()
}

//! The `trajswarm` command line.

fn main() -> std::process::ExitCode {
    // Safety: the first statement of `main`, before any thread is started.
    #[cfg(all(feature = "gpu", unix))]
    let _runtime_dir = unsafe { trajswarm::eval::quiet_adapter_probe() };
    trajswarm::cli::main()
}

//! The suite's command line: see `harness::cli`.
fn main() -> std::process::ExitCode {
    harness::cli::main()
}

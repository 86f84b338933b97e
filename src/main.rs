//! The suite's command line: see the `gantry_suite` library.
fn main() -> std::process::ExitCode {
    gantry_suite::main()
}

//! The suite's whole command line (`compare`, `run`, `check`, `sweep`, `ablation`,
//! `review`, …) with one more controller kind: `pid-ff`, this crate's PID.
//!
//! ```sh
//! cargo run --release -p own-controller-example -- check examples/own-controller/spec.toml
//! ```
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut registry = rust_ctrl::Registry::builtin();
    own_controller_example::register(&mut registry);
    gantry_suite::main_with(registry)
}

//! The command line inside Python: the wheel's `gantry-suite` console command
//! (`gantry_ctrl/cli.py`) runs the suite's own command line, the same program as the Rust
//! binary, with this Python (`sys.executable -m gantry_ctrl.cli`) as the program its worker
//! processes start (an FMU's runs, `harness::run::isolate`).
use std::ffi::OsString;

use pyo3::prelude::*;

/// Runs the command line with `argv` (`sys.argv`: the program's name first) and returns its
/// exit code. The GIL is released while it runs.
#[pyfunction]
pub fn cli_main(py: Python<'_>, argv: Vec<String>) -> PyResult<u8> {
    let exe: String = py.import("sys")?.getattr("executable")?.extract()?;
    let args: Vec<OsString> = argv.into_iter().map(OsString::from).collect();
    let worker = (exe.into(), vec!["-m".to_string(), "gantry_ctrl.cli".to_string()]);
    Ok(py.allow_threads(move || gantry_suite::main_from(args, Some(worker))).0)
}

//! The command line inside Python: the wheel's `gantry-suite` console command
//! (`gantry_ctrl/cli.py`) runs the suite's own command line, the same program as the Rust
//! binary, with this Python (`sys.executable -m gantry_ctrl.cli`) as the program its worker
//! processes start (an FMU's or a Python class's runs, `harness::run::isolate`).
use std::ffi::OsString;

use gantry_suite::python_kind::DESCRIBE_ARG;
use harness::run::isolate::WORKER_ARG;
use pyo3::prelude::*;

/// Runs the command line with `argv` (`sys.argv`: the program's name first) and returns its
/// exit code. The GIL is released while it runs.
#[pyfunction]
pub fn cli_main(py: Python<'_>, argv: Vec<String>) -> PyResult<u8> {
    let exe: String = py.import("sys")?.getattr("executable")?.extract()?;
    let args: Vec<OsString> = argv.into_iter().map(OsString::from).collect();
    let worker = (exe.into(), vec!["-m".to_string(), "gantry_ctrl.cli".to_string()]);
    // A Python class runs in this process in a worker, in the `__describe` child and under
    // `--in-process`; otherwise the suite only describes it (`gantry_suite::python_kind`).
    let worker_of_one = args.get(1).is_some_and(|a| a == WORKER_ARG || a == DESCRIBE_ARG);
    let here = worker_of_one || args.iter().any(|a| a == "--in-process");
    if worker_of_one {
        harness::run::isolate::sandbox::set_runtime_reads(python_reads(py)?);
    }
    let mut registry = rust_ctrl::registry::Registry::builtin();
    if here {
        crate::kind::register(&mut registry);
    }
    let run = move || gantry_suite::main_from_registry(registry, args, Some(worker));
    if worker_of_one {
        // One run, on this thread: holding the GIL throughout makes each tick's call into
        // the class a nested acquire (cheap) rather than a real one.
        Ok(run().0)
    } else {
        Ok(py.allow_threads(run).0)
    }
}

/// What this Python reads once a worker's limits are set: its prefixes and the folders of
/// `sys.path` (the standard library, site-packages), but for the working folder (the first
/// entry under `-m`) and any folder that is the root or holds the home folder.
fn python_reads(py: Python<'_>) -> PyResult<Vec<std::path::PathBuf>> {
    use harness::run::isolate::sandbox::too_wide;
    let sys = py.import("sys")?;
    let mut out: Vec<std::path::PathBuf> = vec![];
    for attr in ["prefix", "base_prefix", "exec_prefix", "base_exec_prefix"] {
        out.push(sys.getattr(attr)?.extract::<String>()?.into());
    }
    let cwd = std::env::current_dir().ok();
    for p in sys.getattr("path")?.extract::<Vec<String>>()? {
        let p = std::path::PathBuf::from(p);
        if p.as_os_str().is_empty() || Some(&p) == cwd.as_ref() {
            continue;
        }
        out.push(p);
    }
    out.retain(|p| p.exists() && !too_wide(p));
    out.dedup();
    Ok(out)
}

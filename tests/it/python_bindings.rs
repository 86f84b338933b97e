//! The Python bindings with the official `mujoco==3.17.0` package: Experiment I's C3, run
//! in a Python stepping loop and as MuJoCo's control callback, gives the native harness's
//! ‖e‖₂, ‖e‖∞ and final estimates (identical here: the wheel ships the very library the
//! harness links, and the tick's arithmetic is the same Rust code). Skipped, saying so, when
//! no Python with `gantry_ctrl` and `mujoco` is at hand; under CI it never skips.
use std::path::Path;
use std::process::Command;

use harness::plant::AxisLoop;

use crate::support;

fn python() -> Option<String> {
    support::python_importing("gantry_ctrl, mujoco", "the Python cross-check")
}

/// Runs `python/<script>` with `args`; it must succeed. Its output.
fn run_script(py: &str, script: &str, args: &[&Path]) -> std::process::Output {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("python").join(script);
    let o = Command::new(py).arg(path).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{script}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

#[test]
fn python_api_checks_pass() {
    let Some(py) = python() else { return };
    run_script(&py, "test_bindings.py", &[]);
}

#[test]
fn official_mujoco_through_the_bindings_matches_the_native_harness() {
    let Some(py) = python() else { return };
    let path = support::defaults().scenarios.join("exp1.toml");
    let s = support::load(&path);
    let mut c3 = s.controller("C3").unwrap().build();
    let r = AxisLoop::new(&s.gantry).run(&s.loop_spec, c3.as_mut()).unwrap();
    let native = [r.truth.rms * 1e6, r.truth.max * 1e6];
    let est = r.last().theta;

    let o = run_script(&py, "cross_check.py", &[&path]);
    let runs: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(runs.len(), 2);
    let close = |a: f64, b: f64| a == b || ((a - b) / b).abs() <= 1e-9;
    for run in runs {
        let mode = run["mode"].as_str().unwrap();
        assert_eq!(run["mujoco_version"], "3.17.0");
        let py = [run["rms_um"].as_f64().unwrap(), run["max_um"].as_f64().unwrap()];
        assert!(
            close(py[0], native[0]) && close(py[1], native[1]),
            "{mode}: python {py:?} vs native {native:?} µm"
        );
        let pe: Vec<f64> = run["final_estimates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        for k in 0..6 {
            assert!(
                close(pe[k], est[k]),
                "{mode}: estimate {k}: python {} vs native {}",
                pe[k],
                est[k]
            );
        }
        eprintln!("{mode}: python {py:?} native {native:?} (identical: {})", py == native);
    }
}

/// A PD written in Python, run by the harness from Python, on Experiment I, a two-axis
/// scenario and one with hardware effects, against rust-ctrl's PD through the native command
/// line on the same files: the same figures, exactly. (python/test_suite.py checks the rest
/// of the harness from Python: traces, estimates, errors from `step`, specs.)
#[test]
fn a_python_controller_through_the_harness_matches_the_native_cli_exactly() {
    let Some(py) = python() else { return };
    let o = run_script(&py, "test_suite.py", &[]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let compared = v["compared"].as_object().unwrap();
    assert_eq!(compared.len(), 3);
    for (label, c) in compared {
        let out = tempfile::tempdir().unwrap();
        let r = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
            .arg("run")
            .arg(c["scenario"].as_str().unwrap())
            .args(["--no-mcap", "--out"])
            .arg(out.path())
            .output()
            .unwrap();
        assert!(r.status.success(), "{label}: {}", String::from_utf8_lossy(&r.stderr));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
        let native = &s["runs"][0];
        assert_eq!(native["controller"], "PD");
        for key in ["rms_um", "max_um", "rms_measured_um", "max_measured_um"] {
            let (a, b) = (c[key].as_f64().unwrap(), native[key].as_f64().unwrap());
            assert_eq!(a.to_bits(), b.to_bits(), "{label} {key}: Python {a}, native CLI {b}");
        }
        println!(
            "{label}: Python PD = native PD: ‖e‖₂ {} µm, ‖e‖∞ {} µm",
            c["rms_um"], c["max_um"]
        );
    }
}

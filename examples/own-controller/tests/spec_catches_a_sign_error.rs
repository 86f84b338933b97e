//! The example's spec passes with the PID as written, and fails when the PID has a sign
//! error (its friction compensation subtracted, with the sign eq. (1) gives friction): the
//! bars catch a broken copy of one's own controller, and name what failed with its figure.
use std::path::Path;
use std::process::Command;

use harness::judge::check::{self, BarResult, Spec};
use harness::run::runner::RunOptions;
use harness::setup::experiment::Context;
use own_controller_example::KIND;
use rust_ctrl::Registry;

fn here(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn bars_with(registry: Registry) -> Vec<BarResult> {
    let ctx = Context::new(registry, here("../../models/gantry.xml"));
    let spec = Spec::load(&here("spec.toml"), &ctx).unwrap();
    let results = check::evaluate(&spec, &RunOptions::default()).unwrap().bars;
    println!("{}", check::summary_text(&spec, &results));
    results
}

#[test]
fn the_pid_as_written_passes_its_bars() {
    let mut registry = Registry::builtin();
    own_controller_example::register(&mut registry);
    let results = bars_with(registry);
    assert!(results.len() >= 5);
    assert!(results.iter().all(|r| r.pass));
}

#[test]
fn a_sign_error_in_the_friction_compensation_fails_them() {
    let mut registry = Registry::builtin();
    registry.replace(KIND, "PID", |a| {
        Ok(own_controller_example::build(a)?.with_friction_sign_error())
    });
    let results = bars_with(registry);
    let failed: Vec<&BarResult> = results.iter().filter(|r| !r.pass).collect();
    assert!(!failed.is_empty(), "the broken PID passed every bar");
    assert!(failed.iter().all(|r| r.controller == "PID"), "{failed:?}");
    assert!(failed.iter().any(|r| r.name == "PID ‖e‖₂ ≤ 15 µm"), "{failed:?}");
}

/// The same through the command line: exit 0, the figures printed.
#[test]
fn the_example_binary_checks_its_spec_like_gantry_suite() {
    let out = tempfile_dir();
    let o = Command::new(env!("CARGO_BIN_EXE_own-controller-example"))
        .arg("check")
        .arg(here("spec.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("PASS PID ‖e‖₂ ≤ 15 µm") && stdout.contains("all 5 bars pass"),
        "{stdout}"
    );
    assert!(out.join("junit.xml").is_file());
    let _ = std::fs::remove_dir_all(&out);
}

fn tempfile_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("own-controller-check-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

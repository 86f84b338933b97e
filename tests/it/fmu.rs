//! Controllers exported as FMUs (FMI 2.0 and 3.0 co-simulation): the test FMUs built from
//! examples/fmu/pd/pd.c (FMI 2.0) and examples/fmu/pd3/pd3.c (FMI 3.0) give rust-ctrl's PD's
//! figures with the same gains (to 1e-9: here exactly); every run has its own instance (the
//! runs of one plan do not share state); a spec's relative bars work for an FMU; bad FMUs are
//! in tests/bad_inputs.
use std::process::Command;
use std::sync::Arc;

use harness::plant::model::Substeps;
use harness::run::runner::{self, RunOptions};
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Experiment, Overrides};

use crate::support;

fn context() -> Context {
    let mut r = Registry::builtin();
    fmu_controller::register(&mut r);
    Context::new(r, support::defaults().model)
}

#[test]
fn the_fmu_pd_tracks_exactly_as_rust_ctrls_pd() {
    let path = support::repo("examples/fmu/pd.toml");
    for f in ["examples/fmu/pd.fmu", "examples/fmu/pd3.fmu"] {
        assert!(support::repo(f).is_file(), "the build script builds the test FMU {f}");
    }
    let ctx = context();
    // Two experiments (1 and 4 substeps), all six runs at once on the pool: each FMU run has
    // its own instance, so none sees another's state.
    let list: Vec<Arc<Experiment>> = [1, 4]
        .iter()
        .map(|&n| {
            let over = Overrides {
                substeps: Some(Substeps::Count(n)),
                ..Overrides::default()
            };
            Arc::new(Experiment::load(&path, &ctx, &over).unwrap())
        })
        .collect();
    let outs = runner::run(&list, &RunOptions::default()).unwrap();
    for three in outs.chunks(3) {
        let pd = &three[2];
        assert_eq!(pd.controller(), "PD");
        for (fmu, want) in [(&three[0], "PD-FMU"), (&three[1], "PD-FMU3")] {
            assert_eq!(fmu.controller(), want);
            for (a, b) in [
                (fmu.result.truth.rms, pd.result.truth.rms),
                (fmu.result.truth.max, pd.result.truth.max),
                (fmu.result.measured.rms, pd.result.measured.rms),
            ] {
                assert!((a - b).abs() <= 1e-9 * b.abs(), "FMU {a} vs PD {b}");
            }
            let same = fmu.result.trace.iter().zip(&pd.result.trace).all(|(a, b)| a.v == b.v);
            assert!(same, "{want}: every command equals PD's");
            println!(
                "substeps {}: {want} ‖e‖₂ = {:.9} µm, PD {:.9} µm; every command identical: {same}",
                fmu.experiment.gantry.substeps,
                fmu.result.truth.rms * 1e6,
                pd.result.truth.rms * 1e6
            );
        }
    }
}

#[test]
fn a_specs_relative_bars_hold_for_an_fmu() {
    let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .arg("check")
        .arg(support::repo("examples/fmu/spec.toml"))
        .arg("--no-mcap")
        .arg("--out")
        .arg(tempfile::tempdir().unwrap().path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("all 4 bars pass"), "{text}");
}

#[test]
fn a_failing_fmu_stops_the_run_with_a_clear_error_and_its_log_finished() {
    // fmi2DoStep / fmi3DoStep fail from t = 0.5 s (the test FMUs' parameter fail_at); then a
    // NaN output from t = 0.5 s (nan_at). The run stops at tick 2500 as a failed run (status
    // `error`, exit code 1: the controller under test failed), and the log written so far is
    // finished: its summary section is there and run_end says it failed.
    let dir = tempfile::tempdir().unwrap();
    for (file, param, call) in [
        ("pd.fmu", "fail_at", "fmi2DoStep at t = 0.500000 s returned Error"),
        ("pd3.fmu", "fail_at", "fmi3DoStep at t = 0.500000 s returned Error"),
        ("pd3.fmu", "nan_at", "the output is NaN at t = 0.500000 s"),
    ] {
        let scenario = dir.path().join("s.toml");
        let fmu = support::repo("examples/fmu").join(file);
        std::fs::write(
            &scenario,
            format!(
                "name = \"failing\"\nmodel = {:?}\nduration = 1.0\nmetric_period = 0.5\n\
                 [[controllers]]\nkind = \"fmu\"\nname = \"F\"\npath = {:?}\nparameters = {{ {param} = 0.5 }}\n",
                support::defaults().model.display().to_string(),
                fmu.display().to_string(),
            ),
        )
        .unwrap();
        let out = dir.path().join(format!("out-{file}-{param}"));
        let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{file} {param}: {err}");
        assert!(
            err.contains("controller F failed at step 2500") && err.contains(call),
            "{file} {param}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        let log = harness::run::mcaplog::read_log(&out.join("failing_F.mcap")).unwrap();
        assert!(
            log.has_summary && log.read_error.is_none(),
            "{file} {param}: the log is finished"
        );
        let status = log.status().expect("run_end metadata");
        assert_ne!(status, "complete", "{:?}", log.end);
        assert_eq!(
            log.ticks.len(),
            2500,
            "{file} {param}: the ticks before the failure are logged"
        );
        println!("{file} {param}: exit 1, log finished with run_end {:?}", log.end);
    }
}

/// An input the FMU does not need may be left unmapped (`""`): the PD without feed-forward
/// (k_ff = 0) and without a_d gives every command of the PD given an a_d it ignores. Two
/// inputs mapped onto one variable are refused, naming both.
#[test]
fn an_input_may_be_left_unmapped_and_two_on_one_variable_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = support::repo("examples/fmu/pd.fmu").display().to_string();
    let entry = |name: &str, inputs: &str| {
        format!(
            "[[controllers]]\nkind = \"fmu\"\nname = \"{name}\"\npath = {fmu:?}\ninputs = {{ {inputs} }}\nparameters = {{ k_ff = 0.0 }}\n"
        )
    };
    let head = format!(
        "name = \"unmapped\"\nmodel = {:?}\nduration = 0.5\nmetric_period = 0.25\n",
        support::defaults().model.display().to_string()
    );
    let text = format!(
        "{head}{}{}",
        entry("ALL", "a_d = \"a_d\""),
        entry("NO_AD", "a_d = \"\"")
    );
    let path = dir.path().join("s.toml");
    let e = Arc::new(Experiment::parse(text, &path, &context(), &Overrides::default()).unwrap());
    let outs = runner::run(&[e], &RunOptions::default()).unwrap();
    let (all, no_ad) = (&outs[0], &outs[1]);
    assert!(
        all.result
            .trace
            .iter()
            .zip(&no_ad.result.trace)
            .all(|(a, b)| a.v == b.v)
    );
    assert_eq!(all.result.truth, no_ad.result.truth);
    let text = format!("{head}{}", entry("TWICE", "x = \"v\""));
    let err = Experiment::parse(text, &path, &context(), &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("inputs x and v are both mapped to variable 'v'") && err.contains("controllers[0]"),
        "{err}"
    );
    println!("refused: {err}");
}

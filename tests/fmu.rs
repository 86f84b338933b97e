//! Controllers exported as FMUs (FMI 2.0 co-simulation): the test FMU built from
//! examples/fmu/pd/pd.c gives rust-ctrl's PD's figures with the same gains (to 1e-9: here
//! exactly); every run has its own instance (the runs of one plan do not share state); a
//! spec's relative bars work for an FMU; bad FMUs are in tests/bad_inputs.
use std::process::Command;
use std::sync::Arc;

use harness::experiment::{Context, Experiment, Overrides};
use harness::model::Substeps;
use harness::runner::{self, RunOptions};
use harness::rust_ctrl::Registry;

mod support;

fn context() -> Context {
    let mut r = Registry::builtin();
    harness::fmu::register(&mut r);
    Context::new(r, support::defaults().model)
}

#[test]
fn the_fmu_pd_tracks_exactly_as_rust_ctrls_pd() {
    let path = support::repo("examples/fmu/pd.toml");
    assert!(
        support::repo("examples/fmu/pd.fmu").is_file(),
        "the build script builds the test FMU"
    );
    let ctx = context();
    // Two experiments (1 and 4 substeps), all four runs at once on the pool: each FMU run has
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
    for pair in outs.chunks(2) {
        let (fmu, pd) = (&pair[0], &pair[1]);
        assert_eq!((fmu.controller(), pd.controller()), ("PD-FMU", "PD"));
        for (a, b) in [
            (fmu.result.truth.rms, pd.result.truth.rms),
            (fmu.result.truth.max, pd.result.truth.max),
            (fmu.result.measured.rms, pd.result.measured.rms),
        ] {
            assert!((a - b).abs() <= 1e-9 * b.abs(), "FMU {a} vs PD {b}");
        }
        let same = fmu.result.trace.iter().zip(&pd.result.trace).all(|(a, b)| a.v == b.v);
        println!(
            "substeps {}: PD-FMU ‖e‖₂ = {:.9} µm, PD {:.9} µm; every command identical: {same}",
            fmu.experiment.gantry.substeps,
            fmu.result.truth.rms * 1e6,
            pd.result.truth.rms * 1e6
        );
    }
}

#[test]
fn a_specs_relative_bars_hold_for_an_fmu() {
    let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .arg("check")
        .arg(support::repo("examples/fmu/spec.toml"))
        .arg("--out")
        .arg(tempfile::tempdir().unwrap().path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("all 2 bars pass"), "{text}");
}

//! Cost per tick of a controller exported as an FMU (examples/fmu/pd.fmu, the PD of
//! examples/fmu/pd/pd.c, FMI 2.0; examples/fmu/pd3.fmu, its FMI 3.0 twin), in one run:
//! `cargo bench --bench fmu`.
//!
//! - the controller's step alone (set 5 inputs, doStep, get the output), against rust-ctrl's
//!   PD with the same gains, over 1 000 000 synthetic ticks;
//! - a whole closed-loop run of Experiment I (examples/fmu/pd.toml, 100 000 ticks), each FMU
//!   against the PD, run one after the other on this thread.
//!
//! - the same closed-loop run of pd.fmu in a worker process (the suite's isolation of foreign
//!   code, `harness::run::isolate`: the worker started, the experiment rebuilt there, the
//!   reply read back) against in process, per tick over the whole 20 s run.
//!
//! Medians of 7 rounds; the difference is the FMU call's cost.
use std::sync::Arc;
use std::time::Instant;

use harness::run::runner::{self, RunOptions};
use harness::rust_ctrl::Registry;
use harness::rust_ctrl::interface::{Input, Measurement, Reference};
use harness::setup::experiment::{Context, Experiment, Overrides};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut registry = Registry::builtin();
    fmu_controller::register(&mut registry);
    let ctx = Context::new(registry, root.join("models/gantry.xml"));
    let e = Arc::new(
        Experiment::load(&root.join("examples/fmu/pd.toml"), &ctx, &Overrides::default())
            .expect("examples/fmu/pd.toml and the FMU the build script makes (cargo build)"),
    );
    let names = ["PD-FMU", "PD-FMU3", "PD"];
    let plans: Vec<_> = names.iter().map(|n| e.controller(n).unwrap()).collect();
    let n = 1_000_000;
    let mut step = [vec![], vec![], vec![]];
    for _ in 0..7 {
        for (i, plan) in plans.iter().enumerate() {
            let mut c = plan.build();
            c.reset();
            let t0 = Instant::now();
            let mut acc = 0.0;
            for k in 0..n {
                let t = k as f64 * 2e-4;
                let input = Input {
                    t,
                    reference: Reference {
                        x: 0.1 * t.sin(),
                        v: 0.1 * t.cos(),
                        a: -0.1 * t.sin(),
                    },
                    measured: Measurement {
                        x: 0.1 * t.sin() + 1e-6,
                        v: 0.1 * t.cos(),
                    },
                };
                acc += c.step(&input).v;
            }
            std::hint::black_box(acc);
            step[i].push(t0.elapsed().as_secs_f64() / n as f64);
        }
    }
    let opts = RunOptions {
        in_place: true,
        ..RunOptions::default()
    };
    let mut run = [vec![], vec![], vec![]];
    let ticks = e.loop_spec.steps() as f64;
    let index: Vec<usize> = names
        .iter()
        .map(|n| e.controllers.iter().position(|c| c.name == *n).unwrap())
        .collect();
    for _ in 0..7 {
        for (i, idx) in index.iter().enumerate() {
            let t0 = Instant::now();
            let out = runner::run_one(&e, *idx, &opts).unwrap();
            assert_eq!(out.controller(), names[i]);
            std::hint::black_box(out.result.truth);
            run[i].push(t0.elapsed().as_secs_f64() / ticks);
        }
    }
    // In a worker process, as the command line runs an FMU, against in process.
    let iso = harness::run::isolate::Isolation::new(env!("CARGO_BIN_EXE_gantry-suite").into(), &["fmu"]);
    let isolated = RunOptions {
        in_place: true,
        isolation: Some(&iso),
        ..RunOptions::default()
    };
    let (mut here, mut worker) = (vec![], vec![]);
    for _ in 0..7 {
        for (opts, into) in [(&opts, &mut here), (&isolated, &mut worker)] {
            let t0 = Instant::now();
            let out = runner::run_one(&e, index[0], opts).unwrap();
            std::hint::black_box(out.result.truth);
            into.push(t0.elapsed().as_secs_f64() / ticks);
        }
    }
    let us = |v: &Vec<f64>| median(v.clone()) * 1e6;
    println!("FMU controllers against rust-ctrl's PD, medians of 7 rounds:");
    for (i, label) in [(0, "FMI 2.0 (pd.fmu) "), (1, "FMI 3.0 (pd3.fmu)")] {
        println!(
            "  {label} step alone:      FMU {:.3} µs, PD {:.3} µs: the FMU call costs {:.3} µs per tick ({n} ticks)",
            us(&step[i]),
            us(&step[2]),
            us(&step[i]) - us(&step[2])
        );
        println!(
            "  {label} closed-loop run: FMU {:.3} µs/tick, PD {:.3} µs/tick: +{:.3} µs per tick (Experiment I, {ticks} ticks)",
            us(&run[i]),
            us(&run[2]),
            us(&run[i]) - us(&run[2])
        );
    }
    println!(
        "  FMI 2.0 (pd.fmu)  isolated run:    worker {:.3} µs/tick, in process {:.3} µs/tick: {:.3}x (the whole 20 s run, start-up and reply included; in process here is a warm process, its 8th run)",
        us(&worker),
        us(&here),
        median(worker.clone()) / median(here.clone())
    );
    // As a user runs it: the command line on a scenario of pd.fmu alone, a fresh process
    // each time, with and without `--in-process`.
    let dir = std::env::temp_dir().join(format!("gantry-bench-fmu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("pd_fmu.toml");
    std::fs::write(
        &scenario,
        format!(
            "name = \"pd_fmu\"\nmodel = {:?}\n[[controllers]]\nkind = \"fmu\"\nname = \"PD-FMU\"\npath = {:?}\nparameters = {{ k_p = 1.0e4, k_d = 200.0, k_ff = 1.0, e_n = 1.55 }}\n",
            root.join("models/gantry.xml").display().to_string(),
            root.join("examples/fmu/pd.fmu").display().to_string()
        ),
    )
    .unwrap();
    let command = |extra: &[&str]| {
        let t0 = Instant::now();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
            .args(["run", scenario.to_str().unwrap(), "--no-mcap", "--out"])
            .arg(dir.join("out"))
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        t0.elapsed().as_secs_f64() / ticks
    };
    let (mut cmd_here, mut cmd_worker) = (vec![], vec![]);
    for _ in 0..7 {
        cmd_worker.push(command(&[]));
        cmd_here.push(command(&["--in-process"]));
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "  FMI 2.0 (pd.fmu)  the command:     `run` {:.3} µs/tick, `run --in-process` {:.3} µs/tick: {:.3}x (a fresh process each, everything included)",
        us(&cmd_worker),
        us(&cmd_here),
        median(cmd_worker.clone()) / median(cmd_here.clone())
    );
}

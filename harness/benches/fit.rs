//! What `fit` costs, in one run. `cargo bench -p harness --bench fit`.
//!
//! 1. Per simulated step, a replay rollout (a recorded run's commands replayed segment by
//!    segment, 0.1 s each after a 10 ms pre-roll, pre-roll steps counted) against a closed-loop
//!    tick of the same plant and controller: `examples/fit/stage_heldout.toml` (LuGre friction,
//!    cogging, a delay), C3, 10 s. Medians of 7 rounds, each round both back to back; target
//!    ≤ 1.2×.
//! 2. The example fit (examples/fit/: 10 parameters, 30 s at 5 kHz, 299 segments, a held-out
//!    run) from the excitation to fit.json, on the machine's cores: its wall time, iterations
//!    and replays (target < 60 s on 2 cores).
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use harness::plant::AxisLoop;
use harness::plant::replay::{Replay, Segment};
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Experiment, Overrides};
use harness::studies::fit::{Fit, FitOptions};

mod common;
use common::{median, repo};

fn context() -> Context {
    Context::new(Registry::builtin(), repo("models/gantry.xml"))
}

fn main() {
    let ctx = context();
    let e = Experiment::load(&repo("examples/fit/stage_heldout.toml"), &ctx, &Overrides::default()).unwrap();
    let plan = &e.controllers[0];
    let n = e.loop_spec.steps();
    let mut lp = AxisLoop::new(&e.gantry);
    let trace = lp.run(&e.loop_spec, plan.build().as_mut()).unwrap().trace;
    let v: Vec<f64> = trace.iter().map(|t| t.v).collect();
    let x: Vec<[f64; 2]> = trace.iter().map(|t| [t.x, t.xdot]).collect();
    let (seg, warm) = (500, 50);
    let mut replay = Replay::new(e.gantry.clone(), e.loop_spec.clone()).unwrap();
    let mut out = vec![0.0; seg];
    let (mut closed, mut replayed) = (vec![], vec![]);
    for _ in 0..7 {
        let t0 = Instant::now();
        let r = lp.run(&e.loop_spec, plan.build().as_mut()).unwrap();
        closed.push(t0.elapsed().as_secs_f64() / n as f64);
        std::hint::black_box(r.truth);
        let (t0, mut steps) = (Instant::now(), 0usize);
        let mut s = warm;
        while s + seg < v.len() {
            let segment = Segment {
                warm_from: s - warm,
                warm_state: x[s - warm],
                start: s,
                state: x[s],
                commands: &v[s - warm..s + seg],
            };
            replay.run(&segment, &mut out).unwrap();
            std::hint::black_box(&out);
            steps += warm + seg;
            s += seg;
        }
        replayed.push(t0.elapsed().as_secs_f64() / steps as f64);
    }
    let ratio = median(replayed.iter().zip(&closed).map(|(a, b)| a / b).collect());
    println!(
        "replay {:.3} µs/step against the closed loop's {:.3} µs/tick (C3, stage_heldout): ratio {ratio:.3}× (median of 7 per-round ratios; target ≤ 1.2×)",
        median(replayed) * 1e6,
        median(closed) * 1e6
    );
    example_fit(&ctx);
}

/// examples/fit/ end to end into a temporary folder: excite, record, fit.
fn example_fit(ctx: &Context) {
    let dir = std::env::temp_dir().join(format!("gantry-fit-bench-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("rec")).unwrap();
    for f in [
        "base.toml",
        "fit.toml",
        "stage_truth.toml",
        "stage_truth.xml",
        "stage_heldout.toml",
    ] {
        std::fs::copy(repo(&format!("examples/fit/{f}")), dir.join(f)).unwrap();
    }
    let base = Experiment::load(&dir.join("base.toml"), ctx, &Overrides::default()).unwrap();
    let (rows, _) = harness::studies::fit::excite::excitation(&base, 30.0);
    let csv: String = std::iter::once("t,x_d\n".to_string())
        .chain(rows.iter().map(|(t, x)| format!("{t:.6},{x:.9}\n")))
        .collect();
    std::fs::write(dir.join("excite.csv"), csv).unwrap();
    for (scenario, log) in [("stage_truth.toml", "train"), ("stage_heldout.toml", "heldout")] {
        let e = Arc::new(Experiment::load(&dir.join(scenario), ctx, &Overrides::default()).unwrap());
        let stop = AtomicBool::new(false);
        let logging = harness::run::runner::Logging {
            dir: dir.join("rec"),
            options: harness::run::mcaplog::LogOptions::new(1).unwrap(),
        };
        let opts = harness::run::runner::RunOptions {
            logging: Some(&logging),
            pool: None,
            in_place: false,
            stop: Box::leak(Box::new(stop)),
            on_done: &|_| {},
            on_failed: &|_| {},
            isolation: None,
        };
        let runs = harness::run::runner::run_all(std::slice::from_ref(&e), &opts).unwrap();
        let path = runs.done[0].log.clone().unwrap();
        std::fs::rename(path, dir.join(format!("rec/{log}.mcap"))).unwrap();
    }
    let fit = Fit::load(&dir.join("fit.toml"), ctx).unwrap();
    let stop = AtomicBool::new(false);
    let t0 = Instant::now();
    let o = fit
        .run(&FitOptions {
            pool: None,
            stop: &stop,
            on_line: &|_| {},
        })
        .unwrap();
    println!(
        "fit of {} parameters to 30 s at 5 kHz ({} segments): {:.1} s wall on {} threads, {} iterations, {} replays (target < 60 s on 2 cores)",
        fit.params.len(),
        fit.train.iter().map(|p| p.segments.len()).sum::<usize>(),
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        o.iterations,
        o.rollouts
    );
    let _ = std::fs::remove_dir_all(&dir);
}

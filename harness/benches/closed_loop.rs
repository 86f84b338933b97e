//! Per-step cost of the closed loop against bare `mj_step` of the same model, in one run.
//! Target: closed loop ≤ 1.15× bare stepping. `cargo bench -p harness --bench closed_loop`.
//!
//! The baseline of each controller is bare `mj_step` replaying that controller's own motor
//! voltages (the same physics work: a sliding carriage costs MuJoCo's friction constraint
//! more than one at rest). Each measurement simulates 20 s (100 000 control periods, one
//! substep); baseline and loop are measured back to back in each of 11 rounds, and the
//! median of the per-round ratios is printed, which cancels most of a shared machine's drift.
use std::time::Instant;

use harness::plant::AxisLoop;
use rust_ctrl::{Controller, Diarc, DiarcParams, LumpedDiarc, LumpedParams, Pd, PdParams};

mod common;
use common::median;

fn main() {
    let (g, spec) = common::paper_plant();
    let n = spec.steps();
    let mut lp = AxisLoop::new(&g);
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(Pd::new("PD", PdParams::default()).unwrap()),
        Box::new(Diarc::new("C3", DiarcParams::default()).unwrap()),
        Box::new(LumpedDiarc::new("C4", LumpedParams::c4(rust_ctrl::DeadZone::EXP1)).unwrap()),
    ];
    let voltages: Vec<Vec<f64>> = ctrls
        .iter_mut()
        .map(|c| lp.run(&spec, c.as_mut()).unwrap().trace.iter().map(|t| t.w).collect())
        .collect();
    let rounds = 11;
    let mut bare: Vec<Vec<f64>> = vec![vec![]; ctrls.len()];
    let mut closed: Vec<Vec<f64>> = vec![vec![]; ctrls.len()];
    for _ in 0..rounds {
        for (i, c) in ctrls.iter_mut().enumerate() {
            let t0 = Instant::now();
            lp.bare_replay(&voltages[i]);
            bare[i].push(t0.elapsed().as_secs_f64() / n as f64);
            let t0 = Instant::now();
            let r = lp.run(&spec, c.as_mut()).expect("run");
            closed[i].push(t0.elapsed().as_secs_f64() / n as f64);
            std::hint::black_box(r.truth);
        }
    }
    for (i, c) in ctrls.iter().enumerate() {
        let ratio = median(closed[i].iter().zip(&bare[i]).map(|(a, b)| a / b).collect());
        println!(
            "{:<4} closed loop {:.3} µs/step, bare mj_step replaying its voltages {:.3} µs/step: ratio {:.3}× (median of {rounds} per-round ratios; target ≤ 1.15×)",
            c.name(),
            median(closed[i].clone()) * 1e6,
            median(bare[i].clone()) * 1e6,
            ratio
        );
    }
}

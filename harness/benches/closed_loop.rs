//! Per-step cost of the closed loop against bare `mj_step` of the same model, in one run.
//! Target: closed loop ≤ 1.15× bare stepping. `cargo bench -p harness --bench closed_loop`.
//!
//! Each measurement simulates 20 s (100 000 control periods, one substep); the two are
//! interleaved over 9 rounds and the medians compared, which cancels most of a shared
//! machine's drift.
use std::time::Instant;

use harness::model::{Gantry, Substeps};
use harness::sim::{AxisLoop, LoopSpec};
use rust_ctrl::{Controller, Diarc, DiarcParams, LumpedDiarc, LumpedParams, Pd, PdParams};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let g = Gantry::load(&harness::default_model_path(), 2e-4, Substeps::Count(1)).unwrap();
    let spec = LoopSpec::paper();
    let n = spec.steps();
    let mut lp = AxisLoop::new(&g);
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(Pd::new("PD", PdParams::default()).unwrap()),
        Box::new(Diarc::new(DiarcParams::default()).unwrap()),
        Box::new(LumpedDiarc::new("C4", LumpedParams::c4(rust_ctrl::DeadZone::EXP1)).unwrap()),
    ];
    // The baseline replays C3's voltages: bare mj_step doing the same physics.
    let w: Vec<f64> = lp.run(&spec, ctrls[1].as_mut()).unwrap().trace.iter().map(|t| t.w).collect();
    let rounds = 9;
    let mut bare = vec![];
    let mut closed: Vec<Vec<f64>> = vec![vec![]; ctrls.len()];
    for _ in 0..rounds {
        let t0 = Instant::now();
        lp.bare_replay(&w);
        bare.push(t0.elapsed().as_secs_f64() / n as f64);
        for (i, c) in ctrls.iter_mut().enumerate() {
            let t0 = Instant::now();
            let r = lp.run(&spec, c.as_mut()).expect("run");
            closed[i].push(t0.elapsed().as_secs_f64() / n as f64);
            std::hint::black_box(r.truth);
        }
    }
    let b = median(bare);
    println!("bare mj_step (replay):   {:.3} µs/step (median of {rounds} × {n} steps)", b * 1e6);
    for (i, c) in ctrls.iter().enumerate() {
        let m = median(closed[i].clone());
        println!("closed loop with {:<4}    {:.3} µs/step   ratio {:.3}× (target ≤ 1.15×)", c.name(), m * 1e6, m / b);
    }
}

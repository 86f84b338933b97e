//! Per-step cost of each controller (criterion). Target: C3 ≤ 0.3 µs on this machine.
use criterion::{Criterion, criterion_group, criterion_main};
use rust_ctrl::reference::Sinusoids;
use rust_ctrl::{Controller, Input, Measurement};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let dz = rust_ctrl::DeadZone::EXP1;
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(rust_ctrl::LumpedDiarc::new("C1", rust_ctrl::LumpedParams::c1()).unwrap()),
        Box::new(rust_ctrl::LumpedDiarc::new("C2", rust_ctrl::LumpedParams::c2([1.6, 1.8, 1.8, -1.4])).unwrap()),
        Box::new(rust_ctrl::Diarc::new("C3", rust_ctrl::DiarcParams::default()).unwrap()),
        Box::new(rust_ctrl::LumpedDiarc::new("C4", rust_ctrl::LumpedParams::c4(dz)).unwrap()),
        Box::new(rust_ctrl::RobustAdaptive::new("C5", rust_ctrl::RobustParams::default()).unwrap()),
    ];
    let traj = Sinusoids::paper();
    // Pre-computed inputs along the trajectory with a small tracking error, so that the
    // estimator's update path (not only the hold path) is exercised.
    let inputs: Vec<Input> = (0..5000)
        .map(|k| {
            let t = 1.0 + k as f64 * 2e-4;
            let r = traj.at(t);
            let q = ((r.x + 1e-6 * (7.0 * t).sin()) / 0.5e-6).round() * 0.5e-6;
            Input {
                t,
                reference: r,
                measured: Measurement { x: q, v: r.v },
            }
        })
        .collect();
    let mut group = c.benchmark_group("controller_step");
    for ctrl in ctrls.iter_mut() {
        let name = ctrl.name().to_string();
        group.bench_function(&name, |b| {
            let mut i = 0usize;
            b.iter(|| {
                let out = ctrl.step(black_box(&inputs[i]));
                i = (i + 1) % inputs.len();
                black_box(out)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! `step()` of every controller allocates nothing: a counting global allocator (per thread,
//! so that parallel tests do not disturb each other) sees zero allocations across many steps.
#![allow(unsafe_code)]
use rust_ctrl::reference::Sinusoids;
use rust_ctrl::*;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations_in;

#[test]
fn no_controller_allocates_in_step() {
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(LumpedDiarc::new("C1", LumpedParams::c1()).unwrap()),
        Box::new(LumpedDiarc::new("C2", LumpedParams::c2([1.6, 1.8, 1.8, -1.4])).unwrap()),
        Box::new(Diarc::new("C3", DiarcParams::default()).unwrap()),
        Box::new(LumpedDiarc::new("C4", LumpedParams::c4(DeadZone::EXP1)).unwrap()),
        Box::new(RobustAdaptive::new("C5", RobustParams::default()).unwrap()),
        Box::new(Pd::new("PD", PdParams::default()).unwrap()),
    ];
    let traj = Sinusoids::paper();
    let inputs: Vec<Input> = (0..20_000)
        .map(|k| {
            let t = k as f64 * 2e-4;
            let r = traj.at(t);
            let q = ((r.x + 2e-6 * (9.0 * t).sin()) / 0.5e-6).round() * 0.5e-6;
            Input {
                t,
                reference: r,
                measured: Measurement { x: q, v: r.v },
            }
        })
        .collect();
    for c in ctrls.iter_mut() {
        let mut acc = 0.0;
        let n = allocations_in(|| {
            for i in &inputs {
                acc += c.step(i).v;
            }
        });
        assert!(acc.is_finite());
        assert_eq!(n, 0, "{} allocated {n} times in {} steps", c.name(), inputs.len());
    }
    // The counter works: a Vec allocates.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 10]))) > 0);
}

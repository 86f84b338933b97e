//! The closed loop (sensor, controller, dead-zone, mj_step, checks, trace) allocates nothing
//! per tick: a 2 s run makes exactly as many allocations as a 1 s run (the trace is
//! reserved up front, MuJoCo steps in its own arena).
#![allow(unsafe_code)]
use harness::model::{Gantry, Substeps};
use harness::sim::{AxisLoop, LoopSpec};
use rust_ctrl::{Diarc, DiarcParams};

mod support;

#[path = "../rust-ctrl/tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations_in;

#[test]
fn allocations_do_not_grow_with_run_length() {
    let g = Gantry::load(&support::defaults().model, 2e-4, Substeps::Count(1)).unwrap();
    let mut lp = AxisLoop::new(&g);
    let mut c3 = Diarc::new("C3", DiarcParams::default()).unwrap();
    let mut count = |duration: f64| {
        let spec = LoopSpec {
            duration,
            metric_period: 0.5,
            ..LoopSpec::paper()
        };
        let mut len = 0;
        let n = allocations_in(|| len = lp.run(&spec, &mut c3).unwrap().trace.len());
        assert_eq!(len, spec.steps());
        n
    };
    let (one, two) = (count(1.0), count(2.0));
    assert_eq!(one, two, "1 s: {one} allocations, 2 s: {two}");
}

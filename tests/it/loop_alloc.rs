//! The closed loop (sensor, controller, dead-zone, mj_step, checks, trace) allocates nothing
//! per tick: a 2 s run makes exactly as many allocations as a 1 s run (the trace is
//! reserved up front, MuJoCo steps in its own arena).
use harness::plant::model::{Gantry, Substeps};
use harness::plant::{AxisLoop, LoopSpec};
use rust_ctrl::{Diarc, DiarcParams};

use crate::support;

use crate::counting_alloc::allocations_in;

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

/// Memory independent of duration: with the figure trace capped (here at 2000 ticks, the
/// suite's cap being harness::plant::TRACE_CAP), a run 10× longer asks the allocator for no
/// more bytes, and its metrics still come from every tick of the window.
#[test]
fn a_run_ten_times_longer_allocates_no_more_bytes() {
    use crate::counting_alloc::allocated_in;
    let g = Gantry::load(&support::defaults().model, 2e-4, Substeps::Count(1)).unwrap();
    let mut lp = AxisLoop::new(&g);
    let mut c3 = Diarc::new("C3", DiarcParams::default()).unwrap();
    let mut run = |duration: f64, cap: usize| {
        let spec = LoopSpec {
            duration,
            metric_period: 0.5,
            trace_cap: cap,
            ..LoopSpec::paper()
        };
        let mut r = None;
        let (_, bytes) = allocated_in(|| r = Some(lp.run(&spec, &mut c3).unwrap()));
        (bytes, r.unwrap())
    };
    let (short, rs) = run(2.0, 2000);
    let (long, rl) = run(20.0, 2000);
    assert_eq!(short, long, "2 s: {short} bytes, 20 s: {long} bytes");
    assert!(rs.is_decimated() && rl.is_decimated() && rl.trace.len() <= 2000);
    assert_eq!((rl.steps, rl.window().len()), (100_000, 2500));
    // The decimated run's figures equal the full run's: same window, same extremes.
    let (_, full) = run(20.0, harness::plant::TRACE_CAP);
    assert!(!full.is_decimated() && full.trace.len() == 100_000);
    assert_eq!((rl.truth, rl.measured), (full.truth, full.measured));
    assert_eq!(rl.theta_extent, full.theta_extent);
    assert_eq!(rl.last(), full.last());
    assert_eq!(rl.trace.last().unwrap().t, full.trace.last().unwrap().t);
    // The peaks are kept: the decimated trace's largest |e| is the full trace's.
    let peak = |tr: &[harness::plant::Tick]| tr.iter().map(|t| (t.x - t.reference.x).abs()).fold(0.0, f64::max);
    assert_eq!(peak(&rl.trace), peak(&full.trace));
}

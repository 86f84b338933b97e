//! Sweep throughput on two cores against one, in one run. Target: ≥ 1.8×.
//! `cargo bench -p harness --bench sweep`.
//!
//! The sweep: scenarios/sweeps/bench.toml (16 rows: 8 load variants × C2, C3, each a 4 s
//! run of trajectory (35)). Each round runs the whole sweep on a rayon pool of one thread,
//! then on a pool of two; the ratio is taken per round (so both halves see the same
//! machine load) and its median over 7 rounds is reported with the median throughputs.
use std::time::Instant;

use harness::run::runner::RunOptions;
use harness::studies::sweep::Plan;

mod common;
use common::median;

fn main() {
    let path = common::repo("scenarios/sweeps/bench.toml");
    let plan = Plan::load(&path, &common::context()).unwrap();
    let rows = plan.rows.len() as f64;
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap())
        .collect();
    // Warm-up (page cache, lazy MuJoCo initialisation), and the reference table.
    let on = |pool| RunOptions {
        pool: Some(pool),
        ..RunOptions::default()
    };
    let reference = plan.run(None, &on(&pools[1]), &|_| {}).unwrap();
    let (mut t1, mut t2, mut ratio) = (vec![], vec![], vec![]);
    for _ in 0..7 {
        let mut times = [0.0; 2];
        for (i, pool) in pools.iter().enumerate() {
            let t0 = Instant::now();
            let table = plan.run(None, &on(pool), &|_| {}).unwrap();
            times[i] = t0.elapsed().as_secs_f64();
            assert_eq!(table, reference, "a sweep's rows must not depend on the thread count");
        }
        t1.push(times[0]);
        t2.push(times[1]);
        ratio.push(times[0] / times[1]);
    }
    println!(
        "sweep {}: {} rows, {} cores available",
        plan.file.name,
        rows,
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!(
        "  1 thread : median {:.3} s, {:.2} rows/s",
        median(t1.clone()),
        rows / median(t1)
    );
    println!(
        "  2 threads: median {:.3} s, {:.2} rows/s",
        median(t2.clone()),
        rows / median(t2)
    );
    println!(
        "  throughput 2 threads / 1 thread: median {:.3}× (per round: {})",
        median(ratio.clone()),
        ratio.iter().map(|r| format!("{r:.3}")).collect::<Vec<_>>().join(", ")
    );
    println!("  (target: >= 1.8×; rows identical at both thread counts)");
}

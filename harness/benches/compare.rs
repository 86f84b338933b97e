//! The whole of `compare` (six 20 s runs, Table I, figures, summary.json, report.html)
//! against bare `mj_step` over the same number of steps, in one run. Target: ≤ 1.5×.
//! `cargo bench -p harness --bench compare`.
//!
//! The baseline replays each run's recorded motor voltages through bare `mj_step` on one
//! thread (the same physics work, 600 000 steps). `compare` is measured as the binary runs
//! it (its runs spread over the cores, MCAP logs on, their compression on background
//! threads), pinned to one thread, and without logs. Medians of 5 rounds.
use std::time::Instant;

use std::sync::Arc;

use harness::judge::check::{Bar, SpecFile};
use harness::judge::paper;
use harness::plant::AxisLoop;
use harness::present::report;
use harness::run::runner::{self, RunOptions};
use harness::setup::experiment::Experiment;

fn compare_once(
    list: &[Arc<Experiment>],
    bars: &[Bar],
    out: &std::path::Path,
    mcap: bool,
    pool: Option<&rayon::ThreadPool>,
) -> usize {
    let logging = runner::Logging {
        dir: out.to_path_buf(),
        options: Default::default(),
    };
    let opts = RunOptions {
        logging: mcap.then_some(&logging),
        pool,
        ..RunOptions::default()
    };
    let outs = runner::run(list, &opts).unwrap();
    let mut text = report::table_one(&outs);
    let findings = paper::findings(bars, &outs);
    text.push_str(&paper::findings_text(&findings));
    report::write_outputs(out, "bench", &outs, true, &text, &findings)
        .unwrap()
        .len()
}

mod common;
use common::median;

fn main() {
    let list = vec![
        common::experiment("scenarios/exp1.toml"),
        common::experiment("scenarios/exp2.toml"),
    ];
    let bars = SpecFile::load(&common::repo("specs/paper.toml")).unwrap().bars;
    let outs = runner::run(&list, &RunOptions::default()).unwrap();
    let voltages: Vec<(Arc<Experiment>, Vec<f64>)> = outs
        .iter()
        .map(|o| (o.experiment.clone(), o.result.trace.iter().map(|t| t.w).collect()))
        .collect();
    let steps: usize = voltages.iter().map(|(_, w)| w.len()).sum();
    let tmp = std::env::temp_dir().join(format!("gantry-bench-{}", std::process::id()));
    harness::render::output::prepare_out_dir(&tmp).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();

    let (mut bare, mut cmp, mut cmp1, mut cmp_nolog) = (vec![], vec![], vec![], vec![]);
    for _ in 0..5 {
        let t0 = Instant::now();
        for (e, w) in &voltages {
            AxisLoop::new(&e.gantry).bare_replay(w);
        }
        bare.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        compare_once(&list, &bars, &tmp, true, None);
        cmp.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        compare_once(&list, &bars, &tmp, true, Some(&one));
        cmp1.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        compare_once(&list, &bars, &tmp, false, None);
        cmp_nolog.push(t0.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&tmp);
    let (b, c, c1, cn) = (median(bare), median(cmp), median(cmp1), median(cmp_nolog));
    let th = rayon::current_num_threads();
    println!("bare mj_step, {steps} steps (1 thread):                   {b:.3} s");
    println!(
        "compare with MCAP logs, runs + plots + files ({th} threads): {c:.3} s   ratio {:.2}× (target ≤ 1.5×)",
        c / b
    );
    println!(
        "compare with MCAP logs, pinned to 1 thread:               {c1:.3} s   ratio {:.2}×",
        c1 / b
    );
    println!(
        "compare without logs (--no-mcap, {th} threads):             {cn:.3} s   ratio {:.2}×",
        cn / b
    );
}

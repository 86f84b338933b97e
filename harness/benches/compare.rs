//! The whole of `compare` (six 20 s runs, Table I, figures, summary.json, report.html)
//! against bare `mj_step` over the same number of steps, in one run. Target: ≤ 1.5×.
//! `cargo bench -p harness --bench compare`.
//!
//! The baseline replays each run's recorded motor voltages through bare `mj_step` on one
//! thread (the same physics work, 600 000 steps). `compare` is measured as the binary runs
//! it (its runs spread over the cores, MCAP logs on, their compression on background
//! threads), pinned to one thread, and without logs. Medians of 5 rounds.
use std::time::Instant;

use harness::report;
use harness::runner;
use harness::scenario::Scenario;
use harness::sim::AxisLoop;

fn compare_once(list: &[Scenario], out: &std::path::Path, mcap: bool) -> usize {
    let logging = runner::Logging {
        dir: out.to_path_buf(),
        options: Default::default(),
    };
    let outs = runner::run_all_logged(list, None, mcap.then_some(&logging), &|_| {}).unwrap();
    let mut text = report::table_one(&outs);
    text.push_str(&report::findings_text(&report::findings(&outs)));
    report::write_outputs(out, "bench", list, &outs, true, &text, serde_json::json!({}))
        .unwrap()
        .len()
}

mod common;
use common::median;

fn main() {
    let dir = harness::cli::default_scenarios_dir();
    let list = vec![
        Scenario::load(&dir.join("exp1.toml")).unwrap(),
        Scenario::load(&dir.join("exp2.toml")).unwrap(),
    ];
    let outs = runner::run_all(&list, None, &|_| {}).unwrap();
    let voltages: Vec<(usize, Vec<f64>)> = outs
        .iter()
        .map(|o| {
            (
                list.iter().position(|s| s.file.name == o.scenario).unwrap(),
                o.result.trace.iter().map(|t| t.w).collect(),
            )
        })
        .collect();
    let steps: usize = voltages.iter().map(|(_, w)| w.len()).sum();
    let gantries: Vec<_> = list.iter().map(|s| s.gantry(None).unwrap()).collect();
    let tmp = std::env::temp_dir().join(format!("gantry-bench-{}", std::process::id()));
    report::prepare_out_dir(&tmp).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();

    let (mut bare, mut cmp, mut cmp1, mut cmp_nolog) = (vec![], vec![], vec![], vec![]);
    for _ in 0..5 {
        let t0 = Instant::now();
        for (si, w) in &voltages {
            AxisLoop::new(&gantries[*si]).bare_replay(w);
        }
        bare.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        compare_once(&list, &tmp, true);
        cmp.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        one.install(|| compare_once(&list, &tmp, true));
        cmp1.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        compare_once(&list, &tmp, false);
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

//! `run FILE.toml`: any scenario, with the same outputs for its controllers: a line per
//! controller, the cross-axis table of a two-axis run, the estimates beside the truth,
//! figures, report.html, summary.json and the MCAP logs.
use crate::ExitCode;
use std::sync::Arc;

use harness::judge::check::SpecFile;
use harness::judge::paper;
use harness::present::report;
use harness::render::output::prepare_out_dir;
use harness::setup::experiment::{Experiment, Overrides};

use super::{Env, exit_code, isolation, logging, pool, run_with_progress, wrote};
use crate::cli::RunArgs;

pub(crate) fn run(args: RunArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let RunArgs {
        ref file,
        ref common,
        ref physics,
        ref logs,
    } = args;
    let file = &env.defaults.resolve(crate::Shipped::Scenario, file);
    let out = common.out_or("out");
    let pool = pool(common.jobs)?;
    // The output folder first: an unwritable one stops the command before anything is read.
    prepare_out_dir(&out)?;
    let over = Overrides {
        model: None,
        substeps: physics.substeps(),
        edits: vec![],
    };
    let e = Arc::new(Experiment::load(file, &env.ctx, &over)?);
    let logging = logging(logs, &out)?;
    say!(
        "run {}: {} controller(s), {} s",
        file.display(),
        e.controllers.len(),
        e.loop_spec.duration
    );
    let list = vec![e];
    let iso = isolation(common)?;
    let runs = run_with_progress("run", &list, logging.as_ref(), pool.as_ref(), iso.as_ref(), env)?;
    let outs = &runs.done;
    let mut text = String::new();
    for o in outs {
        let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
        text.push_str(&format!(
            "{:<6} ‖e‖₂ = {:8.3} µm  ‖e‖∞ = {:8.3} µm  (measured {:.3} / {:.3})\n",
            o.controller(),
            t.rms,
            t.max,
            m.rms,
            m.max
        ));
    }
    for f in &runs.failed {
        text.push_str(&format!("{:<6} FAILED: {}\n", f.controller(), f.failure));
    }
    text.push('\n');
    let cross = report::cross_axis_table(outs);
    if !cross.is_empty() {
        text.push_str(&cross);
        text.push('\n');
    }
    for o in outs.iter().filter(|o| !o.plan().theta_names.is_empty()) {
        text.push_str(&report::estimates_table(o));
        text.push('\n');
    }
    say_raw!("\n{text}");
    // The paper's findings where this is one of the paper's scenarios (exp1, exp2).
    let bars = SpecFile::load(&env.defaults.spec).map(|s| s.bars).unwrap_or_default();
    let findings = paper::findings(&bars, outs);
    let title = format!("gantry-suite: {}", list[0].name);
    let files = report::write_run_outputs(&out, &title, outs, &runs.failed, false, &text, &findings)?;
    wrote(&files, &runs, &out, env);
    Ok(exit_code(&runs))
}

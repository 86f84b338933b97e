//! `compare`: the paper's comparative experiments I and II (exp1.toml, exp2.toml): Table I
//! beside the paper's, the paper's findings (the default spec's bars of these scenarios)
//! measured, C3's and C4's estimates beside the ground truth and Fig. 5, Figs. 4-9,
//! summary.json, report.html and one MCAP log per run.
use crate::ExitCode;
use std::sync::Arc;

use harness::judge::check::SpecFile;
use harness::judge::paper;
use harness::present::report;
use harness::render::output::prepare_out_dir;
use harness::setup::experiment::{Experiment, Overrides};

use super::{Env, exit_code, isolation, logging, pool, run_with_progress, threads, wrote};
use crate::cli::CompareArgs;

pub(crate) fn run(args: CompareArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let CompareArgs {
        ref common,
        ref physics,
        ref logs,
        scenarios,
        model,
    } = args;
    let out = common.out_or("out");
    let pool = pool(common.jobs)?;
    // The output folder first: an unwritable one stops the command before anything is read.
    prepare_out_dir(&out)?;
    let dir = scenarios.unwrap_or_else(|| env.defaults.scenarios.clone());
    let over = Overrides {
        model,
        substeps: physics.substeps(),
        edits: vec![],
    };
    let list = vec![
        Arc::new(Experiment::load(&dir.join("exp1.toml"), &env.ctx, &over)?),
        Arc::new(Experiment::load(&dir.join("exp2.toml"), &env.ctx, &over)?),
    ];
    let bars = SpecFile::load(&env.defaults.spec)?.bars;
    let logging = logging(logs, &out)?;
    let n_runs: usize = list.iter().map(|e| e.controllers.len()).sum();
    say!(
        "compare: Experiment I ({}) and II ({}), {n_runs} runs of {} s on {} thread(s)",
        list[0].path.display(),
        list[1].path.display(),
        list[0].loop_spec.duration,
        threads(&pool)
    );
    let iso = isolation(common)?;
    let runs = run_with_progress("compare", &list, logging.as_ref(), pool.as_ref(), iso.as_ref(), env)?;
    let outs = &runs.done;
    let g = &list[0].gantry;
    let mut text = format!(
        "model {} ({} physics substep(s) per Ts, dt = {} s)\n\n",
        list[0].model_path.display(),
        g.substeps,
        g.timestep()
    );
    text.push_str(&report::table_one(outs));
    text.push('\n');
    let findings = paper::findings(&bars, outs);
    text.push_str(&paper::findings_text(&findings));
    text.push('\n');
    for o in outs.iter().filter(|o| o.controller() == "C3" || o.controller() == "C4") {
        text.push_str(&report::estimates_table(o));
        text.push('\n');
    }
    say_raw!("\n{text}");
    say!("writing {} ...", out.display());
    let files = report::write_run_outputs(
        &out,
        "gantry-suite: the paper's comparative experiments",
        outs,
        &runs.failed,
        true,
        &text,
        &findings,
    )?;
    wrote(&files, &runs, &out, env);
    Ok(exit_code(&runs))
}

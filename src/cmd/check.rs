//! `check [SPEC.toml] [--baseline DIR] [--save-baseline FILE]`: runs a validation spec (default: the paper's
//! findings); exit 0 when every bar passes and, against a baseline, no metric got worse
//! beyond its tolerance; 1 otherwise. Writes summary.json (the runs, the bars, the
//! comparison), check.html (the bars with their headroom, the runs, every figure) and a
//! JUnit XML report for CI systems, and an MCAP log per run (`--no-mcap`: none). The physics
//! flags are `run`'s: `--substeps`/`--timestep` replace each scenario's step and a spec's
//! substeps lists.
use crate::ExitCode;

use harness::judge::baseline::{self, Results};
use harness::judge::check::Spec;
use harness::present::check::{self as job, Outputs};
use harness::render::output::prepare_out_dir;
use harness::run::runner::RunOptions;
use harness::setup::experiment::Overrides;

use super::progress::Progress;
use super::{Env, logging, pool, progress_line, warn};
use crate::cli::CheckArgs;

pub(crate) fn run(args: CheckArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let CheckArgs {
        spec,
        junit,
        baseline,
        tolerance,
        save_baseline,
        ref physics,
        ref logs,
        ref common,
    } = args;
    let out = common.out_or("out");
    let pool = pool(common.jobs)?;
    let path = spec.map_or_else(
        || env.defaults.spec.clone(),
        |s| env.defaults.resolve(crate::Shipped::Spec, &s),
    );
    let over = Overrides {
        model: None,
        substeps: physics.substeps(),
        edits: vec![],
    };
    let spec = Spec::load_with(&path, &env.ctx, &over, &harness::render::output::read_text)?;
    // The baseline is read before anything runs: a bad folder stops the check at once.
    let base = baseline.as_deref().map(Results::load).transpose()?;
    // Then the output folder, whose stale summary goes (a baseline in the same folder was
    // read above).
    prepare_out_dir(&out)?;
    let logging = logging(logs, &out)?;
    let outputs = Outputs {
        junit: junit.unwrap_or_else(|| out.join("junit.xml")),
        save_baseline,
        ..Outputs::into_dir(&out)
    };
    let experiments: Vec<_> = spec.runs.iter().map(|r| r.experiment.clone()).collect();
    let n_runs = experiments.iter().map(|e| e.controllers.len()).sum();
    say!("{}", header(&path, &spec, n_runs, base.as_ref()));
    warn(&experiments);
    let progress = Progress::new("check", n_runs, "runs", false);
    let on_done = |o: &harness::run::runner::RunOutcome| {
        progress_line(o);
        progress.done(&format!("{} {}", o.scenario(), o.controller()));
    };
    let on_failed = |f: &harness::run::runner::FailedRun| {
        super::failed_line(f);
        progress.ended(
            &format!("{} {}", f.scenario(), f.controller()),
            &f.failure.status.as_str().replace('_', " "),
        );
    };
    let iso = super::isolation(common)?;
    let opts = RunOptions {
        logging: logging.as_ref(),
        pool: pool.as_ref(),
        in_place: false,
        stop: env.stop,
        on_done: &on_done,
        on_failed: &on_failed,
        isolation: iso.as_ref(),
    };
    let running = super::Running::start();
    let ran = job::run(&spec, &opts, base.as_ref(), tolerance, Some(&outputs));
    drop(running);
    progress.finish();
    let ran = ran?;
    say_raw!("\n{}", ran.text);
    if let Some(b) = &base {
        say_raw!("\n{}", baseline::table(&job::baseline_title(b), &ran.changes, false));
    }
    if let Some(file) = &outputs.save_baseline {
        say!("baseline: {} ({} runs)", file.display(), ran.checked.runs.len());
    }
    say!(
        "report: {} ({} figures); JUnit report: {}; summary: {}",
        out.join("check.html").display(),
        ran.files.len().saturating_sub(1) / 2,
        outputs.junit.display(),
        out.join("summary.json").display()
    );
    if logging.is_some() {
        say!("MCAP logs: {} in {}", ran.checked.runs.len(), out.display());
    }
    env.wall_time();
    if ran.stopped() {
        return Ok(crate::stopped_code());
    }
    Ok(if ran.pass() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The first line: what the check runs (`n_runs` runs).
fn header(path: &std::path::Path, spec: &Spec, n_runs: usize, base: Option<&Results>) -> String {
    let n_bars: usize = spec
        .runs
        .iter()
        .map(|r| {
            spec.file
                .bars
                .iter()
                .filter(|b| b.scenario == r.experiment.name)
                .count()
        })
        .sum();
    format!(
        "check {}: {} scenario(s), {n_runs} run(s), {n_bars} bar(s){}",
        path.display(),
        spec.file.scenarios.len(),
        base.map(|b| format!(", against the baseline {}", b.path.display()))
            .unwrap_or_default()
    )
}

//! `check [SPEC.toml] [--baseline DIR] [--save-baseline FILE]`: runs a validation spec (default: the paper's
//! findings); exit 0 when every bar passes and, against a baseline, no metric got worse
//! beyond its tolerance; 1 otherwise. Writes summary.json (the runs, the bars, the
//! comparison), check.html (the bars with their headroom, the runs, every figure) and a
//! JUnit XML report for CI systems, and an MCAP log per run (`--no-mcap`: none). The physics
//! flags are `run`'s: `--substeps`/`--timestep` replace each scenario's step and a spec's
//! substeps lists.
use crate::ExitCode;
use std::path::PathBuf;

use harness::judge::baseline::{self, Percent, Recorded, Results};
use harness::judge::check::{self, Spec};
use harness::render::output::{prepare_out_dir, write_atomic};
use harness::run::runner::RunOptions;
use harness::setup::experiment::Overrides;

use super::progress::Progress;
use super::{Env, logging, pool, progress_line, warn};
use crate::cli::{Common, LogFlags, PhysicsFlags};

/// What `check` is asked, beside the flags every command has.
pub(crate) struct Args {
    /// The spec (none: the paper's).
    pub spec: Option<PathBuf>,
    /// Where the JUnit report goes (none: into the output folder).
    pub junit: Option<PathBuf>,
    /// A previous result folder or summary to compare with.
    pub baseline: Option<PathBuf>,
    /// How much worse a metric may get against it.
    pub tolerance: Percent,
    /// Where to write this check's figures as a baseline file.
    pub save_baseline: Option<PathBuf>,
}

pub(crate) fn run(
    args: Args,
    common: &Common,
    physics: &PhysicsFlags,
    logs: &LogFlags,
    env: &Env,
) -> anyhow::Result<ExitCode> {
    let Args {
        spec,
        junit,
        baseline,
        tolerance,
        save_baseline,
    } = args;
    let out = common.out_or("out");
    let pool = pool(common.jobs)?;
    // The output folder first: an unwritable one stops the command before anything is read.
    let path = spec.unwrap_or_else(|| env.defaults.spec.clone());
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
    let junit = junit.unwrap_or_else(|| out.join("junit.xml"));
    let n_scenarios = spec.file.scenarios.len();
    let n_runs: usize = spec.runs.iter().map(|r| r.experiment.controllers.len()).sum();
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
    say!(
        "check {}: {n_scenarios} scenario(s), {} run(s), {n_bars} bar(s){}",
        path.display(),
        n_runs,
        base.as_ref()
            .map(|b| format!(", against the baseline {}", b.path.display()))
            .unwrap_or_default()
    );
    let experiments: Vec<_> = spec.runs.iter().map(|r| r.experiment.clone()).collect();
    warn(&experiments);
    let progress = Progress::new("check", n_runs, "runs", false);
    let on_done = |o: &harness::run::runner::RunOutcome| {
        progress_line(o);
        progress.done(&format!("{} {}", o.scenario(), o.controller()));
    };
    let on_failed = |f: &harness::run::runner::FailedRun| {
        super::failed_line(f);
        progress.done(&format!("{} {}", f.scenario(), f.controller()));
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
    let checked = check::evaluate(&spec, &opts);
    drop(running);
    progress.finish();
    let checked = checked?;
    let mut text = check::summary_text(&spec, &checked.bars);
    if !checked.failed.is_empty() {
        text.push_str(&format!("{} run(s) did not run to their end:\n", checked.failed.len()));
        for f in &checked.failed {
            text.push_str(&format!("  {}\n", f.line()));
        }
    }
    say_raw!("\n{text}");
    let changes = match &base {
        None => vec![],
        Some(b) => {
            let changes = spec.against_baseline(b, &checked.runs, tolerance);
            let title = format!("against the baseline {}:", b.path.display());
            say_raw!("\n{}", baseline::table(&title, &changes, false));
            write_atomic(
                &out.join("baseline.txt"),
                baseline::table(&title, &changes, true).as_bytes(),
            )?;
            changes
        }
    };
    let summary = out.join("summary.json");
    let compared = base.as_ref().map(|b| (b.path.as_path(), changes.as_slice()));
    // The figures and check.html first, summary.json last: a folder with a summary is complete.
    let files = harness::present::report::write_check_outputs(&out, &spec, &checked, compared, &text)?;
    harness::present::summary::write_check(&spec, &checked, compared, &junit, &summary)?;
    if let Some(file) = &save_baseline {
        let now: Vec<Recorded> = checked.runs.iter().map(Recorded::of).collect();
        write_atomic(file, baseline::baseline_json(file, &spec.file.name, &now)?.as_bytes())?;
        say!("baseline: {} ({} runs)", file.display(), now.len());
    }
    say!(
        "report: {} ({} figures); JUnit report: {}; summary: {}",
        out.join("check.html").display(),
        files.len().saturating_sub(1) / 2,
        junit.display(),
        summary.display()
    );
    if logging.is_some() {
        say!("MCAP logs: {} in {}", checked.runs.len(), out.display());
    }
    env.wall_time();
    let pass = checked.pass() && changes.iter().all(|c| c.pass());
    if checked
        .failed
        .iter()
        .any(|f| f.failure.status == harness::RunStatus::Stopped)
    {
        return Ok(crate::stopped_code());
    }
    Ok(if pass { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

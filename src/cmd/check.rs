//! `check [SPEC.toml]`: runs a validation spec (default: the paper's findings); exit 0 when
//! every bar passes, 1 when one fails; a JUnit XML report for CI systems.
use std::path::PathBuf;
use std::process::ExitCode;

use harness::check::{self, Spec};
use harness::output::{prepare_out_dir, write_atomic};
use harness::runner::RunOptions;

use super::{Env, pool, progress_line, warn};
use crate::cli::Common;

pub(crate) fn run(
    spec: Option<PathBuf>,
    junit: Option<PathBuf>,
    common: &Common,
    env: &Env,
) -> anyhow::Result<ExitCode> {
    let out = common.out_or("out");
    let pool = pool(common.jobs)?;
    // The output folder first: an unwritable one stops the command before anything is read.
    prepare_out_dir(&out)?;
    let path = spec.unwrap_or_else(|| env.defaults.spec.clone());
    let spec = Spec::load(&path, &env.ctx)?;
    let junit = junit.unwrap_or_else(|| out.join("junit.xml"));
    let n_scenarios = spec.file.scenarios.len();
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
    println!(
        "check {}: {n_scenarios} scenario(s), {} run(s), {n_bars} bar(s)",
        path.display(),
        spec.runs.len()
    );
    let experiments: Vec<_> = spec.runs.iter().map(|r| r.experiment.clone()).collect();
    warn(&experiments);
    let opts = RunOptions {
        logging: None,
        pool: pool.as_ref(),
        stop: env.stop,
        on_done: &progress_line,
    };
    let results = check::evaluate(&spec, &opts)?;
    let text = check::summary_text(&spec, &results);
    print!("\n{text}");
    write_atomic(&junit, check::junit_xml(&spec, &results).as_bytes())?;
    println!("JUnit report: {}", junit.display());
    env.wall_time();
    Ok(if results.iter().all(|r| r.pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

//! `ablation`: Table I with each hardware effect of a profile alone, its extra rows, and the
//! whole profile, beside the paper's hardware figures; the paper's ordering (the default
//! spec's `[[ordering]]`) checked in every row.
use crate::ExitCode;

use harness::render::output::prepare_out_dir;
use harness::run::runner::RunOptions;
use harness::setup::experiment::{Experiment, Overrides};
use harness::studies::ablation::{self, Profile};

use super::progress::Progress;
use super::{Env, list, pool, threads};
use crate::cli::AblationArgs;

pub(crate) fn run(args: AblationArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let AblationArgs {
        profile,
        scenarios,
        ref common,
    } = args;
    let out = common.out_or("out/ablation");
    let pool = pool(common.jobs)?;
    // The output folder first: an unwritable one stops the command before anything is read.
    prepare_out_dir(&out)?;
    let dir = scenarios.unwrap_or_else(|| env.defaults.scenarios.clone());
    let profile_path = profile.unwrap_or_else(|| env.defaults.profile.clone());
    let prof = Profile::load(&profile_path)?;
    let over = Overrides::default();
    let exp1 = Experiment::load(&dir.join("exp1.toml"), &env.ctx, &over)?;
    let exp2 = Experiment::load(&dir.join("exp2.toml"), &env.ctx, &over)?;
    let ordering = harness::judge::check::SpecFile::load(&env.defaults.spec)?.ordering;
    if ordering.is_empty() {
        anyhow::bail!(
            "{}: no [[ordering]] entries: the ablation checks the paper's ordering with them",
            env.defaults.spec.display()
        );
    }
    let rows = prof.rows();
    say!(
        "ablation {}: {} rows × 6 runs, {} threads",
        profile_path.display(),
        rows.len(),
        threads(&pool)
    );
    let progress = Progress::new("ablation", rows.len() * 6, "runs", true);
    let on_done = |o: &harness::run::runner::RunOutcome| progress.done(&format!("{} {}", o.scenario(), o.controller()));
    let iso = super::isolation(common)?;
    let _running = super::Running::start();
    let opts = RunOptions {
        logging: None,
        pool: pool.as_ref(),
        in_place: false,
        stop: env.stop,
        on_done: &on_done,
        on_failed: &|_| {},
        isolation: iso.as_ref(),
    };
    let table = ablation::run(&env.ctx, &exp1, &exp2, &prof, &ordering, &opts);
    progress.finish();
    let table = table?;
    for w in &table.warnings {
        say_err!("warning: {w}");
    }
    let text = ablation::text(&table.rows);
    say_raw!("\n{text}");
    let sources = [
        (profile_path.as_path(), prof.text.as_str()),
        (exp1.path.as_path(), exp1.text.as_str()),
        (exp2.path.as_path(), exp2.text.as_str()),
    ];
    let files = ablation::write(&out, &table.rows, &text, &profile_path, &sources)?;
    say!("\nwrote {}", list(&files));
    env.wall_time();
    Ok(ExitCode::SUCCESS)
}

//! `sweep FILE.toml [--shard I/N] [--resume]`: a parameter sweep, its rows in parallel, with its
//! progress on stderr (`progress`); each row kept in `rows/` as it finishes (`--resume` picks them
//! up after an interruption); sweep.csv, sweep.json and the plot of its metric.
use crate::ExitCode;

use harness::render::output::prepare_out_dir;
use harness::run::runner::RunOptions;
use harness::studies::sweep::checkpoint::Checkpoint;
use harness::studies::sweep::{Plan, Shard};

use super::progress::Progress;
use super::{Env, list, pool, threads};
use crate::cli::SweepArgs;

pub(crate) fn run(args: SweepArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let SweepArgs {
        ref file,
        ref common,
        shard,
        resume,
    } = args;
    let file = &env.defaults.resolve(crate::Shipped::Sweep, file);
    let shard: Option<Shard> = shard
        .map(|s| s.resolve(|k| std::env::var(k).ok()))
        .transpose()
        .map_err(|e| anyhow::anyhow!(e))?;
    let out = common.out_or("out/sweep");
    let pool = pool(common.jobs)?;
    // The output folder first: an unwritable one stops the command before anything is read.
    prepare_out_dir(&out)?;
    let plan = Plan::load(file, &env.ctx)?;
    let checkpoint = Checkpoint::open(&out, &plan, resume)?;
    let done = if resume { checkpoint.done()? } else { Default::default() };
    let mine = plan.rows_of(shard);
    let todo = mine.iter().filter(|i| !done.contains_key(i)).count();
    say!(
        "sweep {}: {} rows ({} parameter(s) × controllers){}, {} threads",
        file.display(),
        plan.rows.len(),
        plan.params.len(),
        shard
            .map(|s| format!(", shard {}/{}: {todo} rows", s.index, s.count))
            .unwrap_or_default(),
        threads(&pool)
    );
    if resume {
        say!("resuming: {} of these rows were done, {todo} to run", mine.len() - todo);
    }
    let progress = Progress::new("sweep", todo, "rows", true);
    let iso = super::isolation(common)?;
    let _running = super::Running::start();
    let opts = RunOptions {
        logging: None,
        pool: pool.as_ref(),
        in_place: false,
        stop: env.stop,
        on_done: &|_| {},
        on_failed: &|_| {},
        isolation: iso.as_ref(),
    };
    let save_error = std::sync::Mutex::new(None);
    let table = plan.run_from(
        shard,
        &opts,
        &|row| {
            progress.done(&format!("row {} ({})", row.row, row.controller));
            if let Err(e) = checkpoint.save(row)
                && let Ok(mut slot) = save_error.lock()
            {
                slot.get_or_insert(e);
            }
        },
        done,
    );
    progress.finish();
    if let Some(e) = save_error.into_inner().ok().flatten() {
        return Err(e.into());
    }
    let table = table?;
    // The files first: a reader that stops early (`| head`) or a closed stdout loses nothing.
    let files = table.write(&out)?;
    say_raw!("{}", table.summary());
    let failed = table.rows.iter().filter(|r| !r.status.is_ok()).count();
    if failed > 0 {
        say!("{failed} row(s) did not finish (see their status)");
    }
    say!("wrote {}", list(&files));
    env.wall_time();
    Ok(ExitCode::SUCCESS)
}

//! One module per command; what they share is here: the environment every command runs in
//! ([`Env`]), the thread pool of `--jobs`, the MCAP flags, and the lines they print.
use crate::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use harness::run::isolate::Isolation;
use harness::run::mcaplog::LogOptions;
use harness::run::runner::{FailedRun, Logging, RunOutcome, Runs};
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Experiment};

use crate::Defaults;
use crate::cli::{Command, Common, LogFlags};

mod ablation;
mod check;
mod compare;
mod diff;
mod excite;
mod export_fmu;
mod fit;
mod init;
mod merge;
mod progress;
mod review;
mod run;
mod soak;
mod sweep;

/// What every command runs with.
pub(crate) struct Env {
    pub ctx: Context,
    pub defaults: Defaults,
    /// Set by Ctrl-C.
    pub stop: &'static AtomicBool,
    pub start: Instant,
}

impl Env {
    pub fn new(registry: Registry, defaults: Defaults, stop: &'static AtomicBool) -> Self {
        Self {
            ctx: Context::new(registry, defaults.model.clone()),
            defaults,
            stop,
            start: Instant::now(),
        }
    }

    pub fn wall_time(&self) {
        say!("wall time {:.2} s", self.start.elapsed().as_secs_f64());
    }
}

pub(crate) fn run(command: Command, env: &Env) -> anyhow::Result<ExitCode> {
    match command {
        Command::Compare(a) => compare::run(a, env),
        Command::Run(a) => run::run(a, env),
        Command::Check(a) => check::run(a, env),
        Command::Ablation(a) => ablation::run(a, env),
        Command::Sweep(a) => sweep::run(a, env),
        Command::Merge(a) => merge::run(a),
        Command::Fit(a) => fit::run(a, env),
        Command::Excite(a) => excite::run(a, env),
        Command::Diff(a) => diff::run(a),
        Command::Review(a) => review::run(a),
        Command::Soak(a) => soak::run(a, env),
        Command::Init(a) => init::run(&a, env),
        Command::ExportFmu(a) => export_fmu::run(a, env),
        Command::Worker => Ok(ExitCode::from(harness::run::isolate::serve(&env.ctx, env.stop))),
        Command::Describe => Ok(ExitCode::from(crate::python_kind::serve_describe(&env.ctx.registry))),
    }
}

/// How many run calls are going on (the signal thread's grace timer waits for them, see
/// `crate::watch_signals`).
pub(crate) static RUNNING: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Counts as running while it lives.
pub(crate) struct Running;

impl Running {
    pub fn start() -> Self {
        RUNNING.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        Running
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        RUNNING.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

/// Where the foreign controllers' runs go, from `--in-process`, `--run-timeout`,
/// `--run-memory`, `--grace` (which also sets the grace period of in-process runs),
/// `--require-sandbox` and `--allow-read`: a worker process per FMU or Python run, unless
/// `--in-process` (then the runs' records say that nothing limited them).
pub(crate) fn isolation(common: &Common) -> anyhow::Result<Option<Isolation>> {
    let grace = match common.grace {
        Some(g) if !(g.is_finite() && g >= 0.0) => {
            anyhow::bail!("--grace = {g}: must be a number of seconds, 0 or more")
        }
        Some(g) => g,
        None => harness::run::isolate::DEFAULT_GRACE.as_secs_f64(),
    };
    crate::set_grace(grace);
    if let Some(t) = common.run_timeout.filter(|t| !(t.is_finite() && *t > 0.0)) {
        anyhow::bail!("--run-timeout = {t}: must be a positive number of seconds");
    }
    if common.run_memory == Some(0) {
        anyhow::bail!("--run-memory = 0: must be a positive number of MB");
    }
    let (program, args) = crate::worker_program()?;
    let mut iso = Isolation::new(program, &[fmu_controller::KIND, crate::python_kind::KIND]);
    iso.args = args;
    iso.in_process = common.in_process;
    iso.require = common.require_sandbox;
    for p in &common.allow_read {
        if !p.exists() {
            anyhow::bail!("--allow-read {}: no such file or folder", p.display());
        }
    }
    iso.allow_read = common.allow_read.clone();
    if !crate::runs_in_python() {
        // The cargo-built binary: a Python class's workers are a Python with the wheel.
        iso.program_of = Some(|kind| {
            (kind == crate::python_kind::KIND)
                .then(|| crate::python_kind::program(None).ok())
                .flatten()
        });
    }
    iso.timeout = common.run_timeout;
    if let Some(mb) = common.run_memory {
        iso.memory = Some(mb << 20);
    }
    iso.grace = std::time::Duration::from_secs_f64(grace);
    Ok(Some(iso))
}

/// The exit code of a command whose runs were `runs`: 128 + the signal if one stopped
/// them, 1 if a run failed (its controller's bars fail), else 0.
pub(crate) fn exit_code(runs: &Runs) -> ExitCode {
    if runs.stopped() {
        crate::stopped_code()
    } else if runs.failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// One line per failed run, on stderr.
pub(crate) fn failed_line(f: &FailedRun) {
    say_err!("  {} (after {:.2} s)", f.line(), f.wall_s);
}

/// The pool of `--jobs` (none: rayon's default, one thread per core).
///
/// Under Slurm, `--jobs` defaults to the job's `SLURM_CPUS_PER_TASK` (the cores it was
/// given, where rayon would otherwise take every core of the node).
pub(crate) fn pool(jobs: Option<usize>) -> anyhow::Result<Option<rayon::ThreadPool>> {
    let jobs = jobs.or_else(|| {
        std::env::var("SLURM_CPUS_PER_TASK")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
    });
    match jobs {
        None => Ok(None),
        Some(0) => anyhow::bail!("--jobs = 0: must be at least 1"),
        Some(n) => Ok(Some(rayon::ThreadPoolBuilder::new().num_threads(n).build()?)),
    }
}

/// The number of threads the runs get.
pub(crate) fn threads(pool: &Option<rayon::ThreadPool>) -> usize {
    pool.as_ref()
        .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
}

/// The MCAP logs of `--no-mcap` / `--mcap-decimate`, into `dir`.
pub(crate) fn logging(logs: &LogFlags, dir: &std::path::Path) -> anyhow::Result<Option<Logging>> {
    if logs.no_mcap {
        return Ok(None);
    }
    Ok(Some(Logging {
        dir: dir.to_path_buf(),
        options: LogOptions::new(logs.mcap_decimate)?,
    }))
}

/// One line per finished run.
pub(crate) fn progress_line(o: &RunOutcome) {
    let t = o.result.truth.scaled(1e6);
    say!(
        "  [{}] {:<4} done in {:5.2} s: ‖e‖₂ = {:8.3} µm, ‖e‖∞ = {:8.3} µm",
        o.scenario(),
        o.controller(),
        o.wall_s,
        t.rms,
        t.max
    );
    for w in o.warnings() {
        say_err!("warning: {w}");
    }
}

/// Runs `list` with a line per finished run (after the experiments' warnings): what
/// `compare` and `run` do.
pub(crate) fn run_with_progress(
    what: &str,
    list: &[Arc<Experiment>],
    logging: Option<&Logging>,
    pool: Option<&rayon::ThreadPool>,
    isolation: Option<&Isolation>,
    env: &Env,
) -> anyhow::Result<Runs> {
    warn(list);
    let runs = list.iter().map(|e| e.controllers.len()).sum();
    let progress = progress::Progress::new(what, runs, "runs", false);
    let on_done = |o: &RunOutcome| {
        progress_line(o);
        progress.done(&format!("{} {}", o.scenario(), o.controller()));
    };
    let on_failed = |f: &FailedRun| {
        failed_line(f);
        progress.ended(
            &format!("{} {}", f.scenario(), f.controller()),
            &f.failure.status.as_str().replace('_', " "),
        );
    };
    let opts = harness::run::runner::RunOptions {
        logging,
        pool,
        in_place: false,
        stop: env.stop,
        on_done: &on_done,
        on_failed: &on_failed,
        isolation,
    };
    let _running = Running::start();
    let outs = harness::run::runner::run_all(list, &opts);
    progress.finish();
    Ok(outs?)
}

/// The last lines of `compare` and `run`: what they wrote.
pub(crate) fn wrote(files: &[std::path::PathBuf], runs: &Runs, out: &std::path::Path, env: &Env) {
    // Every log in the folder: the finished runs' and the stopped or failed ones' (a run
    // that never started has none).
    let logs = runs.done.iter().filter(|o| o.log.is_some()).count()
        + runs
            .failed
            .iter()
            .filter(|f| f.log.as_ref().is_some_and(|p| p.exists()))
            .count();
    say!(
        "wrote {} files and {logs} MCAP logs: {}",
        files.len(),
        out.join("report.html").display()
    );
    env.wall_time();
}

/// The experiments' warnings, on stderr, before they run.
pub(crate) fn warn(experiments: &[Arc<Experiment>]) {
    for e in experiments {
        for w in e.warnings() {
            say_err!("warning: {w}");
        }
    }
}

/// `a, b, c` of file paths.
pub(crate) fn list(files: &[std::path::PathBuf]) -> String {
    files
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

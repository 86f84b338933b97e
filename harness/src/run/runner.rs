//! Runs experiments: every (experiment, controller) pair is one independent closed-loop run
//! with its own `MjData` and its own controller built from the plan, spread over a rayon
//! pool. Each run is deterministic by itself, so the results do not depend on how many
//! threads ran them; they come back in the order of the experiments and their
//! `[[controllers]]` entries.
//!
//! Everything a run may vary by is passed in [`RunOptions`]: the MCAP logs, the thread pool,
//! the stop flag (set by a Ctrl-C handler, say), and a callback per finished run. Nothing
//! here prints.
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use crate::error::{Failure, HarnessError, RunStatus};
use crate::run::isolate::sandbox::Sandbox;
use crate::setup::experiment::Experiment;

pub use crate::measure::metrics::LEARNING_FLOOR;
pub use crate::run::outcome::{FailedRun, RunOutcome, Runs, find};
pub use crate::run::single::{Logging, Ran, RunOptions, log_path, run_here};

/// Runs every controller of every experiment, as [`run_all`], and returns the first failed
/// run's error if one failed: for a caller to whom any failure is the end.
pub fn run(experiments: &[Arc<Experiment>], opts: &RunOptions) -> Result<Vec<RunOutcome>, HarnessError> {
    let runs = run_all(experiments, opts)?;
    match runs.failed.into_iter().next() {
        Some(f) => Err(f.error),
        None => Ok(runs.done),
    }
}

/// Runs every controller of every experiment. A run that fails (its controller fails, it
/// diverges, reaches the end of travel, crashes its worker, is stopped) is a result
/// ([`FailedRun`]) and finishes its log marked with how it ended; the other runs go on. Only
/// an error of set-up (a log that cannot be written) ends the whole: the first is returned.
pub fn run_all(experiments: &[Arc<Experiment>], opts: &RunOptions) -> Result<Runs, HarnessError> {
    if let Some(l) = opts.logging {
        check_log_space(experiments, l, free_bytes(&l.dir))?;
    }
    let jobs: Vec<(usize, usize)> = experiments
        .iter()
        .enumerate()
        .flat_map(|(ei, e)| (0..e.controllers.len()).map(move |ci| (ei, ci)))
        .collect();
    let ran = map(opts, &jobs, |&(ei, ci)| {
        let start = Instant::now();
        let e = &experiments[ei];
        // A signal before this run began: it does not start (no log, no figures).
        if opts.stop.load(std::sync::atomic::Ordering::SeqCst) {
            let f = FailedRun {
                experiment: e.clone(),
                index: ci,
                failure: Failure {
                    status: RunStatus::NotStarted,
                    message: "a signal stopped the command before this run began".into(),
                    step: None,
                    t: None,
                    signal: None,
                },
                sandbox: None,
                wall_s: 0.0,
                log: None,
                error: HarnessError::Interrupted { step: 0, t: 0.0 },
            };
            (opts.on_failed)(&f);
            return Ok(Err(f));
        }
        match run_recorded(e, ci, opts) {
            Ok(o) => Ok(Ok(o)),
            Err(failed) => match Failure::of(&failed.0) {
                Some(failure) => {
                    let (err, sandbox) = *failed;
                    let f = FailedRun {
                        experiment: e.clone(),
                        index: ci,
                        failure,
                        sandbox,
                        wall_s: start.elapsed().as_secs_f64(),
                        log: opts.logging.and_then(|l| {
                            let p = log_path(l, e, ci);
                            let partial = crate::run::isolate::partial_log(&p);
                            [p, partial].into_iter().find(|p| p.exists())
                        }),
                        error: err,
                    };
                    (opts.on_failed)(&f);
                    Ok(Err(f))
                }
                None => Err(failed.0),
            },
        }
    });
    let mut runs = Runs::default();
    for r in ran {
        match r? {
            Ok(o) => runs.done.push(o),
            Err(f) => runs.failed.push(f),
        }
    }
    Ok(runs)
}

/// The free space (bytes) of the file system holding `dir` (or its nearest existing parent);
/// `None` where it cannot be read.
pub fn free_bytes(dir: &std::path::Path) -> Option<f64> {
    let dir = dir.ancestors().find(|d| d.exists())?;
    let s = rustix::fs::statvfs(dir).ok()?;
    Some(s.f_bavail as f64 * s.f_frsize as f64)
}

/// The MCAP logs of a command's runs would not fit in the free space.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{duration} s: the MCAP logs of {runs} run(s) would take about {need_gb:.1} GB, more than the {free_gb:.1} GB free in {}; shorten `duration`, log every N-th tick with --mcap-decimate N, or run with --no-mcap", dir.display())]
pub struct LogsTooLarge {
    /// The `duration` of the scenario whose runs take the most.
    pub duration: f64,
    /// How many runs log.
    pub runs: usize,
    /// The logs' estimated size and the free space (GB).
    pub need_gb: f64,
    /// The free space (GB).
    pub free_gb: f64,
    /// Where the logs go.
    pub dir: PathBuf,
}

/// Refuses, before anything runs, logs that would not fit in `free` bytes: their size is
/// estimated per run ([`LogOptions::estimated_bytes`](crate::run::mcaplog::LogOptions::estimated_bytes)),
/// and the error names the scenario whose runs take the most, its key `duration`, and the ways
/// out. A disk that fills during a run would otherwise end it with a write error after hours,
/// with a log cut short. `free = None` (unknown) passes.
pub fn check_log_space(
    experiments: &[Arc<Experiment>],
    logging: &Logging,
    free: Option<f64>,
) -> Result<(), HarnessError> {
    let Some(free) = free else { return Ok(()) };
    let per_experiment: Vec<f64> = experiments
        .iter()
        .map(|e| {
            e.controllers.len() as f64
                * logging
                    .options
                    .estimated_bytes(e.loop_spec.steps(), e.loop_spec.x_axis.is_some())
        })
        .collect();
    let need: f64 = per_experiment.iter().sum();
    if need <= free {
        return Ok(());
    }
    let (worst, _) = per_experiment
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
    let e = &experiments[worst];
    let runs: usize = experiments.iter().map(|e| e.controllers.len()).sum();
    Err(HarnessError::rule(
        &e.path,
        "duration",
        LogsTooLarge {
            duration: e.loop_spec.duration,
            runs,
            need_gb: need / 1e9,
            free_gb: free / 1e9,
            dir: logging.dir.clone(),
        },
    ))
}

/// `f` over `items` as `opts` says: one after another on the calling thread (`in_place`), or
/// in parallel on its pool (rayon's global one by default). The results keep `items`' order.
pub fn map<I: Sync, T: Send>(opts: &RunOptions, items: &[I], f: impl Fn(&I) -> T + Sync + Send) -> Vec<T> {
    if opts.in_place {
        return items.iter().map(f).collect();
    }
    let all = || items.par_iter().map(&f).collect();
    match opts.pool {
        Some(pool) => pool.install(all),
        None => all(),
    }
}

/// One run: controller `index` of `e`, in a worker process where `opts` isolates its kind
/// ([`crate::run::isolate`]), else here.
pub fn run_one(e: &Arc<Experiment>, index: usize, opts: &RunOptions) -> Result<RunOutcome, HarnessError> {
    run_recorded(e, index, opts).map_err(|failed| failed.0)
}

/// [`run_one`], with a failed run's error the record of its sandbox (a foreign controller's
/// run: the limits its worker held, or that it ran in process).
fn run_recorded(
    e: &Arc<Experiment>,
    index: usize,
    opts: &RunOptions,
) -> Result<RunOutcome, Box<(HarnessError, Option<Sandbox>)>> {
    let start = Instant::now();
    let kind = &e.controllers[index].kind;
    let (ran, sandbox) = match opts.isolation.filter(|i| i.foreign(kind)) {
        Some(iso) => match crate::run::isolate::check_required(iso, e, index) {
            Err(err) => return Err(Box::new((err, None))),
            Ok(()) if iso.isolates(kind) => crate::run::isolate::run_in_worker(iso, e, index, opts),
            Ok(()) => (run_here(e, index, opts), Some(Sandbox::in_process())),
        },
        None => (run_here(e, index, opts), None),
    };
    let (result, cross, log) = ran.map_err(|err| Box::new((err, sandbox.clone())))?;
    let out = RunOutcome {
        experiment: e.clone(),
        index,
        result,
        cross,
        wall_s: start.elapsed().as_secs_f64(),
        log,
        sandbox,
    };
    (opts.on_done)(&out);
    Ok(out)
}

//! Runs experiments: every (experiment, controller) pair is one independent closed-loop run
//! with its own `MjData` and its own controller built from the plan, spread over a rayon
//! pool. Each run is deterministic by itself, so the results do not depend on how many
//! threads ran them; they come back in the order of the experiments and their
//! `[[controllers]]` entries.
//!
//! Everything a run may vary by is passed in [`RunOptions`]: the MCAP logs, the thread pool,
//! the stop flag (set by a Ctrl-C handler, say), and a callback per finished run. Nothing
//! here prints.
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rayon::prelude::*;

use crate::error::{Failure, HarnessError, sig};
use crate::measure::crossaxis::{self, CrossAxis};
use crate::measure::metrics::{Metric, RunView};
use crate::plant::{AxisLoop, NEVER_STOP, NoSink, RunResult};
use crate::run::mcaplog::sink::RunEnd;
use crate::run::mcaplog::{LogExtras, LogHeader, LogOptions, McapSink};
use crate::setup::experiment::{ControllerPlan, Experiment, Warning, WarningKind};

pub use crate::measure::metrics::LEARNING_FLOOR;

/// Where and how runs write their MCAP logs: `<dir>/<scenario>_<controller>.mcap`.
#[derive(Clone, Debug)]
pub struct Logging {
    /// The folder the logs go to.
    pub dir: PathBuf,
    /// How they are written.
    pub options: LogOptions,
}

/// How to run (see the module comment).
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// One MCAP log per run, or none.
    pub logging: Option<&'a Logging>,
    /// The pool the runs go to (default: rayon's global pool).
    pub pool: Option<&'a rayon::ThreadPool>,
    /// Run on the calling thread, one run after another, instead of on a pool: for
    /// controllers that must stay on one thread (a Python object, which holds the GIL).
    pub in_place: bool,
    /// Once set, every running loop stops at its next tick with
    /// [`HarnessError::Interrupted`], and its log is finished as `interrupted`.
    pub stop: &'a AtomicBool,
    /// Called once per finished run, from the thread that ran it.
    pub on_done: &'a (dyn Fn(&RunOutcome) + Sync),
    /// Called once per failed run ([`run`] records them), from the thread that ran it.
    pub on_failed: &'a (dyn Fn(&FailedRun) + Sync),
    /// Where foreign controllers (an FMU's native code) run: in a worker process, with its
    /// limits ([`crate::run::isolate`]), or, `None`, in this process.
    pub isolation: Option<&'a crate::run::isolate::Isolation>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            logging: None,
            pool: None,
            in_place: false,
            stop: &NEVER_STOP,
            on_done: &|_| {},
            on_failed: &|_| {},
            isolation: None,
        }
    }
}

impl<'a> RunOptions<'a> {
    /// The options of the runs nested in a [`map`] under these (an ablation's pairs, a
    /// sweep's rows): the same stop flag and in-place choice; no logs, no pool of their own
    /// (the outer map holds the threads), nothing reported per run.
    pub fn nested(&self) -> RunOptions<'a> {
        RunOptions {
            logging: None,
            pool: None,
            in_place: self.in_place,
            stop: self.stop,
            on_done: &|_| {},
            on_failed: &|_| {},
            isolation: self.isolation,
        }
    }
}

impl std::fmt::Debug for RunOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("logging", &self.logging)
            .finish_non_exhaustive()
    }
}

/// One finished run.
#[derive(Debug)]
pub struct RunOutcome {
    /// The experiment it ran in.
    pub experiment: Arc<Experiment>,
    /// Which of the experiment's controllers ran.
    pub index: usize,
    /// The run's result.
    pub result: RunResult,
    /// Cross-axis figures of a two-axis run (see [`crate::measure::crossaxis`]).
    pub cross: Option<CrossAxis>,
    /// Its wall time (s).
    pub wall_s: f64,
    /// The run's MCAP log, if it wrote one.
    pub log: Option<PathBuf>,
}

impl RunOutcome {
    /// The controller's plan.
    pub fn plan(&self) -> &ControllerPlan {
        &self.experiment.controllers[self.index]
    }

    /// The scenario's name.
    pub fn scenario(&self) -> &str {
        &self.experiment.name
    }

    /// The controller's display name.
    pub fn controller(&self) -> &str {
        &self.plan().name
    }

    /// Final estimates (as many as the controller has).
    pub fn final_estimates(&self) -> Vec<f64> {
        self.result.last().theta().to_vec()
    }

    /// What the metrics of this run are computed from.
    pub fn view(&self) -> RunView<'_> {
        let p = self.plan();
        RunView {
            result: &self.result,
            truth: &p.truth,
            bounds: p.bounds.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice())),
            cross: self.cross.as_ref(),
            lemma2: p.lemma2.as_ref(),
            monitors_updates: p.monitors_updates,
        }
    }

    /// A figure of this run.
    pub fn metric(&self, m: Metric) -> Option<f64> {
        m.of(&self.view())
    }

    /// What happened in the run that a user should know and that did not stop it: an
    /// actuator limit that clipped Y's command, with how often and from when; an estimator
    /// that hardly learned (it updated on fewer than [`LEARNING_FLOOR`] of the ticks).
    pub fn warnings(&self) -> Vec<Warning> {
        let mut out: Vec<Warning> = self.saturation_warning().into_iter().collect();
        out.extend(self.learning_warning());
        out
    }

    fn warning(&self, kind: WarningKind, message: String) -> Warning {
        Warning {
            scenario: self.scenario().to_string(),
            controller: self.controller().to_string(),
            kind,
            message,
        }
    }

    fn learning_warning(&self) -> Option<Warning> {
        let share = self.metric(Metric::UpdateFraction)?;
        if share >= LEARNING_FLOOR {
            return None;
        }
        let p = self.plan();
        let gate = match &p.lemma2 {
            Some(l) => format!(
                "its samples count only where |w_d| >= H = {} (m/s^2), which the reference rarely asks for",
                sig(l.h)
            ),
            None => "its samples were rarely usable".to_string(),
        };
        Some(self.warning(
            WarningKind::Learning,
            format!(
                "its estimator updated on {:.2} % of the ticks ({} of {}): {gate}, so its estimates stay near θ(0); give the reference more acceleration (a larger amplitude or a faster trajectory), or a narrower Ω (theta_min/theta_max), which lowers Lemma 2's bound on H",
                100.0 * share,
                self.result.updates,
                self.result.steps
            ),
        ))
    }

    fn saturation_warning(&self) -> Option<Warning> {
        let s = self.result.saturation;
        let g = &self.experiment.gantry;
        match (s.first_t, g.y.ctrl_limit) {
            (Some(t0), Some([lo, hi])) if s.ticks > 0 => Some(self.warning(
                WarningKind::Saturation,
                format!(
                    "actuator '{}' saturated: the command left [{lo:.6}, {hi:.6}] V at {} of {} ticks ({:.2} %), first at t = {t0:.4} s",
                    g.plant.y.actuator,
                    s.ticks,
                    self.result.steps,
                    100.0 * s.ticks as f64 / self.result.steps.max(1) as f64
                ),
            )),
            _ => None,
        }
    }

    /// Every figure of this run by its metric's name ([`Metric::PER_RUN`]; `None` where the
    /// run has no such figure): summary.json's `metrics`, and what a baseline compares.
    pub fn metrics(&self) -> BTreeMap<String, Option<f64>> {
        let view = self.view();
        Metric::PER_RUN.iter().map(|m| (m.to_string(), m.of(&view))).collect()
    }
}

/// A run that did not run to its end: a result like a finished one, with its status and
/// message in place of figures.
#[derive(Debug)]
pub struct FailedRun {
    /// The experiment it ran in.
    pub experiment: Arc<Experiment>,
    /// Which of the experiment's controllers ran.
    pub index: usize,
    /// How and where it ended.
    pub failure: Failure,
    /// Its wall time (s).
    pub wall_s: f64,
    /// Its MCAP log (finished with how it ended), if it wrote one.
    pub log: Option<PathBuf>,
    /// The run's error as it was returned.
    pub error: HarnessError,
}

impl FailedRun {
    /// The controller's plan.
    pub fn plan(&self) -> &ControllerPlan {
        &self.experiment.controllers[self.index]
    }

    /// The scenario's name.
    pub fn scenario(&self) -> &str {
        &self.experiment.name
    }

    /// The controller's display name.
    pub fn controller(&self) -> &str {
        &self.plan().name
    }

    /// The run as one line: `[scenario] controller status: message`.
    pub fn line(&self) -> String {
        format!(
            "[{}] {} {}: {}",
            self.scenario(),
            self.controller(),
            self.failure.status.as_str().to_uppercase(),
            self.failure.message
        )
    }
}

/// Every run of a command: the finished ones (in the order of the experiments and their
/// controllers) and the failed ones (in the same order).
#[derive(Debug, Default)]
pub struct Runs {
    /// The runs that ran to their end.
    pub done: Vec<RunOutcome>,
    /// The runs that did not.
    pub failed: Vec<FailedRun>,
}

impl Runs {
    /// Whether a signal stopped a run (the command then exits 128 + the signal).
    pub fn stopped(&self) -> bool {
        self.failed
            .iter()
            .any(|f| f.failure.status == crate::error::RunStatus::Stopped)
    }
}

/// The run of controller `controller` in scenario `scenario`.
pub fn find<'a>(outs: &'a [RunOutcome], scenario: &str, controller: &str) -> Option<&'a RunOutcome> {
    outs.iter()
        .find(|o| o.scenario() == scenario && o.controller() == controller)
}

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
        match run_one(e, ci, opts) {
            Ok(o) => Ok(Ok(o)),
            Err(err) => match Failure::of(&err) {
                Some(failure) => {
                    let f = FailedRun {
                        experiment: e.clone(),
                        index: ci,
                        failure,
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
                None => Err(err),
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

/// Where the log of controller `index` of `e` goes.
pub fn log_path(l: &Logging, e: &Experiment, index: usize) -> PathBuf {
    l.dir.join(format!("{}_{}.mcap", e.log_stem, e.controllers[index].name))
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

/// What a run's log carries for Foxglove: the time origin (now, or `SOURCE_DATE_EPOCH`),
/// every body of the model and the tool site as `/tf` frames, and the model file (as read:
/// a scenario's payloads and mechanisms are applied on top of it) and the scenario as
/// attachments.
fn log_extras(e: &Experiment) -> Result<LogExtras, HarnessError> {
    let (bodies, tool) = e.gantry.frame_names();
    let model = std::fs::read(&e.model_path).map_err(|err| HarnessError::Read {
        path: e.model_path.clone(),
        err,
    })?;
    let file_name = |p: &std::path::Path, or: &str| {
        p.file_name()
            .map_or_else(|| or.to_string(), |n| n.to_string_lossy().into_owned())
    };
    Ok(LogExtras {
        origin_ns: crate::run::mcaplog::time_origin_ns(),
        bodies,
        tool,
        attachments: vec![
            (file_name(&e.model_path, "model.xml"), "application/xml".into(), model),
            (
                file_name(&e.path, "scenario.toml"),
                "application/toml".into(),
                e.text.clone().into_bytes(),
            ),
        ],
    })
}

/// One run: controller `index` of `e`, in a worker process where `opts` isolates its kind
/// ([`crate::run::isolate`]), else here.
pub fn run_one(e: &Arc<Experiment>, index: usize, opts: &RunOptions) -> Result<RunOutcome, HarnessError> {
    let start = Instant::now();
    let (result, cross, log) = match opts.isolation.filter(|i| i.isolates(&e.controllers[index].kind)) {
        Some(iso) => crate::run::isolate::run_in_worker(iso, e, index, opts)?,
        None => run_here(e, index, opts)?,
    };
    let out = RunOutcome {
        experiment: e.clone(),
        index,
        result,
        cross,
        wall_s: start.elapsed().as_secs_f64(),
        log,
    };
    (opts.on_done)(&out);
    Ok(out)
}

/// What a run gives: its result, its cross-axis figures, its log.
pub type Ran = (RunResult, Option<CrossAxis>, Option<PathBuf>);

/// One run in this process: controller `index` of `e`.
pub fn run_here(e: &Arc<Experiment>, index: usize, opts: &RunOptions) -> Result<Ran, HarnessError> {
    let plan = &e.controllers[index];
    let mut ctrl = plan.build();
    let mut ctrl_x = e.x_axis.as_ref().map(|p| p.build());
    let cx = ctrl_x.as_mut().map(|c| c.as_mut() as &mut dyn rust_ctrl::Controller);
    let g = &e.gantry;
    let spec = &e.loop_spec;
    let mut lp = AxisLoop::new(g);
    let (result, log) = match opts.logging {
        None => (lp.run_axes(spec, ctrl.as_mut(), cx, &mut NoSink, opts.stop)?, None),
        Some(l) => {
            let path = log_path(l, e, index);
            let header = LogHeader {
                scenario_name: e.name.clone(),
                scenario_path: e.path.display().to_string(),
                scenario_text: e.text.clone(),
                model_path: e.model_path.display().to_string(),
                model_sha256: e.model_sha256.clone(),
                controller: plan.name.clone(),
                kind: plan.kind.clone(),
                theta_names: plan.theta_names.clone(),
                true_theta: plan.truth.clone(),
                ts: spec.ts,
                duration: spec.duration,
                metric_period: spec.metric_period,
                substeps: g.substeps,
                timestep: g.timestep(),
                steps: spec.steps(),
                decimate: l.options.decimate(),
                two_axis: spec.x_axis.is_some(),
                command_params: e.command_params.clone(),
            };
            let mut sink = McapSink::create_with(&path, &header, l.options, &log_extras(e)?)?;
            let r = lp.run_axes(spec, ctrl.as_mut(), cx, &mut sink, opts.stop);
            let msg = r.as_ref().err().map(|e| e.to_string()).unwrap_or_default();
            sink.finish(RunEnd::of(&r), &msg)?;
            (r?, Some(path))
        }
    };
    let x_names: Vec<&str> = ctrl_x.as_ref().map(|c| c.theta_names().to_vec()).unwrap_or_default();
    let cross = crossaxis::measure(g, &e.file.mechanisms, spec, &result, &x_names);
    Ok((result, cross, log))
}

//! One run in this process, and what every run is given: where its log goes ([`Logging`]),
//! the options of a command's runs ([`RunOptions`]), and which kinds go to a worker process
//! instead, with what limits ([`Isolation`], used by [`crate::run::isolate`]). The runner
//! ([`crate::run::runner`]) spreads runs over a pool; the worker runs one with [`run_here`].
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crate::error::HarnessError;
use crate::measure::crossaxis::{self, CrossAxis};
use crate::plant::{AxisLoop, NEVER_STOP, NoSink, RunResult, Tee, TickSink};
use crate::run::mcaplog::sink::RunEnd;
use crate::run::mcaplog::{LogExtras, LogHeader, LogOptions, McapSink};
use crate::run::outcome::{FailedRun, RunOutcome};
use crate::setup::experiment::Experiment;

/// The address-space limit of a worker by default (bytes): 4 GiB.
pub const DEFAULT_MEMORY: u64 = 4 << 30;

/// The grace period by default: how long a worker may take to stop after a signal.
pub const DEFAULT_GRACE: Duration = Duration::from_secs(3);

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
    /// Called once per failed run ([`crate::run::runner::run_all`] records them), from the thread that ran it.
    pub on_failed: &'a (dyn Fn(&FailedRun) + Sync),
    /// Where foreign controllers (an FMU's native code) run: in a worker process, with its
    /// limits ([`crate::run::isolate`]), or, `None`, in this process.
    pub isolation: Option<&'a Isolation>,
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
    /// The options of the runs nested in a [`crate::run::runner::map`] under these (an ablation's pairs, a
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

/// A program and its first arguments.
pub type Program = (PathBuf, Vec<String>);

/// The worker program of a kind, where another program than the suite's serves it.
pub type ProgramOf = fn(&str) -> Option<Program>;

/// Which kinds run in a worker, and the worker's limits.
#[derive(Clone, Debug)]
pub struct Isolation {
    /// The program to start as the worker (the suite's own: `std::env::current_exe()`).
    pub program: PathBuf,
    /// Its arguments before [`crate::run::isolate::WORKER_ARG`] (none for the suite's executable; `-m
    /// gantry_ctrl.cli` for Python running the wheel's command line).
    pub args: Vec<String>,
    /// The kinds whose runs go to a worker (`fmu`).
    pub kinds: Vec<String>,
    /// Wall time per run (s); none: the scenario's `run_timeout`, else no limit.
    pub timeout: Option<f64>,
    /// Address space per worker (bytes); none: no limit.
    pub memory: Option<u64>,
    /// How long a worker may take to stop after a signal before it is killed.
    pub grace: Duration,
    /// Whether the worker sets its file, socket and process limits (Landlock, seccomp;
    /// [`crate::run::isolate::sandbox`]).
    pub sandbox: bool,
    /// Refuse to run foreign code whose limits cannot all hold (`--require-sandbox`): the
    /// kernel is checked before each such run, and the worker checks again.
    pub require: bool,
    /// Paths the workers may read besides what the sandbox allows (`--allow-read`).
    pub allow_read: Vec<PathBuf>,
    /// The foreign kinds run in this process (`--in-process`): nothing goes to a worker, and
    /// the runs' records say that nothing limited them.
    pub in_process: bool,
    /// The worker program of a kind whose runs another program serves (`python`: a Python
    /// with the suite's wheel, `PYTHON -m gantry_ctrl.cli`); none, or `None` for the kind:
    /// [`Isolation::program`].
    pub program_of: Option<ProgramOf>,
}

impl Isolation {
    /// Runs of `kinds` in workers of `program`, with the default limits.
    pub fn new(program: PathBuf, kinds: &[&str]) -> Self {
        Self {
            program,
            args: vec![],
            kinds: kinds.iter().map(|k| k.to_string()).collect(),
            timeout: None,
            memory: Some(DEFAULT_MEMORY),
            grace: DEFAULT_GRACE,
            sandbox: true,
            require: false,
            allow_read: vec![],
            in_process: false,
            program_of: None,
        }
    }

    /// The program and its first arguments that serve `kind`'s workers.
    pub fn worker_of(&self, kind: &str) -> Program {
        self.program_of
            .and_then(|f| f(kind))
            .unwrap_or_else(|| (self.program.clone(), self.args.clone()))
    }

    /// Whether `kind` is foreign code (its runs go to workers unless `--in-process`).
    pub fn foreign(&self, kind: &str) -> bool {
        self.kinds.iter().any(|k| k == kind)
    }

    /// Whether a controller of `kind` runs in a worker.
    pub fn isolates(&self, kind: &str) -> bool {
        !self.in_process && self.foreign(kind)
    }
}

/// Where the log of controller `index` of `e` goes.
pub fn log_path(l: &Logging, e: &Experiment, index: usize) -> PathBuf {
    l.dir.join(format!("{}_{}.mcap", e.log_stem, e.controllers[index].name))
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

/// What a run gives: its result, its cross-axis figures, its log.
pub type Ran = (RunResult, Option<CrossAxis>, Option<PathBuf>);

/// One run in this process: controller `index` of `e`.
pub fn run_here(e: &Arc<Experiment>, index: usize, opts: &RunOptions) -> Result<Ran, HarnessError> {
    run_here_with(e, index, opts, &mut NoSink)
}

/// As [`run_here`], every tick also to `extra` as it happens (a worker's stream of ticks).
pub fn run_here_with<X: TickSink>(
    e: &Arc<Experiment>,
    index: usize,
    opts: &RunOptions,
    extra: &mut X,
) -> Result<Ran, HarnessError> {
    let plan = &e.controllers[index];
    let mut ctrl = plan.build();
    let mut ctrl_x = e.x_axis.as_ref().map(|p| p.build());
    let cx = ctrl_x.as_mut().map(|c| c.as_mut() as &mut dyn rust_ctrl::Controller);
    let g = &e.gantry;
    let spec = &e.loop_spec;
    let mut lp = AxisLoop::new(g);
    let (result, log) = match opts.logging {
        None => (
            lp.run_axes(spec, ctrl.as_mut(), cx, &mut Tee(&mut NoSink, extra), opts.stop)?,
            None,
        ),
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
            let r = lp.run_axes(spec, ctrl.as_mut(), cx, &mut Tee(&mut sink, extra), opts.stop);
            let msg = r.as_ref().err().map(|e| e.to_string()).unwrap_or_default();
            sink.finish(RunEnd::of(&r), &msg)?;
            (r?, Some(path))
        }
    };
    let x_names: Vec<&str> = ctrl_x.as_ref().map(|c| c.theta_names().to_vec()).unwrap_or_default();
    let cross = crossaxis::measure(g, &e.file.mechanisms, spec, &result, &x_names);
    Ok((result, cross, log))
}

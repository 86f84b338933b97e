//! What runs give: a finished run ([`RunOutcome`]: its result, cross-axis figures, log, and
//! the metrics and warnings computed from them), a run that did not run to its end
//! ([`FailedRun`]: its status and message), a command's runs ([`Runs`]), and the record of
//! the limits a foreign controller's run held ([`Sandbox`], filled in by `run::isolate`).
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use crate::error::{Failure, HarnessError, sig};
use crate::measure::crossaxis::CrossAxis;
use crate::measure::metrics::{LEARNING_FLOOR, Metric, RunView};
use crate::plant::RunResult;
use crate::setup::experiment::{ControllerPlan, Experiment, Warning, WarningKind};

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
    /// A foreign controller's run: the limits it ran under.
    pub sandbox: Option<Sandbox>,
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
    /// A foreign controller's run: the limits it ran under (none where its worker never
    /// replied).
    pub sandbox: Option<Sandbox>,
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
        self.failed.iter().any(|f| f.failure.status.by_signal())
    }
}

/// The run of controller `controller` in scenario `scenario`.
pub fn find<'a>(outs: &'a [RunOutcome], scenario: &str, controller: &str) -> Option<&'a RunOutcome> {
    outs.iter()
        .find(|o| o.scenario() == scenario && o.controller() == controller)
}

/// A foreign controller's run's sandbox, as summary.json and the reports record it.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sandbox {
    /// The run went to a worker process (false: `--in-process`, nothing limited).
    pub isolated: bool,
    /// Every limit held ([`Sandbox::missing`] is empty).
    pub contained: bool,
    /// The kernel's Landlock ABI version (0: none).
    pub landlock_abi: i64,
    /// Writes only to the run's folders (Landlock).
    pub writes: bool,
    /// Reads only of the system's files, the run's folders and the files the scenario names
    /// (Landlock).
    pub reads: bool,
    /// `socket()` refused for every family (seccomp).
    pub sockets: bool,
    /// Signals and abstract UNIX sockets kept to the worker (Landlock's scopes or seccomp).
    pub scopes: bool,
    /// `ptrace` and cross-process memory calls refused (seccomp).
    pub ptrace: bool,
    /// The seccomp filter set.
    pub seccomp: bool,
    /// No new privileges, every capability dropped.
    pub no_privileges: bool,
    /// The worker's address-space limit (MB); none: no limit.
    pub memory_limit_mb: Option<u64>,
    /// What `--allow-read` and the scenario's `[sandbox] allow_read` added to the reads.
    pub widened_reads: Vec<String>,
    /// What did not hold.
    pub missing: Vec<String>,
}

impl Sandbox {
    /// The record of a foreign controller run in the suite's own process (`--in-process`).
    pub fn in_process() -> Self {
        Self {
            missing: vec!["a worker process (--in-process: nothing limits the controller)".to_string()],
            ..Self::default()
        }
    }

    /// One line for a report: `contained (Landlock ABI 6, seccomp, 4096 MB)` or `NOT
    /// contained: what is missing`.
    pub fn line(&self) -> String {
        if self.contained {
            let mem = self.memory_limit_mb.map(|m| format!(", {m} MB")).unwrap_or_default();
            let widened = match self.widened_reads.len() {
                0 => String::new(),
                n => format!(", {n} read(s) allowed besides"),
            };
            format!("contained (Landlock ABI {}, seccomp{mem}{widened})", self.landlock_abi)
        } else {
            format!("NOT contained: no {}", self.missing.join("; no "))
        }
    }
}

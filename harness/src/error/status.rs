//! How a run ended ([`RunStatus`]) and, for one that did not run to its end, what happened
//! and where ([`Failure`]): what summary.json, the reports and a worker's reply record.
use std::fmt;

use super::{Divergence, HarnessError};

/// How a run ended, as summary.json, the reports and the worker's reply record it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// It ran to its end.
    Ok,
    /// The controller returned an error or a command that is not a finite number, or the
    /// simulation diverged.
    Error,
    /// The worker process running it died by a signal (a crash in foreign code).
    Crashed,
    /// It ran past its wall-time limit (`--run-timeout`, `[control] run_timeout`).
    TimedOut,
    /// Its worker process used more memory than its limit.
    OutOfMemory,
    /// An axis reached the end of its travel.
    EndOfTravel,
    /// A signal (SIGTERM, SIGINT) stopped it.
    Stopped,
    /// A signal stopped the command before it began: it has no figures and no log.
    NotStarted,
}

impl RunStatus {
    /// The status as summary.json writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Error => "error",
            RunStatus::Crashed => "crashed",
            RunStatus::TimedOut => "timed_out",
            RunStatus::OutOfMemory => "out_of_memory",
            RunStatus::EndOfTravel => "end_of_travel",
            RunStatus::Stopped => "stopped",
            RunStatus::NotStarted => "not_started",
        }
    }

    /// Whether a signal ended it (stopped it, or kept it from starting).
    pub fn by_signal(self) -> bool {
        matches!(self, RunStatus::Stopped | RunStatus::NotStarted)
    }
}

impl fmt::Display for RunStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A run that did not run to its end: its status, what happened, and where.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Failure {
    /// How it ended (never [`RunStatus::Ok`]).
    pub status: RunStatus,
    /// What happened, as one sentence.
    pub message: String,
    /// The tick it ended at, where known.
    pub step: Option<usize>,
    /// The time it ended at (s), where known.
    pub t: Option<f64>,
    /// The signal that ended the worker process of a crashed run. (Always written: the
    /// worker's reply is postcard, which has no optional fields.)
    pub signal: Option<i32>,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.status, self.message)
    }
}

impl Failure {
    /// The failure a run's error is, where it is one: a controller's failure or a divergence
    /// (`error`), the end of travel, a stop (`stopped`), or a contained failure. `None` for
    /// errors of set-up (a file, a log that cannot be written), which end the command.
    pub fn of(e: &HarnessError) -> Option<Failure> {
        let at = |status, message: String, step: usize, t: f64| Failure {
            status,
            message,
            step: Some(step),
            t: Some(t),
            signal: None,
        };
        match e {
            HarnessError::Diverged {
                step,
                t,
                what: Divergence::Controller { axis, name, v, reason },
            } => {
                let why = reason.trim().trim_start_matches('(').trim_end_matches(')');
                let what = if why.is_empty() {
                    format!("put out v = {v}, not a finite command")
                } else {
                    why.to_string()
                };
                Some(at(
                    RunStatus::Error,
                    format!("{axis}controller {name} failed at step {step} (t = {t:.6} s): {what}"),
                    *step,
                    *t,
                ))
            }
            HarnessError::Diverged { step, t, .. } => Some(at(RunStatus::Error, e.to_string(), *step, *t)),
            HarnessError::EndOfTravel { step, t, .. } => Some(at(RunStatus::EndOfTravel, e.to_string(), *step, *t)),
            HarnessError::Interrupted { step, t } => Some(at(RunStatus::Stopped, e.to_string(), *step, *t)),
            HarnessError::RunFailed(f) => Some(f.clone()),
            _ => None,
        }
    }
}

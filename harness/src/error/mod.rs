//! Errors of the harness. Each is made where the problem is found, with what names it: the
//! file and key of a scenario, spec, sweep or profile, the model and element, the step and
//! time of a run. A caller turns each into one message and exit code 2; `Interrupted` means
//! the run was asked to stop (exit code 130 in the command line), `Stopped` that work
//! outside a run's ticks (a fit's replays) was.
//!
//! Causes are written into the message rather than chained as `source`, so that printing
//! the error once (`{e}`, or anyhow's `{e:#}`) says everything exactly once.
use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

mod status;
pub mod warning;
pub use status::{Failure, RunStatus};
pub use warning::{Warning, WarningKind};

/// A value as an error shows it: a number as Rust prints it (`0.00003`, `NaN`), or text.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number, shown as Rust prints an `f64`.
    Number(f64),
    /// Text, shown as it is (a list, a path, a description).
    Text(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Number(v) => write!(f, "{v}"),
            Value::Text(s) => f.write_str(s),
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Number(v)
    }
}

impl From<usize> for Value {
    fn from(v: usize) -> Self {
        Value::Number(v as f64)
    }
}

impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Text(v)
    }
}

impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Text(v.into())
    }
}

/// `x` with the digits that matter, as messages print a measured or derived number: four
/// significant digits, trailing zeros dropped (`-0.294`, `1550`), and an exponent below
/// 1e-3 or from 1e6 on (`1e-5`, `2.5e6`); 0 as `0`.
pub fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{x:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{e}", trim(m.to_string()));
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    trim(format!("{x:.decimals$}"))
}

/// `x` with six decimals, as `init` writes a model's truth, unless it is too small for them
/// to show ([`sig`] then: `1e-5`, not `0.000010`).
pub fn six(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        sig(x)
    } else {
        format!("{x:.6}")
    }
}

/// Why a setting is refused.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Why {
    /// Its value is out of range.
    #[error("{value}: {must}")]
    Range {
        /// The value given.
        value: Value,
        /// What it must be ("must be a positive number").
        must: String,
    },
    /// rust-ctrl refused it (a dead-zone, a trajectory), naming the field itself.
    #[error("{0}")]
    Param(rust_ctrl::ParamError),
}

/// A setting refused: its key (as written in a scenario file) and why. Checks of settings
/// return this; whoever knows the file attaches it ([`SettingError::in_file`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    /// The key as a scenario file writes it (`effects.dac.bits`).
    pub key: String,
    /// Why it is refused.
    pub why: Why,
}

impl std::fmt::Display for SettingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.why {
            Why::Range { value, must } => write!(f, "{} = {value}: {must}", self.key),
            Why::Param(e) => write!(f, "{}: {e}", self.key),
        }
    }
}

impl std::error::Error for SettingError {}

impl Why {
    /// What the value must be (a range's rule, or rust-ctrl's message).
    pub fn must(&self) -> String {
        match self {
            Why::Range { must, .. } => must.clone(),
            Why::Param(e) => e.to_string(),
        }
    }
}

impl SettingError {
    /// `key = value` out of range: it `must` …
    pub fn new(key: impl Into<String>, value: impl Into<Value>, must: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            why: Why::Range {
                value: value.into(),
                must: must.into(),
            },
        }
    }

    /// `key` refused by rust-ctrl's validation.
    pub fn param(key: impl Into<String>, e: rust_ctrl::ParamError) -> Self {
        Self {
            key: key.into(),
            why: Why::Param(e),
        }
    }

    /// The same error as a problem with key `key` of the file `path`.
    pub fn in_file(self, path: impl Into<PathBuf>) -> HarnessError {
        HarnessError::InFile {
            path: path.into(),
            key: self.key,
            problem: Problem::Setting(self.why),
        }
    }
}

/// What is wrong with a key of a file.
#[derive(Debug, Error)]
pub enum Problem {
    /// The file's text does not parse, or the key does not fit its type (serde's message).
    #[error("{0}")]
    Parse(String),
    /// A value out of range, or refused by rust-ctrl.
    #[error("{0}")]
    Setting(Why),
    /// A rule about the key that is not a range (a name used twice, a missing table): the
    /// typed error of the module that checks it ([`Rule`] for the shapes every file shares).
    #[error("{0}")]
    Rule(Box<dyn std::error::Error + Send + Sync>),
    /// A controller's parameters (from rust-ctrl's registry).
    #[error("{0}")]
    Controller(rust_ctrl::BuildError),
    /// An error of a file this key points to (a spec's scenario, a sweep row's scenario).
    #[error("{0}")]
    Nested(Box<HarnessError>),
}

/// A rule of a file's key that is not a range, in the shapes every kind of file shares
/// (a scenario, a spec, a sweep, a profile). A module with rules of its own has its own
/// enum beside it; both go into [`Problem::Rule`].
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Rule {
    /// A list that needs entries has none (`table`: `[[controllers]]`).
    #[error("at least one {table} entry is needed")]
    NoEntries {
        /// The list, as the file writes it.
        table: &'static str,
    },
    /// A name that must be unique is given twice.
    #[error("'{name}' is used twice")]
    UsedTwice {
        /// The name.
        name: String,
    },
    /// Two keys of which at most one may be given.
    #[error("give {one} or {other}, not both")]
    Exclusive {
        /// One key.
        one: &'static str,
        /// The other.
        other: &'static str,
    },
    /// A name that becomes part of file names.
    #[error("'{name}' must be non-empty letters, digits, '_' or '-'")]
    BadName {
        /// The name given.
        name: String,
    },
    /// An interval `[min, max]` that is not ordered and finite.
    #[error("[{min}, {max}] is not a finite [min, max]")]
    NotAnInterval {
        /// The lower end given.
        min: f64,
        /// The upper end given.
        max: f64,
    },
    /// A file that should hold JSON of a kind (`what`: "a summary.json") does not
    /// (`message`: the JSON parser's).
    #[error("not {what}: {message}")]
    NotJson {
        /// What the file should be.
        what: &'static str,
        /// The JSON parser's message.
        message: String,
    },
    /// A key that must be there is missing.
    #[error("missing")]
    Missing,
    /// A value that must be a finite number.
    #[error("{value} is not a finite number")]
    NotFinite {
        /// The value given.
        value: f64,
    },
}

/// What went wrong in a run, at the step [`HarnessError::Diverged`] names.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Divergence {
    /// MuJoCo's own warning (a bad qpos, qvel, qacc or ctrl: NaN, Inf or huge).
    #[error("MuJoCo reported a bad {quantity} (NaN, Inf or huge)")]
    Mujoco {
        /// `qpos`, `qvel`, `qacc` or `ctrl`.
        quantity: &'static str,
    },
    /// An axis's position is not a number.
    #[error("{axis} position = {x}")]
    NotFinite {
        /// The axis, `y` or `x`.
        axis: &'static str,
        /// Its position (NaN or infinite).
        x: f64,
    },
    /// A host's command to the stepped plant (`axis`: "y" or "x") is not a number.
    #[error("the command {axis}.v = {v} is not a finite voltage")]
    Command {
        /// The axis, `y` or `x`.
        axis: &'static str,
        /// The command given (V).
        v: f64,
    },
    /// A controller put out a command that is not a finite number (`axis`: "" for Y, "X "
    /// for X), with what the controller says of it.
    #[error("{axis}controller {name} output v = {v}{reason}")]
    Controller {
        /// "" for Y, "X " for X.
        axis: &'static str,
        /// The controller's display name.
        name: String,
        /// Its command (NaN or infinite).
        v: f64,
        /// What it says of its failure (` (…)`), or nothing.
        reason: String,
    },
}

/// Why MuJoCo could not give a model.
#[derive(Debug, Error)]
pub enum LoadError {
    /// There is no file at the path.
    #[error("no such file")]
    NoSuchFile,
    /// The file cannot be read.
    #[error("{0}")]
    Unreadable(std::io::Error),
    /// MuJoCo's loader refused it (its message).
    #[error("{0}")]
    Mujoco(mujoco_rs::error::MjModelError),
    /// A variant's model editing (MjSpec) or its compilation failed.
    #[error("{0}")]
    Edit(mujoco_rs::error::MjEditError),
    /// The edited model does not compile.
    #[error("the variant does not compile: {0}")]
    Compile(mujoco_rs::error::MjEditError),
    /// A setting of the variant needs an element the model lacks.
    #[error("{key}: no {element} named '{name}'{purpose}")]
    MissingElement {
        /// The scenario key that needs it (`mechanisms.yaw`).
        key: String,
        /// The kind of element (`joint`, `body`, `site`).
        element: &'static str,
        /// Its name.
        name: String,
        /// What it is needed for, as the end of the message.
        purpose: &'static str,
    },
    /// An attribute edit (`model.<element>.<name>.<attribute>`) the element cannot take.
    #[error("{key}: {why}")]
    Attribute {
        /// The edit's key.
        key: String,
        /// Why, and what to do instead.
        why: &'static str,
    },
}

/// Why a message does not decode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum DecodeError {
    /// The message ends inside a varint.
    #[error("truncated varint")]
    TruncatedVarint,
    /// A varint of more than 64 bits.
    #[error("varint too long")]
    LongVarint,
    /// The message ends inside a double.
    #[error("truncated double")]
    TruncatedDouble,
    /// A wire type the suite never writes.
    #[error("unexpected wire type {0}")]
    WireType(u64),
}

/// Why a log's run metadata does not read back.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MetadataError {
    /// A key the header needs is missing.
    #[error("metadata lacks '{key}'")]
    Lacks {
        /// The key.
        key: String,
    },
    /// A key's value is not the JSON of its type.
    #[error("metadata '{key}': {message}")]
    Json {
        /// The key.
        key: String,
        /// The JSON parser's message.
        message: String,
    },
}

/// Why a log could not be read.
#[derive(Debug, Error)]
pub enum LogError {
    /// The file does not start with MCAP's magic.
    #[error("not an MCAP file (no magic)")]
    NoMagic,
    /// An MCAP file without the suite's run metadata.
    #[error("no gantry-suite/run metadata: not a log of this suite")]
    NoRunMetadata,
    /// The run metadata does not read back.
    #[error("metadata: {0}")]
    Metadata(MetadataError),
    /// The mcap crate's reader refused it.
    #[error("{0}")]
    Mcap(mcap::McapError),
    /// A message that does not decode.
    #[error("{topic} message {sequence}: {what}")]
    Record {
        /// Its channel's topic.
        topic: String,
        /// Its sequence number (the tick).
        sequence: u32,
        /// Why it does not decode.
        what: DecodeError,
    },
}

/// Every error of the harness (see the module comment).
#[derive(Debug, Error)]
pub enum HarnessError {
    /// MuJoCo gave no model for the file (or its variant).
    #[error("cannot load model {path}: {err}")]
    ModelLoad {
        /// The model file.
        path: PathBuf,
        /// Why.
        err: LoadError,
    },
    /// An axis's joint is not in the model.
    #[error("model {path}: no joint named '{name}'")]
    MissingJoint {
        /// The model file.
        path: PathBuf,
        /// The joint's name.
        name: String,
    },
    /// An axis's joint is not a slide.
    #[error("model {path}: joint '{name}' must be a slide joint")]
    NotSlide {
        /// The model file.
        path: PathBuf,
        /// The joint's name.
        name: String,
    },
    /// An axis's actuator is not in the model.
    #[error("model {path}: no actuator named '{name}'")]
    MissingActuator {
        /// The model file.
        path: PathBuf,
        /// The actuator's name.
        name: String,
    },
    /// An axis's actuator does not drive its joint directly.
    #[error("model {path}: actuator '{name}' must drive joint '{joint}' directly")]
    ActuatorTransmission {
        /// The model file.
        path: PathBuf,
        /// The actuator's name.
        name: String,
        /// The joint it should drive.
        joint: String,
    },
    /// An axis's actuator is not a plain motor.
    #[error("model {path}: actuator '{name}' must be a plain motor (fixed gain, no bias, no dynamics)")]
    NotMotor {
        /// The model file.
        path: PathBuf,
        /// The actuator's name.
        name: String,
    },
    /// An element of a driven axis breaks a rule of the plant (1).
    #[error("model {}: {element} {rule}", path.display())]
    AxisRule {
        /// The model file.
        path: PathBuf,
        /// The element (`joint 'y'`).
        element: String,
        /// The rule it breaks, as the end of the sentence.
        rule: String,
    },
    /// A driven joint's parameter out of range.
    #[error("model {path}: joint '{name}': {what} = {value} must be {must}")]
    BadJointParameter {
        /// The model file.
        path: PathBuf,
        /// The joint's name.
        name: String,
        /// The parameter (`damping`).
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        must: &'static str,
    },
    /// A key of a scenario, spec, sweep or profile file.
    #[error("{}: key `{key}`: {problem}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The key, as the file writes it.
        key: String,
        /// What is wrong with it.
        problem: Problem,
    },
    /// A setting that does not come from a file (a command-line override, an API call).
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// A run that went wrong at `step` (ending at `t`): what happened.
    #[error("simulation diverged at step {step} (t = {t:.6} s): {what}")]
    Diverged {
        /// The tick.
        step: usize,
        /// The time at its end (s).
        t: f64,
        /// What happened.
        what: Divergence,
    },
    /// An axis reached the end of its travel (its joint's range): the reference leaves it, or
    /// the controller drove the carriage there.
    #[error("the {axis} axis reached the end of its travel at step {step} (t = {t:.6} s): position {x:.6} m, travel [{}, {}] m", range[0], range[1])]
    EndOfTravel {
        /// The tick.
        step: usize,
        /// The time at its end (s).
        t: f64,
        /// The axis, `y` or `x`.
        axis: &'static str,
        /// Its position (m).
        x: f64,
        /// Its joint's range (m).
        range: [f64; 2],
    },
    /// The run was asked to stop (the stop flag) and stopped after `step`.
    #[error("interrupted at step {step} (t = {t:.6} s)")]
    Interrupted {
        /// The last tick run.
        step: usize,
        /// The time at its end (s).
        t: f64,
    },
    /// Work that is not a run's ticks (a fit's replays) was asked to stop and stopped
    /// between two of its pieces: `what` says where, for the caller's message.
    #[error("{what}")]
    Stopped {
        /// What stopped, and where ("the fit stopped between replays").
        what: &'static str,
    },
    /// A run that did not run to its end, contained (crashed, timed out, out of memory, failed).
    #[error("{0}")]
    RunFailed(Failure),
    /// `--require-sandbox`, and a foreign controller whose limits this machine cannot set.
    #[error("{}: controller '{controller}': --require-sandbox refuses to run it: this machine lacks {lacks}", scenario.display())]
    Sandbox {
        /// The scenario file.
        scenario: PathBuf,
        /// The controller's display name.
        controller: String,
        /// What the kernel (or the command line) lacks.
        lacks: String,
    },
    /// A file cannot be read.
    #[error("{}: {err}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The system's error.
        err: std::io::Error,
    },
    /// A file cannot be written.
    #[error("cannot write {}: {err}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The system's error.
        err: std::io::Error,
    },
    /// A log cannot be read back.
    #[error("{}: {err}", path.display())]
    ReadLog {
        /// The log.
        path: PathBuf,
        /// Why.
        err: LogError,
    },
}

impl HarnessError {
    /// A problem with `key` of the file `path`.
    pub fn in_file(path: impl Into<PathBuf>, key: impl Into<String>, problem: Problem) -> Self {
        Self::InFile {
            path: path.into(),
            key: key.into(),
            problem,
        }
    }

    /// A rule about `key` of `path` is broken: `rule` says which, a typed error of the
    /// module that checks it ([`Rule`] for the shapes every file shares). A plain message
    /// (`String`, `&str`) is not an `Error`, so it does not compile.
    pub fn rule(
        path: impl Into<PathBuf>,
        key: impl Into<String>,
        rule: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::in_file(path, key, Problem::Rule(Box::new(rule)))
    }
}

#[cfg(test)]
mod tests;

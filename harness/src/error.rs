//! Errors of the harness. Each is made where the problem is found, with what names it: the
//! file and key of a scenario, spec, sweep or profile, the model and element, the step and
//! time of a run. A caller turns each into one message and exit code 2; `Interrupted` means
//! the run was asked to stop (exit code 130 in the command line).
//!
//! Causes are written into the message rather than chained as `source`, so that printing
//! the error once (`{e}`, or anyhow's `{e:#}`) says everything exactly once.
use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// A value as an error shows it: a number as Rust prints it (`0.00003`, `NaN`), or text.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Number(f64),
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

/// Why a setting is refused.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Why {
    /// Its value is out of range.
    #[error("{value}: {must}")]
    Range { value: Value, must: String },
    /// rust-ctrl refused it (a dead-zone, a trajectory), naming the field itself.
    #[error("{0}")]
    Param(rust_ctrl::ParamError),
}

/// A setting refused: its key (as written in a scenario file) and why. Checks of settings
/// return this; whoever knows the file attaches it ([`SettingError::in_file`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    pub key: String,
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
    /// A rule about the key that is not a range (a name used twice, a missing table).
    #[error("{0}")]
    Rule(String),
    /// A controller's parameters (from rust-ctrl's registry).
    #[error("{0}")]
    Controller(rust_ctrl::BuildError),
    /// An error of a file this key points to (a spec's scenario, a sweep row's scenario).
    #[error("{0}")]
    Nested(Box<HarnessError>),
}

/// Why MuJoCo could not give a model.
#[derive(Debug, Error)]
pub enum LoadError {
    #[error("no such file")]
    NoSuchFile,
    #[error("{0}")]
    Unreadable(std::io::Error),
    #[error("{0}")]
    Mujoco(mujoco_rs::error::MjModelError),
    /// A variant's model editing (MjSpec) or its compilation failed.
    #[error("{0}")]
    Edit(mujoco_rs::error::MjEditError),
    #[error("the variant does not compile: {0}")]
    Compile(mujoco_rs::error::MjEditError),
    /// A setting of the variant needs an element the model lacks.
    #[error("{key}: no {element} named '{name}'{purpose}")]
    MissingElement {
        key: String,
        element: &'static str,
        name: String,
        purpose: &'static str,
    },
}

/// Why a log could not be read.
#[derive(Debug, Error)]
pub enum LogError {
    #[error("not an MCAP file (no magic)")]
    NoMagic,
    #[error("no gantry-suite/run metadata: not a log of this suite")]
    NoRunMetadata,
    #[error("metadata: {0}")]
    Metadata(String),
    #[error("{0}")]
    Mcap(mcap::McapError),
    #[error("{topic} message {sequence}: {what}")]
    Record { topic: String, sequence: u32, what: String },
}

#[derive(Debug, Error)]
pub enum HarnessError {
    #[error("cannot load model {path}: {err}")]
    ModelLoad { path: PathBuf, err: LoadError },
    #[error("model {path}: no joint named '{name}'")]
    MissingJoint { path: PathBuf, name: String },
    #[error("model {path}: joint '{name}' must be a slide joint")]
    NotSlide { path: PathBuf, name: String },
    #[error("model {path}: no actuator named '{name}'")]
    MissingActuator { path: PathBuf, name: String },
    #[error("model {path}: actuator '{name}' must drive joint '{joint}' directly")]
    ActuatorTransmission { path: PathBuf, name: String, joint: String },
    #[error("model {path}: actuator '{name}' must be a plain motor (fixed gain, no bias, no dynamics)")]
    NotMotor { path: PathBuf, name: String },
    /// An element of a driven axis breaks a rule of the plant (1).
    #[error("model {}: {element} {rule}", path.display())]
    AxisRule {
        path: PathBuf,
        element: String,
        rule: String,
    },
    #[error("model {path}: joint '{name}': {what} = {value} must be {must}")]
    BadJointParameter {
        path: PathBuf,
        name: String,
        what: &'static str,
        value: f64,
        must: &'static str,
    },
    /// A key of a scenario, spec, sweep or profile file.
    #[error("{}: key `{key}`: {problem}", path.display())]
    InFile {
        path: PathBuf,
        key: String,
        problem: Problem,
    },
    /// A setting that does not come from a file (a command-line override, an API call).
    #[error(transparent)]
    Setting(#[from] SettingError),
    #[error("simulation diverged at step {step} (t = {t:.6} s): {what}")]
    Diverged { step: usize, t: f64, what: String },
    #[error("interrupted at step {step} (t = {t:.6} s)")]
    Interrupted { step: usize, t: f64 },
    #[error("{}: {err}", path.display())]
    Read { path: PathBuf, err: std::io::Error },
    #[error("cannot write {}: {err}", path.display())]
    Write { path: PathBuf, err: std::io::Error },
    #[error("{}: {err}", path.display())]
    ReadLog { path: PathBuf, err: LogError },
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

    /// A rule about `key` of `path` is broken.
    pub fn rule(path: impl Into<PathBuf>, key: impl Into<String>, msg: impl Into<String>) -> Self {
        Self::in_file(path, key, Problem::Rule(msg.into()))
    }
}

//! Errors of the harness. Each names what is wrong (file, key, value); the CLI turns every
//! one of them into a message and exit code 2.
use std::path::PathBuf;

use thiserror::Error;

#[derive(Debug, Error)]
pub enum HarnessError {
    #[error("cannot load model {path}: {msg}")]
    ModelLoad { path: PathBuf, msg: String },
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
    #[error("model {path}: joint '{name}': {what} = {value} must be {must}")]
    BadJointParameter {
        path: PathBuf,
        name: String,
        what: &'static str,
        value: f64,
        must: &'static str,
    },
    #[error("{path}: key `{key}`: {msg}")]
    Scenario { path: PathBuf, key: String, msg: String },
    #[error("{key} = {value}: {reason}")]
    BadSetting { key: String, value: String, reason: String },
    #[error("simulation diverged at step {step} (t = {t:.6} s): {what}")]
    Diverged { step: usize, t: f64, what: String },
    #[error("interrupted at step {step} (t = {t:.6} s)")]
    Interrupted { step: usize, t: f64 },
    #[error(transparent)]
    Param(#[from] rust_ctrl::ParamError),
    #[error("cannot write {path}: {msg}")]
    Output { path: PathBuf, msg: String },
    // The cause is printed in the message, not chained as a `source` (which `{:#}` would
    // print a second time).
    #[error("{path}: {err}")]
    Io { path: PathBuf, err: std::io::Error },
}

impl HarnessError {
    pub fn setting(key: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        Self::BadSetting {
            key: key.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

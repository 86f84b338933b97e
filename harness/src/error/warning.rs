//! What a user should know that does not stop the command, one type for every command
//! (`compare` and `run` before and after the runs, `fit`, `ablation`, the Python API, whose
//! warning categories are named after [`WarningKind::as_str`]).
/// Something a user should know that does not stop the command: an experiment's (a model
/// that clips, Ω, Lemma 2, a run that hardly learned), a fit's, an ablation row's.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// The scenario's name (empty: it concerns no one scenario, as a fit's).
    pub scenario: String,
    /// The controller it concerns, `(model)` for the plant (empty: none).
    pub controller: String,
    /// What it is about (a Python user filters on it as a warning category).
    pub kind: WarningKind,
    /// What the user should know.
    pub message: String,
}

/// What a [`Warning`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum WarningKind {
    /// The model: an actuator limit, a joint nobody drives, friction softer than the truth
    /// assumes.
    Model,
    /// The truth lies outside Ω (Assumption 2).
    Assumption2,
    /// The controller reports another Ω than the scenario's.
    Omega,
    /// Gravity acts along the axis.
    Gravity,
    /// H is below Lemma 2's bound.
    Lemma2,
    /// An actuator limit clipped the command during the run.
    Saturation,
    /// The estimator hardly updated during the run.
    Learning,
    /// A fit's result: a correlation, an interval wider than the bounds, a parameter or a
    /// start correction on its bound, a model the steps stopped approaching.
    Fit,
    /// A run that did not finish, which the command went on without (an ablation's row).
    Run,
}

impl WarningKind {
    /// Its name (`saturation`), as a Python warning category is named after it.
    pub fn as_str(self) -> &'static str {
        match self {
            WarningKind::Model => "model",
            WarningKind::Assumption2 => "assumption2",
            WarningKind::Omega => "omega",
            WarningKind::Gravity => "gravity",
            WarningKind::Lemma2 => "lemma2",
            WarningKind::Saturation => "saturation",
            WarningKind::Learning => "learning",
            WarningKind::Fit => "fit",
            WarningKind::Run => "run",
        }
    }
}

impl Warning {
    /// A warning of `kind` that concerns no one scenario or controller.
    pub fn new(kind: WarningKind, message: impl Into<String>) -> Self {
        Self {
            scenario: String::new(),
            controller: String::new(),
            kind,
            message: message.into(),
        }
    }

    /// What the model does that a run may suffer from (the scenario filled in later).
    pub fn model(message: impl Into<String>) -> Self {
        Self {
            controller: "(model)".into(),
            ..Self::new(WarningKind::Model, message)
        }
    }
}

impl std::fmt::Display for Warning {
    /// `[scenario] controller: message`, or the message alone when it concerns none.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.scenario.is_empty() && self.controller.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "[{}] {}: {}", self.scenario, self.controller, self.message)
        }
    }
}

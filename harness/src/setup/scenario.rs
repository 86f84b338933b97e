//! Scenario files as written: a TOML file defines one experiment (model, dead-zone,
//! trajectory, sensor, disturbance, duration, physics substeps, payloads, mechanisms,
//! effects, the X axis) and the controllers that run in it. [`crate::setup::experiment`] turns one
//! into an [`crate::setup::experiment::Experiment`], checked once, ready to run.
//!
//! Every key is documented in the book (docs/src/reference/scenario.md). Unknown keys and wrong types
//! are errors naming the file and the key's path (serde, here); ranges are checked where
//! the settings are used (`LoopSpec::validate`, `Mechanisms::validate`, …) and named there.
//! Controller `params` overlay the kind's defaults (Section IV's values for the paper's
//! kinds): only the keys you give change, and an unknown key is an error.
//!
//! ```toml
//! name = "exp1"
//! model = "../models/gantry.xml"     # relative to this file
//! duration = 20.0
//! [dead_zone]                        # volts, E not folded in: eq. (36)
//! m_r = 0.9
//! b_r = 1.2
//! m_l = 1.0
//! b_l = -1.0
//! [[controllers]]
//! kind = "c3"                        # c1 | c2 | c3 | c4 | c5 | pd, or a kind of your own
//! params = { k_s = 200.0 }
//! ```
use std::path::Path;

use rust_ctrl::DeadZone;
use rust_ctrl::reference::Trajectory;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{HarnessError, Problem};
use crate::plant::effects::{Disturbance, Effects};
use crate::plant::mjcf;
use crate::plant::model::{Carriages, PlantMap, Substeps};
use crate::plant::settings::Initial;
use crate::plant::variant::{Mechanisms, PayloadSpec, Variant};

/// One `[[controllers]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerEntry {
    /// A kind of the registry: `c1` … `c5`, `pd`, or one an embedding program registered.
    pub kind: String,
    /// Display name (default: the kind's, for example "C3").
    #[serde(default)]
    pub name: Option<String>,
    /// Overrides of the kind's default parameters (for the paper's kinds, rust-ctrl's
    /// `*Params` types).
    #[serde(default)]
    pub params: Option<toml::Table>,
    /// The set Ω the run's estimates are checked against, by estimate name (`B = [0.7, 1.0]`);
    /// see [`crate::setup::experiment::scenario_omega`] for the default. The check takes Ω from
    /// here, never from the controller under test.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<std::collections::BTreeMap<String, [f64; 2]>>,
    /// The entry's other keys: settings of a kind that takes them (an FMU's `path`,
    /// `inputs`, `output`, `parameters`); any other kind refuses them, naming the key.
    #[serde(flatten)]
    pub settings: toml::Table,
}

/// The scenario's `[control]`: the control period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Control {
    /// Control period Ts (s).
    pub ts: f64,
}

impl Default for Control {
    fn default() -> Self {
        Self {
            ts: rust_ctrl::TS_PAPER,
        }
    }
}

/// The scenario's `[physics]`: how many physics steps a control period gets.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Physics substeps per control period (default: from the model's timestep).
    pub substeps: Option<usize>,
    /// Or the physics timestep (s), which must divide Ts.
    pub timestep: Option<f64>,
    /// The time constant (s) of the driven axes' dry-friction constraint, over the model's
    /// own (see [`crate::plant::model::Gantry::stiffen_friction`]); at least twice the
    /// physics step, MuJoCo's floor. `init` sets it where the model leaves MuJoCo's soft
    /// default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_timeconst: Option<f64>,
}

/// The scenario's `[sensor]`: the encoder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Encoder resolution (m).
    pub resolution: f64,
    /// Standard deviation of Gaussian position noise added before quantization (m).
    pub noise_std: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            resolution: 0.5e-6,
            noise_std: 0.0,
            seed: 0,
        }
    }
}

fn default_model() -> String {
    "default".into()
}
fn default_duration() -> f64 {
    20.0
}
fn default_period() -> f64 {
    10.0
}
fn default_dead_zone() -> DeadZone {
    DeadZone::EXP1
}

/// Which carriage a payload rides on: the body that holds that axis's joint (`y_carriage`
/// and `x_carriage` in `models/gantry.xml`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Carriage {
    /// The X carriage.
    X,
    /// The Y carriage.
    Y,
}

/// A payload added to a carriage (a model variant, see [`crate::plant::variant`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// The carriage it rides on.
    pub carriage: Carriage,
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Position on the carriage (m).
    #[serde(default)]
    pub offset: [f64; 3],
    /// Picked up at this time (s): the payload rides from then on (a plant that changes
    /// mid-run; default: from the start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// Put down at this time (s) (default: never).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
}

impl Payload {
    /// Whether the payload rides at time `t`: `from ≤ t < until`.
    pub fn rides_at(&self, t: f64) -> bool {
        self.from.is_none_or(|f| f <= t) && self.until.is_none_or(|u| t < u)
    }

    /// Whether it is picked up or put down during the run.
    pub fn is_timed(&self) -> bool {
        self.from.is_some() || self.until.is_some()
    }
}

/// The X axis under its own closed loop (a two-axis run; see [`crate::measure::crossaxis`]).
///
/// X has no dead-zone, so its controller is C1, the paper's DIARC structure without the
/// dead-zone inverse (lumped θ = [B, A, E, f_N], the same gains λ = 200, k_s = 50, γ, d_cM
/// and LS settings as Y's), or `pd`, or a kind of one's own. X's defaults for C1: θ(0) =
/// [0.8, 0.25, 1.0, 0] and Ω = [0.5, 1.5] × [0.1, 0.4] × [0.8, 1.6] × [−2, 2], which contain
/// the default model's X truth [1.0, 0.2, 1.2, 0] (read from the model: B = 45/45, A = 9/45,
/// E = 54/45) with margin, the way (38) contains Y's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct XAxisEntry {
    /// X's reference (default: hold at 0, where X starts).
    #[serde(default = "hold_at_zero")]
    pub trajectory: Trajectory,
    /// X's controller (default: C1 with X's defaults above).
    #[serde(default)]
    pub controller: Option<ControllerEntry>,
}

fn hold_at_zero() -> Trajectory {
    Trajectory::hold(0.0)
}

/// A scenario file as written (defaults filled in).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short identifier, used in file names.
    pub name: String,
    /// Its title (reports; default the name).
    #[serde(default)]
    pub title: String,
    /// MJCF path relative to the scenario file, or "default" for the suite's model.
    #[serde(default = "default_model")]
    pub model: String,
    /// Which joints, actuators, body and site of the model the harness drives (default:
    /// `models/gantry.xml`'s names; see [`PlantMap`]).
    #[serde(default, skip_serializing_if = "PlantMap::is_default")]
    pub plant: PlantMap,
    /// Simulated time (s).
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// The metrics are taken over the last `metric_period` s.
    #[serde(default = "default_period")]
    pub metric_period: f64,
    /// Wall time (s) a run in a worker process may take before it is killed as `timed_out`
    /// (`--run-timeout` overrides it; see [`crate::run::isolate`]). None: no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run_timeout: Option<f64>,
    /// `[control]`.
    #[serde(default)]
    pub control: Control,
    /// `[physics]`.
    #[serde(default)]
    pub physics: Physics,
    /// `[sensor]`.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// The simulated dead-zone, volts, without E (eq. (36) by default).
    #[serde(default = "default_dead_zone")]
    pub dead_zone: DeadZone,
    /// Y's reference (default trajectory (35)).
    #[serde(default = "Trajectory::paper")]
    pub trajectory: Trajectory,
    /// Lumped disturbance f_u (m/s²) beyond MuJoCo's own friction.
    #[serde(default)]
    pub disturbance: Disturbance,
    /// Payloads added to the carriages (a model variant).
    #[serde(default)]
    pub payloads: Vec<Payload>,
    /// Cross-axis mechanisms (a model variant; see [`crate::plant::variant`]).
    #[serde(default)]
    pub mechanisms: Mechanisms,
    /// The X axis under its own closed loop; none = X is left alone.
    #[serde(default)]
    pub x_axis: Option<XAxisEntry>,
    /// Hardware effects on the Y axis (see [`crate::plant::effects`]); none by default.
    #[serde(default)]
    pub effects: Effects,
    /// Where the axes start (see [`Initial`]).
    #[serde(default, skip_serializing_if = "Initial::is_default")]
    pub initial: Initial,
    /// `[sandbox]`: what a foreign controller's worker may read besides what it needs.
    #[serde(default, skip_serializing_if = "SandboxSpec::is_default")]
    pub sandbox: SandboxSpec,
    /// The controllers of the Y axis, each run on its own.
    pub controllers: Vec<ControllerEntry>,
}

/// A scenario's `[sandbox]` table: the foreign controllers' workers
/// (`crate::run::isolate::sandbox`) read only the system's files, their own folders and the
/// files the scenario names; `allow_read` adds paths (relative to the scenario file), which
/// each run's record lists.
///
/// ```toml
/// [sandbox]
/// allow_read = ["/opt/vendor/licence.dat", "lookup_tables"]
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SandboxSpec {
    /// Files or folders the workers may read besides.
    #[serde(default)]
    pub allow_read: Vec<String>,
}

impl SandboxSpec {
    /// Nothing set (the table is left out when the scenario is written back).
    pub fn is_default(&self) -> bool {
        self.allow_read.is_empty()
    }

    /// Each `allow_read` path as written, and where it is for the scenario file `scenario`
    /// (a relative one from its folder).
    pub fn allow_read_paths<'a>(&'a self, scenario: &Path) -> impl Iterator<Item = (&'a str, std::path::PathBuf)> + 'a {
        let dir = scenario.parent().unwrap_or(Path::new(".")).to_path_buf();
        self.allow_read.iter().map(move |p| (p.as_str(), dir.join(p)))
    }
}

/// Deserializes `text` (of `file`) with the failing key's path in the error: scenario,
/// spec, sweep and profile files.
pub fn from_toml<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T, HarnessError> {
    let de = toml::Deserializer::parse(text)
        .map_err(|e| HarnessError::in_file(file, "(syntax)", Problem::Parse(e.to_string().trim_end().into())))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." { "(top level)".to_string() } else { key };
        HarnessError::in_file(file, key, Problem::Parse(e.into_inner().message().into()))
    })
}

/// A name used in output file names: letters, digits, `_` and `-`.
pub fn is_file_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl ScenarioFile {
    /// The substep setting of `[physics]`.
    pub fn substeps(&self) -> Substeps {
        match (self.physics.substeps, self.physics.timestep) {
            (Some(n), _) => Substeps::Count(n),
            (None, Some(dt)) => Substeps::Timestep(dt),
            (None, None) => Substeps::FromModel,
        }
    }

    /// Whether the variant needs the carriages' bodies (payloads, the yaw hinge).
    pub fn needs_carriages(&self) -> bool {
        !self.payloads.is_empty() || self.mechanisms.yaw.is_some()
    }

    /// The times (s, ascending, each once) at which a payload is picked up or put down.
    pub fn payload_changes(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self
            .payloads
            .iter()
            .flat_map(|p| p.from.into_iter().chain(p.until))
            .collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }

    /// What this scenario changes in its model file (payloads, mechanisms, the resonance),
    /// with `carriages` the bodies of Y's and X's joints (see [`crate::plant::model::carriages`];
    /// needed only where [`ScenarioFile::needs_carriages`]), as the plant is at time `t`: a
    /// payload that does not ride then keeps its body, with no mass, so that every model of
    /// a run has one layout and MuJoCo can swap them mid-run.
    pub fn variant_at(&self, carriages: &Carriages, t: f64) -> Variant {
        let mut v = self.variant(carriages);
        for (spec, p) in v.payloads.iter_mut().zip(&self.payloads) {
            if !p.rides_at(t) {
                spec.mass = 0.0;
            }
        }
        v
    }

    /// What this scenario changes in its model file (payloads, mechanisms, the resonance),
    /// with `carriages` the bodies of Y's and X's joints (see [`crate::plant::model::carriages`];
    /// needed only where [`ScenarioFile::needs_carriages`]).
    pub fn variant(&self, carriages: &Carriages) -> Variant {
        Variant {
            plant: self.plant.clone(),
            payloads: self
                .payloads
                .iter()
                .map(|p| PayloadSpec {
                    body: match p.carriage {
                        Carriage::Y => carriages.y.clone(),
                        Carriage::X => carriages.x.clone().unwrap_or_else(|| mjcf::X_CARRIAGE.into()),
                    },
                    mass: p.mass,
                    offset: p.offset,
                })
                .collect(),
            mechanisms: self.mechanisms,
            resonance: self.effects.resonance,
            x_carriage: carriages.x.clone(),
            edits: vec![],
        }
    }
}

/// A rule of a scenario file beyond the shapes of [`crate::error::Rule`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioRule {
    /// The X axis's controller is of a kind that compensates a dead-zone, which X has not.
    #[error(
        "{kind}: the X axis has no dead-zone; use \"c1\" (the DIARC without dead-zone), \"pd\" or a kind of your own"
    )]
    DeadZoneKindOnX {
        /// The kind given.
        kind: String,
    },
    /// `model` names a file that is not there (`resolved`: where it was looked for).
    #[error("'{written}' is {}: no such file (a relative model path is taken from the scenario file's folder; \"default\" is the suite's own model)", resolved.display())]
    NoSuchModel {
        /// `model` as written.
        written: String,
        /// Where it was looked for.
        resolved: std::path::PathBuf,
    },
    /// `sandbox.allow_read` names a path that is not there (`resolved`: where it was looked
    /// for).
    #[error("'{written}' is {}: no such file or folder (a relative path is taken from the scenario file's folder)", resolved.display())]
    NoSuchReadPath {
        /// The path as written.
        written: String,
        /// Where it was looked for.
        resolved: std::path::PathBuf,
    },
    /// `plant.lock` names a driven axis's joint.
    #[error("'{joint}' is a driven axis; a locked joint is one no axis drives")]
    LockDriven {
        /// The joint named.
        joint: String,
    },
    /// An entry's `omega` names an estimate the controller does not have.
    #[error("the controller has no estimate named {name:?} (its estimates: {})", known.join(", "))]
    NoSuchEstimate {
        /// The name given.
        name: String,
        /// The controller's estimates.
        known: Vec<String>,
    },
}

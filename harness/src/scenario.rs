//! Scenario files: a TOML file defines one experiment (model, dead-zone, trajectory,
//! sensor, disturbance, duration, physics substeps) and the controllers that run in it.
//!
//! Every key is documented in the README ("Scenario files"). Unknown keys, wrong types and
//! out-of-range values are errors that name the file and the key. Controller `params`
//! overlay the controller's defaults (Section IV's values): only the keys you give change,
//! and an unknown key is an error.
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
//! kind = "c3"                        # c1 | c2 | c3 | c4 | c5 | pd
//! params = { k_s = 200.0 }
//! ```
use std::path::{Path, PathBuf};

use rust_ctrl::reference::Trajectory;
use rust_ctrl::{
    Controller, DeadZone, Diarc, DiarcParams, LumpedDiarc, LumpedParams, Pd, PdParams, RobustAdaptive, RobustParams,
};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::HarnessError;
use crate::effects::Effects;
use crate::model::{AxisTruth, Gantry, Substeps};
use crate::sim::{Disturbance, LoopSpec, XLoopSpec};
use crate::variant::{Mechanisms, PayloadSpec, Variant};

/// The kinds of controller a scenario can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    C1,
    C2,
    C3,
    C4,
    C5,
    Pd,
}

impl Kind {
    pub fn default_name(self) -> &'static str {
        match self {
            Kind::C1 => "C1",
            Kind::C2 => "C2",
            Kind::C3 => "C3",
            Kind::C4 => "C4",
            Kind::C5 => "C5",
            Kind::Pd => "PD",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerEntry {
    pub kind: Kind,
    /// Display name (default: the kind, upper case).
    #[serde(default)]
    pub name: Option<String>,
    /// Overrides of the controller's parameters (see rust-ctrl's `*Params` types).
    #[serde(default)]
    pub params: Option<toml::Table>,
}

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

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Physics substeps per control period (default: from the model's timestep).
    pub substeps: Option<usize>,
    /// Or the physics timestep (s), which must divide Ts.
    pub timestep: Option<f64>,
}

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

/// Which carriage a payload rides on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Carriage {
    X,
    Y,
}

impl Carriage {
    /// The body in models/gantry.xml.
    pub fn body(self) -> &'static str {
        match self {
            Carriage::X => "x_carriage",
            Carriage::Y => "y_carriage",
        }
    }
}

/// A payload added to a carriage (model editing; see `Gantry::load_with_payloads`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    pub carriage: Carriage,
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Position on the carriage (m).
    #[serde(default)]
    pub offset: [f64; 3],
}

/// The X axis under its own closed loop (a two-axis run; see [`crate::crossaxis`]).
///
/// X has no dead-zone, so its controller is C1, the paper's DIARC structure without the
/// dead-zone inverse (lumped θ = [B, A, E, f_N], the same gains λ = 200, k_s = 50, γ, d_cM
/// and LS settings as Y's), or `pd`. X's defaults: θ(0) = [0.8, 0.25, 1.0, 0] and
/// Ω = [0.5, 1.5] × [0.1, 0.4] × [0.8, 1.6] × [−2, 2], which contain the default model's X
/// truth [1.0, 0.2, 1.2, 0] (read from the model: B = 45/45, A = 9/45, E = 54/45) with
/// margin, the way (38) contains Y's.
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

/// C1's defaults on the X axis (see [`XAxisEntry`]).
pub fn x_axis_c1(ts: f64) -> LumpedParams {
    LumpedParams {
        ts,
        theta0: [0.8, 0.25, 1.0, 0.0],
        theta_min: [0.5, 0.1, 0.8, -2.0],
        theta_max: [1.5, 0.4, 1.6, 2.0],
        ..LumpedParams::c1()
    }
}

/// A scenario file as written (defaults filled in).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short identifier, used in file names.
    pub name: String,
    #[serde(default)]
    pub title: String,
    /// MJCF path relative to the scenario file, or "default" for models/gantry.xml.
    #[serde(default = "default_model")]
    pub model: String,
    /// Simulated time (s).
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// The metrics are taken over the last `metric_period` s.
    #[serde(default = "default_period")]
    pub metric_period: f64,
    #[serde(default)]
    pub control: Control,
    #[serde(default)]
    pub physics: Physics,
    #[serde(default)]
    pub sensor: SensorSpec,
    /// The simulated dead-zone, volts, without E (eq. (36) by default).
    #[serde(default = "default_dead_zone")]
    pub dead_zone: DeadZone,
    #[serde(default = "Trajectory::paper")]
    pub trajectory: Trajectory,
    /// Lumped disturbance f_u (m/s²) beyond MuJoCo's own friction.
    #[serde(default)]
    pub disturbance: Disturbance,
    /// Payloads added to the carriages (a model variant).
    #[serde(default)]
    pub payloads: Vec<Payload>,
    /// Cross-axis mechanisms (a model variant; see [`crate::variant`]).
    #[serde(default)]
    pub mechanisms: Mechanisms,
    /// The X axis under its own closed loop; none = X is left alone.
    #[serde(default)]
    pub x_axis: Option<XAxisEntry>,
    /// Hardware effects on the Y axis (see [`crate::effects`]); none by default.
    #[serde(default)]
    pub effects: Effects,
    pub controllers: Vec<ControllerEntry>,
}

/// A loaded scenario: the file, where it came from, and its resolved model path.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub file: ScenarioFile,
    pub path: PathBuf,
    pub model_path: PathBuf,
    /// The file's text as run (recorded in logs and summaries).
    pub text: String,
}

fn key_error(path: &Path, key: &str, msg: impl std::fmt::Display) -> HarnessError {
    HarnessError::Scenario {
        path: path.to_path_buf(),
        key: key.to_string(),
        msg: msg.to_string(),
    }
}

/// A setting error raised while building this scenario's model or loop, restated as an
/// error of the scenario file (`file: key: …`); other errors pass through.
fn in_file(path: &Path, e: HarnessError) -> HarnessError {
    match e {
        HarnessError::BadSetting { key, value, reason } => key_error(path, &key, format!("{value}: {reason}")),
        other => other,
    }
}

/// Deserializes with the failing key's path in the error (scenario and spec files).
pub(crate) fn from_toml<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T, HarnessError> {
    let de = toml::Deserializer::parse(text).map_err(|e| key_error(file, "(syntax)", e.to_string().trim_end()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        key_error(
            file,
            if key == "." { "(top level)" } else { &key },
            e.into_inner().message(),
        )
    })
}

impl Scenario {
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|err| HarnessError::Io {
            path: path.to_path_buf(),
            err,
        })?;
        Self::parse(&text, path)
    }

    /// Parses scenario text; `path` labels errors and anchors the relative model path.
    pub fn parse(text: &str, path: &Path) -> Result<Self, HarnessError> {
        let file: ScenarioFile = from_toml(text, path)?;
        let model_path = if file.model == "default" {
            crate::default_model_path()
        } else {
            path.parent().unwrap_or(Path::new(".")).join(&file.model)
        };
        let s = Self {
            file,
            path: path.to_path_buf(),
            model_path,
            text: text.to_string(),
        };
        s.check_keys()?;
        Ok(s)
    }

    /// Range checks that serde cannot express, each naming its key.
    fn check_keys(&self) -> Result<(), HarnessError> {
        let f = &self.file;
        let p = &self.path;
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(key_error(p, key, format!("{v} must be a positive number")))
            }
        };
        if f.name.is_empty()
            || !f
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(key_error(
                p,
                "name",
                format!("'{}' must be non-empty letters, digits, '_' or '-'", f.name),
            ));
        }
        positive("duration", f.duration)?;
        positive("metric_period", f.metric_period)?;
        positive("control.ts", f.control.ts)?;
        if f.metric_period > f.duration {
            return Err(key_error(
                p,
                "metric_period",
                format!("{} is longer than duration = {}", f.metric_period, f.duration),
            ));
        }
        if f.physics.substeps.is_some() && f.physics.timestep.is_some() {
            return Err(key_error(p, "physics", "give substeps or timestep, not both"));
        }
        if !(f.sensor.resolution.is_finite() && f.sensor.resolution >= 0.0) {
            return Err(key_error(
                p,
                "sensor.resolution",
                format!("{} must be >= 0 (m)", f.sensor.resolution),
            ));
        }
        if !(f.sensor.noise_std.is_finite() && f.sensor.noise_std >= 0.0) {
            return Err(key_error(
                p,
                "sensor.noise_std",
                format!("{} must be >= 0 (m)", f.sensor.noise_std),
            ));
        }
        f.dead_zone
            .validate("dead_zone")
            .map_err(|e| key_error(p, "dead_zone", e))?;
        f.trajectory
            .validate("trajectory")
            .map_err(|e| key_error(p, "trajectory", e))?;
        for (i, pl) in f.payloads.iter().enumerate() {
            if !(pl.mass.is_finite() && pl.mass > 0.0) {
                return Err(key_error(
                    p,
                    &format!("payloads[{i}].mass"),
                    format!("{} must be a positive mass (kg)", pl.mass),
                ));
            }
            if !pl.offset.iter().all(|v| v.is_finite()) {
                return Err(key_error(
                    p,
                    &format!("payloads[{i}].offset"),
                    format!("{:?} must be finite (m)", pl.offset),
                ));
            }
        }
        f.mechanisms.validate("mechanisms").map_err(|e| in_file(p, e))?;
        f.effects.validate().map_err(|e| in_file(p, e))?;
        if let Some(xa) = &f.x_axis {
            xa.trajectory
                .validate("x_axis.trajectory")
                .map_err(|e| key_error(p, "x_axis.trajectory", e))?;
            if let Some(c) = &xa.controller
                && !matches!(c.kind, Kind::C1 | Kind::Pd)
            {
                return Err(key_error(
                    p,
                    "x_axis.controller.kind",
                    format!(
                        "{}: the X axis has no dead-zone; use \"c1\" (the DIARC without dead-zone) or \"pd\"",
                        format!("{:?}", c.kind).to_lowercase()
                    ),
                ));
            }
        }
        if f.controllers.is_empty() {
            return Err(key_error(
                p,
                "controllers",
                "at least one [[controllers]] entry is needed",
            ));
        }
        let mut names = std::collections::BTreeSet::new();
        for i in 0..f.controllers.len() {
            let name = self.controller_name(i);
            if !names.insert(name.clone()) {
                return Err(key_error(
                    p,
                    &format!("controllers[{i}].name"),
                    format!("'{name}' is used twice"),
                ));
            }
        }
        Ok(())
    }

    pub fn controller_name(&self, i: usize) -> String {
        let c = &self.file.controllers[i];
        c.name.clone().unwrap_or_else(|| c.kind.default_name().to_string())
    }

    pub fn substeps(&self) -> Substeps {
        match (self.file.physics.substeps, self.file.physics.timestep) {
            (Some(n), _) => Substeps::Count(n),
            (None, Some(dt)) => Substeps::Timestep(dt),
            (None, None) => Substeps::FromModel,
        }
    }

    pub fn loop_spec(&self) -> LoopSpec {
        let f = &self.file;
        LoopSpec {
            ts: f.control.ts,
            duration: f.duration,
            metric_period: f.metric_period,
            resolution: f.sensor.resolution,
            noise_std: f.sensor.noise_std,
            seed: f.sensor.seed,
            dead_zone: f.dead_zone,
            trajectory: f.trajectory.clone(),
            disturbance: f.disturbance,
            effects: f.effects.clone(),
            x_axis: f.x_axis.as_ref().map(|x| XLoopSpec {
                trajectory: x.trajectory.clone(),
            }),
        }
    }

    /// What this scenario changes in its model file (payloads, mechanisms).
    pub fn variant(&self) -> Variant {
        Variant {
            payloads: self
                .file
                .payloads
                .iter()
                .map(|p| PayloadSpec {
                    body: p.carriage.body().to_string(),
                    mass: p.mass,
                    offset: p.offset,
                })
                .collect(),
            mechanisms: self.file.mechanisms,
            resonance: self.file.effects.resonance,
        }
    }

    /// X's controller in a two-axis run (see [`XAxisEntry`]), or none.
    pub fn x_controller(&self) -> Result<Option<Box<dyn Controller>>, HarnessError> {
        let Some(xa) = &self.file.x_axis else { return Ok(None) };
        let ts = self.file.control.ts;
        let entry = xa.controller.clone().unwrap_or(ControllerEntry {
            kind: Kind::C1,
            name: None,
            params: None,
        });
        let name = entry
            .name
            .clone()
            .unwrap_or_else(|| format!("X-{}", entry.kind.default_name()));
        let p = &self.path;
        let map_err = |e: rust_ctrl::ParamError| key_error(p, "x_axis.controller.params", e);
        let (key, over) = ("x_axis.controller.params", entry.params.as_ref());
        Ok(Some(match entry.kind {
            Kind::Pd => Box::new(Pd::new(&name, overlaid(p, key, PdParams::default(), over)?).map_err(map_err)?),
            _ => Box::new(LumpedDiarc::new(&name, overlaid(p, key, x_axis_c1(ts), over)?).map_err(map_err)?),
        }))
    }

    /// Loads and configures the scenario's model.
    /// Settings errors name this scenario file and the key.
    pub fn gantry(&self, substeps: Option<Substeps>) -> Result<Gantry, HarnessError> {
        Gantry::load_variant(
            &self.model_path,
            &self.variant(),
            self.file.control.ts,
            substeps.unwrap_or_else(|| self.substeps()),
        )
        .map_err(|e| in_file(&self.path, e))
    }

    /// Checks the loop settings against the model, errors naming this file.
    pub fn validate_loop(&self, g: &Gantry) -> Result<(), HarnessError> {
        self.loop_spec().validate(g).map_err(|e| in_file(&self.path, e))
    }

    /// Builds controller `i`. C4's inverse defaults to the scenario's true dead-zone.
    pub fn controller(&self, i: usize) -> Result<Box<dyn Controller>, HarnessError> {
        let c = &self.file.controllers[i];
        let name = self.controller_name(i);
        let ts = self.file.control.ts;
        let key = format!("controllers[{i}].params");
        let p = &self.path;
        let map_err = |e: rust_ctrl::ParamError| key_error(p, &key, e);
        Ok(match c.kind {
            Kind::C1 => Box::new(
                LumpedDiarc::new(
                    &name,
                    self.params(
                        i,
                        LumpedParams {
                            ts,
                            ..LumpedParams::c1()
                        },
                    )?,
                )
                .map_err(map_err)?,
            ),
            Kind::C2 => {
                let nominal = DiarcParams::default().theta0;
                let base = LumpedParams {
                    ts,
                    ..LumpedParams::c2([nominal[2], nominal[3], nominal[4], nominal[5]])
                };
                Box::new(LumpedDiarc::new(&name, self.params(i, base)?).map_err(map_err)?)
            }
            Kind::C3 => Box::new(
                Diarc::named(
                    &name,
                    self.params(
                        i,
                        DiarcParams {
                            ts,
                            ..DiarcParams::default()
                        },
                    )?,
                )
                .map_err(map_err)?,
            ),
            Kind::C4 => {
                let base = LumpedParams {
                    ts,
                    ..LumpedParams::c4(self.file.dead_zone)
                };
                Box::new(LumpedDiarc::new(&name, self.params(i, base)?).map_err(map_err)?)
            }
            Kind::C5 => {
                let mut r = RobustAdaptive::new(self.params(
                    i,
                    RobustParams {
                        ts,
                        ..RobustParams::default()
                    },
                )?)
                .map_err(map_err)?;
                r.set_name(&name);
                Box::new(r)
            }
            Kind::Pd => Box::new(Pd::new(&name, self.params(i, PdParams::default())?).map_err(map_err)?),
        })
    }

    /// C3's parameters of entry `i` (Section IV's overlaid with the entry's `params`).
    pub fn diarc_params(&self, i: usize) -> Result<DiarcParams, HarnessError> {
        self.params(
            i,
            DiarcParams {
                ts: self.file.control.ts,
                ..DiarcParams::default()
            },
        )
    }

    /// The default parameters overlaid with entry `i`'s `params` table.
    fn params<T: Serialize + DeserializeOwned>(&self, i: usize, base: T) -> Result<T, HarnessError> {
        overlaid(
            &self.path,
            &format!("controllers[{i}].params"),
            base,
            self.file.controllers[i].params.as_ref(),
        )
    }

    /// The ground truth of controller `i`'s estimates, in its own parameterisation
    /// (`None` where an estimate has no physical counterpart, for example C5's D̂).
    pub fn truth_for(&self, kind: Kind, truth: &AxisTruth) -> Vec<Option<f64>> {
        match kind {
            Kind::C3 => truth.theta(&self.file.dead_zone).iter().map(|&v| Some(v)).collect(),
            Kind::C1 | Kind::C2 | Kind::C4 => vec![Some(truth.b), Some(truth.a), Some(truth.e), Some(0.0)],
            // C5's ê estimates the inverse slope 1/(E·m) of the (symmetric) dead-zone.
            Kind::C5 => vec![
                Some(truth.b),
                Some(truth.a),
                Some(1.0 / (truth.e * self.file.dead_zone.m_r)),
                None,
            ],
            Kind::Pd => vec![],
        }
    }
}

/// `base` overlaid with the `over` table (key `key` of `path` in errors).
fn overlaid<T: Serialize + DeserializeOwned>(
    path: &Path,
    key: &str,
    base: T,
    over: Option<&toml::Table>,
) -> Result<T, HarnessError> {
    let Some(over) = over else { return Ok(base) };
    let mut table = toml::Table::try_from(&base).map_err(|e| key_error(path, key, e))?;
    overlay(&mut table, over);
    serde_path_to_error::deserialize(toml::Value::Table(table))
        .map_err(|e| key_error(path, &format!("{key}.{}", e.path()), e.into_inner().message()))
}

/// Recursively overlays `over` onto `base` (tables merge, other values replace).
fn overlay(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => overlay(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scenario, HarnessError> {
        Scenario::parse(text, Path::new("scenarios/test.toml"))
    }

    const MIN: &str = "name = \"t\"\n[[controllers]]\nkind = \"c3\"\n";

    #[test]
    fn minimal_scenario_takes_the_paper_defaults() {
        let s = parse(MIN).unwrap();
        assert_eq!(s.file.duration, 20.0);
        assert_eq!(s.file.dead_zone, DeadZone::EXP1);
        assert_eq!(s.loop_spec(), LoopSpec::paper());
        assert_eq!(s.controller(0).unwrap().name(), "C3");
    }

    #[test]
    fn unknown_keys_and_wrong_types_name_the_key() {
        let e = parse(&format!("{MIN}durration = 3.0\n")).unwrap_err().to_string();
        assert!(e.contains("durration") && e.contains("test.toml"), "{e}");
        let e = parse("name = \"t\"\nduration = \"long\"\n[[controllers]]\nkind = \"c3\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("duration"), "{e}");
        let e = parse(
            "name = \"t\"\n[dead_zone]\nm_r = 0.9\nb_r = 1.2\nm_l = 1.0\nb_l = 1.0\n[[controllers]]\nkind = \"c3\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("dead_zone.b_l"), "{e}");
        let s = parse("name = \"t\"\n[[controllers]]\nkind = \"c3\"\nparams = { k_z = 1.0 }\n").unwrap();
        let e = s.controller(0).err().unwrap().to_string();
        assert!(e.contains("controllers[0].params") && e.contains("k_z"), "{e}");
        let s = parse("name = \"t\"\n[[controllers]]\nkind = \"c3\"\nparams = { theta_min = [0.7, 0.1, 1.2, 1.4, 1.2, -1.8, 3.0] }\n").unwrap();
        assert!(s.controller(0).is_err());
        let s = parse("name = \"t\"\n[[controllers]]\nkind = \"c3\"\nparams = { lambda = -1.0 }\n").unwrap();
        let e = s.controller(0).err().unwrap().to_string();
        assert!(e.contains("lambda"), "{e}");
    }

    #[test]
    fn params_overlay_only_changes_the_given_keys() {
        let s =
            parse("name = \"t\"\n[[controllers]]\nkind = \"c3\"\nparams = { k_s = 150.0, ls = { tau_f = 0.02 } }\n")
                .unwrap();
        let p: DiarcParams = s.params(0, DiarcParams::default()).unwrap();
        assert_eq!(p.k_s, 150.0);
        assert_eq!(p.ls.tau_f, 0.02);
        assert_eq!(p.ls.alpha, 0.1);
        assert_eq!(p.lambda, 200.0);
    }
}

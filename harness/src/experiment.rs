//! A scenario file parsed once into everything a run needs: an [`Experiment`].
//!
//! ```text
//! scenario.toml ──from_toml──► ScenarioFile ──Experiment::from_file──► Experiment
//!                                              1. the file's keys and the loop's settings
//!                                              2. the model (or its variant) compiled, substeps
//!                                              3. the references against the model's travel
//!                                              4. one plan per controller (the registry), its truth
//!                                              5. the model file's SHA-256
//! ```
//!
//! Every error is made here, at the step that finds it, naming the scenario file and key
//! (or the model and element). Nothing downstream checks again: the runner builds each
//! run's controllers from the plans, and the loop only `debug_assert!`s its settings.
//!
//! **Ground truth of the estimates.** A controller's estimates are checked against the
//! compiled model by their names ([`truth_of`]), the suite's vocabulary for the plant of
//! eq. (1): `B`, `A`, `E`, `f_N` (gravity along the axis: 0 on a horizontal one), the dead-zone's E-folded `m_r`, `m_r*b_r`, `m_l`,
//! `m_l*b_l` (shifted by gravity along the axis, see `AxisTruth::theta`), and C5's inverse slope `e` = 1/(E·m_r). A controller of one's own that names
//! its estimates so is checked like the paper's; any other name has no truth (`null`).
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rust_ctrl::registry::{BuildArgs, BuildError, Plan, Registry};
use rust_ctrl::{Controller, DeadZone};
use sha2::{Digest, Sha256};

use crate::error::{HarnessError, Problem, SettingError};
use crate::model::{self, AxisTruth, Gantry, Substeps};
use crate::scenario::{self, ControllerEntry, DEAD_ZONE_KINDS, PAPER_OMEGA, ScenarioFile};
use crate::sim::{LoopSpec, XLoopSpec};

/// What loading needs besides the file: the controller kinds, and the model a scenario
/// means by `model = "default"`.
#[derive(Clone, Debug)]
pub struct Context {
    pub registry: Registry,
    pub default_model: PathBuf,
    /// The command line's `--params` (see [`ParamOverlay`]): laid over the `params` of every
    /// `[[controllers]]` entry of the kinds they name, in every scenario loaded.
    pub params: Vec<ParamOverlay>,
}

impl Context {
    pub fn new(registry: Registry, default_model: impl Into<PathBuf>) -> Self {
        Self {
            registry,
            default_model: default_model.into(),
            params: vec![],
        }
    }
}

/// `KINDS.KEY=VALUE` from the command line: a default of one controller parameter for every
/// entry of the given kinds (`c1,c2,c4.theta_min=[0.7, 0.1, 1.0, -2.0]`, `c3.ls.rho_m=1e300`),
/// laid under the entry's own `params` (a key the entry sets keeps the entry's value), so
/// that a whole spec can be run under another reading of a default without a copy of its
/// scenarios. VALUE is a TOML value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamOverlay {
    pub kinds: Vec<String>,
    /// The key path under `params`, as a nested table holding the value.
    pub table: toml::Table,
    /// As written, for messages.
    pub text: String,
}

impl ParamOverlay {
    /// Parses `KINDS.KEY=VALUE`; the error says what is wrong with `text`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let form = "the form KIND[,KIND...].KEY[.KEY...]=VALUE, e.g. c1,c2,c4.theta_min=[0.7,0.1,1.2,-2.0]";
        let (lhs, rhs) = text
            .split_once('=')
            .ok_or_else(|| format!("--params {text:?}: no '=' ({form})"))?;
        let (kinds, path) = lhs
            .trim()
            .split_once('.')
            .ok_or_else(|| format!("--params {text:?}: no '.' between the kinds and the key ({form})"))?;
        let kinds: Vec<String> = kinds.split(',').map(|k| k.trim().to_string()).collect();
        let keys: Vec<&str> = path.split('.').map(str::trim).collect();
        if kinds.iter().any(String::is_empty) || keys.iter().any(|k| k.is_empty()) {
            return Err(format!("--params {text:?}: an empty kind or key ({form})"));
        }
        let value: toml::Table = toml::from_str(&format!("v = {}", rhs.trim())).map_err(|e| {
            format!(
                "--params {text:?}: {:?} is not a TOML value: {}",
                rhs.trim(),
                e.message()
            )
        })?;
        let mut v = value["v"].clone();
        for k in keys.iter().rev() {
            let mut t = toml::Table::new();
            t.insert((*k).to_string(), v);
            v = toml::Value::Table(t);
        }
        let toml::Value::Table(table) = v else {
            unreachable!("at least one key")
        };
        Ok(Self {
            kinds,
            table,
            text: text.to_string(),
        })
    }
}

/// Settings a command imposes on every scenario it loads (`compare --model`, `--substeps`,
/// a spec's `substeps = [1, 4]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// The MJCF to run instead of the scenario's.
    pub model: Option<PathBuf>,
    /// The substeps instead of the scenario's `[physics]`.
    pub substeps: Option<Substeps>,
}

/// One controller of an experiment, checked: every run builds its own from the plan.
pub struct ControllerPlan {
    /// Display name (unique in the experiment).
    pub name: String,
    /// The registry's kind.
    pub kind: String,
    /// The `[[controllers]]` entry as written (recorded in summaries).
    pub entry: ControllerEntry,
    plan: Box<dyn Plan>,
    /// Names of its estimates, in order.
    pub theta_names: Vec<String>,
    /// The model's truth of each estimate, where it has one ([`truth_of`]).
    pub truth: Vec<Option<f64>>,
    /// The set Ω its estimates must stay in, `(min, max)`, from the scenario
    /// ([`scenario_omega`]), if it has one.
    pub bounds: Option<Bounds>,
    /// The Ω the controller itself reports (`Controller::bounds`), for comparison only.
    pub reported_bounds: Option<Bounds>,
    /// The estimates whose truth lies outside Ω (Assumption 2 violated), described.
    pub truth_outside_omega: Vec<String>,
    /// Lemma 2 for a controller that estimates the dead-zone with a threshold H (C3).
    pub lemma2: Option<Lemma2>,
}

impl ControllerPlan {
    /// Whether the controller reports another Ω than the scenario's, or none (a warning).
    pub fn omega_differs(&self) -> bool {
        self.bounds.is_some() && self.bounds != self.reported_bounds
    }
}

/// Lemma 2 checked for one controller: its threshold H against the bound for its Ω and the
/// scenario's dead-zone (recorded in summary.json; metric `lemma2_margin` = H − bound).
///
/// The paper's Lemma 2 takes `H = max{Δ(m_r b_r), Δ(m_l b_l)}`, the widths of Ω in the
/// products. Its proof (Appendix C) also needs `(m_r b_r)_max / m̂_r ≥ b_r` for every m̂_r
/// in Ω, which the widths alone do not give. What the inverse (4) needs for `v ≥ b_r`
/// whenever `w_d ≥ H`, with any estimates in Ω, is `w_d ≥ m̂_r·b_r − (m_r b_r)^`, i.e.
/// `H ≥ m_r,max·b_r − (m_r b_r)_min`, and on the left `H ≥ (m_l b_l)_max − m_l,max·b_l`,
/// with the true break points `b_r`, `b_l` of the scenario's dead-zone (volts: where the
/// branches begin, which gravity along the axis does not move). The suite requires both, the paper's and this one: `bound`
/// is the larger. The default Ω (38) and dead-zone (36) give 0.6 and 0.7, and the paper's
/// H = 0.7 meets both.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Lemma2 {
    /// The controller's H.
    pub h: f64,
    /// The paper's bound: the larger width of Ω in m_r·b_r and m_l·b_l.
    pub h_paper: f64,
    /// The bound from the true break points and Ω's slopes (see the type's comment).
    pub h_break_points: f64,
    /// max(h_paper, h_break_points).
    pub bound: f64,
    /// H ≥ bound (to 1e-9, relative).
    pub holds: bool,
}

impl Lemma2 {
    /// Lemma 2 for estimates named `names` with truth `truth`, Ω `bounds` and threshold
    /// `h`; none where the controller does not estimate the four dead-zone parameters.
    pub fn of(names: &[String], dz: &DeadZone, bounds: &Option<(Vec<f64>, Vec<f64>)>, h: Option<f64>) -> Option<Self> {
        let h = h?;
        let (lo, hi) = bounds.as_ref()?;
        let at = |n: &str| {
            names
                .iter()
                .position(|x| x == n)
                .filter(|&i| i < lo.len() && i < hi.len())
        };
        let (mr, mrbr, ml, mlbl) = (at("m_r")?, at("m_r*b_r")?, at("m_l")?, at("m_l*b_l")?);
        let h_paper = (hi[mrbr] - lo[mrbr]).max(hi[mlbl] - lo[mlbl]);
        let (b_r, b_l) = (dz.b_r, dz.b_l);
        let h_break_points = (hi[mr] * b_r - lo[mrbr]).max(hi[mlbl] - hi[ml] * b_l);
        let bound = h_paper.max(h_break_points);
        Some(Self {
            h,
            h_paper,
            h_break_points,
            bound,
            holds: h >= bound * (1.0 - 1e-9),
        })
    }
}

impl std::fmt::Debug for ControllerPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerPlan")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

impl ControllerPlan {
    /// A fresh controller for one run.
    pub fn build(&self) -> Box<dyn Controller> {
        self.plan.build()
    }
}

/// Something a user should know about an experiment that does not stop it.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    pub scenario: String,
    pub controller: String,
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[{}] {}: {}", self.scenario, self.controller, self.message)
    }
}

/// A scenario checked and ready to run (see the module comment).
#[derive(Debug)]
pub struct Experiment {
    /// The scenario's `name`.
    pub name: String,
    /// The scenario file.
    pub path: PathBuf,
    /// Its text as run (recorded in logs).
    pub text: String,
    /// The file's settings, defaults filled in (recorded in summaries; a sweep's rows and
    /// the ablation's rows start from them).
    pub file: ScenarioFile,
    pub model_path: PathBuf,
    pub model_sha256: String,
    /// The compiled model (or its variant), configured for the scenario's Ts and substeps.
    pub gantry: Arc<Gantry>,
    pub loop_spec: LoopSpec,
    /// The Y axis's controllers, in the file's order.
    pub controllers: Vec<ControllerPlan>,
    /// X's controller in a two-axis run.
    pub x_axis: Option<ControllerPlan>,
    /// The command line's `--params` ([`Context::params`]) that applied to a controller of
    /// this scenario, as written (recorded in logs).
    pub command_params: Vec<String>,
}

/// The model's truth of an estimate named `name` (see the module comment), for an axis
/// `truth` behind the dead-zone `dz` (none: the X axis, whose dead-zone names have no truth).
pub fn truth_of(name: &str, truth: &AxisTruth, dz: Option<&DeadZone>) -> Option<f64> {
    match name {
        "B" => return Some(truth.b),
        "A" => return Some(truth.a),
        "E" => return Some(truth.e),
        // The nominal f_u: gravity along the axis, 0 on a horizontal one (see AxisTruth::theta).
        "f_N" => return Some(truth.gravity),
        _ => {}
    }
    let dz = dz?;
    let th = truth.theta(dz);
    match name {
        "m_r" => Some(th[2]),
        "m_r*b_r" => Some(th[3]),
        "m_l" => Some(th[4]),
        "m_l*b_l" => Some(th[5]),
        // C5's ê estimates the inverse slope 1/(E·m) of the (symmetric) dead-zone.
        "e" => Some(1.0 / (truth.e * dz.m_r)),
        _ => None,
    }
}

/// A box `(min, max)`, one interval per estimate.
pub type Bounds = (Vec<f64>, Vec<f64>);

/// The set Ω a controller's estimates are checked against (metric
/// `estimates_outside_bounds`, the truths outside Ω, Lemma 2), from the scenario and never
/// from the controller under test, which could report any set, or none, and pass:
/// 1. the entry's `omega = { NAME = [min, max], … }`, estimates it does not name unbounded;
/// 2. else the entry's `params.theta_min` and `params.theta_max` (the paper's notation for
///    C3's Ω, as the scenario sets it), where both have one number per estimate;
/// 3. else, for a controller whose estimates carry C3's six names, the paper's Ω (38)
///    ([`crate::scenario::PAPER_OMEGA`]);
/// 4. else none: the controller's estimates have no Ω to be checked against.
///
/// `key` is the entry's key (`controllers[0]`) for errors: an `omega` name that is not one
/// of the controller's estimates, or a `[min, max]` that is not ordered and finite.
pub fn scenario_omega(
    entry: &ControllerEntry,
    names: &[String],
    path: &Path,
    key: &str,
) -> Result<Option<Bounds>, HarnessError> {
    if let Some(omega) = &entry.omega {
        let (mut lo, mut hi) = (vec![f64::NEG_INFINITY; names.len()], vec![f64::INFINITY; names.len()]);
        for (name, [a, b]) in omega {
            let k = format!("{key}.omega.{name}");
            let Some(i) = names.iter().position(|n| n == name) else {
                return Err(HarnessError::rule(
                    path,
                    &k,
                    format!(
                        "the controller has no estimate named {name:?} (its estimates: {})",
                        names.join(", ")
                    ),
                ));
            };
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(HarnessError::rule(
                    path,
                    &k,
                    format!("[{a}, {b}] is not a finite [min, max]"),
                ));
            }
            (lo[i], hi[i]) = (*a, *b);
        }
        return Ok(Some((lo, hi)));
    }
    let param = |k: &str| -> Option<Vec<f64>> {
        let v = entry.params.as_ref()?.get(k)?.as_array()?;
        let xs: Vec<f64> = v
            .iter()
            .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
            .collect::<Option<_>>()?;
        (xs.len() == names.len()).then_some(xs)
    };
    // The paper's (38), placed by name, for exactly C3's six estimates.
    let paper: Option<Bounds> = (names.len() == PAPER_OMEGA.len())
        .then(|| {
            let (mut lo, mut hi) = (vec![0.0; names.len()], vec![0.0; names.len()]);
            for (n, a, b) in PAPER_OMEGA {
                let i = names.iter().position(|x| x == n)?;
                (lo[i], hi[i]) = (a, b);
            }
            Some((lo, hi))
        })
        .flatten();
    let (min, max) = (param("theta_min"), param("theta_max"));
    if paper.is_none() && min.is_none() && max.is_none() {
        return Ok(None);
    }
    let (lo, hi) = paper.unwrap_or_else(|| (vec![f64::NEG_INFINITY; names.len()], vec![f64::INFINITY; names.len()]));
    Ok(Some((min.unwrap_or(lo), max.unwrap_or(hi))))
}

/// Descriptions of the estimates whose truth lies outside `(min, max)`.
pub fn outside(names: &[String], truth: &[Option<f64>], bounds: &Option<(Vec<f64>, Vec<f64>)>) -> Vec<String> {
    let Some((lo, hi)) = bounds else { return vec![] };
    names
        .iter()
        .zip(truth)
        .enumerate()
        .filter_map(|(i, (n, t))| {
            t.filter(|t| i < lo.len() && (*t < lo[i] || *t > hi[i]))
                .map(|t| format!("{n} = {t:.4} not in [{}, {}]", lo[i], hi[i]))
        })
        .collect()
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> Result<String, HarnessError> {
    let bytes = std::fs::read(path).map_err(|err| HarnessError::Read {
        path: path.to_path_buf(),
        err,
    })?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// A controller error of the entry at `key` (`controllers[0]`, `x_axis.controller`).
fn build_error(path: &Path, key: &str, e: BuildError) -> HarnessError {
    let (key, problem) = match e {
        BuildError::Params { key: k, message } if k.is_empty() => (format!("{key}.params"), Problem::Parse(message)),
        BuildError::Params { key: k, message } => (format!("{key}.params.{k}"), Problem::Parse(message)),
        e @ BuildError::UnknownKind { .. } => (format!("{key}.kind"), Problem::Controller(e)),
        e @ BuildError::Param(_) => (format!("{key}.params"), Problem::Controller(e)),
        BuildError::UnknownSetting { key: k, kind, accepted } => {
            let e = BuildError::UnknownSetting {
                kind,
                key: k.clone(),
                accepted,
            };
            (format!("{key}.{k}"), Problem::Controller(e))
        }
        e @ BuildError::Other(_) => (key.to_string(), Problem::Controller(e)),
    };
    HarnessError::in_file(path, key, problem)
}

/// A name of the scenario's `[plant]` table that the model lacks, as an error of that key
/// (naming the scenario, the key and the model); the default names' errors stay the model's.
fn plant_key(e: HarnessError, plant: &crate::model::PlantMap, path: &Path) -> HarnessError {
    let key = |k: &str, e: &HarnessError| HarnessError::rule(path, k, e.to_string());
    match &e {
        HarnessError::MissingJoint { name, .. } if !plant.is_default() && *name == plant.y.joint => {
            key("plant.y.joint", &e)
        }
        HarnessError::MissingActuator { name, .. } if !plant.is_default() && *name == plant.y.actuator => {
            key("plant.y.actuator", &e)
        }
        HarnessError::MissingJoint { name, .. } if plant.x.as_ref().is_some_and(|x| x.joint == *name) => {
            key("plant.x.joint", &e)
        }
        HarnessError::MissingActuator { name, .. } if plant.x.as_ref().is_some_and(|x| x.actuator == *name) => {
            key("plant.x.actuator", &e)
        }
        _ => e,
    }
}

impl Experiment {
    /// Reads, parses and checks the scenario file at `path`.
    pub fn load(path: &Path, ctx: &Context, over: &Overrides) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|err| HarnessError::Read {
            path: path.to_path_buf(),
            err,
        })?;
        Self::parse(text, path, ctx, over)
    }

    /// Parses and checks scenario `text`; `path` labels errors and anchors a relative model.
    pub fn parse(text: String, path: &Path, ctx: &Context, over: &Overrides) -> Result<Self, HarnessError> {
        let file: ScenarioFile = scenario::from_toml(&text, path)?;
        Self::from_file(file, text, path, ctx, over)
    }

    /// Checks `file` (whose text is `text`, from `path`) and builds what its runs need.
    pub fn from_file(
        file: ScenarioFile,
        text: String,
        path: &Path,
        ctx: &Context,
        over: &Overrides,
    ) -> Result<Self, HarnessError> {
        let mut file = file;
        // The command line's `--params`, under the entries' own.
        let mut command_params = vec![];
        // Per entry, the `params` keys the command line set (where the entry did not), so
        // that an error in one names the flag, not the file.
        let mut from_command: Vec<Vec<(String, String)>> = vec![vec![]; file.controllers.len()];
        for o in &ctx.params {
            let mut applied = false;
            for (i, c) in file.controllers.iter_mut().enumerate() {
                if !o.kinds.contains(&c.kind) {
                    continue;
                }
                applied = true;
                let own = c.params.take().unwrap_or_default();
                for k in o.table.keys().filter(|k| !own.contains_key(*k)) {
                    from_command[i].push((k.clone(), o.text.clone()));
                }
                let mut t = o.table.clone();
                rust_ctrl::registry::merge(&mut t, &own);
                c.params = Some(t);
            }
            if applied {
                command_params.push(o.text.clone());
            }
        }
        let in_file = |e: SettingError| e.in_file(path);
        let rule = |key: &str, msg: String| HarnessError::rule(path, key, msg);
        // 1. The file's keys and the loop's settings.
        if !scenario::is_file_name(&file.name) {
            return Err(rule(
                "name",
                format!("'{}' must be non-empty letters, digits, '_' or '-'", file.name),
            ));
        }
        let loop_spec = LoopSpec {
            ts: file.control.ts,
            duration: file.duration,
            metric_period: file.metric_period,
            resolution: file.sensor.resolution,
            noise_std: file.sensor.noise_std,
            seed: file.sensor.seed,
            dead_zone: file.dead_zone,
            trajectory: file.trajectory.clone(),
            disturbance: file.disturbance,
            effects: file.effects.clone(),
            x_axis: file.x_axis.as_ref().map(|x| XLoopSpec {
                trajectory: x.trajectory.clone(),
            }),
            trace_cap: crate::sim::TRACE_CAP,
        };
        loop_spec.validate().map_err(in_file)?;
        if file.physics.substeps.is_some() && file.physics.timestep.is_some() {
            return Err(rule("physics", "give substeps or timestep, not both".into()));
        }
        for (i, p) in file.payloads.iter().enumerate() {
            if !(p.mass.is_finite() && p.mass > 0.0) {
                return Err(in_file(SettingError::new(
                    format!("payloads[{i}].mass"),
                    p.mass,
                    "must be a positive mass (kg)",
                )));
            }
            if !p.offset.iter().all(|v| v.is_finite()) {
                return Err(in_file(SettingError::new(
                    format!("payloads[{i}].offset"),
                    format!("{:?}", p.offset),
                    "must be finite (m)",
                )));
            }
            for (key, t) in [("from", p.from), ("until", p.until)] {
                if let Some(t) = t
                    && !(t.is_finite() && t > 0.0 && t < file.duration)
                {
                    return Err(in_file(SettingError::new(
                        format!("payloads[{i}].{key}"),
                        t,
                        format!(
                            "must be a time (s) inside the run, after 0 and before duration = {}",
                            file.duration
                        ),
                    )));
                }
            }
            if let (Some(f), Some(u)) = (p.from, p.until)
                && f >= u
            {
                return Err(in_file(SettingError::new(
                    format!("payloads[{i}].until"),
                    u,
                    format!("must come after from = {f} s (a payload is picked up before it is put down)"),
                )));
            }
        }
        file.mechanisms.validate().map_err(in_file)?;
        let x_entry = file.x_axis.as_ref().map(|x| {
            x.controller.clone().unwrap_or(ControllerEntry {
                kind: "c1".into(),
                name: None,
                params: None,
                omega: None,
                settings: toml::Table::new(),
            })
        });
        if let Some(c) = &x_entry
            && DEAD_ZONE_KINDS.contains(&c.kind.as_str())
        {
            return Err(rule(
                "x_axis.controller.kind",
                format!(
                    "{}: the X axis has no dead-zone; use \"c1\" (the DIARC without dead-zone), \"pd\" or a kind of your own",
                    c.kind
                ),
            ));
        }
        if file.controllers.is_empty() {
            return Err(rule(
                "controllers",
                "at least one [[controllers]] entry is needed".into(),
            ));
        }
        let mut names = Vec::with_capacity(file.controllers.len());
        for (i, c) in file.controllers.iter().enumerate() {
            let default = ctx.registry.default_name(&c.kind).ok_or_else(|| {
                build_error(
                    path,
                    &format!("controllers[{i}]"),
                    BuildError::UnknownKind {
                        kind: c.kind.clone(),
                        known: ctx.registry.kinds().map(String::from).collect(),
                    },
                )
            })?;
            let name = c.name.clone().unwrap_or_else(|| default.to_string());
            if names.contains(&name) {
                return Err(rule(
                    &format!("controllers[{i}].name"),
                    format!("'{name}' is used twice"),
                ));
            }
            names.push(name);
        }

        // 2. The model, or its variant, for the scenario's Ts and substeps.
        let model_path = match &over.model {
            Some(m) => m.clone(),
            None if file.model == "default" => ctx.default_model.clone(),
            None => path.parent().unwrap_or(Path::new(".")).join(&file.model),
        };
        if !model_path.is_file() && over.model.is_none() && file.model != "default" {
            return Err(rule(
                "model",
                format!(
                    "'{}' is {}: no such file (a relative model path is taken from the scenario file's folder; \"default\" is the suite's own model)",
                    file.model,
                    model_path.display()
                ),
            ));
        }
        let carriages = if file.needs_carriages() {
            model::carriages(&model_path, &file.plant)?
        } else {
            model::Carriages::default()
        };
        let model = model::compile(&model_path, &file.variant_at(&carriages, 0.0))?;
        let substeps = over.substeps.unwrap_or(file.substeps());
        let n = substeps.resolve(loop_spec.ts, model.opt().timestep).map_err(|e| {
            // A command's override is not a key of the file.
            if over.substeps.is_some() {
                HarnessError::Setting(e)
            } else {
                e.in_file(path)
            }
        })?;
        let mut gantry = Gantry::configure(model, &model_path, loop_spec.ts, n, &file.plant)
            .map_err(|e| plant_key(e, &file.plant, path))?;
        // A payload picked up or put down: the plant at each change, swapped in mid-run.
        for at in file.payload_changes() {
            let m = model::compile(&model_path, &file.variant_at(&carriages, at))?;
            let changed = Gantry::configure(m, &model_path, loop_spec.ts, n, &file.plant)
                .map_err(|e| plant_key(e, &file.plant, path))?;
            gantry.push_change(at, changed)?;
        }
        if loop_spec.effects.friction.is_some() {
            // The friction shape replaces MuJoCo's frictionloss (its truth already read).
            gantry.take_friction();
        }

        // 3. The references against the model's travel.
        loop_spec.check_model(&gantry).map_err(in_file)?;

        // 4. One plan per controller, with its truth.
        let plan = |key: &str,
                    name: String,
                    entry: &ControllerEntry,
                    params: Option<&toml::Table>,
                    axis: (&AxisTruth, Option<&DeadZone>)| {
            let args = BuildArgs {
                name: &name,
                ts: loop_spec.ts,
                plant_dead_zone: file.dead_zone,
                params,
                settings: Some(&entry.settings),
                base_dir: Some(path.parent().unwrap_or(Path::new("."))),
            };
            let plan = ctx
                .registry
                .plan(&entry.kind, &args)
                .map_err(|e| build_error(path, key, e))?;
            let probe = plan.build();
            let theta_names: Vec<String> = probe.theta_names().iter().map(|n| n.to_string()).collect();
            let truth = theta_names
                .iter()
                .map(|n| truth_of(n, axis.0, axis.1))
                .collect::<Vec<_>>();
            // Ω from the scenario; what the controller reports is only compared with it.
            let bounds = scenario_omega(entry, &theta_names, path, key)?;
            let reported = probe.bounds().map(|(a, b)| (a.to_vec(), b.to_vec()));
            let truth_outside_omega = outside(&theta_names, &truth, &bounds);
            let lemma2 = axis
                .1
                .and_then(|dz| Lemma2::of(&theta_names, dz, &bounds, probe.lemma2_h()));
            Ok::<_, HarnessError>(ControllerPlan {
                name,
                kind: entry.kind.clone(),
                entry: entry.clone(),
                plan,
                theta_names,
                truth,
                bounds,
                truth_outside_omega,
                lemma2,
                reported_bounds: reported,
            })
        };
        let controllers = file
            .controllers
            .iter()
            .zip(names)
            .enumerate()
            .map(|(i, (c, name))| {
                // The truth at the run's end: after a payload change, the new plant's.
                let truth_y = gantry.final_truth_y();
                let y = (&truth_y, Some(&file.dead_zone));
                plan(&format!("controllers[{i}]"), name, c, c.params.as_ref(), y).map_err(|mut e| {
                    if let HarnessError::InFile { key, .. } = &mut e
                        && let Some((_, text)) = from_command[i]
                            .iter()
                            .find(|(k, _)| key.starts_with(&format!("controllers[{i}].params.{k}")))
                    {
                        key.push_str(&format!(" (set by the command line's --params '{text}')"));
                    }
                    e
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let x_axis = match &x_entry {
            None => None,
            Some(c) => {
                let key = "x_axis.controller";
                let default = ctx.registry.default_name(&c.kind).ok_or_else(|| {
                    build_error(
                        path,
                        key,
                        BuildError::UnknownKind {
                            kind: c.kind.clone(),
                            known: ctx.registry.kinds().map(String::from).collect(),
                        },
                    )
                })?;
                let name = c.name.clone().unwrap_or_else(|| format!("X-{default}"));
                // C1 on X starts from X's own θ(0) and Ω (see `XAxisEntry`).
                let params = if c.kind == "c1" {
                    let mut t = scenario::x_axis_c1_defaults();
                    if let Some(p) = &c.params {
                        rust_ctrl::registry::merge(&mut t, p);
                    }
                    Some(t)
                } else {
                    c.params.clone()
                };
                let (_, truth_x) = gantry.x_or("x_axis").map_err(in_file)?;
                Some(plan(key, name, c, params.as_ref(), (&truth_x, None))?)
            }
        };

        // 5. The model file's identity, for the logs, and its path as people read it
        //    (`scenarios/../models/gantry.xml` → `/…/models/gantry.xml`).
        let model_sha256 = sha256_file(&model_path)?;
        let model_path = std::fs::canonicalize(&model_path).unwrap_or(model_path);
        Ok(Self {
            name: file.name.clone(),
            path: path.to_path_buf(),
            text,
            file,
            model_path,
            model_sha256,
            gantry: Arc::new(gantry),
            loop_spec,
            controllers,
            x_axis,
            command_params,
        })
    }

    /// What the user should know before the runs: what the model does that a run may
    /// suffer from (an actuator that clips), the truths outside the Ω a controller runs
    /// with (Assumption 2), and an H below Lemma 2's bound.
    pub fn warnings(&self) -> Vec<Warning> {
        let mut out: Vec<Warning> = self
            .gantry
            .warnings
            .iter()
            .map(|m| Warning {
                scenario: self.name.clone(),
                controller: "(model)".into(),
                message: m.clone(),
            })
            .collect();
        for c in &self.controllers {
            if !c.truth_outside_omega.is_empty() {
                out.push(Warning {
                    scenario: self.name.clone(),
                    controller: c.name.clone(),
                    message: format!(
                        "the true θ lies outside the Ω it runs with (Assumption 2): {}; widen theta_min/theta_max to contain it",
                        c.truth_outside_omega.join(", ")
                    ),
                });
            }
            if c.omega_differs() {
                let fmt = |b: &Option<Bounds>| match b {
                    None => "none".to_string(),
                    Some((lo, hi)) => lo
                        .iter()
                        .zip(hi)
                        .map(|(a, b)| format!("[{a}, {b}]"))
                        .collect::<Vec<_>>()
                        .join(" "),
                };
                out.push(Warning {
                    scenario: self.name.clone(),
                    controller: c.name.clone(),
                    message: format!(
                        "it reports Ω {} where the scenario's is {}: its estimates are checked against the scenario's (set `omega` or params.theta_min/theta_max in its [[controllers]] entry to change it)",
                        fmt(&c.reported_bounds),
                        fmt(&c.bounds)
                    ),
                });
            }
            let g = self.gantry.truth_y.gravity;
            if g != 0.0 && c.lemma2.is_some() {
                out.push(Warning {
                    scenario: self.name.clone(),
                    controller: c.name.clone(),
                    message: format!(
                        "gravity acts along the axis (g_a = {g:.4} m/s^2): its estimates of m_r*b_r and m_l*b_l converge to the intercepts shifted by -g_a (the truth reported), and the inverse (4), which changes branch at w_d = 0, leaves commands w_d between g_a and 0 in the dead band; tracking degrades as |g_a| grows (a counterbalance keeps it small)"
                    ),
                });
            }
            if let Some(l) = c.lemma2.as_ref().filter(|l| !l.holds) {
                out.push(Warning {
                    scenario: self.name.clone(),
                    controller: c.name.clone(),
                    message: format!(
                        "H = {} is below Lemma 2's bound {:.4} for its Ω and the dead-zone (Ω's widths: {:.4}, the break points: {:.4}), so its estimator may regress on commands inside the dead-zone; set params.h >= {:.4}",
                        l.h, l.bound, l.h_paper, l.h_break_points, l.bound
                    ),
                });
            }
        }
        out
    }

    /// The controller plan named `name`.
    pub fn controller(&self, name: &str) -> Option<&ControllerPlan> {
        self.controllers.iter().find(|c| c.name == name)
    }
}

#[cfg(test)]
mod omega_tests {
    use super::*;

    fn entry(text: &str) -> ControllerEntry {
        toml::from_str(text).unwrap()
    }

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn omega_comes_from_the_scenario_then_the_paper() {
        let c3 = names(&rust_ctrl::diarc::THETA_NAMES);
        let p = Path::new("s.toml");
        // C3's names, nothing set: the paper's (38).
        let (lo, hi) = scenario_omega(&entry("kind = \"c3\""), &c3, p, "c").unwrap().unwrap();
        assert_eq!(lo, [0.7, 0.1, 1.2, 1.4, 1.2, -1.8]);
        assert_eq!(hi, [1.0, 0.4, 1.7, 1.9, 1.9, -1.2]);
        // The scenario's params widen it.
        let e = entry("kind = \"c3\"\nparams = { theta_max = [1.0, 0.4, 2.0, 1.9, 1.9, -1.2] }");
        let (lo, hi) = scenario_omega(&e, &c3, p, "c").unwrap().unwrap();
        assert_eq!((lo[2], hi[2]), (1.2, 2.0));
        // `omega` by name; the estimates it does not name are unbounded.
        let e = entry("kind = \"pd\"\nomega = { K = [1.0, 2.0] }");
        let (lo, hi) = scenario_omega(&e, &names(&["K", "D"]), p, "c").unwrap().unwrap();
        assert_eq!(
            (lo[0], hi[0], lo[1], hi[1]),
            (1.0, 2.0, f64::NEG_INFINITY, f64::INFINITY)
        );
        // Other names and nothing set: no Ω, whatever the controller would report.
        assert_eq!(
            scenario_omega(&entry("kind = \"c4\""), &names(&["B", "A", "E", "f_N"]), p, "c").unwrap(),
            None
        );
        // A wrong name is an error naming the key.
        let e = entry("kind = \"c3\"\nomega = { Q = [0.0, 1.0] }");
        let err = scenario_omega(&e, &c3, p, "controllers[0]").unwrap_err().to_string();
        assert!(err.contains("controllers[0].omega.Q"), "{err}");
    }

    /// The suite's Ω (38) is the paper's, as C3's defaults also have it.
    #[test]
    fn the_papers_omega_is_c3s_default() {
        let d = rust_ctrl::DiarcParams::default();
        for (i, (name, lo, hi)) in PAPER_OMEGA.iter().enumerate() {
            assert_eq!(*name, rust_ctrl::diarc::THETA_NAMES[i]);
            assert_eq!((*lo, *hi), (d.theta_min[i], d.theta_max[i]));
        }
    }
}

//! A scenario file parsed once into everything a run needs: an [`Experiment`].
//!
//! ```text
//! scenario.toml ──from_toml──► ScenarioFile ──Experiment::from_file──► Experiment
//!                                              0. the command line's --params laid under the entries'
//!                                              1. the file's keys and the loop's settings
//!                                              2. the model (or its variant) compiled, substeps
//!                                              3. the references against the model's travel
//!                                              4. one plan per controller (the registry), its truth
//!                                              5. the model file's SHA-256
//! ```
//!
//! Each step is a function of its own, called in this order by [`Experiment::from_file`];
//! every error is made at the step that finds it, naming the scenario file and key (or the
//! model and element). Nothing downstream checks again: the runner builds each run's
//! controllers from the plans, and the loop only `debug_assert!`s its settings.
//!
//! The truth each estimate is checked against comes from the compiled model by the
//! estimate's name ([`crate::measure::truth`]).
mod context;
mod plan;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use sha2::{Digest, Sha256};

use context::CommandParams;
pub use context::{Context, OverlayError, Overrides, ParamOverlay};
use plan::Planner;
pub use plan::{ControllerPlan, scenario_omega};

use crate::error::{HarnessError, Problem, Rule, SettingError, sig};
use crate::measure::truth::Bounds;
use crate::plant::mjcf::PlantMap;
use crate::plant::model::{self, Gantry};
use crate::plant::settings::{LoopSpec, XLoopSpec};
use crate::plant::trace::TRACE_CAP;
use crate::setup::scenario::{self, ScenarioFile, ScenarioRule};

pub use crate::error::warning::{Warning, WarningKind};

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
    /// The model file as run (canonical).
    pub model_path: PathBuf,
    /// Its SHA-256 (recorded in logs).
    pub model_sha256: String,
    /// The compiled model (or its variant), configured for the scenario's Ts and substeps.
    pub gantry: Arc<Gantry>,
    /// The loop's settings, checked.
    pub loop_spec: LoopSpec,
    /// The Y axis's controllers, in the file's order.
    pub controllers: Vec<ControllerPlan>,
    /// X's controller in a two-axis run.
    pub x_axis: Option<ControllerPlan>,
    /// The command line's `--params` ([`Context::params`]) that applied to a controller of
    /// this scenario, as written (recorded in logs).
    pub command_params: Vec<String>,
    /// The stem of its runs' MCAP logs (`{log_stem}_{controller}.mcap`): its name, with the
    /// substep count where a spec runs it under several.
    pub log_stem: String,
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

    /// Checks `file` (whose text is `text`, from `path`) and builds what its runs need, in
    /// the steps of the module comment.
    pub fn from_file(
        mut file: ScenarioFile,
        text: String,
        path: &Path,
        ctx: &Context,
        over: &Overrides,
    ) -> Result<Self, HarnessError> {
        // 0. The command line's `--params`, under the entries' own; a recorded reference's
        //    samples read.
        let command = CommandParams::lay(&mut file, &ctx.params);
        crate::setup::table::load(&mut file.trajectory, path, "trajectory")?;
        if let Some(x) = file.x_axis.as_mut() {
            crate::setup::table::load(&mut x.trajectory, path, "x_axis.trajectory")?;
        }
        // 1. The file's keys and the loop's settings.
        let loop_spec = loop_settings(&file, path)?;
        check_payloads(&file, path)?;
        check_lock(&file, path)?;
        file.mechanisms.validate().map_err(|e| e.in_file(path))?;
        let planner = Planner {
            ctx,
            file: &file,
            path,
            ts: loop_spec.ts,
        };
        let x_entry = planner.x_entry()?;
        let names = planner.y_names()?;
        // 2. The model, or its variant, for the scenario's Ts and substeps.
        let model_path = model_path(&file, path, ctx, over)?;
        check_allow_read(&file, path)?;
        let gantry = compile_plant(&file, path, &model_path, &loop_spec, over)?;
        // 3. The references against the model's travel.
        loop_spec.check_model(&gantry).map_err(|e| e.in_file(path))?;
        // 4. One plan per controller, with its truth: at the run's end (after a payload
        //    change, the new plant's).
        let truth_y = gantry.final_truth_y();
        let controllers = file
            .controllers
            .iter()
            .zip(names)
            .enumerate()
            .map(|(i, (c, name))| {
                let key = format!("controllers[{i}]");
                planner
                    .plan(&key, name, c, c.params.as_ref(), (&truth_y, Some(&file.dead_zone)))
                    .map_err(|e| command.attribute(i, e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let x_axis = x_entry.map(|c| planner.x_plan(&c, &gantry)).transpose()?;
        // 5. The model file's identity, for the logs, and its path as people read it
        //    (`scenarios/../models/gantry.xml` → `/…/models/gantry.xml`).
        let model_sha256 = sha256_file(&model_path)?;
        let model_path = std::fs::canonicalize(&model_path).unwrap_or(model_path);
        Ok(Self {
            name: file.name.clone(),
            log_stem: file.name.clone(),
            path: path.to_path_buf(),
            text,
            file,
            model_path,
            model_sha256,
            gantry: Arc::new(gantry),
            loop_spec,
            controllers,
            x_axis,
            command_params: command.applied,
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
            .map(|w| Warning {
                scenario: self.name.clone(),
                ..w.clone()
            })
            .collect();
        for c in &self.controllers {
            if !c.truth_outside_omega.is_empty() {
                out.push(Warning {
                    scenario: self.name.clone(),
                    controller: c.name.clone(),
                    kind: WarningKind::Assumption2,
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
                    kind: WarningKind::Omega,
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
                    kind: WarningKind::Gravity,
                    message: format!(
                        "gravity acts along the axis (g_a = {} m/s^2): its estimates of m_r*b_r and m_l*b_l converge to the intercepts shifted by -g_a (the truth reported), and the inverse (4), which changes branch at w_d = 0, leaves commands w_d between g_a and 0 in the dead band; tracking degrades as |g_a| grows (a counterbalance keeps it small)",
                        sig(g)
                    ),
                });
            }
            if let Some(l) = c.lemma2.as_ref().filter(|l| !l.holds) {
                out.push(Warning {
                    scenario: self.name.clone(),
                    controller: c.name.clone(),
                    kind: WarningKind::Lemma2,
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

/// Step 1: the file's name and the loop's settings, checked.
fn loop_settings(file: &ScenarioFile, path: &Path) -> Result<LoopSpec, HarnessError> {
    if !scenario::is_file_name(&file.name) {
        return Err(HarnessError::rule(
            path,
            "name",
            Rule::BadName {
                name: file.name.clone(),
            },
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
        initial: file.initial,
        trace_cap: TRACE_CAP,
    };
    loop_spec.validate().map_err(|e| e.in_file(path))?;
    if let Some(t) = file.run_timeout.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(HarnessError::rule(
            path,
            "run_timeout",
            SettingError::new("run_timeout", t, "must be a positive number of seconds"),
        ));
    }
    if file.physics.substeps.is_some() && file.physics.timestep.is_some() {
        return Err(HarnessError::rule(
            path,
            "physics",
            Rule::Exclusive {
                one: "substeps",
                other: "timestep",
            },
        ));
    }
    Ok(loop_spec)
}

/// Step 1: the joints `plant.lock` takes out are none of the driven axes'.
fn check_lock(file: &ScenarioFile, path: &Path) -> Result<(), HarnessError> {
    let driven: Vec<&str> = std::iter::once(file.plant.y.joint.as_str())
        .chain(file.plant.x.as_ref().map(|x| x.joint.as_str()))
        .collect();
    for (i, j) in file.plant.lock.iter().enumerate() {
        if driven.contains(&j.as_str()) {
            return Err(HarnessError::rule(
                path,
                format!("plant.lock[{i}]"),
                ScenarioRule::LockDriven { joint: j.clone() },
            ));
        }
    }
    Ok(())
}

/// Step 1: every payload's mass, offset and times.
fn check_payloads(file: &ScenarioFile, path: &Path) -> Result<(), HarnessError> {
    let in_file = |e: SettingError| e.in_file(path);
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
    Ok(())
}

/// Step 2: the MJCF the scenario runs (the command's, the suite's default, or the file's,
/// relative to the scenario), which must exist.
fn model_path(file: &ScenarioFile, path: &Path, ctx: &Context, over: &Overrides) -> Result<PathBuf, HarnessError> {
    let model_path = match &over.model {
        Some(m) => m.clone(),
        None if file.model == "default" => ctx.default_model.clone(),
        None => path.parent().unwrap_or(Path::new(".")).join(&file.model),
    };
    if !model_path.is_file() && over.model.is_none() && file.model != "default" {
        return Err(HarnessError::rule(
            path,
            "model",
            ScenarioRule::NoSuchModel {
                written: file.model.clone(),
                resolved: model_path,
            },
        ));
    }
    Ok(model_path)
}

/// Step 2: each `[sandbox] allow_read` path (relative to the scenario) must exist: a
/// misspelt one would widen nothing, and the run would fail later inside the sandbox.
fn check_allow_read(file: &ScenarioFile, path: &Path) -> Result<(), HarnessError> {
    for (i, (written, resolved)) in file.sandbox.allow_read_paths(path).enumerate() {
        if !resolved.exists() {
            return Err(HarnessError::rule(
                path,
                format!("sandbox.allow_read[{i}]"),
                ScenarioRule::NoSuchReadPath {
                    written: written.to_string(),
                    resolved,
                },
            ));
        }
    }
    Ok(())
}

/// Step 2: the model (or its variant) compiled for the scenario's Ts and substeps, its axes
/// resolved, with the plant of each payload change and without MuJoCo's frictionloss where
/// a friction shape replaces it.
fn compile_plant(
    file: &ScenarioFile,
    path: &Path,
    model_path: &Path,
    loop_spec: &LoopSpec,
    over: &Overrides,
) -> Result<Gantry, HarnessError> {
    let carriages = if file.needs_carriages() {
        model::carriages(model_path, &file.plant)?
    } else {
        model::Carriages::default()
    };
    let variant_at = |t: f64| {
        let mut v = file.variant_at(&carriages, t);
        v.edits.clone_from(&over.edits);
        v
    };
    let model = model::compile(model_path, &variant_at(0.0))?;
    let substeps = over.substeps.unwrap_or(file.substeps());
    let n = substeps.resolve(loop_spec.ts, model.opt().timestep).map_err(|e| {
        // A command's override is not a key of the file.
        if over.substeps.is_some() {
            HarnessError::Setting(e)
        } else {
            e.in_file(path)
        }
    })?;
    let mut gantry = Gantry::configure(model, model_path, loop_spec.ts, n, &file.plant)
        .map_err(|e| plant_key(e, &file.plant, path))?;
    // A payload picked up or put down: the plant at each change, swapped in mid-run.
    for at in file.payload_changes() {
        let m = model::compile(model_path, &variant_at(at))?;
        let changed = Gantry::configure(m, model_path, loop_spec.ts, n, &file.plant)
            .map_err(|e| plant_key(e, &file.plant, path))?;
        gantry.push_change(at, changed)?;
    }
    if let Some(tc) = file.physics.friction_timeconst {
        let h = gantry.timestep();
        if !(tc.is_finite() && tc >= 2.0 * h * (1.0 - 1e-9)) {
            return Err(SettingError::new(
                "physics.friction_timeconst",
                tc,
                format!(
                    "must be at least twice the physics step ({} s), below which MuJoCo stiffens no further",
                    sig(2.0 * h)
                ),
            )
            .in_file(path));
        }
        gantry.stiffen_friction(tc);
    }
    if loop_spec.effects.friction.is_some() {
        // The friction shape replaces MuJoCo's frictionloss (its truth already read).
        gantry.take_friction();
    }
    Ok(gantry)
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> Result<String, HarnessError> {
    let bytes = std::fs::read(path).map_err(|err| HarnessError::Read {
        path: path.to_path_buf(),
        err,
    })?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// A name of the scenario's `[plant]` table that the model lacks, as an error of that key
/// (naming the scenario, the key and the model); the default names' errors stay the model's.
fn plant_key(e: HarnessError, plant: &PlantMap, path: &Path) -> HarnessError {
    let key = |k: &str, e: HarnessError| HarnessError::in_file(path, k, Problem::Nested(Box::new(e)));
    match &e {
        HarnessError::MissingJoint { name, .. } if !plant.is_default() && *name == plant.y.joint => {
            key("plant.y.joint", e)
        }
        HarnessError::MissingActuator { name, .. } if !plant.is_default() && *name == plant.y.actuator => {
            key("plant.y.actuator", e)
        }
        HarnessError::MissingJoint { name, .. } if plant.x.as_ref().is_some_and(|x| x.joint == *name) => {
            key("plant.x.joint", e)
        }
        HarnessError::MissingActuator { name, .. } if plant.x.as_ref().is_some_and(|x| x.actuator == *name) => {
            key("plant.x.actuator", e)
        }
        _ => e,
    }
}

#[cfg(test)]
mod omega_tests {
    use std::path::Path;

    use super::*;
    use crate::setup::scenario::ControllerEntry;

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
}

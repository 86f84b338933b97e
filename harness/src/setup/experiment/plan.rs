//! One plan per controller (step 4 of loading): the registry validates the entry's
//! parameters once, and the plan carries what the checks need of the controller: its
//! estimates' names, their truth, the Ω of the scenario (never the controller's own), the
//! truths outside it and Lemma 2.
use std::path::Path;

use rust_ctrl::Controller;
use rust_ctrl::DeadZone;
use rust_ctrl::registry::{BuildArgs, BuildError, Plan};

use crate::error::{HarnessError, Problem, Rule};
use crate::measure::truth::{Bounds, Lemma2, PAPER_OMEGA, outside, truth_of};
use crate::plant::model::{AxisTruth, Gantry};
use crate::setup::experiment::Context;
use crate::setup::scenario::{ControllerEntry, ScenarioFile, ScenarioRule};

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
    /// Whether it says at each tick if its estimator updated (`update_fraction`).
    pub monitors_updates: bool,
}

impl ControllerPlan {
    /// Whether the controller reports another Ω than the scenario's, or none (a warning).
    pub fn omega_differs(&self) -> bool {
        self.bounds.is_some() && self.bounds != self.reported_bounds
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

/// The set Ω a controller's estimates are checked against (metric
/// `estimates_outside_bounds`, the truths outside Ω, Lemma 2), from the scenario and never
/// from the controller under test, which could report any set, or none, and pass:
/// 1. the entry's `omega = { NAME = [min, max], … }`, estimates it does not name unbounded;
/// 2. else the entry's `params.theta_min` and `params.theta_max` (the paper's notation for
///    C3's Ω, as the scenario sets it), where both have one number per estimate;
/// 3. else, for a controller whose estimates carry C3's six names, the paper's Ω (38)
///    ([`PAPER_OMEGA`]);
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
                    ScenarioRule::NoSuchEstimate {
                        name: name.clone(),
                        known: names.to_vec(),
                    },
                ));
            };
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(HarnessError::rule(path, &k, Rule::NotAnInterval { min: *a, max: *b }));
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

/// Plans the controllers of one scenario file (see the module comment).
pub(super) struct Planner<'a> {
    pub ctx: &'a Context,
    pub file: &'a ScenarioFile,
    pub path: &'a Path,
    pub ts: f64,
}

impl Planner<'_> {
    /// The display name of every Y entry (its own, or its kind's default), each used once.
    pub(super) fn y_names(&self) -> Result<Vec<String>, HarnessError> {
        let (file, path) = (self.file, self.path);
        if file.controllers.is_empty() {
            return Err(HarnessError::rule(
                path,
                "controllers",
                Rule::NoEntries {
                    table: "[[controllers]]",
                },
            ));
        }
        let mut names = Vec::with_capacity(file.controllers.len());
        for (i, c) in file.controllers.iter().enumerate() {
            let default = self.default_name(&format!("controllers[{i}]"), &c.kind)?;
            let name = c.name.clone().unwrap_or_else(|| default.to_string());
            if names.contains(&name) {
                return Err(HarnessError::rule(
                    path,
                    format!("controllers[{i}].name"),
                    Rule::UsedTwice { name },
                ));
            }
            names.push(name);
        }
        Ok(names)
    }

    /// The X axis's entry of a two-axis scenario (its own, or C1), refused where its kind
    /// compensates a dead-zone, which X has not.
    pub(super) fn x_entry(&self) -> Result<Option<ControllerEntry>, HarnessError> {
        let Some(x) = &self.file.x_axis else { return Ok(None) };
        let c = x.controller.clone().unwrap_or(ControllerEntry {
            kind: "c1".into(),
            name: None,
            params: None,
            omega: None,
            settings: toml::Table::new(),
        });
        if self
            .ctx
            .registry
            .facts(&c.kind)
            .is_some_and(|f| f.compensates_dead_zone)
        {
            return Err(HarnessError::rule(
                self.path,
                "x_axis.controller.kind",
                ScenarioRule::DeadZoneKindOnX { kind: c.kind },
            ));
        }
        Ok(Some(c))
    }

    fn default_name(&self, key: &str, kind: &str) -> Result<&str, HarnessError> {
        self.ctx.registry.default_name(kind).ok_or_else(|| {
            build_error(
                self.path,
                key,
                BuildError::UnknownKind {
                    kind: kind.into(),
                    known: self.ctx.registry.kinds().map(String::from).collect(),
                },
            )
        })
    }

    /// The plan of X's entry `c` on `gantry`'s X axis: the kind's X-axis
    /// defaults (C1 starts from X's own θ(0) and Ω) under the entry's `params`.
    pub(super) fn x_plan(&self, c: &ControllerEntry, gantry: &Gantry) -> Result<ControllerPlan, HarnessError> {
        let key = "x_axis.controller";
        let default = self.default_name(key, &c.kind)?;
        let name = c.name.clone().unwrap_or_else(|| format!("X-{default}"));
        let params = match self.ctx.registry.facts(&c.kind).and_then(|f| f.x_axis_params.clone()) {
            Some(mut t) => {
                if let Some(p) = &c.params {
                    rust_ctrl::registry::merge(&mut t, p);
                }
                Some(t)
            }
            None => c.params.clone(),
        };
        let (_, truth_x) = gantry.x_or("x_axis").map_err(|e| e.in_file(self.path))?;
        self.plan(key, name, c, params.as_ref(), (&truth_x, None))
    }

    /// The plan of `entry` (at `key`, named `name`, with `params`) for an axis of truth
    /// `axis.0` behind the dead-zone `axis.1` (none: the X axis).
    pub(super) fn plan(
        &self,
        key: &str,
        name: String,
        entry: &ControllerEntry,
        params: Option<&toml::Table>,
        axis: (&AxisTruth, Option<&DeadZone>),
    ) -> Result<ControllerPlan, HarnessError> {
        let path = self.path;
        let args = BuildArgs {
            name: &name,
            ts: self.ts,
            plant_dead_zone: self.file.dead_zone,
            params,
            settings: Some(&entry.settings),
            base_dir: Some(path.parent().unwrap_or(Path::new("."))),
        };
        let plan = self
            .ctx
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
        Ok(ControllerPlan {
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
            monitors_updates: probe.monitors_updates(),
        })
    }
}

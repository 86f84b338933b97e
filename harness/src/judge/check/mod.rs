//! Validation specs: scenarios and the bars their runs must meet, with pass/fail exit codes.
//!
//! ```toml
//! name = "paper"
//! [[scenarios]]
//! file = "../scenarios/exp1.toml"     # relative to the spec
//! substeps = [1, 4]                   # run under each (default: the scenario's own)
//! [[bars]]
//! name = "C2 at least 1.8× C3"
//! scenario = "exp1"
//! controller = "C2"
//! metric = "rms_ratio"                # controller's ‖e‖₂ / over's ‖e‖₂
//! over = "C3"
//! min = 1.8
//! ```
//!
//! A bar's `metric` is any [`Metric`] (a ratio needs `over`); it has `min`, `max` or both,
//! inclusive. A figure a run does not have (a cross-axis figure of a Y-only run, an estimate
//! error of a controller without estimates) fails its bar. `check` exits 0 when every bar
//! passes, 1 when one fails, 2 on an error.
//!
//! A spec may also list `[[ordering]]` entries, bars of the same form that state who beats
//! whom without the margins of `[[bars]]`: the ablation checks the paper's ordering with
//! them under each hardware effect (`check` leaves them to it).
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::{HarnessError, Rule};
use crate::judge::baseline::Percent;
use crate::measure::metrics::Metric;
use crate::plant::model::Substeps;
use crate::render::output::read_text;
use crate::run::runner::{RunOutcome, find};
use crate::setup::experiment::{Context, Experiment, Overrides};
use crate::setup::scenario::from_toml;

/// A rule of a spec file beyond the shapes of [`Rule`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecRule {
    /// A scenario's `substeps` lists 0.
    #[error("0 is not a substep count")]
    ZeroSubsteps,
    /// A tolerance names a ratio, which no single run has.
    #[error("a ratio is not a figure of one run")]
    RatioOfOneRun,
    /// `[baseline.scenarios.NAME]` names no scenario of the spec.
    #[error("'{name}' is no scenario of this spec (it has: {})", known.join(", "))]
    NotOfThisSpec {
        /// The name given.
        name: String,
        /// The spec's scenarios.
        known: Vec<String>,
    },
    /// A bar's `scenario` is none of the spec's.
    #[error("no scenario named '{name}' in this spec")]
    NoSuchScenario {
        /// The name given.
        name: String,
    },
    /// A bar's `controller` or `over` is none of its scenario's.
    #[error("scenario '{scenario}' has no controller '{name}' (it has {known:?})")]
    NoSuchController {
        /// The bar's scenario.
        scenario: String,
        /// The name given.
        name: String,
        /// The scenario's controllers.
        known: Vec<String>,
    },
    /// A ratio bar without `over`.
    #[error("a ratio needs `over`")]
    RatioNeedsOver,
    /// `over` on a bar that is not a ratio.
    #[error("`over` goes only with a ratio metric")]
    OverWithoutRatio,
    /// A bar with neither limit.
    #[error("a bar needs `min`, `max` or both")]
    NoLimits,
    /// `estimates` on a bar of another metric.
    #[error("`estimates` goes only with estimate_error_max_pct, not {metric}")]
    EstimatesWithout {
        /// The bar's metric.
        metric: Metric,
    },
    /// `estimates` names an estimate the controller lacks.
    #[error("{controller} has no estimate named {name:?} (it has {known:?})")]
    NoSuchEstimate {
        /// The bar's controller.
        controller: String,
        /// The name given.
        name: String,
        /// The controller's estimates.
        known: Vec<String>,
    },
}

/// One bar: a figure of one run (or a ratio of two) and the limits it must meet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bar {
    /// The bar's name, as reports print it.
    pub name: String,
    /// The scenario (its `name`) whose runs it measures.
    pub scenario: String,
    /// The controller (its display name) whose figure it is.
    pub controller: String,
    /// The figure.
    pub metric: Metric,
    /// For a ratio: the controller it is taken over.
    #[serde(default)]
    pub over: Option<String>,
    /// The least the figure may be (inclusive).
    #[serde(default)]
    pub min: Option<f64>,
    /// The most the figure may be (inclusive).
    #[serde(default)]
    pub max: Option<f64>,
    /// With `estimate_error_max_pct`: only these estimates count (by name; default all),
    /// for a bar on one mechanism's estimate, such as A on a low-speed run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub estimates: Vec<String>,
}

impl Bar {
    /// Whether `measured` meets the bar (a NaN never does).
    pub fn passes(&self, measured: f64) -> bool {
        measured.is_finite() && self.min.is_none_or(|m| measured >= m) && self.max.is_none_or(|m| measured <= m)
    }

    /// `0.8 ≤ x ≤ 1.2`, `≥ 1.8`, `≤ 3`.
    pub fn text(&self) -> String {
        bar_text(self.min, self.max)
    }

    /// The bar's figure on `outs` (runs of its scenario); NaN when a run or figure is missing.
    pub fn measure(&self, outs: &[RunOutcome]) -> f64 {
        let Some(o) = find(outs, &self.scenario, &self.controller) else {
            return f64::NAN;
        };
        let v = if self.metric.is_ratio() {
            self.over
                .as_deref()
                .and_then(|d| find(outs, &self.scenario, d))
                .and_then(|d| self.metric.ratio(&o.view(), &d.view()))
        } else if !self.estimates.is_empty() {
            // The worst error among the named estimates (`check_bar` made sure they exist).
            let p = o.plan();
            let est = o.final_estimates();
            let keep: Vec<Option<f64>> = p
                .theta_names
                .iter()
                .zip(&p.truth)
                .map(|(n, t)| if self.estimates.contains(n) { *t } else { None })
                .collect();
            crate::measure::metrics::worst_estimate_error(&est, &keep)
        } else {
            o.metric(self.metric)
        };
        v.unwrap_or(f64::NAN)
    }
}

fn bar_text(min: Option<f64>, max: Option<f64>) -> String {
    match (min, max) {
        (Some(a), Some(b)) => format!("{a} ≤ x ≤ {b}"),
        (Some(a), None) => format!("≥ {a}"),
        (None, Some(b)) => format!("≤ {b}"),
        (None, None) => "-".into(),
    }
}

/// One `[[scenarios]]` entry of a spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecScenario {
    /// The scenario file, relative to the spec.
    pub file: String,
    /// Run under each of these substep counts (empty: the scenario's own).
    #[serde(default)]
    pub substeps: Vec<usize>,
}

/// A spec file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// Its short name.
    pub name: String,
    /// Its title (report pages; default the name).
    #[serde(default)]
    pub title: String,
    /// The scenarios its bars measure.
    pub scenarios: Vec<SpecScenario>,
    /// The bars every run must meet (`check`'s verdict).
    pub bars: Vec<Bar>,
    /// The paper's ordering for the ablation (see the module comment).
    #[serde(default)]
    pub ordering: Vec<Bar>,
    /// How `check --baseline` compares with a previous result folder.
    #[serde(default)]
    pub baseline: BaselineSpec,
}

/// A spec's `[baseline]` table: per-metric tolerances over the command line's default,
/// `tolerance = { max_um = "10%", estimate_error_max_pct = "20%" }`, and per scenario over
/// those, `scenarios.NAME = { max_um = "100%" }`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineSpec {
    /// Per metric: the tolerance over the command line's.
    #[serde(default)]
    pub tolerance: std::collections::BTreeMap<String, Percent>,
    /// Per scenario, per metric: over the spec's.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub scenarios: std::collections::BTreeMap<String, std::collections::BTreeMap<String, Percent>>,
}

impl SpecFile {
    /// Reads and parses a spec file (its bars are checked against its scenarios by
    /// [`Spec::load`]).
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        from_toml(&read_text(path)?, path)
    }
}

/// One experiment of a spec, under one substep count (`None`: the scenario's own).
#[derive(Debug)]
pub struct SpecRun {
    /// The experiment.
    pub experiment: Arc<Experiment>,
    /// The substep count it runs under (`None`: the scenario's own).
    pub substeps: Option<usize>,
}

/// A spec loaded and checked, with its experiments.
#[derive(Debug)]
pub struct Spec {
    /// The spec file as written.
    pub file: SpecFile,
    /// Where it was read.
    pub path: PathBuf,
    /// The spec file's text, as read (for the report page).
    pub text: String,
    /// Per `[[scenarios]]` entry, its experiment under each substep count, in file order.
    pub runs: Vec<SpecRun>,
    /// The `[baseline]` table's per-metric tolerances.
    pub tolerances: std::collections::BTreeMap<Metric, Percent>,
    /// Its per-scenario tolerances (`[baseline.scenarios.NAME]`).
    pub scenario_tolerances: std::collections::BTreeMap<String, std::collections::BTreeMap<Metric, Percent>>,
}

impl Spec {
    /// Every run of `runs` against the baseline `base`, each metric at the spec's tolerance
    /// for it (its `[baseline]` tables), else at `default`: what `check --baseline` and the
    /// Python `check(baseline=)` compare.
    pub fn against_baseline(
        &self,
        base: &crate::judge::baseline::Results,
        runs: &[RunOutcome],
        default: Percent,
    ) -> Vec<crate::judge::baseline::Change> {
        use crate::judge::baseline::{Recorded, Tolerances, compare};
        let tol = Tolerances {
            default,
            per_metric: self.tolerances.clone(),
            per_scenario: self.scenario_tolerances.clone(),
        };
        let now: Vec<Recorded> = runs.iter().map(Recorded::of).collect();
        compare(base, &now, &tol)
    }

    /// Reads the spec at `path` and loads and checks its scenarios (with `ctx`) and bars.
    pub fn load(path: &Path, ctx: &Context) -> Result<Self, HarnessError> {
        Self::load_with(path, ctx, &Overrides::default(), &read_text)
    }

    /// As [`Spec::load`], under a command's overrides (`over.substeps` in place of the spec's
    /// and the scenarios' substeps, `over.model` in place of each scenario's), with `read`
    /// giving each file's text: `init` loads the spec and scenario it is about to write this
    /// way, exactly as `check` will load them.
    pub fn load_with(
        path: &Path,
        ctx: &Context,
        over: &Overrides,
        read: &dyn Fn(&Path) -> Result<String, HarnessError>,
    ) -> Result<Self, HarnessError> {
        let text = read(path)?;
        let file: SpecFile = from_toml(&text, path)?;
        let rule = |key: &str, r: SpecRule| HarnessError::rule(path, key, r);
        if file.scenarios.is_empty() {
            return Err(HarnessError::rule(
                path,
                "scenarios",
                Rule::NoEntries { table: "[[scenarios]]" },
            ));
        }
        if file.bars.is_empty() {
            return Err(HarnessError::rule(path, "bars", Rule::NoEntries { table: "[[bars]]" }));
        }
        let mut runs = vec![];
        for (i, s) in file.scenarios.iter().enumerate() {
            let sp = path.parent().unwrap_or(Path::new(".")).join(&s.file);
            if s.substeps.contains(&0) {
                return Err(rule(&format!("scenarios[{i}].substeps"), SpecRule::ZeroSubsteps));
            }
            let variants: Vec<Option<usize>> = match over.substeps {
                // The command's physics step replaces the spec's list.
                Some(Substeps::Count(n)) => vec![Some(n)],
                Some(_) => vec![None],
                None if s.substeps.is_empty() => vec![None],
                None => s.substeps.iter().copied().map(Some).collect(),
            };
            let scenario_text = read(&sp)?;
            let several = variants.len() > 1;
            for n in variants {
                let over = Overrides {
                    substeps: over.substeps.or(n.map(Substeps::Count)),
                    model: over.model.clone(),
                    edits: over.edits.clone(),
                };
                let mut e = Experiment::parse(scenario_text.clone(), &sp, ctx, &over)?;
                if let (true, Some(n)) = (several, n) {
                    e.log_stem = format!("{}_substeps{n}", e.name);
                }
                runs.push(SpecRun {
                    experiment: Arc::new(e),
                    substeps: n,
                });
            }
        }
        for (list, bars) in [("bars", &file.bars), ("ordering", &file.ordering)] {
            for (i, b) in bars.iter().enumerate() {
                check_bar(path, &format!("{list}[{i}]"), b, &runs)?;
            }
        }
        let metric_tolerances = |key: &str, table: &std::collections::BTreeMap<String, Percent>| {
            let mut out = std::collections::BTreeMap::new();
            for (k, v) in table {
                let m: Metric = k
                    .parse()
                    .map_err(|e| HarnessError::rule(path, format!("{key}.{k}"), e))?;
                if m.is_ratio() {
                    return Err(rule(&format!("{key}.{k}"), SpecRule::RatioOfOneRun));
                }
                out.insert(m, *v);
            }
            Ok(out)
        };
        let tolerances = metric_tolerances("baseline.tolerance", &file.baseline.tolerance)?;
        let mut scenario_tolerances = std::collections::BTreeMap::new();
        for (name, table) in &file.baseline.scenarios {
            let key = format!("baseline.scenarios.{name}");
            if !runs.iter().any(|r| &r.experiment.name == name) {
                let mut known: Vec<&str> = runs.iter().map(|r| r.experiment.name.as_str()).collect();
                known.dedup();
                return Err(rule(
                    &key,
                    SpecRule::NotOfThisSpec {
                        name: name.clone(),
                        known: known.into_iter().map(String::from).collect(),
                    },
                ));
            }
            scenario_tolerances.insert(name.clone(), metric_tolerances(&key, table)?);
        }
        Ok(Self {
            file,
            path: path.to_path_buf(),
            text,
            runs,
            tolerances,
            scenario_tolerances,
        })
    }

    /// The experiments of the scenario named `name` (one per substep count).
    pub fn experiments(&self, name: &str) -> impl Iterator<Item = &SpecRun> {
        self.runs.iter().filter(move |r| r.experiment.name == name)
    }
}

/// A bar's scenario and controllers exist, its metric fits `over`, its limits are numbers.
fn check_bar(path: &Path, key: &str, b: &Bar, runs: &[SpecRun]) -> Result<(), HarnessError> {
    let key = |k: &str| format!("{key}.{k}");
    let rule = |k: &str, r: SpecRule| HarnessError::rule(path, key(k), r);
    let Some(run) = runs.iter().find(|r| r.experiment.name == b.scenario) else {
        return Err(rule(
            "scenario",
            SpecRule::NoSuchScenario {
                name: b.scenario.clone(),
            },
        ));
    };
    let names: Vec<&str> = run.experiment.controllers.iter().map(|c| c.name.as_str()).collect();
    for (k, c) in [("controller", Some(&b.controller)), ("over", b.over.as_ref())] {
        if let Some(c) = c
            && !names.contains(&c.as_str())
        {
            return Err(rule(
                k,
                SpecRule::NoSuchController {
                    scenario: b.scenario.clone(),
                    name: c.clone(),
                    known: names.iter().map(|n| n.to_string()).collect(),
                },
            ));
        }
    }
    if b.metric.is_ratio() != b.over.is_some() {
        let r = if b.metric.is_ratio() {
            SpecRule::RatioNeedsOver
        } else {
            SpecRule::OverWithoutRatio
        };
        return Err(rule("over", r));
    }
    if b.min.is_none() && b.max.is_none() {
        return Err(rule("min", SpecRule::NoLimits));
    }
    if !b.estimates.is_empty() {
        if b.metric != Metric::EstimateErrorMaxPct {
            return Err(rule("estimates", SpecRule::EstimatesWithout { metric: b.metric }));
        }
        let plan = run.experiment.controller(&b.controller);
        let have: Vec<&str> = plan
            .map(|p| p.theta_names.iter().map(String::as_str).collect())
            .unwrap_or_default();
        for (i, n) in b.estimates.iter().enumerate() {
            if !have.contains(&n.as_str()) {
                return Err(rule(
                    &format!("estimates[{i}]"),
                    SpecRule::NoSuchEstimate {
                        controller: b.controller.clone(),
                        name: n.clone(),
                        known: have.iter().map(|h| h.to_string()).collect(),
                    },
                ));
            }
        }
    }
    for (k, v) in [("min", b.min), ("max", b.max)] {
        if let Some(v) = v
            && !v.is_finite()
        {
            return Err(HarnessError::rule(path, key(k), Rule::NotFinite { value: v }));
        }
    }
    Ok(())
}

mod verdict;

pub use verdict::{BarResult, Checked, evaluate, junit_xml, summary_text};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::runner::RunOptions;
    use rust_ctrl::Registry;

    #[test]
    fn headroom_is_the_distance_inside_the_nearer_bound() {
        let r = |measured, min, max| BarResult {
            name: "b".into(),
            scenario: "s".into(),
            controller: "C3".into(),
            substeps: None,
            measured,
            min,
            max,
            pass: true,
        };
        assert_eq!(r(2.0, None, Some(3.0)).headroom(), (1.0, Some(1.0 / 3.0)));
        assert_eq!(r(4.0, None, Some(3.0)).headroom(), (-1.0, Some(-1.0 / 3.0)));
        assert_eq!(r(9.0, Some(6.0), None).headroom(), (3.0, Some(0.5)));
        // Both bounds: the nearer one counts.
        let (d, rel) = r(1.1, Some(0.8), Some(1.2)).headroom();
        assert!((d - 0.1).abs() < 1e-12 && (rel.unwrap() - 0.1 / 1.2).abs() < 1e-12);
        // A bound of 0 has no relative headroom; a missing figure has none at all.
        assert_eq!(r(0.0, None, Some(0.0)).headroom(), (0.0, None));
        assert!(r(f64::NAN, None, Some(1.0)).headroom().0.is_nan());
    }

    fn bar(metric: Metric, min: Option<f64>, max: Option<f64>) -> Bar {
        Bar {
            name: "b".into(),
            scenario: "s".into(),
            controller: "C3".into(),
            metric,
            over: None,
            min,
            max,
            estimates: vec![],
        }
    }

    #[test]
    fn limits_are_inclusive_and_a_missing_figure_fails() {
        let b = bar(Metric::RmsUm, Some(1.0), Some(2.0));
        assert!(b.passes(1.0) && b.passes(2.0) && b.passes(1.5));
        assert!(!b.passes(0.999) && !b.passes(2.001) && !b.passes(f64::NAN) && !b.passes(f64::INFINITY));
        assert_eq!(b.text(), "1 ≤ x ≤ 2");
        assert_eq!(bar(Metric::RmsUm, Some(1.8), None).text(), "≥ 1.8");
        assert_eq!(bar(Metric::RmsUm, None, Some(3.0)).text(), "≤ 3");
        // No run of the bar's scenario: NaN.
        assert!(b.measure(&[]).is_nan());
    }

    fn repo(rel: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
    }

    fn spec(dir: &Path, bars: &str) -> Result<Spec, HarnessError> {
        let scenario = dir.join("s.toml");
        std::fs::write(
            &scenario,
            "name = \"s\"\nduration = 0.4\nmetric_period = 0.2\n[[controllers]]\nkind = \"c3\"\n[[controllers]]\nkind = \"pd\"\n",
        )
        .unwrap();
        let path = dir.join("spec.toml");
        std::fs::write(&path, format!("name = \"t\"\n[[scenarios]]\nfile = \"s.toml\"\n{bars}")).unwrap();
        Spec::load(&path, &Context::new(Registry::builtin(), repo("models/gantry.xml")))
    }

    #[test]
    fn bars_are_checked_against_the_specs_scenarios() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().to_path_buf();
        let head = "[[bars]]\nname = \"x\"\nscenario = \"s\"\n";
        let err = |bars: &str| spec(&dir, bars).unwrap_err().to_string();
        let e = err(&format!("{head}controller = \"C9\"\nmetric = \"rms_um\"\nmax = 1.0\n"));
        assert!(e.contains("bars[0].controller") && e.contains("C9"), "{e}");
        let e = err(&format!(
            "{head}controller = \"C3\"\nmetric = \"rms_ratio\"\nmax = 1.0\n"
        ));
        assert!(e.contains("bars[0].over") && e.contains("a ratio needs"), "{e}");
        let e = err(&format!("{head}controller = \"C3\"\nmetric = \"rms_um\"\n"));
        assert!(e.contains("bars[0].min"), "{e}");
        let e = err(&format!("{head}controller = \"C3\"\nmetric = \"rms_um\"\nmax = nan\n"));
        assert!(e.contains("bars[0].max") && e.contains("finite"), "{e}");
        let e = err("[[bars]]\nname = \"x\"\nscenario = \"t\"\ncontroller = \"C3\"\nmetric = \"rms_um\"\nmax = 1.0\n");
        assert!(e.contains("bars[0].scenario"), "{e}");
        let e = err(&format!(
            "{head}controller = \"C3\"\nmetric = \"rms_um\"\nmax = 1.0\n[[ordering]]\nname = \"o\"\nscenario = \"s\"\ncontroller = \"C9\"\nmetric = \"rms_um\"\nmax = 1.0\n"
        ));
        assert!(e.contains("ordering[0].controller"), "{e}");
    }

    #[test]
    fn evaluate_measures_figures_ratios_and_fails_a_figure_the_run_lacks() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().to_path_buf();
        let bars = "[[bars]]\nname = \"ratio\"\nscenario = \"s\"\ncontroller = \"PD\"\nmetric = \"rms_ratio\"\nover = \"C3\"\nmin = 0.0\n\
                    [[bars]]\nname = \"tool\"\nscenario = \"s\"\ncontroller = \"C3\"\nmetric = \"tool_x_rms_um\"\nmax = 1.0\n\
                    [[bars]]\nname = \"estimates\"\nscenario = \"s\"\ncontroller = \"PD\"\nmetric = \"estimate_error_pct\"\nmax = 3.0\n";
        let s = spec(&dir, bars).unwrap();
        let checked = evaluate(&s, &RunOptions::default()).unwrap();
        assert_eq!(checked.runs.len(), 2);
        let r = checked.bars;
        assert_eq!(r.len(), 3);
        assert!(r[0].pass && r[0].measured > 0.0, "{r:?}");
        // A Y-only run has no tool point, and the PD no estimates: those bars fail, named.
        assert!(!r[1].pass && r[1].measured.is_nan(), "{r:?}");
        assert!(!r[2].pass && r[2].measured.is_nan(), "{r:?}");
        let text = summary_text(&s, &r);
        assert!(
            text.contains("2 of 3 bars FAIL") && text.contains("tool: measured NaN"),
            "{text}"
        );
        let xml = junit_xml(&s, &r, &[]);
        assert_eq!(xml.matches("<failure").count(), 2);
    }
}

//! What changed between two versions of a controller: a run's figures against a baseline's.
//!
//! Any result folder is a baseline: `compare`, `run` and `check` write a summary.json whose
//! runs carry every figure by its metric's name (`metrics`). A run is matched by its
//! scenario, controller and physics substeps; [`compare`] then takes each per-run metric
//! (the paper's ‖e‖₂ and ‖e‖∞, the estimate error, the cross-axis figures, …; every one of
//! them an error, so lower is better) and calls it worse when
//!
//! ```text
//! after > before + tolerance·|before| + 1e-9        (tolerance 5 % unless the spec says otherwise)
//! ```
//!
//! The absolute 1e-9 (µm, %) keeps a figure that is exactly 0 on one machine (θ̂ outside Ω
//! under the projection, the induced error of a rigid model) from failing on the last bits
//! of another machine's floating point. A run the baseline lacks is reported as new, never
//! as a failure; a figure the baseline had and the run lacks fails.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{HarnessError, Rule};

use crate::measure::metrics::Metric;
use crate::render::output::{read_text, to_json};
use crate::run::runner::RunOutcome;

/// A rule of a summary.json read as a baseline.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BaselineRule {
    /// No `runs` list.
    #[error("a summary.json lists its runs under `runs`")]
    NoRuns,
}

/// A fraction written as a percentage in files and flags: `"5%"`, `"0.5 %"`, or the number `5`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Percent(pub f64);

impl std::str::FromStr for Percent {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        let n = t.strip_suffix('%').unwrap_or(t).trim();
        match n.parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(Percent(v / 100.0)),
            _ => Err(format!("'{s}' is not a percentage >= 0 (for example 5%)")),
        }
    }
}

impl<'de> Deserialize<'de> for Percent {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Text(String),
        }
        let raw = Raw::deserialize(d)?;
        let text = match raw {
            Raw::Number(v) => v.to_string(),
            Raw::Text(s) => s,
        };
        text.parse().map_err(serde::de::Error::custom)
    }
}

impl std::fmt::Display for Percent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}%", self.0 * 100.0)
    }
}

/// How much worse a metric may get: a default, overrides per metric (a spec's
/// `[baseline] tolerance = { max_um = "10%" }`) and, over those, per scenario (`[baseline.
/// scenarios.NAME] max_um = "100%"`: a scenario whose figure is known to spread more).
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances {
    /// The tolerance of every metric not named below (the command line's `--tolerance`).
    pub default: Percent,
    /// Per metric, over the default.
    pub per_metric: BTreeMap<Metric, Percent>,
    /// Per scenario and metric, over those.
    pub per_scenario: BTreeMap<String, BTreeMap<Metric, Percent>>,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            default: Percent(0.05),
            per_metric: BTreeMap::new(),
            per_scenario: BTreeMap::new(),
        }
    }
}

impl Tolerances {
    /// The tolerance of metric `m` in scenario `scenario`.
    pub fn of(&self, scenario: &str, m: Metric) -> Percent {
        self.per_scenario
            .get(scenario)
            .and_then(|t| t.get(&m))
            .or_else(|| self.per_metric.get(&m))
            .copied()
            .unwrap_or(self.default)
    }
}

/// Never worse below this absolute change (µm, %): see the module comment.
pub const ABSOLUTE_FLOOR: f64 = 1e-9;

/// One run of a result folder: who ran, under how many substeps, and every figure. The
/// part of a run's record that is read back (by `check --baseline` and `diff`), and one type
/// for it both ways: a summary.json's run records carry it flattened
/// (`present::summary::RunSummary`), a baseline file's runs are it, and [`Results::load`]
/// reads either with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "OnDisk")]
pub struct Recorded {
    /// The scenario's name.
    pub experiment: String,
    /// The controller's display name.
    pub controller: String,
    /// The substep count (`None`: the scenario's own).
    pub substeps: Option<usize>,
    /// Every figure by its metric's name (`None`: the run has none).
    pub metrics: BTreeMap<String, Option<f64>>,
}

/// A run record as files hold it: older summaries have the substeps under `settings` only,
/// and summaries from before `metrics` carry the four paper indexes alone.
#[derive(Deserialize)]
struct OnDisk {
    experiment: String,
    controller: String,
    #[serde(default)]
    substeps: Option<usize>,
    #[serde(default)]
    settings: Option<OnDiskSettings>,
    #[serde(default)]
    metrics: Option<BTreeMap<String, Option<f64>>>,
    #[serde(default)]
    rms_um: Option<f64>,
    #[serde(default)]
    max_um: Option<f64>,
    #[serde(default)]
    rms_measured_um: Option<f64>,
    #[serde(default)]
    max_measured_um: Option<f64>,
}

#[derive(Deserialize)]
struct OnDiskSettings {
    #[serde(default)]
    substeps: Option<usize>,
}

impl From<OnDisk> for Recorded {
    fn from(r: OnDisk) -> Self {
        let four = [
            ("rms_um", r.rms_um),
            ("max_um", r.max_um),
            ("rms_measured_um", r.rms_measured_um),
            ("max_measured_um", r.max_measured_um),
        ];
        Self {
            experiment: r.experiment,
            controller: r.controller,
            substeps: r.substeps.or(r.settings.and_then(|s| s.substeps)),
            metrics: r
                .metrics
                .unwrap_or_else(|| four.iter().map(|(k, v)| (k.to_string(), *v)).collect()),
        }
    }
}

/// A baseline file (schema `gantry-suite/baseline/1`).
#[derive(Serialize)]
struct BaselineFile<'a> {
    schema: &'static str,
    spec: &'a str,
    suite_version: &'static str,
    runs: &'a [Recorded],
}

/// A result folder's runs (its summary.json).
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// The summary.json read.
    pub path: PathBuf,
    /// Its runs, in its order.
    pub runs: Vec<Recorded>,
}

/// A baseline file of `runs` (what `check --save-baseline` writes, what specs/baselines/
/// holds): schema, the spec's name, the suite's version, and per run its experiment,
/// controller, substeps and metrics, in the order run. [`Results::load`] reads it like a
/// summary.json, whose runs have the same keys; it has no paths, so it reads the same on any
/// machine. `file` is where it goes, for the error should it not serialise.
pub fn baseline_json(file: &Path, spec: &str, runs: &[Recorded]) -> Result<String, HarnessError> {
    let f = BaselineFile {
        schema: "gantry-suite/baseline/1",
        spec,
        suite_version: crate::SUITE_VERSION,
        runs,
    };
    // Through a JSON value, whose keys are sorted: the files' layout as committed.
    let v = serde_json::to_value(&f).map_err(|e| HarnessError::Write {
        path: file.to_path_buf(),
        err: std::io::Error::other(e),
    })?;
    Ok(format!("{}\n", to_json(file, &v)?))
}

impl Results {
    /// The runs of `dir/summary.json` (or of the summary.json file given).
    pub fn load(dir: &Path) -> Result<Self, HarnessError> {
        let path = if dir.is_dir() {
            dir.join("summary.json")
        } else {
            dir.to_path_buf()
        };
        let text = read_text(&path)?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            HarnessError::rule(
                &path,
                "(json)",
                Rule::NotJson {
                    what: "a summary.json",
                    message: e.to_string(),
                },
            )
        })?;
        let runs = v
            .get("runs")
            .filter(|r| r.is_array())
            .ok_or_else(|| HarnessError::rule(&path, "runs", BaselineRule::NoRuns))?;
        let out: Vec<Recorded> = serde_path_to_error::deserialize(runs).map_err(|e| {
            let at = e.path().to_string();
            let at = at.trim_start_matches('.');
            let key = if at.starts_with('[') || at.is_empty() {
                format!("runs{at}")
            } else {
                format!("runs.{at}")
            };
            let message = e.inner().to_string();
            if let Some(field) = message
                .strip_prefix("missing field `")
                .and_then(|m| m.split('`').next())
            {
                HarnessError::rule(&path, format!("{key}.{field}"), Rule::Missing)
            } else {
                HarnessError::rule(
                    &path,
                    key,
                    Rule::NotJson {
                        what: "a summary.json",
                        message,
                    },
                )
            }
        })?;
        Ok(Self { path, runs: out })
    }

    /// The run of `experiment`, `controller` under `substeps`.
    pub fn find(&self, experiment: &str, controller: &str, substeps: usize) -> Option<&Recorded> {
        self.runs.iter().find(|r| {
            r.experiment == experiment && r.controller == controller && r.substeps.is_none_or(|n| n == substeps)
        })
    }
}

impl Recorded {
    /// A finished run, as its summary records it.
    pub fn of(o: &RunOutcome) -> Self {
        Self {
            experiment: o.scenario().to_string(),
            controller: o.controller().to_string(),
            substeps: Some(o.experiment.gantry.substeps),
            metrics: o.metrics(),
        }
    }
}

/// How one metric of one run compares with the baseline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Change {
    /// The run's scenario.
    pub scenario: String,
    /// Its controller.
    pub controller: String,
    /// Its substep count (`None`: the scenario's own).
    pub substeps: Option<usize>,
    /// The metric's name; empty for a run the baseline lacks.
    pub metric: String,
    /// The baseline's figure.
    pub before: Option<f64>,
    /// This run's figure.
    pub after: Option<f64>,
    /// (after − before)/|before|, where both exist and before ≠ 0.
    pub change: Option<f64>,
    /// The tolerance applied (a fraction).
    pub tolerance: f64,
    /// The verdict.
    pub status: Status,
}

/// The verdict on one figure against the baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Within the tolerance (or better).
    Same,
    /// Better beyond the tolerance.
    Better,
    /// Worse beyond the tolerance: a failure.
    Worse,
    /// The baseline has no such run: reported, not a failure.
    New,
    /// The baseline had the figure and the run has none: a failure.
    Missing,
}

impl Change {
    /// Whether the figure passes the gate (not worse, not missing).
    pub fn pass(&self) -> bool {
        !matches!(self.status, Status::Worse | Status::Missing)
    }

    /// `exp1 C3 rms_um`, with the substep count where it has one.
    pub fn label(&self) -> String {
        let sub = self.substeps.map(|n| format!(" [substeps={n}]")).unwrap_or_default();
        format!("{} {} {}{sub}", self.scenario, self.controller, self.metric)
    }
}

/// Every metric of every run of `now` against `base` (see the module comment).
pub fn compare(base: &Results, now: &[Recorded], tol: &Tolerances) -> Vec<Change> {
    let mut out = vec![];
    for r in now {
        let substeps = r.substeps.unwrap_or(0);
        let Some(b) = base.find(&r.experiment, &r.controller, substeps) else {
            out.push(Change {
                scenario: r.experiment.clone(),
                controller: r.controller.clone(),
                substeps: r.substeps,
                metric: String::new(),
                before: None,
                after: None,
                change: None,
                tolerance: 0.0,
                status: Status::New,
            });
            continue;
        };
        for m in Metric::PER_RUN {
            let (before, after) = (
                b.metrics.get(m.as_str()).copied().flatten(),
                r.metrics.get(m.as_str()).copied().flatten(),
            );
            let t = tol.of(&r.experiment, m).0;
            // A figure where less is worse (learning, Lemma 2's margin) is compared negated.
            let sign = if m.higher_is_better() { -1.0 } else { 1.0 };
            let status = match (before.map(|v| sign * v), after.map(|v| sign * v)) {
                (None, None) => continue,
                (None, Some(_)) => Status::New,
                (Some(_), None) => Status::Missing,
                (Some(a), Some(z)) if z > a + t * a.abs() + ABSOLUTE_FLOOR => Status::Worse,
                (Some(a), Some(z)) if z < a - ABSOLUTE_FLOOR => Status::Better,
                _ => Status::Same,
            };
            out.push(Change {
                scenario: r.experiment.clone(),
                controller: r.controller.clone(),
                substeps: r.substeps,
                metric: m.to_string(),
                before,
                after,
                change: before
                    .zip(after)
                    .filter(|(a, _)| *a != 0.0)
                    .map(|(a, z)| (z - a) / a.abs()),
                tolerance: t,
                status,
            });
        }
    }
    out
}

/// The comparison as a table: metric, before, after, change, pass; every row with `all`,
/// else only the rows that are not the same as before (and a count of those that are).
pub fn table(title: &str, changes: &[Change], all: bool) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "{title}");
    let _ = writeln!(
        s,
        "  {:<56} {:>14} {:>14} {:>9} {:>6}  result",
        "run, metric", "before", "after", "change", "tol."
    );
    let f = |v: Option<f64>| v.map(|v| format!("{v:>14.6}")).unwrap_or(format!("{:>14}", "-"));
    for c in changes.iter().filter(|c| all || c.status != Status::Same) {
        if c.status == Status::New && c.metric.is_empty() {
            let _ = writeln!(
                s,
                "  {:<56} {:>14} {:>14} {:>9} {:>6}  new run (not in the baseline)",
                c.label(),
                "",
                "",
                "",
                ""
            );
            continue;
        }
        let change = c
            .change
            .map(|v| format!("{:>+8.2}%", 100.0 * v))
            .unwrap_or(format!("{:>9}", "-"));
        let result = match c.status {
            Status::Same => "PASS",
            Status::Better => "PASS (better)",
            Status::Worse => "FAIL (worse)",
            Status::New => "PASS (new figure)",
            Status::Missing => "FAIL (figure gone)",
        };
        let _ = writeln!(
            s,
            "  {:<56} {} {} {change} {:>5.1}%  {result}",
            c.label(),
            f(c.before),
            f(c.after),
            100.0 * c.tolerance
        );
    }
    let same = changes.iter().filter(|c| c.status == Status::Same).count();
    if !all && same > 0 {
        let _ = writeln!(s, "  ({same} more within the tolerance, unchanged or nearly)");
    }
    let worse = changes.iter().filter(|c| !c.pass()).count();
    let new = changes
        .iter()
        .filter(|c| c.status == Status::New && c.metric.is_empty())
        .count();
    let compared = changes.iter().filter(|c| !c.metric.is_empty()).count();
    if worse == 0 {
        let _ = writeln!(s, "no metric worse than before ({compared} compared, {new} new run(s))");
    } else {
        let _ = writeln!(s, "{worse} of {compared} metrics worse than before:");
        for c in changes.iter().filter(|c| !c.pass()) {
            let _ = writeln!(
                s,
                "  {}: {} → {}",
                c.label(),
                c.before.map_or("-".into(), |v| format!("{v:.6}")),
                c.after.map_or("-".into(), |v| format!("{v:.6}"))
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(rms: f64, outside: f64) -> Recorded {
        Recorded {
            experiment: "exp1".into(),
            controller: "C3".into(),
            substeps: Some(1),
            metrics: [
                ("rms_um", Some(rms)),
                ("estimates_outside_bounds", Some(outside)),
                ("tool_x_rms_um", None),
            ]
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
        }
    }

    fn base(r: Recorded) -> Results {
        Results {
            path: "base".into(),
            runs: vec![r],
        }
    }

    #[test]
    fn worse_beyond_the_tolerance_fails_and_new_runs_do_not() {
        let tol = Tolerances::default();
        let b = base(run(1.0, 0.0));
        let at = |rms: f64| compare(&b, &[run(rms, 0.0)], &tol)[0].status;
        assert_eq!(at(1.0), Status::Same);
        assert_eq!(at(1.05), Status::Same);
        assert_eq!(at(1.0501), Status::Worse);
        assert_eq!(at(0.5), Status::Better);
        // Exactly 0 stays 0 up to the absolute floor.
        let c = compare(&b, &[run(1.0, 1e-12)], &tol);
        assert_eq!(c[1].status, Status::Same);
        let c = compare(&b, &[run(1.0, 1e-6)], &tol);
        assert_eq!(c[1].status, Status::Worse);
        // A run the baseline lacks is new, and passes.
        let mut other = run(9.0, 0.0);
        other.controller = "Mine".into();
        let c = compare(&b, &[other], &tol);
        assert_eq!((c.len(), c[0].status, c[0].pass()), (1, Status::New, true));
        // A per-metric tolerance.
        let mut tol = Tolerances::default();
        tol.per_metric.insert(Metric::RmsUm, Percent(0.5));
        assert_eq!(compare(&b, &[run(1.4, 0.0)], &tol)[0].status, Status::Same);
    }

    #[test]
    fn percentages_read_with_or_without_the_sign() {
        assert_eq!("5%".parse::<Percent>(), Ok(Percent(0.05)));
        assert_eq!(" 0.5 % ".parse::<Percent>(), Ok(Percent(0.005)));
        assert_eq!("10".parse::<Percent>(), Ok(Percent(0.1)));
        assert!("-1%".parse::<Percent>().is_err() && "x".parse::<Percent>().is_err());
        let p: BTreeMap<String, Percent> = toml::from_str("a = \"2%\"\nb = 3\n").unwrap();
        assert_eq!((p["a"], p["b"]), (Percent(0.02), Percent(0.03)));
    }
}

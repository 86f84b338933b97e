//! Validation specs: scenarios and the bars they must meet, with pass/fail exit codes.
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
//! Metrics: `rms_um`, `max_um` (MuJoCo's true position), `rms_measured_um`,
//! `max_measured_um`, `rms_ratio`, `max_ratio` (against `over`), `estimate_error_pct` (the
//! largest |θ̂ − θ|/|θ| over the final estimates that have a truth, in %),
//! `estimates_outside_bounds` (the largest distance of θ̂ outside the controller's Ω at any
//! tick: property P1 of the projection, 0 when it holds). A bar has `min`, `max` or both.
//! `check` exits 0 when every bar passes, 1 when one fails, 2 on an error.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::HarnessError;
use crate::model::Substeps;
use crate::runner::{self, Factory, RunOutcome};
use crate::scenario::Scenario;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    RmsUm,
    MaxUm,
    RmsMeasuredUm,
    MaxMeasuredUm,
    RmsRatio,
    MaxRatio,
    EstimateErrorPct,
    EstimatesOutsideBounds,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bar {
    pub name: String,
    pub scenario: String,
    pub controller: String,
    pub metric: Metric,
    #[serde(default)]
    pub over: Option<String>,
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecScenario {
    pub file: String,
    #[serde(default)]
    pub substeps: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    pub name: String,
    #[serde(default)]
    pub title: String,
    pub scenarios: Vec<SpecScenario>,
    pub bars: Vec<Bar>,
}

/// A loaded spec with its scenarios.
#[derive(Clone, Debug)]
pub struct Spec {
    pub file: SpecFile,
    pub path: PathBuf,
    pub scenarios: Vec<(Scenario, Vec<usize>)>,
}

fn spec_err(path: &Path, key: &str, msg: impl std::fmt::Display) -> HarnessError {
    HarnessError::Scenario {
        path: path.to_path_buf(),
        key: key.into(),
        msg: msg.to_string(),
    }
}

impl Spec {
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|err| HarnessError::Io {
            path: path.to_path_buf(),
            err,
        })?;
        let file: SpecFile = crate::scenario::from_toml(&text, path)?;
        if file.scenarios.is_empty() {
            return Err(spec_err(
                path,
                "scenarios",
                "at least one [[scenarios]] entry is needed",
            ));
        }
        if file.bars.is_empty() {
            return Err(spec_err(path, "bars", "at least one [[bars]] entry is needed"));
        }
        let mut scenarios = vec![];
        for (i, s) in file.scenarios.iter().enumerate() {
            let sp = path.parent().unwrap_or(Path::new(".")).join(&s.file);
            if s.substeps.contains(&0) {
                return Err(spec_err(
                    path,
                    &format!("scenarios[{i}].substeps"),
                    "0 is not a substep count",
                ));
            }
            scenarios.push((Scenario::load(&sp)?, s.substeps.clone()));
        }
        for (i, b) in file.bars.iter().enumerate() {
            let key = |k: &str| format!("bars[{i}].{k}");
            let Some((sc, _)) = scenarios.iter().find(|(s, _)| s.file.name == b.scenario) else {
                return Err(spec_err(
                    path,
                    &key("scenario"),
                    format!("no scenario named '{}' in this spec", b.scenario),
                ));
            };
            let names: Vec<String> = (0..sc.file.controllers.len()).map(|c| sc.controller_name(c)).collect();
            for (k, c) in [("controller", Some(&b.controller)), ("over", b.over.as_ref())] {
                if let Some(c) = c
                    && !names.contains(c)
                {
                    return Err(spec_err(
                        path,
                        &key(k),
                        format!("scenario '{}' has no controller '{c}' (it has {names:?})", b.scenario),
                    ));
                }
            }
            let ratio = matches!(b.metric, Metric::RmsRatio | Metric::MaxRatio);
            if ratio != b.over.is_some() {
                return Err(spec_err(
                    path,
                    &key("over"),
                    if ratio {
                        "a ratio needs `over`"
                    } else {
                        "`over` goes only with a ratio metric"
                    },
                ));
            }
            if b.min.is_none() && b.max.is_none() {
                return Err(spec_err(path, &key("min"), "a bar needs `min`, `max` or both"));
            }
            for (k, v) in [("min", b.min), ("max", b.max)] {
                if let Some(v) = v
                    && !v.is_finite()
                {
                    return Err(spec_err(path, &key(k), format!("{v} is not a finite number")));
                }
            }
        }
        Ok(Self {
            file,
            path: path.to_path_buf(),
            scenarios,
        })
    }
}

/// One bar, measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BarResult {
    pub name: String,
    pub scenario: String,
    pub controller: String,
    pub substeps: Option<usize>,
    pub measured: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub pass: bool,
}

impl BarResult {
    pub fn label(&self) -> String {
        match self.substeps {
            Some(n) => format!("{} [substeps={n}]", self.name),
            None => self.name.clone(),
        }
    }

    pub fn bar_text(&self) -> String {
        match (self.min, self.max) {
            (Some(a), Some(b)) => format!("{a} ≤ x ≤ {b}"),
            (Some(a), None) => format!("≥ {a}"),
            (None, Some(b)) => format!("≤ {b}"),
            (None, None) => "-".into(),
        }
    }
}

fn measure(bar: &Bar, outs: &[RunOutcome]) -> f64 {
    let find = |c: &str| outs.iter().find(|o| o.scenario == bar.scenario && o.controller == c);
    let Some(o) = find(&bar.controller) else {
        return f64::NAN;
    };
    let um = 1e6;
    match bar.metric {
        Metric::RmsUm => o.result.truth.rms * um,
        Metric::MaxUm => o.result.truth.max * um,
        Metric::RmsMeasuredUm => o.result.measured.rms * um,
        Metric::MaxMeasuredUm => o.result.measured.max * um,
        Metric::RmsRatio | Metric::MaxRatio => {
            let Some(d) = bar.over.as_deref().and_then(find) else {
                return f64::NAN;
            };
            if bar.metric == Metric::RmsRatio {
                o.result.truth.rms / d.result.truth.rms
            } else {
                o.result.truth.max / d.result.truth.max
            }
        }
        Metric::EstimateErrorPct => crate::report::worst_estimate_error(o).unwrap_or(0.0),
        Metric::EstimatesOutsideBounds => {
            let Some((lo, hi)) = &o.bounds else { return 0.0 };
            let mut worst = 0.0f64;
            for t in &o.result.trace {
                for i in 0..lo.len().min(t.breakdown.n_theta as usize) {
                    let v = t.breakdown.theta[i];
                    let out = if v.is_nan() {
                        f64::INFINITY
                    } else {
                        (lo[i] - v).max(v - hi[i]).max(0.0)
                    };
                    worst = worst.max(out);
                }
            }
            worst
        }
    }
}

/// Runs the spec's scenarios (controllers built by `factory`) and measures every bar.
pub fn evaluate(
    spec: &Spec,
    factory: &Factory<'_>,
    progress: &(dyn Fn(&RunOutcome) + Sync),
) -> Result<Vec<BarResult>, HarnessError> {
    let mut results = vec![];
    for (sc, variants) in &spec.scenarios {
        let list: Vec<Option<usize>> = if variants.is_empty() {
            vec![None]
        } else {
            variants.iter().copied().map(Some).collect()
        };
        for n in list {
            let outs = runner::run_all_with(
                std::slice::from_ref(sc),
                n.map(Substeps::Count),
                None,
                factory,
                progress,
            )?;
            for bar in spec.file.bars.iter().filter(|b| b.scenario == sc.file.name) {
                let measured = measure(bar, &outs);
                let pass = measured.is_finite()
                    && bar.min.is_none_or(|m| measured >= m)
                    && bar.max.is_none_or(|m| measured <= m);
                results.push(BarResult {
                    name: bar.name.clone(),
                    scenario: bar.scenario.clone(),
                    controller: bar.controller.clone(),
                    substeps: n,
                    measured,
                    min: bar.min,
                    max: bar.max,
                    pass,
                });
            }
        }
    }
    Ok(results)
}

/// The plain summary: one line per bar, failures named with their measured value.
pub fn summary_text(spec: &Spec, results: &[BarResult]) -> String {
    let mut s = String::new();
    let failed = results.iter().filter(|r| !r.pass).count();
    let _ = writeln!(
        s,
        "spec {} ({}): {} bars",
        spec.file.name,
        spec.path.display(),
        results.len()
    );
    for r in results {
        let _ = writeln!(
            s,
            "  {} {:<62} measured {:>10.4}  (bar {})",
            if r.pass { "PASS" } else { "FAIL" },
            r.label(),
            r.measured,
            r.bar_text()
        );
    }
    if failed == 0 {
        let _ = writeln!(s, "all {} bars pass", results.len());
    } else {
        let _ = writeln!(s, "{failed} of {} bars FAIL:", results.len());
        for r in results.iter().filter(|r| !r.pass) {
            let _ = writeln!(s, "  {}: measured {:.4}, bar {}", r.label(), r.measured, r.bar_text());
        }
    }
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A JUnit XML report (one testcase per bar), for CI systems.
pub fn junit_xml(spec: &Spec, results: &[BarResult]) -> String {
    let failures = results.iter().filter(|r| !r.pass).count();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let name = xml_escape(&spec.file.name);
    let _ = writeln!(
        x,
        "<testsuites name=\"{name}\" tests=\"{}\" failures=\"{failures}\">",
        results.len()
    );
    let _ = writeln!(
        x,
        "  <testsuite name=\"{name}\" tests=\"{}\" failures=\"{failures}\" errors=\"0\">",
        results.len()
    );
    for r in results {
        let _ = write!(
            x,
            "    <testcase classname=\"{name}.{}.{}\" name=\"{}\"",
            xml_escape(&r.scenario),
            xml_escape(&r.controller),
            xml_escape(&r.label())
        );
        if r.pass {
            let _ = writeln!(x, "/>");
        } else {
            let msg = format!("measured {:.6}, bar {}", r.measured, r.bar_text());
            let _ = writeln!(
                x,
                ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>",
                xml_escape(&msg),
                xml_escape(&msg)
            );
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

/// The repository's default spec, `specs/paper.toml`.
pub fn default_spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("specs")
        .join("paper.toml")
}

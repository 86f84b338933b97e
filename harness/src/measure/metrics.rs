//! Every figure the suite reports about a run, under one name: [`Metric`]. Specs' bars,
//! sweeps' columns, summaries and reports all read a run's figures through it.
//!
//! The paper's indexes (Table I) are over the last trajectory period: ‖e‖₂ = RMS of the
//! tracking error, ‖e‖∞ = its largest magnitude ([`Norms`]), from MuJoCo's true position
//! (`rms_um`, `max_um`) or the quantized measurement (`rms_measured_um`, …). The estimate
//! error is the largest |θ̂ − θ|/|θ| over the final estimates that have a truth (%);
//! `estimates_outside_bounds` the largest distance of θ̂ outside Ω at any tick (property P1
//! of the projection: 0 when it holds). The cross-axis figures are those of
//! [`crate::measure::crossaxis`]. The ratios compare two runs of one scenario.
use serde::{Deserialize, Serialize};

pub use rust_ctrl::norms::Norms;

use crate::measure::crossaxis::CrossAxis;
use crate::plant::RunResult;

/// Which lists a metric is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scope {
    /// A figure of one run that a sweep's table has a column for.
    Column,
    /// A figure of one run that needs the whole run or is a check of its settings, which a
    /// sweep reports otherwise (`estimates_outside_bounds` needs every tick;
    /// `lemma2_margin` and `saturated_ticks` are warnings there).
    Run,
    /// A figure of two runs.
    Ratio,
}

/// The one list of metrics: each variant with its name in files and its [`Scope`]. Every
/// other list ([`Metric::ALL`], [`Metric::PER_RUN`], [`Metric::SWEEP_COLUMNS`]) and the
/// names both ways are derived from it, so a new metric is one line here (and its
/// computation in [`Metric::of`]).
macro_rules! metrics {
    ($( $(#[$doc:meta])* $variant:ident = $name:literal, $scope:ident; )*) => {
        /// A named figure of a run (or, for the ratios, of two runs).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        pub enum Metric {
            $( $(#[$doc])* #[serde(rename = $name)] $variant, )*
        }

        impl Metric {
            /// Every metric, in table order.
            pub const ALL: [Metric; [$(Metric::$variant),*].len()] = [$(Metric::$variant),*];

            /// The name in files (`rms_um`).
            pub const fn as_str(self) -> &'static str {
                match self {
                    $( Metric::$variant => $name, )*
                }
            }

            const fn scope(self) -> Scope {
                match self {
                    $( Metric::$variant => Scope::$scope, )*
                }
            }
        }
    };
}

metrics! {
    /// ‖e‖₂ over the last period from MuJoCo's true position (µm).
    RmsUm = "rms_um", Column;
    /// ‖e‖∞ over the last period from the true position (µm).
    MaxUm = "max_um", Column;
    /// ‖e‖₂ from the quantized measurement (µm).
    RmsMeasuredUm = "rms_measured_um", Column;
    /// ‖e‖∞ from the quantized measurement (µm).
    MaxMeasuredUm = "max_measured_um", Column;
    /// The largest |θ̂ − θ|/|θ| of the final estimates that have a truth (%). Specs written
    /// before the name had `max` call it `estimate_error_pct`.
    #[serde(alias = "estimate_error_pct")]
    EstimateErrorMaxPct = "estimate_error_max_pct", Column;
    /// The largest distance of θ̂ outside Ω at any tick (P1 of the projection: 0 when it holds).
    EstimatesOutsideBounds = "estimates_outside_bounds", Run;
    /// X's ‖e‖₂ in a two-axis run (µm).
    XRmsUm = "x_rms_um", Column;
    /// The tool point's error along x (µm).
    ToolXRmsUm = "tool_x_rms_um", Column;
    /// The tool point's error along y (µm).
    ToolYRmsUm = "tool_y_rms_um", Column;
    /// The error along x that Y's motion induces (µm).
    InducedXRmsUm = "induced_x_rms_um", Column;
    /// The error along y that X's motion induces (µm).
    InducedYRmsUm = "induced_y_rms_um", Column;
    /// The first-order estimate of [`Metric::InducedXRmsUm`] (µm).
    EstimateInducedXRmsUm = "estimate_induced_x_rms_um", Column;
    /// The first-order estimate of [`Metric::InducedYRmsUm`] (µm).
    EstimateInducedYRmsUm = "estimate_induced_y_rms_um", Column;
    /// The contour error of a two-axis path (µm).
    ContourRmsUm = "contour_rms_um", Column;
    /// H − Lemma 2's bound for the controller's Ω and the dead-zone
    /// ([`crate::measure::truth::Lemma2`]): ≥ 0 when the lemma holds; none for a controller
    /// without H. A spec requires the lemma with `min = 0`.
    Lemma2Margin = "lemma2_margin", Run;
    /// Ticks at which an actuator limit clipped Y's command (0 without limits).
    SaturatedTicks = "saturated_ticks", Run;
    /// The share of ticks at which the controller's estimator updated (0 to 1), for a law
    /// that says (`Controller::monitors_updates`); a spec requires learning with `min`.
    UpdateFraction = "update_fraction", Run;
    /// A run's ‖e‖₂ over another's.
    RmsRatio = "rms_ratio", Ratio;
    /// A run's ‖e‖∞ over another's.
    MaxRatio = "max_ratio", Ratio;
}

/// The share of ticks below which an estimator is said to have hardly learned: a run warns,
/// and the spec `init` writes requires C3's [`Metric::UpdateFraction`] at least this.
pub const LEARNING_FLOOR: f64 = 0.05;

/// The metrics of [`Metric::ALL`] whose scope is one of `scopes`, in order (`N` of them).
const fn select<const N: usize>(scopes: &[Scope]) -> [Metric; N] {
    let mut out = [Metric::RmsUm; N];
    let (mut i, mut j) = (0, 0);
    while i < Metric::ALL.len() {
        let m = Metric::ALL[i];
        let mut k = 0;
        while k < scopes.len() {
            if m.scope() as u8 == scopes[k] as u8 {
                out[j] = m;
                j += 1;
            }
            k += 1;
        }
        i += 1;
    }
    assert!(j == N, "the count of a list of metrics");
    out
}

/// How many metrics of [`Metric::ALL`] have one of `scopes`.
const fn count(scopes: &[Scope]) -> usize {
    let (mut i, mut n) = (0, 0);
    while i < Metric::ALL.len() {
        let mut k = 0;
        while k < scopes.len() {
            if Metric::ALL[i].scope() as u8 == scopes[k] as u8 {
                n += 1;
            }
            k += 1;
        }
        i += 1;
    }
    n
}

const PER_RUN_SCOPES: [Scope; 2] = [Scope::Column, Scope::Run];
const COLUMN_SCOPES: [Scope; 1] = [Scope::Column];

/// What the figures of one run are computed from.
#[derive(Clone, Copy, Debug)]
pub struct RunView<'a> {
    /// The run's result.
    pub result: &'a RunResult,
    /// The model's truth of each estimate.
    pub truth: &'a [Option<f64>],
    /// The controller's Ω, if it has one.
    pub bounds: Option<(&'a [f64], &'a [f64])>,
    /// The cross-axis figures of a two-axis run.
    pub cross: Option<&'a CrossAxis>,
    /// The controller's Lemma 2, if it has an H.
    pub lemma2: Option<&'a crate::measure::truth::Lemma2>,
    /// Whether the controller says at each tick if its estimator updated.
    pub monitors_updates: bool,
}

impl Metric {
    /// The columns of a sweep's table, in order: every figure of a single run but those that
    /// need the whole run or check its settings (`estimates_outside_bounds`,
    /// `lemma2_margin`, `saturated_ticks`, `update_fraction`), which a sweep reports
    /// otherwise.
    pub const SWEEP_COLUMNS: [Metric; count(&COLUMN_SCOPES)] = select(&COLUMN_SCOPES);

    /// Every figure of one run (all but the ratios), in table order: summary.json's `metrics`.
    pub const PER_RUN: [Metric; count(&PER_RUN_SCOPES)] = select(&PER_RUN_SCOPES);

    /// Whether a larger figure is the better one (learning, Lemma 2's margin); for every
    /// other metric a larger figure is worse, as a baseline compares them.
    pub fn higher_is_better(self) -> bool {
        matches!(self, Metric::UpdateFraction | Metric::Lemma2Margin)
    }

    /// Whether the metric compares two runs (a bar's `over`).
    pub fn is_ratio(self) -> bool {
        matches!(self, Metric::RmsRatio | Metric::MaxRatio)
    }

    /// The figure of one run (µm, %, or Ω's units), `None` where the run has none (a
    /// cross-axis figure of a Y-only run, an estimate error without a truth, a ratio).
    pub fn of(self, r: &RunView) -> Option<f64> {
        let um = 1e6;
        let c = r.cross;
        match self {
            Metric::RmsUm => Some(r.result.truth.rms * um),
            Metric::MaxUm => Some(r.result.truth.max * um),
            Metric::RmsMeasuredUm => Some(r.result.measured.rms * um),
            Metric::MaxMeasuredUm => Some(r.result.measured.max * um),
            Metric::EstimateErrorMaxPct => worst_estimate_error(r.result.last().theta(), r.truth),
            Metric::EstimatesOutsideBounds => Some(outside_bounds(r.result, r.bounds)),
            Metric::XRmsUm => c.map(|c| c.x.rms),
            Metric::ToolXRmsUm => c.map(|c| c.tool_x.rms),
            Metric::ToolYRmsUm => c.map(|c| c.tool_y.rms),
            Metric::InducedXRmsUm => c.map(|c| c.induced_x.rms),
            Metric::InducedYRmsUm => c.map(|c| c.induced_y.rms),
            Metric::EstimateInducedXRmsUm => c.map(|c| c.estimate.induced_x.rms),
            Metric::EstimateInducedYRmsUm => c.map(|c| c.estimate.induced_y.rms),
            Metric::ContourRmsUm => c.map(|c| c.contour.rms),
            Metric::Lemma2Margin => r.lemma2.map(|l| l.h - l.bound),
            Metric::SaturatedTicks => Some(r.result.saturation.ticks as f64),
            Metric::UpdateFraction => r
                .monitors_updates
                .then(|| r.result.updates as f64 / r.result.steps.max(1) as f64),
            Metric::RmsRatio | Metric::MaxRatio => None,
        }
    }

    /// A ratio metric of run `a` over run `b`.
    pub fn ratio(self, a: &RunView, b: &RunView) -> Option<f64> {
        match self {
            Metric::RmsRatio => Some(a.result.truth.rms / b.result.truth.rms),
            Metric::MaxRatio => Some(a.result.truth.max / b.result.truth.max),
            _ => None,
        }
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A name that is no [`Metric`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("'{name}' is not a metric")]
pub struct UnknownMetric {
    /// The name as given.
    pub name: String,
}

impl std::str::FromStr for Metric {
    type Err = UnknownMetric;

    /// A metric by its name (or the old `estimate_error_pct`).
    fn from_str(s: &str) -> Result<Self, UnknownMetric> {
        if s == "estimate_error_pct" {
            return Ok(Metric::EstimateErrorMaxPct);
        }
        Metric::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| UnknownMetric { name: s.into() })
    }
}

/// Relative error of each estimate against its truth, in % (`None` without a truth, or
/// where the truth is 0).
pub fn estimate_errors(estimates: &[f64], truth: &[Option<f64>]) -> Vec<Option<f64>> {
    estimates
        .iter()
        .zip(truth)
        .map(|(e, t)| t.filter(|t| *t != 0.0).map(|t| 100.0 * (e - t) / t.abs()))
        .collect()
}

/// The largest |error| of [`estimate_errors`] (%), `None` when no estimate has a truth.
pub fn worst_estimate_error(estimates: &[f64], truth: &[Option<f64>]) -> Option<f64> {
    let errs: Vec<f64> = estimate_errors(estimates, truth).into_iter().flatten().collect();
    (!errs.is_empty()).then(|| errs.iter().fold(0.0f64, |a, e| a.max(e.abs())))
}

/// The largest distance of any estimate outside Ω at any tick (0 without Ω; ∞ for a NaN),
/// from the range every estimate took over the run ([`crate::plant::ThetaExtent`]: the same
/// figure as a scan of every tick, since the farthest tick is an extreme).
pub fn outside_bounds(result: &RunResult, bounds: Option<(&[f64], &[f64])>) -> f64 {
    let Some((lo, hi)) = bounds else { return 0.0 };
    let x = &result.theta_extent;
    let mut worst = 0.0f64;
    for i in 0..x.n.min(lo.len()) {
        if x.nan[i] {
            return f64::INFINITY;
        }
        worst = worst.max((lo[i] - x.min[i]).max(0.0)).max((x.max[i] - hi[i]).max(0.0));
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_names_round_trip_and_the_old_name_is_read() {
        for m in Metric::ALL {
            assert_eq!(m.as_str().parse::<Metric>(), Ok(m));
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("\"{m}\""));
        }
        assert_eq!("estimate_error_pct".parse::<Metric>(), Ok(Metric::EstimateErrorMaxPct));
        let m: Metric = serde_json::from_str("\"estimate_error_pct\"").unwrap();
        assert_eq!(m, Metric::EstimateErrorMaxPct);
        assert!("speed".parse::<Metric>().is_err());
    }

    #[test]
    fn the_lists_of_metrics_agree() {
        let per_run: Vec<Metric> = Metric::ALL.into_iter().filter(|m| !m.is_ratio()).collect();
        assert_eq!(per_run, Metric::PER_RUN);
        let columns: Vec<Metric> = per_run
            .into_iter()
            .filter(|m| {
                ![
                    Metric::EstimatesOutsideBounds,
                    Metric::Lemma2Margin,
                    Metric::SaturatedTicks,
                    Metric::UpdateFraction,
                ]
                .contains(m)
            })
            .collect();
        assert_eq!(columns, Metric::SWEEP_COLUMNS);
    }

    #[test]
    fn estimate_errors_skip_estimates_without_truth() {
        let e = estimate_errors(&[1.1, 2.0, 5.0], &[Some(1.0), None, Some(-4.0)]);
        assert!((e[0].unwrap() - 10.0).abs() < 1e-9 && e[1].is_none());
        assert!((e[2].unwrap() - 225.0).abs() < 1e-9);
        assert!((worst_estimate_error(&[1.1, 2.0, 5.0], &[Some(1.0), None, Some(-4.0)]).unwrap() - 225.0).abs() < 1e-9);
        assert_eq!(worst_estimate_error(&[1.0], &[None]), None);
    }
}

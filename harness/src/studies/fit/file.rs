//! The fit file's schema (`gantry-suite fit FIT.toml`); every key is in the book's "Fit the
//! twin to your stage".
use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A fit file as written.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitFile {
    /// The fit's name (a file-name-safe word).
    pub name: String,
    /// The scenario whose plant is identified (relative to this file).
    pub base: String,
    /// The recordings fitted.
    pub recordings: Vec<RecordingEntry>,
    /// The recordings held out: replayed and scored, never fitted.
    #[serde(default)]
    pub validate: Vec<RecordingEntry>,
    /// What to fit: key → `[min, max]`. A scenario key as sweeps write it
    /// (`dead_zone.m_r`) or `model.<element>.<name>.<attribute>`; an integer key
    /// (`effects.delay`) is tried at every value of its range.
    pub params: BTreeMap<String, [f64; 2]>,
    /// How segments are replayed.
    #[serde(default)]
    pub replay: ReplaySettings,
    /// The optimiser's limits.
    #[serde(default)]
    pub optimizer: OptimizerSettings,
}

/// One recording: a CSV with a header, or an MCAP log the suite wrote.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingEntry {
    /// The file (relative to the fit file).
    pub file: String,
    /// Which column holds what (a CSV's header names; an MCAP log's tick fields `t`, `v`,
    /// `w`, `q`, `x`, `qv`, `xdot`).
    #[serde(default)]
    pub columns: Columns,
    /// The columns' units (default SI: s, V, m).
    #[serde(default)]
    pub units: Units,
    /// Added to the recording's time (s, after its unit) so that its first row is at the
    /// scenario's t = 0 or later: where a time-varying disturbance or a payload change
    /// of the base is in the recording's time. Default: the first row is t = 0.
    #[serde(default)]
    pub time_offset: Option<f64>,
}

/// The columns of a recording.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Columns {
    /// Time.
    #[serde(default = "col_t")]
    pub t: String,
    /// The controller's output before the dead-zone.
    #[serde(default = "col_v")]
    pub command: String,
    /// The encoder's position.
    #[serde(default = "col_x")]
    pub position: String,
}

fn col_t() -> String {
    "t".into()
}
fn col_v() -> String {
    "v".into()
}
fn col_x() -> String {
    "x".into()
}

impl Default for Columns {
    fn default() -> Self {
        Self {
            t: col_t(),
            command: col_v(),
            position: col_x(),
        }
    }
}

/// The units of a recording's columns.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// `s`, `ms` or `us`.
    #[serde(default = "unit_s")]
    pub t: String,
    /// `V` or `mV`.
    #[serde(default = "unit_v")]
    pub command: String,
    /// `m`, `mm`, `um` or `nm`.
    #[serde(default = "unit_m")]
    pub position: String,
}

fn unit_s() -> String {
    "s".into()
}
fn unit_v() -> String {
    "V".into()
}
fn unit_m() -> String {
    "m".into()
}

impl Default for Units {
    fn default() -> Self {
        Self {
            t: unit_s(),
            command: unit_v(),
            position: unit_m(),
        }
    }
}

/// The factor to SI of a unit of `what`, or the units it knows.
pub(crate) fn unit_factor(what: &str, unit: &str) -> Result<f64, &'static str> {
    match (what, unit) {
        ("t", "s") | ("command", "V") | ("position", "m") => Ok(1.0),
        ("t", "ms") | ("command", "mV") | ("position", "mm") => Ok(1e-3),
        ("t", "us") | ("position", "um") => Ok(1e-6),
        ("position", "nm") => Ok(1e-9),
        ("t", _) => Err("s, ms or us"),
        ("command", _) => Err("V or mV"),
        _ => Err("m, mm, um or nm"),
    }
}

/// `[replay]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplaySettings {
    /// Each segment's length (s); each starts from the state estimated from the recording.
    pub segment: f64,
    /// The pre-roll before each segment (s) that settles the states a recording cannot
    /// show (a friction shape's bristles, the amplifier, the delay line).
    pub warmup: f64,
    /// Half the window (s) of the local cubic fit that estimates a segment's starting
    /// position and velocity from the recorded positions.
    pub window: f64,
    /// How long (s) before a segment its starting state is observed for the prediction
    /// figure `rms_after_observed_um`: the start of that stretch fitted to the recording
    /// there through the plant, then the replay run on through the segment.
    pub observe: f64,
    /// The largest correction (m, m/s) of a segment's estimated start, the fit's shooting
    /// nodes and the scores' alike: about five times the estimate's own error on a heavy
    /// stage (a µm; 0.2 mm/s where the motion is fast). A light stage whose commands jitter
    /// moves its velocity tick by tick, which the estimate's cubic smooths away (a 1 kg
    /// cart under a PD with 0.5 µm of encoder noise: several mm/s); the fit warns when its
    /// corrections end on this bound.
    pub start_bound: [f64; 2],
}

impl Default for ReplaySettings {
    fn default() -> Self {
        Self {
            segment: 0.5,
            warmup: 0.01,
            window: 0.003,
            observe: 0.05,
            start_bound: [5e-6, 1e-3],
        }
    }
}

/// `[optimizer]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizerSettings {
    /// The most Levenberg-Marquardt iterations.
    pub max_iterations: usize,
    /// Converged when the Gauss-Newton step would lower the cost by less than this many
    /// times the residuals' variance (the parameters within about √(2·tolerance) standard
    /// errors of the optimum), or two steps in a row gained less.
    pub tolerance: f64,
}

impl Default for OptimizerSettings {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1.0,
        }
    }
}

//! An `fmu` entry's settings as a scenario writes them, and the inputs they map.
use serde::Deserialize;
use std::collections::BTreeMap;

/// An `fmu` entry's settings.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Settings {
    pub(crate) path: String,
    #[serde(default)]
    pub(crate) inputs: Inputs,
    #[serde(default = "default_output")]
    pub(crate) output: String,
    #[serde(default)]
    pub(crate) parameters: BTreeMap<String, f64>,
}

/// The output's default name: `u`, the command (`v` is the measured velocity's input).
pub(crate) fn default_output() -> String {
    "u".into()
}

/// The FMU's variable for each input of a tick.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct Inputs {
    pub(crate) x_d: String,
    pub(crate) v_d: String,
    pub(crate) a_d: String,
    pub(crate) x: String,
    pub(crate) v: String,
}

impl Default for Inputs {
    fn default() -> Self {
        Self {
            x_d: "x_d".into(),
            v_d: "v_d".into(),
            a_d: "a_d".into(),
            x: "x".into(),
            v: "v".into(),
        }
    }
}

/// The inputs given to the FMU: value references, which of the tick's five signals (x_d,
/// v_d, a_d, x, v) each takes, and how many there are (an input mapped to `""` is left out).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Inputs5 {
    pub(crate) vrs: [u32; 5],
    pub(crate) signal: [usize; 5],
    pub(crate) n: usize,
}

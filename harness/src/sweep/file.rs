//! A sweep file as written, and its random distributions checked into [`Dist`].
use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::HarnessError;

/// A random parameter as written: `{ min, max }` (uniform real), `{ integers = [lo, hi] }`
/// (uniform integer, both ends included) or `{ choice = [...] }`; [`DistFile::check`] makes
/// it a [`Dist`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistFile {
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub integers: Option<[i64; 2]>,
    pub choice: Option<Vec<toml::Value>>,
}

/// A distribution of one random parameter, checked.
#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    /// Uniform real in `[min, max]` (`min` itself when they are equal).
    Uniform { min: f64, max: f64 },
    /// Uniform integer in `[lo, hi]`.
    Integers { lo: i64, hi: i64 },
    /// One of the values, each equally likely.
    Choice(Vec<toml::Value>),
}

impl DistFile {
    /// Exactly one form, with sensible limits; errors name `key` of `path`.
    pub fn check(&self, path: &Path, key: &str) -> Result<Dist, HarnessError> {
        let rule = |msg: String| HarnessError::rule(path, key, msg);
        let forms = [
            self.min.is_some() || self.max.is_some(),
            self.integers.is_some(),
            self.choice.is_some(),
        ];
        if forms.iter().filter(|f| **f).count() != 1 {
            return Err(rule(
                "give exactly one of { min, max }, { integers = [lo, hi] }, { choice = [...] }".into(),
            ));
        }
        if forms[0] {
            return match (self.min, self.max) {
                (Some(min), Some(max)) if min.is_finite() && max.is_finite() && min <= max => {
                    Ok(Dist::Uniform { min, max })
                }
                _ => Err(rule(format!(
                    "min = {:?}, max = {:?}: need finite min <= max",
                    self.min, self.max
                ))),
            };
        }
        if let Some([lo, hi]) = self.integers {
            if lo > hi {
                return Err(rule(format!("integers = [{lo}, {hi}]: need lo <= hi")));
            }
            return Ok(Dist::Integers { lo, hi });
        }
        match &self.choice {
            Some(c) if c.is_empty() => Err(rule("an empty choice".into())),
            Some(c) => Ok(Dist::Choice(c.clone())),
            None => unreachable!("exactly one form is given"),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Random {
    pub samples: usize,
    #[serde(default)]
    pub seed: u64,
    pub params: BTreeMap<String, DistFile>,
}

/// A sweep file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub name: String,
    /// The base scenario, relative to the sweep file.
    pub base: String,
    /// The metric plotted (a column of the table, see [`crate::metrics::Metric::SWEEP_COLUMNS`]).
    #[serde(default = "default_metric")]
    pub metric: String,
    /// The parameter on the plot's x axis (default: the first parameter).
    #[serde(default)]
    pub plot_x: Option<String>,
    /// The controllers (names in the base scenario) each variant runs with; default: all.
    #[serde(default)]
    pub controllers: Option<Vec<String>>,
    #[serde(default)]
    pub grid: Option<BTreeMap<String, Vec<toml::Value>>>,
    #[serde(default)]
    pub random: Option<Random>,
}

fn default_metric() -> String {
    "rms_um".into()
}

//! A sweep file as written, and its random distributions checked into [`Dist`].
use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::SweepRule;
use crate::error::HarnessError;

/// A random parameter as written: `{ min, max }` (uniform real), `{ integers = [lo, hi] }`
/// (uniform integer, both ends included) or `{ choice = [...] }`; [`DistFile::check`] makes
/// it a [`Dist`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistFile {
    /// A uniform real's lower end.
    pub min: Option<f64>,
    /// Its upper end.
    pub max: Option<f64>,
    /// A uniform integer's `[lo, hi]`.
    pub integers: Option<[i64; 2]>,
    /// The values of a choice.
    pub choice: Option<Vec<toml::Value>>,
}

/// A distribution of one random parameter, checked.
#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    /// Uniform real in `[min, max]` (`min` itself when they are equal).
    Uniform {
        /// The lower end.
        min: f64,
        /// The upper end.
        max: f64,
    },
    /// Uniform integer in `[lo, hi]`.
    Integers {
        /// The lower end.
        lo: i64,
        /// The upper end.
        hi: i64,
    },
    /// One of the values, each equally likely.
    Choice(Vec<toml::Value>),
}

impl DistFile {
    /// Exactly one form, with sensible limits; errors name `key` of `path`.
    pub fn check(&self, path: &Path, key: &str) -> Result<Dist, HarnessError> {
        let rule = |r: SweepRule| HarnessError::rule(path, key, r);
        let forms = [
            self.min.is_some() || self.max.is_some(),
            self.integers.is_some(),
            self.choice.is_some(),
        ];
        if forms.iter().filter(|f| **f).count() != 1 {
            return Err(rule(SweepRule::OneForm));
        }
        if forms[0] {
            return match (self.min, self.max) {
                (Some(min), Some(max)) if min.is_finite() && max.is_finite() && min <= max => {
                    Ok(Dist::Uniform { min, max })
                }
                _ => Err(rule(SweepRule::Uniform {
                    min: self.min,
                    max: self.max,
                })),
            };
        }
        if let Some([lo, hi]) = self.integers {
            if lo > hi {
                return Err(rule(SweepRule::Integers { lo, hi }));
            }
            return Ok(Dist::Integers { lo, hi });
        }
        match &self.choice {
            Some(c) if c.is_empty() => Err(rule(SweepRule::EmptyChoice)),
            Some(c) => Ok(Dist::Choice(c.clone())),
            None => unreachable!("exactly one form is given"),
        }
    }
}

/// A sweep's `[random]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Random {
    /// How many variants to draw.
    pub samples: usize,
    /// The seed of the one stream they are drawn from.
    #[serde(default)]
    pub seed: u64,
    /// Each swept key's distribution.
    pub params: BTreeMap<String, DistFile>,
}

/// A sweep file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Its short name (file names).
    pub name: String,
    /// The base scenario, relative to the sweep file.
    pub base: String,
    /// The metric plotted (a column of the table, see [`crate::measure::metrics::Metric::SWEEP_COLUMNS`]).
    #[serde(default = "default_metric")]
    pub metric: String,
    /// The parameter on the plot's x axis (default: the first parameter).
    #[serde(default)]
    pub plot_x: Option<String>,
    /// The controllers (names in the base scenario) each variant runs with; default: all.
    #[serde(default)]
    pub controllers: Option<Vec<String>>,
    /// Every combination of these keys' values (keys sorted, the last varying fastest).
    #[serde(default)]
    pub grid: Option<BTreeMap<String, Vec<toml::Value>>>,
    /// Or seeded random samples.
    #[serde(default)]
    pub random: Option<Random>,
}

fn default_metric() -> String {
    "rms_um".into()
}

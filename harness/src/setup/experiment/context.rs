//! What loading a scenario needs besides its file ([`Context`]: the controller kinds, the
//! default model, the command line's `--params`), and what a command imposes on every
//! scenario it loads ([`Overrides`]).
use std::path::PathBuf;

use rust_ctrl::registry::Registry;

use crate::plant::model::Substeps;
use crate::setup::scenario::ScenarioFile;

/// What loading needs besides the file: the controller kinds, and the model a scenario
/// means by `model = "default"`.
#[derive(Clone, Debug)]
pub struct Context {
    /// The controller kinds a scenario's `[[controllers]]` may name.
    pub registry: Registry,
    /// The MJCF a scenario's `model = "default"` means.
    pub default_model: PathBuf,
    /// The command line's `--params` (see [`ParamOverlay`]): laid over the `params` of every
    /// `[[controllers]]` entry of the kinds they name, in every scenario loaded.
    pub params: Vec<ParamOverlay>,
}

impl Context {
    /// `registry`'s kinds, `default_model` for `model = "default"`, no `--params`.
    pub fn new(registry: Registry, default_model: impl Into<PathBuf>) -> Self {
        Self {
            registry,
            default_model: default_model.into(),
            params: vec![],
        }
    }
}

/// `KINDS.KEY=VALUE` from the command line: a default of one controller parameter for every
/// entry of the given kinds (`c1,c2,c4.theta_min=[0.7, 0.1, 1.0, -2.0]`, `c3.ls.rho_m=1e300`),
/// laid under the entry's own `params` (a key the entry sets keeps the entry's value), so
/// that a whole spec can be run under another reading of a default without a copy of its
/// scenarios. VALUE is a TOML value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamOverlay {
    /// The kinds whose entries it applies to.
    pub kinds: Vec<String>,
    /// The key path under `params`, as a nested table holding the value.
    pub table: toml::Table,
    /// As written, for messages.
    pub text: String,
}

/// Why a `--params` text is not `KINDS.KEY=VALUE`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OverlayError {
    /// No `=` between the key and the value.
    #[error("--params {text:?}: no '=' ({FORM})")]
    NoEquals {
        /// The flag's text.
        text: String,
    },
    /// No `.` between the kinds and the key.
    #[error("--params {text:?}: no '.' between the kinds and the key ({FORM})")]
    NoDot {
        /// The flag's text.
        text: String,
    },
    /// A kind or a key is empty (`c1,.k=1`, `c3.=1`).
    #[error("--params {text:?}: an empty kind or key ({FORM})")]
    Empty {
        /// The flag's text.
        text: String,
    },
    /// The value does not parse as TOML (`message`: the TOML parser's).
    #[error("--params {text:?}: {value:?} is not a TOML value: {message}")]
    NotToml {
        /// The flag's text.
        text: String,
        /// Its value.
        value: String,
        /// The TOML parser's message.
        message: String,
    },
}

const FORM: &str = "the form KIND[,KIND...].KEY[.KEY...]=VALUE, e.g. c1,c2,c4.theta_min=[0.7,0.1,1.2,-2.0]";

impl ParamOverlay {
    /// Parses `KINDS.KEY=VALUE`; the error says what is wrong with `text`.
    pub fn parse(text: &str) -> Result<Self, OverlayError> {
        let (lhs, rhs) = text
            .split_once('=')
            .ok_or_else(|| OverlayError::NoEquals { text: text.into() })?;
        let (kinds, path) = lhs
            .trim()
            .split_once('.')
            .ok_or_else(|| OverlayError::NoDot { text: text.into() })?;
        let kinds: Vec<String> = kinds.split(',').map(|k| k.trim().to_string()).collect();
        let keys: Vec<&str> = path.split('.').map(str::trim).collect();
        if kinds.iter().any(String::is_empty) || keys.iter().any(|k| k.is_empty()) {
            return Err(OverlayError::Empty { text: text.into() });
        }
        let value: toml::Table = toml::from_str(&format!("v = {}", rhs.trim())).map_err(|e| OverlayError::NotToml {
            text: text.into(),
            value: rhs.trim().into(),
            message: e.message().into(),
        })?;
        let mut v = value["v"].clone();
        for k in keys.iter().rev() {
            let mut t = toml::Table::new();
            t.insert((*k).to_string(), v);
            v = toml::Value::Table(t);
        }
        let toml::Value::Table(table) = v else {
            unreachable!("at least one key")
        };
        Ok(Self {
            kinds,
            table,
            text: text.to_string(),
        })
    }
}

/// Settings a command imposes on every scenario it loads (`compare --model`, `--substeps`,
/// a spec's `substeps = [1, 4]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// The MJCF to run instead of the scenario's.
    pub model: Option<PathBuf>,
    /// The substeps instead of the scenario's `[physics]`.
    pub substeps: Option<Substeps>,
    /// Attributes of the model's elements set before anything else edits it (a fit's
    /// `model.<element>.<name>.<attribute>` keys).
    pub edits: Vec<crate::plant::attribute::AttributeEdit>,
}

/// The command line's `--params` laid under the entries' own `params` (step 0 of loading).
#[derive(Clone, Debug, Default)]
pub(super) struct CommandParams {
    /// The overlays that applied to an entry of the scenario, as written (recorded in logs).
    pub applied: Vec<String>,
    /// Per entry, the `params` keys the command line set (where the entry did not) and the
    /// overlay's text, so that an error in one names the flag, not the file.
    pub keys: Vec<Vec<(String, String)>>,
}

impl CommandParams {
    /// Lays `overlays` under the `params` of `file`'s entries of their kinds.
    pub(super) fn lay(file: &mut ScenarioFile, overlays: &[ParamOverlay]) -> Self {
        let mut out = Self {
            applied: vec![],
            keys: vec![vec![]; file.controllers.len()],
        };
        for o in overlays {
            let mut applied = false;
            for (i, c) in file.controllers.iter_mut().enumerate() {
                if !o.kinds.contains(&c.kind) {
                    continue;
                }
                applied = true;
                let own = c.params.take().unwrap_or_default();
                for k in o.table.keys().filter(|k| !own.contains_key(*k)) {
                    out.keys[i].push((k.clone(), o.text.clone()));
                }
                let mut t = o.table.clone();
                rust_ctrl::registry::merge(&mut t, &own);
                c.params = Some(t);
            }
            if applied {
                out.applied.push(o.text.clone());
            }
        }
        out
    }

    /// `e` (an error of entry `i`) with its key marked as the command line's where the flag
    /// set it.
    pub(super) fn attribute(&self, i: usize, mut e: crate::HarnessError) -> crate::HarnessError {
        if let crate::HarnessError::InFile { key, .. } = &mut e
            && let Some((_, text)) = self.keys[i]
                .iter()
                .find(|(k, _)| key.starts_with(&format!("controllers[{i}].params.{k}")))
        {
            key.push_str(&format!(" (set by the command line's --params '{text}')"));
        }
        e
    }
}

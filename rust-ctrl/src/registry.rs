//! One open registry of controller kinds: the name a scenario gives in `[[controllers]]
//! kind = "…"` → how to build that controller, with its parameters overlaid.
//!
//! The built-in kinds (`c1` … `c5`, `pd`) are entries like any other. A program that embeds
//! the suite registers its own kinds beside them:
//!
//! ```
//! use rust_ctrl::registry::{BuildArgs, Registry};
//! use rust_ctrl::{Pd, PdParams};
//!
//! let mut registry = Registry::builtin();
//! // Any `Controller + Clone` works; here a PD under another name, with its own defaults
//! // that a scenario's `params = { … }` overrides key by key.
//! registry
//!     .register("stiff-pd", "StiffPD", |a: &BuildArgs| {
//!         Ok(Pd::new(a.name, a.overlay(PdParams { k_p: 4e4, k_d: 400.0, ..PdParams::default() })?)?)
//!     })
//!     .unwrap();
//! let plan = registry.plan("stiff-pd", &BuildArgs::new("StiffPD", 2e-4)).unwrap();
//! let ctrl = plan.build();
//! assert_eq!(ctrl.name(), "StiffPD");
//! ```
//!
//! Building is two steps, so that a scenario is checked once and run many times: a
//! constructor validates the parameters and returns a [`Plan`]; every run then calls
//! [`Plan::build`], which cannot fail. For a `Controller + Clone` the plan is the validated
//! controller itself, cloned per run ([`Registry::register`]); other kinds (a controller that
//! lives in another process, say) implement [`Plan`] themselves ([`Registry::register_plan`]).
//!
//! The parameter overlay ([`BuildArgs::overlay`]): the kind's defaults are serialized to a
//! table, the scenario's `params` table is merged into it (tables merge key by key, other
//! values replace), and the result is deserialized back, so only the keys given change and an
//! unknown key is an error naming its path (`ls.tau_f`).
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::deadzone::DeadZone;
use crate::diarc::{Diarc, DiarcParams};
use crate::error::ParamError;
use crate::interface::Controller;
use crate::lumped::{LumpedDiarc, LumpedParams};
use crate::pd::{Pd, PdParams};
use crate::robust::{RobustAdaptive, RobustParams};

/// What a constructor is given.
#[derive(Clone, Copy, Debug)]
pub struct BuildArgs<'a> {
    /// The display name; parameter errors name their fields under it (`C3.k_s`).
    pub name: &'a str,
    /// The control period Ts (s).
    pub ts: f64,
    /// The dead-zone the plant simulates (volts, E not folded in). Only a controller that
    /// is *meant* to know it reads it: C4, whose inverse is the true one. Every other kind
    /// must ignore it, or the validation would be meaningless.
    pub plant_dead_zone: DeadZone,
    /// The scenario's `params` table: overrides of the kind's defaults.
    pub params: Option<&'a toml::Table>,
    /// The entry's other keys, for a kind registered to take them
    /// ([`Registry::register_plan_with_settings`]: an FMU's `path`, say).
    pub settings: Option<&'a toml::Table>,
    /// The folder of the file the entry is in, for settings that name files.
    pub base_dir: Option<&'a Path>,
}

impl<'a> BuildArgs<'a> {
    /// `name` at period `ts`, no overrides, the paper's dead-zone (36).
    pub fn new(name: &'a str, ts: f64) -> Self {
        Self {
            name,
            ts,
            plant_dead_zone: DeadZone::EXP1,
            params: None,
            settings: None,
            base_dir: None,
        }
    }

    /// `base` overlaid with [`BuildArgs::params`] (see the module comment).
    pub fn overlay<T: Serialize + DeserializeOwned>(&self, base: T) -> Result<T, BuildError> {
        let Some(over) = self.params else { return Ok(base) };
        let mut table = toml::Table::try_from(&base).map_err(|e| BuildError::Params {
            key: String::new(),
            message: e.to_string(),
        })?;
        merge(&mut table, over);
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| BuildError::Params {
            key: e.path().to_string(),
            message: e.into_inner().message().to_string(),
        })
    }
}

/// Recursively merges `over` into `base` (tables merge, other values replace).
pub fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Why a controller could not be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// No kind of that name is registered.
    #[error("'{kind}' is not a controller kind (known: {})", known.join(", "))]
    UnknownKind {
        /// The kind given.
        kind: String,
        /// The kinds registered.
        known: Vec<String>,
    },
    /// The `params` table does not fit the kind's parameters.
    #[error("{message}")]
    Params {
        /// The path inside `params` (empty: the table itself).
        key: String,
        /// serde's message.
        message: String,
    },
    /// The parameters are out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A key of the entry the kind does not take (`key` is its name).
    #[error("unknown field `{key}`: a `{kind}` entry takes {}", takes(accepted))]
    UnknownSetting {
        /// The entry's kind.
        kind: String,
        /// The key.
        key: String,
        /// The keys the kind takes besides `kind`, `name` and `params`.
        accepted: Vec<String>,
    },
    /// Anything else a constructor of one's own reports.
    #[error("{0}")]
    Other(String),
}

fn takes(accepted: &[String]) -> String {
    let mut all: Vec<String> = ["kind", "name", "params"].iter().map(|k| format!("`{k}`")).collect();
    all.extend(accepted.iter().map(|k| format!("`{k}`")));
    all.join(", ")
}

/// Why a kind could not be registered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RegistryError {
    /// The kind is registered already.
    #[error("controller kind '{0}' is registered already (Registry::replace swaps one)")]
    Duplicate(String),
    /// Not a kind's name.
    #[error("controller kind '{0}': a kind is a non-empty name of letters, digits, '_' and '-'")]
    BadName(String),
    /// No kind of that name is registered.
    #[error("controller kind '{0}' is not registered")]
    Unknown(String),
}

/// A validated recipe for one controller: every run builds its own from it.
pub trait Plan: Send + Sync {
    /// A fresh controller, in its state at construction.
    fn build(&self) -> Box<dyn Controller>;
}

/// The plan of a `Controller + Clone`: the validated controller, cloned per run.
struct Prototype<C>(C);

impl<C: Controller + Clone + Sync + 'static> Plan for Prototype<C> {
    fn build(&self) -> Box<dyn Controller> {
        Box::new(self.0.clone())
    }
}

type Constructor = Arc<dyn Fn(&BuildArgs) -> Result<Box<dyn Plan>, BuildError> + Send + Sync>;

#[derive(Clone)]
struct Entry {
    default_name: String,
    construct: Constructor,
    /// The entry keys beyond `kind`, `name` and `params` that the kind takes.
    settings: Vec<String>,
    facts: KindFacts,
}

/// What the suite knows of a kind besides how to build it ([`Registry::facts`]); a kind of
/// one's own has the defaults (none of them) unless [`Registry::set_facts`] says otherwise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KindFacts {
    /// It compensates an input dead-zone (an inverse, fixed, true or adaptive), so it has
    /// no place on an axis without one: a scenario refuses it on the X axis.
    pub compensates_dead_zone: bool,
    /// Its parameters' defaults on the X axis, laid under an X entry's own `params`.
    pub x_axis_params: Option<toml::Table>,
}

/// C1's defaults on the suite's X axis (`models/gantry.xml`: B = 1.0 /s, A = 0.2 m/s²,
/// E = 1.2 m/s²/V): θ(0) and Ω of the lumped [B, A, E, f_N] around X's own parameters, as
/// the paper's C1 starts from Y's.
fn c1_on_x() -> toml::Table {
    let arr = |v: [f64; 4]| toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect());
    let mut t = toml::Table::new();
    t.insert("theta0".into(), arr([0.8, 0.25, 1.0, 0.0]));
    t.insert("theta_min".into(), arr([0.5, 0.1, 0.8, -2.0]));
    t.insert("theta_max".into(), arr([1.5, 0.4, 1.6, 2.0]));
    t
}

/// Controller kinds by name (see the module comment).
#[derive(Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<String, Entry>,
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Registry")
            .field("kinds", &self.kinds.keys().collect::<Vec<_>>())
            .finish()
    }
}

/// C2's nominal inverse: the E-folded products `[m_r, m_r b_r, m_l, m_l b_l]` of θ_N, C3's
/// initial values (Section IV), so that C2 starts where C3 starts and never adapts them.
fn c2_nominal() -> [f64; 4] {
    let n = DiarcParams::default().theta0;
    [n[2], n[3], n[4], n[5]]
}

impl Registry {
    /// No kinds at all.
    pub fn empty() -> Self {
        Self::default()
    }

    /// The paper's controllers and the PD, under their scenario names:
    ///
    /// | kind | default name | controller |
    /// |------|--------------|------------|
    /// | `c1` | C1 | [`LumpedDiarc`], no dead-zone inverse |
    /// | `c2` | C2 | [`LumpedDiarc`], inverse fixed at C3's θ_N |
    /// | `c3` | C3 | [`Diarc`], the paper's DIARC with adaptive dead-zone inverse |
    /// | `c4` | C4 | [`LumpedDiarc`], inverse of the plant's true dead-zone |
    /// | `c5` | C5 | [`RobustAdaptive`], law (40) of the paper's reference \[18\] |
    /// | `pd` | PD | [`Pd`] |
    pub fn builtin() -> Self {
        let mut r = Self::empty();
        let ok = "the built-in kinds have distinct valid names";
        r.register("c1", "C1", |a| {
            Ok(LumpedDiarc::new(
                a.name,
                a.overlay(LumpedParams {
                    ts: a.ts,
                    ..LumpedParams::c1()
                })?,
            )?)
        })
        .expect(ok);
        r.register("c2", "C2", |a| {
            let base = LumpedParams {
                ts: a.ts,
                ..LumpedParams::c2(c2_nominal())
            };
            Ok(LumpedDiarc::new(a.name, a.overlay(base)?)?)
        })
        .expect(ok);
        r.register("c3", "C3", |a| {
            Ok(Diarc::new(
                a.name,
                a.overlay(DiarcParams {
                    ts: a.ts,
                    ..DiarcParams::default()
                })?,
            )?)
        })
        .expect(ok);
        r.register("c4", "C4", |a| {
            let base = LumpedParams {
                ts: a.ts,
                ..LumpedParams::c4(a.plant_dead_zone)
            };
            Ok(LumpedDiarc::new(a.name, a.overlay(base)?)?)
        })
        .expect(ok);
        r.register("c5", "C5", |a| {
            Ok(RobustAdaptive::new(
                a.name,
                a.overlay(RobustParams {
                    ts: a.ts,
                    ..RobustParams::default()
                })?,
            )?)
        })
        .expect(ok);
        r.register("pd", "PD", |a| Ok(Pd::new(a.name, a.overlay(PdParams::default())?)?))
            .expect(ok);
        for kind in ["c2", "c3", "c4", "c5"] {
            r.set_facts(
                kind,
                KindFacts {
                    compensates_dead_zone: true,
                    x_axis_params: None,
                },
            )
            .expect(ok);
        }
        r.set_facts(
            "c1",
            KindFacts {
                compensates_dead_zone: false,
                x_axis_params: Some(c1_on_x()),
            },
        )
        .expect(ok);
        r
    }

    /// Sets what the suite knows of `kind` ([`KindFacts`]); an unknown kind is an error.
    pub fn set_facts(&mut self, kind: &str, facts: KindFacts) -> Result<&mut Self, RegistryError> {
        let e = self
            .kinds
            .get_mut(kind)
            .ok_or_else(|| RegistryError::Unknown(kind.into()))?;
        e.facts = facts;
        Ok(self)
    }

    /// What the suite knows of `kind`, if it is registered.
    pub fn facts(&self, kind: &str) -> Option<&KindFacts> {
        self.kinds.get(kind).map(|e| &e.facts)
    }

    /// Registers `kind` (display name `default_name` where a scenario gives none), built by
    /// `construct`, which validates and returns the controller; each run gets a clone of it.
    pub fn register<C, F>(&mut self, kind: &str, default_name: &str, construct: F) -> Result<&mut Self, RegistryError>
    where
        C: Controller + Clone + Sync + 'static,
        F: Fn(&BuildArgs) -> Result<C, BuildError> + Send + Sync + 'static,
    {
        self.register_plan(kind, default_name, move |a| {
            construct(a).map(|c| Box::new(Prototype(c)) as Box<dyn Plan>)
        })
    }

    /// Registers `kind` with a constructor that returns its own [`Plan`].
    pub fn register_plan<F>(&mut self, kind: &str, default_name: &str, construct: F) -> Result<&mut Self, RegistryError>
    where
        F: Fn(&BuildArgs) -> Result<Box<dyn Plan>, BuildError> + Send + Sync + 'static,
    {
        self.register_plan_with_settings(kind, default_name, &[], construct)
    }

    /// As [`Registry::register_plan`], for a kind whose entries have keys of their own
    /// beside `params` (`settings`: their names), which it gets in [`BuildArgs::settings`].
    pub fn register_plan_with_settings<F>(
        &mut self,
        kind: &str,
        default_name: &str,
        settings: &[&str],
        construct: F,
    ) -> Result<&mut Self, RegistryError>
    where
        F: Fn(&BuildArgs) -> Result<Box<dyn Plan>, BuildError> + Send + Sync + 'static,
    {
        if kind.is_empty() || !kind.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(RegistryError::BadName(kind.into()));
        }
        if self.kinds.contains_key(kind) {
            return Err(RegistryError::Duplicate(kind.into()));
        }
        self.insert(kind, default_name, Arc::new(construct));
        if let Some(e) = self.kinds.get_mut(kind) {
            e.settings = settings.iter().map(|s| s.to_string()).collect();
        }
        Ok(self)
    }

    /// Replaces an entry, or adds it: for a test that swaps a built-in kind for a
    /// deliberately broken copy, so that unchanged scenario files and specs run it.
    pub fn replace<C, F>(&mut self, kind: &str, default_name: &str, construct: F) -> &mut Self
    where
        C: Controller + Clone + Sync + 'static,
        F: Fn(&BuildArgs) -> Result<C, BuildError> + Send + Sync + 'static,
    {
        self.insert(
            kind,
            default_name,
            Arc::new(move |a: &BuildArgs| construct(a).map(|c| Box::new(Prototype(c)) as Box<dyn Plan>)),
        );
        self
    }

    fn insert(&mut self, kind: &str, default_name: &str, construct: Constructor) {
        // A replaced kind keeps what the suite knows of it.
        let facts = self.kinds.get(kind).map(|e| e.facts.clone()).unwrap_or_default();
        let entry = Entry {
            default_name: default_name.into(),
            construct,
            settings: vec![],
            facts,
        };
        self.kinds.insert(kind.into(), entry);
    }

    /// Validates `args` for `kind`: the plan every run of this controller is built from.
    pub fn plan(&self, kind: &str, args: &BuildArgs) -> Result<Box<dyn Plan>, BuildError> {
        let entry = self.kinds.get(kind).ok_or_else(|| BuildError::UnknownKind {
            kind: kind.into(),
            known: self.kinds.keys().cloned().collect(),
        })?;
        if let Some(key) = args
            .settings
            .into_iter()
            .flat_map(|t| t.keys())
            .find(|k| !entry.settings.contains(k))
        {
            return Err(BuildError::UnknownSetting {
                kind: kind.into(),
                key: key.clone(),
                accepted: entry.settings.clone(),
            });
        }
        (entry.construct)(args)
    }

    /// One controller of `kind` (a plan built once).
    pub fn build(&self, kind: &str, args: &BuildArgs) -> Result<Box<dyn Controller>, BuildError> {
        Ok(self.plan(kind, args)?.build())
    }

    /// The display name of `kind` where a scenario gives none.
    pub fn default_name(&self, kind: &str) -> Option<&str> {
        self.kinds.get(kind).map(|e| e.default_name.as_str())
    }

    /// Whether `kind` is registered.
    pub fn contains(&self, kind: &str) -> bool {
        self.kinds.contains_key(kind)
    }

    /// The registered kinds, sorted.
    pub fn kinds(&self) -> impl Iterator<Item = &str> {
        self.kinds.keys().map(String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(s: &str) -> toml::Table {
        toml::from_str(s).unwrap()
    }

    #[test]
    fn the_builtin_kinds_build_with_their_names_and_periods() {
        let r = Registry::builtin();
        assert_eq!(r.kinds().collect::<Vec<_>>(), ["c1", "c2", "c3", "c4", "c5", "pd"]);
        for kind in ["c1", "c2", "c3", "c4", "c5", "pd"] {
            let name = r.default_name(kind).unwrap();
            assert_eq!(r.build(kind, &BuildArgs::new(name, 2e-4)).unwrap().name(), name);
        }
    }

    /// The registry's bookkeeping: names, membership, its Debug listing, the period each
    /// built-in kind is given, nested tables merged key by key, and a setting no kind takes.
    #[test]
    fn the_registry_knows_its_kinds_and_passes_the_period_on() {
        let r = Registry::builtin();
        assert_eq!(r.default_name("c3"), Some("C3"));
        assert_eq!(r.default_name("pd"), Some("PD"));
        assert_eq!(r.default_name("c9"), None);
        assert!(r.contains("c5") && !r.contains("c9"));
        assert!(format!("{r:?}").contains("\"c4\""), "{r:?}");
        assert_eq!(Registry::empty().kinds().count(), 0);
        // Each law with a period takes the scenario's: a bad one is refused, naming it.
        for kind in ["c1", "c2", "c3", "c4", "c5"] {
            let e = r.plan(kind, &BuildArgs::new("K", -1.0)).err().unwrap();
            assert!(e.to_string().contains("K.ts"), "{kind}: {e}");
        }
        let mut base = table("k = 1\nls = { a = 1, b = 2 }\n");
        merge(&mut base, &table("ls = { a = 3 }\nz = 4\n"));
        assert_eq!(base, table("k = 1\nz = 4\nls = { a = 3, b = 2 }\n"));
        let settings = table("path = \"x.fmu\"\n");
        let a = BuildArgs {
            settings: Some(&settings),
            ..BuildArgs::new("C3", 2e-4)
        };
        let e = r.plan("c3", &a).err().unwrap();
        assert!(
            matches!(&e, BuildError::UnknownSetting { key, .. } if key == "path"),
            "{e}"
        );
        assert!(e.to_string().contains("takes `kind`, `name`, `params`"), "{e}");
        assert!(
            r.plan(
                "c3",
                &BuildArgs {
                    settings: Some(&toml::Table::new()),
                    ..BuildArgs::new("C3", 2e-4)
                }
            )
            .is_ok()
        );
    }

    #[test]
    fn the_overlay_changes_only_the_given_keys_and_names_unknown_ones() {
        let over = table("k_s = 150.0\nls = { tau_f = 0.02 }\n");
        let a = BuildArgs {
            params: Some(&over),
            ..BuildArgs::new("C3", 2e-4)
        };
        let p: DiarcParams = a.overlay(DiarcParams::default()).unwrap();
        assert_eq!((p.k_s, p.ls.tau_f, p.lambda), (150.0, 0.02, 200.0));
        assert_eq!(p.ls.alpha, DiarcParams::default().ls.alpha);
        let over = table("ls = { tau_z = 0.02 }\n");
        let a = BuildArgs {
            params: Some(&over),
            ..BuildArgs::new("C3", 2e-4)
        };
        let e = Registry::builtin().plan("c3", &a).err().unwrap();
        assert!(matches!(&e, BuildError::Params { key, .. } if key == "ls.tau_z"), "{e}");
        let over = table("lambda = -1.0\n");
        let a = BuildArgs {
            params: Some(&over),
            ..BuildArgs::new("Mine", 2e-4)
        };
        let e = Registry::builtin().plan("c3", &a).err().unwrap();
        assert!(e.to_string().contains("Mine.lambda"), "{e}");
    }

    #[test]
    fn c4_takes_the_plants_dead_zone_and_an_unknown_kind_lists_the_known() {
        let r = Registry::builtin();
        let a = BuildArgs {
            plant_dead_zone: DeadZone::EXP2,
            ..BuildArgs::new("C4", 2e-4)
        };
        assert!(r.plan("c4", &a).is_ok());
        let e = r.plan("c9", &a).err().unwrap();
        assert!(
            e.to_string().contains("c9") && e.to_string().contains("c1, c2, c3, c4, c5, pd"),
            "{e}"
        );
    }

    #[test]
    fn kinds_of_ones_own_register_beside_the_builtin_ones() {
        let mut r = Registry::builtin();
        r.register("mine", "Mine", |a| {
            Ok(Pd::new(a.name, a.overlay(PdParams::default())?)?)
        })
        .unwrap();
        assert!(r.contains("mine") && r.contains("c3"));
        assert_eq!(
            r.register("c3", "C3", |a| Ok(Pd::new(a.name, PdParams::default())?))
                .err(),
            Some(RegistryError::Duplicate("c3".into()))
        );
        assert_eq!(
            r.register("my kind", "X", |a| Ok(Pd::new(a.name, PdParams::default())?))
                .err(),
            Some(RegistryError::BadName("my kind".into()))
        );
        // Letters, digits, '_' and '-' make a kind.
        for ok in ["my_kind", "my-kind", "K2"] {
            assert!(
                r.register(ok, "X", |a| Ok(Pd::new(a.name, PdParams::default())?))
                    .is_ok(),
                "{ok}"
            );
        }
        r.replace("c3", "C3", |a| Ok(Pd::new(a.name, PdParams::default())?));
        assert_eq!(
            r.build("c3", &BuildArgs::new("C3", 2e-4)).unwrap().theta_names().len(),
            0
        );
    }
}

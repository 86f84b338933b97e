//! What the end-to-end tests share (`mod support;` in each): the repository's files and the
//! built-in controllers, the way the command line loads them.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::sync::Arc;

use gantry_suite::Defaults;
use harness::experiment::{Context, Experiment, Overrides};
use harness::rust_ctrl::Registry;

/// This checkout's model, scenarios, spec and profile.
pub fn defaults() -> Defaults {
    Defaults::of_this_checkout()
}

/// A path in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The built-in controllers, this checkout's model as the default.
pub fn context() -> Context {
    Context::new(Registry::builtin(), defaults().model)
}

/// `scenarios/<name>.toml`, loaded.
pub fn scenario(name: &str) -> Arc<Experiment> {
    load(&repo(&format!("scenarios/{name}.toml")))
}

pub fn load(path: &Path) -> Arc<Experiment> {
    Arc::new(Experiment::load(path, &context(), &Overrides::default()).unwrap())
}

/// Scenario text, as if it were the file at `path` (relative paths resolve from there).
pub fn parse(text: &str, path: &Path) -> Result<Arc<Experiment>, harness::HarnessError> {
    Experiment::parse(text.to_string(), path, &context(), &Overrides::default()).map(Arc::new)
}

/// The bad-input corpus, `tests/bad_inputs/cases.toml`: each case's arguments (run from that
/// folder) and the strings its error must name.
#[derive(serde::Deserialize)]
pub struct Corpus {
    pub case: Vec<Case>,
}

#[derive(serde::Deserialize)]
pub struct Case {
    pub name: String,
    pub args: Vec<String>,
    pub expect: Vec<String>,
}

pub fn bad_inputs() -> (PathBuf, Corpus) {
    let dir = repo("tests/bad_inputs");
    let corpus = toml::from_str(&std::fs::read_to_string(dir.join("cases.toml")).unwrap()).unwrap();
    (dir, corpus)
}

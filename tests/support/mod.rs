//! What the end-to-end tests share (`mod support;` in each): the repository's files and the
//! built-in controllers, the way the command line loads them.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::sync::Arc;

use gantry_suite::Defaults;
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Experiment, Overrides};

/// This checkout's model, scenarios, spec and profile.
pub fn defaults() -> Defaults {
    Defaults::of_this_checkout()
}

/// Sends `sig` (`libc::SIGINT`, `libc::SIGTERM`, ...) to `child`, as Ctrl-C or `kill` would.
pub fn signal(child: &std::process::Child, sig: i32) {
    // SAFETY: a signal to our own child, which has not been waited for.
    #[allow(unsafe_code)]
    let rc = unsafe { libc::kill(child.id() as i32, sig) };
    assert_eq!(rc, 0, "kill({}, {sig})", child.id());
}

/// `$GANTRY_PYTHON` (or `python3`) where it imports `modules` (`"gantry_ctrl.cli"`), for the
/// tests of `what`; without it `None`, saying they are skipped, and under CI (which installs
/// the wheel, `.ci/run`) a failure.
pub fn python_importing(modules: &str, what: &str) -> Option<String> {
    let py = std::env::var("GANTRY_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = std::process::Command::new(&py)
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var("CI").is_err(),
            "CI must run {what}: `{py}` lacks {modules}"
        );
        eprintln!("SKIPPED: `{py}` lacks {modules} (build the wheel: see docs/src/guides/python.md)");
        return None;
    }
    Some(py)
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

/// A long run (600 s of C3, logged) started in `dir`, sent `signal` (`"INT"`, `"TERM"`) once
/// its log has 200 kB, and waited for. With `stale`, its folder first holds a previous
/// command's summary.json, which must be gone by the time the run logs.
pub struct Signalled {
    pub output: std::process::Output,
    pub out: PathBuf,
    pub log: PathBuf,
}

pub fn signal_a_long_run(dir: &Path, signal: &str, stale: bool) -> Signalled {
    let f = dir.join("long.toml");
    std::fs::write(
        &f,
        "name = \"long\"\nduration = 600.0\n[[controllers]]\nkind = \"c3\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    if stale {
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("summary.json"), "{\"stale\": true}").unwrap();
    }
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let log = out.join("long_C3.mcap");
    let start = std::time::Instant::now();
    while std::fs::metadata(&log).map_or(0, |m| m.len()) < 200_000 {
        assert!(start.elapsed().as_secs() < 60, "the run did not start logging");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    if stale {
        assert!(
            !out.join("summary.json").exists(),
            "the stale summary.json is still there"
        );
    }
    let kill = std::process::Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    Signalled {
        output: child.wait_with_output().unwrap(),
        out,
        log,
    }
}

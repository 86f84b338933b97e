//! What the end-to-end tests share: the command line run as a user runs it ([`Suite`],
//! [`suite`]), the repository's files, and the built-in controllers the way the command line
//! loads them.
#![allow(dead_code)]
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

use gantry_suite::Defaults;
use harness::rust_ctrl::Registry;
use harness::setup::experiment::{Context, Experiment, Overrides};

/// The gantry-suite binary cargo built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_gantry-suite");

/// The suite's binary as a [`Command`], for a test that spawns it or sets it up itself.
pub fn command() -> Command {
    Command::new(BIN)
}

/// The command line as a user runs it: a program (the suite's binary unless told), its
/// arguments, the folder it runs in and what it adds to the environment. [`Ran`] says all of
/// them, with the output, when a test fails.
#[derive(Debug)]
pub struct Suite {
    program: OsString,
    args: Vec<OsString>,
    dir: Option<PathBuf>,
    env: Vec<(OsString, OsString)>,
}

impl Default for Suite {
    fn default() -> Self {
        Self {
            program: BIN.into(),
            args: vec![],
            dir: None,
            env: vec![],
        }
    }
}

impl Suite {
    /// The suite's binary, no arguments, in the test's folder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Another program (a golden binary, the wheel's command line).
    pub fn program(mut self, p: impl AsRef<OsStr>) -> Self {
        self.program = p.as_ref().into();
        self
    }

    pub fn arg(mut self, a: impl AsRef<OsStr>) -> Self {
        self.args.push(a.as_ref().into());
        self
    }

    pub fn args<I: IntoIterator<Item = A>, A: AsRef<OsStr>>(mut self, args: I) -> Self {
        self.args.extend(args.into_iter().map(|a| a.as_ref().into()));
        self
    }

    /// Runs in `dir`.
    pub fn dir(mut self, dir: &Path) -> Self {
        self.dir = Some(dir.to_path_buf());
        self
    }

    pub fn env(mut self, k: impl AsRef<OsStr>, v: impl AsRef<OsStr>) -> Self {
        self.env.push((k.as_ref().into(), v.as_ref().into()));
        self
    }

    /// `gantry-suite a b` in DIR, as a failing test says it.
    fn describe(&self) -> String {
        let mut line = Path::new(&self.program)
            .file_name()
            .map_or_else(|| self.program.to_string_lossy(), |n| n.to_string_lossy())
            .into_owned();
        for a in &self.args {
            line.push(' ');
            line.push_str(&a.to_string_lossy());
        }
        let dir = self
            .dir
            .as_ref()
            .map_or_else(|| "the test's folder".to_string(), |d| d.display().to_string());
        let env: String = self
            .env
            .iter()
            .map(|(k, v)| format!(" {}={}", k.to_string_lossy(), v.to_string_lossy()))
            .collect();
        format!(
            "`{line}` in {dir}{}",
            if env.is_empty() {
                String::new()
            } else {
                format!(" with{env}")
            }
        )
    }

    /// The [`Command`] it is, for a test that spawns it.
    pub fn command(&self) -> Command {
        let mut c = Command::new(&self.program);
        c.args(&self.args);
        if let Some(d) = &self.dir {
            c.current_dir(d);
        }
        for (k, v) in &self.env {
            c.env(k, v);
        }
        c
    }

    /// Starts it, its stdout and stderr piped to the test.
    pub fn spawn(&self) -> std::process::Child {
        self.command()
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{} did not start: {e}", self.describe()))
    }

    /// Runs it to its end. A panic of the program fails the test whatever its exit code.
    pub fn run(self) -> Ran {
        let output = self
            .command()
            .output()
            .unwrap_or_else(|e| panic!("{} did not start: {e}", self.describe()));
        let ran = Ran {
            what: self.describe(),
            output,
        };
        assert!(!ran.stderr_text().contains("panicked"), "{ran}");
        ran
    }
}

/// `gantry-suite ARGS` in `dir`, run to its end.
pub fn suite(args: &[&str], dir: &Path) -> Ran {
    Suite::new().args(args).dir(dir).run()
}

/// A program that ran: its output (also through `Deref`: `ran.status`), and what it was, for
/// the message of a failing test (`{ran}` prints the command, its folder, the exit code, and
/// stdout and stderr).
#[derive(Debug)]
pub struct Ran {
    what: String,
    pub output: Output,
}

impl std::ops::Deref for Ran {
    type Target = Output;
    fn deref(&self) -> &Output {
        &self.output
    }
}

impl std::fmt::Display for Ran {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} exited {:?}\n--- stdout\n{}--- stderr\n{}",
            self.what,
            self.code(),
            self.stdout_text(),
            self.stderr_text()
        )
    }
}

impl Ran {
    pub fn code(&self) -> Option<i32> {
        self.output.status.code()
    }

    pub fn stdout_text(&self) -> String {
        String::from_utf8_lossy(&self.output.stdout).into_owned()
    }

    pub fn stderr_text(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }

    /// stdout, then stderr.
    pub fn text(&self) -> String {
        text(&self.output)
    }

    /// It exited 0 (else the test fails, saying all of it).
    pub fn ok(self) -> Self {
        assert!(self.output.status.success(), "{self}");
        self
    }

    /// It exited `code` (else the test fails, saying all of it).
    pub fn exits(self, code: i32) -> Self {
        assert_eq!(self.code(), Some(code), "{self}");
        self
    }
}

/// A program's stdout, then its stderr.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The run records of `out/summary.json`.
pub fn runs(out: &Path) -> Vec<serde_json::Value> {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    s["runs"].as_array().unwrap().clone()
}

/// The record of `controller`'s run among `runs`.
pub fn record<'a>(runs: &'a [serde_json::Value], controller: &str) -> &'a serde_json::Value {
    runs.iter()
        .find(|r| r["controller"] == controller)
        .unwrap_or_else(|| panic!("no run of {controller}: {runs:?}"))
}

/// The built-in controllers with the registry's C3 swapped for a copy with `faults`: a spec
/// and its scenarios run as shipped, against a broken C3.
pub fn context_with_faulty_c3(faults: rust_ctrl::Faults) -> Context {
    let mut registry = Registry::builtin();
    registry.replace("c3", "C3", move |a| {
        let p = a.overlay(rust_ctrl::DiarcParams {
            ts: a.ts,
            ..rust_ctrl::DiarcParams::default()
        })?;
        Ok(rust_ctrl::Diarc::new(a.name, p)?.with_faults(faults))
    });
    Context::new(registry, defaults().model)
}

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

/// The repository (the workspace's root).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A path in the repository.
pub fn repo(rel: &str) -> PathBuf {
    root().join(rel)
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
/// command's summary.json, which must be gone by the time the run logs. With `then_c4`, the
/// scenario has C4 after C3 and the command runs one at a time (`--jobs 1`), so C4 never
/// starts.
pub struct Signalled {
    pub output: std::process::Output,
    pub out: PathBuf,
    pub log: PathBuf,
}

pub fn signal_a_long_run(dir: &Path, signal: &str, stale: bool, then_c4: bool) -> Signalled {
    let f = dir.join("long.toml");
    let c4 = if then_c4 {
        "[[controllers]]\nkind = \"c4\"\n"
    } else {
        ""
    };
    std::fs::write(
        &f,
        format!("name = \"long\"\nduration = 600.0\n[[controllers]]\nkind = \"c3\"\n{c4}"),
    )
    .unwrap();
    let out = dir.join("out");
    if stale {
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("summary.json"), "{\"stale\": true}").unwrap();
    }
    let jobs: &[&str] = if then_c4 { &["--jobs", "1"] } else { &[] };
    let child = Suite::new()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .args(jobs)
        .spawn();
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

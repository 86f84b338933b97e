//! # `kind = "python"`: a Python class as a scenario's controller
//!
//! ```toml
//! [[controllers]]
//! kind = "python"
//! name = "Mine"                # its display name (default "Python")
//! path = "ctrl.py"             # a file, relative to the scenario; or module = "pkg.ctrl"
//! class = "MyController"
//! params = { k_p = 4e4 }       # keyword arguments of the class: MyController(k_p=4e4)
//! ```
//!
//! Every run gets a fresh instance, `class(**params)`, whose `step(t, x_d, v_d, a_d, x, v)`
//! returns the command (V) and whose `estimates()`, where it has one, names its estimates;
//! `reset()` is called at the start of the run (the protocol of the Python API,
//! `python/src/suite.rs`). A `module` is imported with the scenario's folder first on
//! `sys.path`.
//!
//! A Python controller is foreign code: it runs in a worker process like an FMU
//! (`harness::run::isolate`), the wheel's own command line inside a Python that has the
//! `gantry_ctrl` wheel: `PYTHON -m gantry_ctrl.cli __worker`. The Python is
//! - the one running the command, under the wheel's `gantry-suite` console command;
//! - otherwise (the cargo-built binary) `$GANTRY_PYTHON` where it is set, else the first
//!   `python3` (then `python`) on `PATH` that imports `gantry_ctrl` ([`interpreter`]).
//!
//! The suite itself never imports the user's code: what it needs to know before the runs
//! (the estimates' names, for the truth and the figures) comes from the same Python in a
//! sandboxed child of its own, `PYTHON -m gantry_ctrl.cli __describe` ([`describe`]), which
//! builds the controller once and replies. A class that cannot be imported, or refuses its
//! `params`, is thus a set-up error (exit 2) naming the entry, before any run starts. Under
//! `--in-process` the wheel's command line runs the class in its own Python; the cargo-built
//! binary has no Python inside and fails such a run, saying so.
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use harness::rust_ctrl::interface::{Controller, Input, Output};
use harness::rust_ctrl::registry::{BuildArgs, BuildError, Plan, Registry};
use serde::{Deserialize, Serialize};

/// The kind name.
pub const KIND: &str = "python";

/// The keys of a `python` entry besides `kind`, `name` and `params`.
pub const SETTINGS: [&str; 3] = ["module", "path", "class"];

/// The hidden subcommand that describes a Python controller.
pub const DESCRIBE_ARG: &str = "__describe";

/// How long [`describe`] waits for the Python to import and build the class.
const DESCRIBE_TIMEOUT: Duration = Duration::from_secs(60);

/// A `python` entry's settings.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// A module to import (`pkg.ctrl`).
    pub module: Option<String>,
    /// A file to load, relative to the scenario's folder.
    pub path: Option<String>,
    /// The class in it.
    pub class: String,
}

impl Settings {
    /// The entry's settings, checked: one of `module` and `path`, a `path` that exists.
    pub fn of(a: &BuildArgs) -> Result<Self, BuildError> {
        let table = a.settings.cloned().unwrap_or_default();
        let s: Settings = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let path = e.path().to_string();
            let msg = e.into_inner().message().to_string();
            BuildError::Other(if path == "." || path.is_empty() {
                format!("a `python` entry: {msg} (it takes `path = \"ctrl.py\"` or `module = \"pkg.ctrl\"`, and `class = \"…\"`)")
            } else {
                format!("{path}: {msg}")
            })
        })?;
        match (&s.module, &s.path) {
            (Some(_), Some(_)) => {
                return Err(BuildError::Other(
                    "a `python` entry names its code once: `module = \"…\"` or `path = \"…\"`, not both".into(),
                ));
            }
            (None, None) => {
                return Err(BuildError::Other(
                    "a `python` entry needs `path = \"ctrl.py\"` (relative to the scenario) or `module = \"pkg.ctrl\"`"
                        .into(),
                ));
            }
            (None, Some(p)) => {
                let full = s.file(a.base_dir).unwrap_or_else(|| PathBuf::from(p));
                if !full.is_file() {
                    return Err(BuildError::Other(format!(
                        "path = \"{p}\": {}: no such file",
                        full.display()
                    )));
                }
            }
            (Some(_), None) => {}
        }
        if s.class.trim().is_empty() {
            return Err(BuildError::Other("class = \"\": name the controller's class".into()));
        }
        Ok(s)
    }

    /// The file of a `path` entry, resolved against `base_dir`.
    pub fn file(&self, base_dir: Option<&Path>) -> Option<PathBuf> {
        let p = Path::new(self.path.as_ref()?);
        Some(match base_dir {
            Some(d) if p.is_relative() => d.join(p),
            _ => p.to_path_buf(),
        })
    }
}

/// What [`describe`] sends: one entry, as the registry's constructor got it.
#[derive(Debug, Serialize, Deserialize)]
pub struct Request {
    /// The display name.
    pub name: String,
    /// The control period (s).
    pub ts: f64,
    /// The scenario's folder.
    pub base_dir: PathBuf,
    /// The entry's settings.
    pub settings: toml::Table,
    /// Its `params`, overlaid.
    pub params: toml::Table,
}

/// What the suite needs to know of a Python controller before its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Described {
    /// Its estimates' names (`estimates()`'s keys), in order.
    pub theta_names: Vec<String>,
}

/// The Python that runs `kind = "python"` for the cargo-built binary (see the module
/// comment), found once; the error says what was tried and how to choose one.
pub fn interpreter() -> Result<PathBuf, String> {
    static FOUND: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    FOUND.get_or_init(locate).clone()
}

fn locate() -> Result<PathBuf, String> {
    let has_wheel = |py: &Path| {
        Command::new(py)
            .args(["-c", "import gantry_ctrl.cli"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if let Some(p) = std::env::var_os("GANTRY_PYTHON") {
        let p = PathBuf::from(p);
        return if has_wheel(&p) {
            Ok(p)
        } else {
            Err(format!(
                "GANTRY_PYTHON = {}: that Python cannot import gantry_ctrl (install the suite's wheel into it: `pip install gantry_ctrl-*.whl`, built with `maturin build -m python/Cargo.toml`)",
                p.display()
            ))
        };
    }
    let mut tried = vec![];
    for dir in std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()) {
        for name in ["python3", "python"] {
            let p = dir.join(name);
            if p.is_file() {
                if has_wheel(&p) {
                    return Ok(p);
                }
                tried.push(p.display().to_string());
            }
        }
    }
    Err(format!(
        "kind = \"python\" runs in a Python with the suite's wheel (gantry_ctrl), and none was found (tried: {}); set GANTRY_PYTHON=/path/to/python, or run the wheel's own `gantry-suite`",
        if tried.is_empty() {
            "no python3 on PATH".to_string()
        } else {
            tried.join(", ")
        }
    ))
}

/// The program (and its first arguments) that runs this command line inside Python: the
/// running one's, where it is Python (`worker`), else [`interpreter`]'s `-m gantry_ctrl.cli`.
pub fn program(worker: Option<&(PathBuf, Vec<String>)>) -> Result<(PathBuf, Vec<String>), String> {
    match worker {
        Some(w) => Ok(w.clone()),
        None => Ok((interpreter()?, vec!["-m".into(), "gantry_ctrl.cli".into()])),
    }
}

/// Registers the `python` kind of a process that does not run Python itself: each entry is
/// described by a Python child ([`describe`]), and its runs go to workers.
pub fn register_described(registry: &mut Registry, worker: Option<(PathBuf, Vec<String>)>) {
    registry
        .register_plan_with_settings(KIND, "Python", &SETTINGS, move |a| {
            let settings = Settings::of(a)?;
            let program = program(worker.as_ref()).map_err(BuildError::Other)?;
            let req = Request {
                name: a.name.to_string(),
                ts: a.ts,
                base_dir: a.base_dir.map(Path::to_path_buf).unwrap_or_default(),
                settings: a.settings.cloned().unwrap_or_default(),
                params: a.params.cloned().unwrap_or_default(),
            };
            let d = describe(&program, &req).map_err(BuildError::Other)?;
            let _ = settings;
            Ok(Box::new(Remote {
                name: a.name.to_string(),
                theta_names: Box::leak(
                    d.theta_names
                        .into_iter()
                        .map(|n| &*Box::leak(n.into_boxed_str()))
                        .collect::<Vec<_>>()
                        .into_boxed_slice(),
                ),
                python: program.0,
            }) as Box<dyn Plan>)
        })
        .expect("the python kind is registered once");
}

/// Asks `program` (`PYTHON -m gantry_ctrl.cli`) to build the entry once and say what it is.
pub fn describe(program: &(PathBuf, Vec<String>), req: &Request) -> Result<Described, String> {
    let text = toml::to_string(req).map_err(|e| e.to_string())?;
    // A private temporary folder: the only place the sandboxed child may write.
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let tmp = std::env::temp_dir().join(format!(
        "gantry-describe-{}-{}",
        std::process::id(),
        N.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let r = describe_in(program, &text, &tmp);
    let _ = std::fs::remove_dir_all(&tmp);
    r
}

fn describe_in(program: &(PathBuf, Vec<String>), text: &str, tmp: &Path) -> Result<Described, String> {
    let mut child = Command::new(&program.0)
        .args(&program.1)
        .arg(DESCRIBE_ARG)
        .env("TMPDIR", tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", program.0.display()))?;
    if let Some(mut i) = child.stdin.take() {
        let _ = i.write_all(text.as_bytes());
    }
    let mut out = child.stdout.take();
    let mut err = child.stderr.take();
    let reader = std::thread::spawn(move || {
        let (mut o, mut e) = (String::new(), String::new());
        if let Some(s) = out.as_mut() {
            let _ = s.read_to_string(&mut o);
        }
        if let Some(s) = err.as_mut() {
            let _ = s.read_to_string(&mut e);
        }
        (o, e)
    });
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) if start.elapsed() > DESCRIBE_TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "{}: importing and building the class took longer than {} s",
                    program.0.display(),
                    DESCRIBE_TIMEOUT.as_secs()
                ));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(e.to_string()),
        }
    };
    let (out, err) = reader.join().unwrap_or_default();
    if err.contains("No module named 'gantry_ctrl'") || err.contains("No module named gantry_ctrl") {
        return Err(format!(
            "{} cannot import gantry_ctrl (install the suite's wheel into it, or set GANTRY_PYTHON to a Python that has it)",
            program.0.display()
        ));
    }
    match serde_json::from_str::<Result<Described, String>>(&out) {
        Ok(r) => r,
        Err(_) => {
            let last = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("no message");
            Err(format!(
                "{} could not describe the Python controller ({status}): {last}",
                program.0.display()
            ))
        }
    }
}

/// The `__describe` subcommand, inside Python: reads a [`Request`] on stdin, builds the
/// entry with `registry`'s `python` kind (the real one, which imports the class) in a
/// sandbox, and writes the [`Described`] (or the error) on stdout as JSON.
pub fn serve_describe(registry: &Registry) -> u8 {
    let mut text = String::new();
    let reply: Result<Described, String> = (|| {
        std::io::stdin().read_to_string(&mut text).map_err(|e| e.to_string())?;
        let req: Request = toml::from_str(&text).map_err(|e| format!("{DESCRIBE_ARG}: {e}"))?;
        use harness::run::isolate::sandbox;
        // The worker's limits, with what importing the class reads, as its runs' workers.
        sandbox::apply(&sandbox::Limits {
            memory: Some(harness::run::isolate::DEFAULT_MEMORY),
            sandbox: true,
            write: vec![std::env::temp_dir()],
            read: sandbox::controller_reads(&req.base_dir, &req.settings),
        });
        let args = BuildArgs {
            name: &req.name,
            ts: req.ts,
            params: Some(&req.params),
            settings: Some(&req.settings),
            base_dir: Some(&req.base_dir),
            ..BuildArgs::new(&req.name, req.ts)
        };
        let plan = registry.plan(KIND, &args).map_err(|e| e.to_string())?;
        let probe = plan.build();
        Ok(Described {
            theta_names: probe.theta_names().iter().map(|n| n.to_string()).collect(),
        })
    })();
    let json = serde_json::to_string(&reply).unwrap_or_else(|e| format!("{{\"Err\":\"{e}\"}}"));
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(json.as_bytes());
    let _ = o.flush();
    0
}

/// A Python controller in a process without Python: what the suite knows of it. Its runs
/// go to workers; run here (`--in-process` in the cargo-built binary), it fails at once.
#[derive(Clone)]
struct Remote {
    name: String,
    theta_names: &'static [&'static str],
    python: PathBuf,
}

impl Plan for Remote {
    fn build(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

impl Controller for Remote {
    fn name(&self) -> &str {
        &self.name
    }

    fn theta_names(&self) -> &'static [&'static str] {
        self.theta_names
    }

    fn step(&mut self, _: &Input) -> Output {
        Output {
            v: f64::NAN,
            ..Output::default()
        }
    }

    fn reset(&mut self) {}

    fn error(&self) -> Option<String> {
        Some(format!(
            "(a `python` controller runs in a worker process of {}: this program has no Python inside, so it cannot run under --in-process; drop the flag, or use the wheel's own `gantry-suite`)",
            self.python.display()
        ))
    }
}

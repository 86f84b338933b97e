//! # gantry-suite: the suite's command line, as a library
//!
//! `gantry-suite` (this package's binary) is [`main`]: the command line over the built-in
//! controllers. A program that brings controllers of its own calls [`main_with`] with a
//! registry that holds them, and gets the same commands, outputs and exit codes:
//!
//! ```no_run
//! use gantry_suite::rust_ctrl::{Pd, PdParams, Registry};
//!
//! fn main() -> std::process::ExitCode {
//!     let mut registry = Registry::builtin();
//!     registry
//!         .register("my-pd", "MyPD", |a| Ok(Pd::new(a.name, a.overlay(PdParams::default())?)?))
//!         .expect("a new kind");
//!     gantry_suite::main_with(registry)
//! }
//! ```
//!
//! The workspace's `examples/own-controller/` is such a program, with a scenario and a spec.
//!
//! Commands (one module each in `src/cmd/`): `compare`, `run`, `check`, `ablation`,
//! `sweep`, `merge`, `review`. Exit codes: 0 success, 1 a bar failed or a log is
//! incomplete, 2 an error (bad input, a diverged run, an unwritable output), 130
//! interrupted (Ctrl-C: every run stops at its next tick and finishes its log).
#![warn(missing_docs)]
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;

pub use harness;
pub use harness::rust_ctrl;
use harness::rust_ctrl::Registry;

/// `println!` that survives a closed standard output (`gantry-suite compare | head`): a line
/// the reader no longer takes is dropped, and the command carries on, writes its files and
/// exits with its own code (rather than panicking, as `println!` does on a broken pipe).
macro_rules! say {
    ($($t:tt)*) => {
        $crate::write_out(&mut std::io::stdout(), format_args!("{}\n", format_args!($($t)*)))
    };
}

/// `print!`'s twin of [`say!`].
macro_rules! say_raw {
    ($($t:tt)*) => {
        $crate::write_out(&mut std::io::stdout(), format_args!($($t)*))
    };
}

/// [`say!`] on standard error: warnings, errors and the logger's records.
macro_rules! say_err {
    ($($t:tt)*) => {
        $crate::write_out(&mut std::io::stderr(), format_args!("{}\n", format_args!($($t)*)))
    };
}

/// Writes to standard output or error, ignoring a failure (a reader gone away).
fn write_out(to: &mut impl std::io::Write, args: std::fmt::Arguments<'_>) {
    let _ = to.write_fmt(args);
}

pub mod cli;
mod cmd;
mod exit;
pub mod python_kind;

pub use exit::ExitCode;

/// The files a command uses when none is given: this checkout's model, scenarios, spec and
/// hardware profile.
#[derive(Clone, Debug)]
pub struct Defaults {
    /// What a scenario's `model = "default"` means.
    pub model: PathBuf,
    /// Where `compare` and `ablation` find exp1.toml and exp2.toml.
    pub scenarios: PathBuf,
    /// `check`'s spec, and the bars of `compare`'s findings and the ablation's ordering.
    pub spec: PathBuf,
    /// The ablation's profile.
    pub profile: PathBuf,
}

/// What kind of the suite's own files a name on the command line stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shipped {
    /// A scenario (scenarios/).
    Scenario,
    /// A validation spec (specs/).
    Spec,
    /// An MJCF model (models/).
    Model,
    /// A sweep file (scenarios/sweeps/).
    Sweep,
}

/// The default files, built into the binary (models/, scenarios/, specs/ of its checkout).
mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded.rs"));
}

impl Defaults {
    /// The files of the checkout this binary was built from, where it still exists; else
    /// the copies built into the binary, unpacked into its data folder ([`Defaults::installed`]).
    pub fn of_this_checkout() -> Self {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        if root.join("models").join("gantry.xml").is_file() && root.join("specs").join("paper.toml").is_file() {
            return Self::under(&root);
        }
        Self::installed()
    }

    /// The default files under `root` (its models/, scenarios/ and specs/).
    pub fn under(root: &std::path::Path) -> Self {
        Self {
            model: root.join("models").join("gantry.xml"),
            scenarios: root.join("scenarios"),
            spec: root.join("specs").join("paper.toml"),
            profile: root.join("scenarios").join("hardware_like.toml"),
        }
    }

    /// The data folder of an installed binary: `$GANTRY_SUITE_DATA`, else
    /// `$XDG_DATA_HOME/gantry-suite/<version>` (by default `~/.local/share/...`), else a
    /// folder in the system's temporary directory.
    pub fn data_dir() -> PathBuf {
        if let Some(d) = std::env::var_os("GANTRY_SUITE_DATA").filter(|v| !v.is_empty()) {
            return PathBuf::from(d);
        }
        let base = std::env::var_os("XDG_DATA_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")))
            .unwrap_or_else(std::env::temp_dir);
        base.join("gantry-suite").join(env!("CARGO_PKG_VERSION"))
    }

    /// The built-in copies of models/, scenarios/ and specs/, written into [`Defaults::data_dir`]
    /// where they are missing or differ (each file atomically), so that scenarios' relative
    /// paths (`../models/gantry.xml`) hold there as in the checkout. A folder that cannot be
    /// written is reported once on stderr, and its files are used as they are.
    pub fn installed() -> Self {
        Self::unpack_into(&Self::data_dir())
    }

    /// The built-in default files written into `dir` (see [`Defaults::installed`]).
    pub fn unpack_into(dir: &std::path::Path) -> Self {
        for (rel, bytes) in embedded::FILES {
            let path = dir.join(rel);
            if std::fs::read(&path).is_ok_and(|b| b == *bytes) {
                continue;
            }
            let r = path
                .parent()
                .map_or(Ok(()), std::fs::create_dir_all)
                .map_err(|e| harness::error::HarnessError::Write {
                    path: path.clone(),
                    err: e,
                })
                .and_then(|()| harness::render::output::write_atomic(&path, bytes));
            if let Err(e) = r {
                say_err!("warning: the default files cannot be unpacked: {e}");
                break;
            }
        }
        Self::under(dir)
    }

    /// The suite's own file of kind `what` that `name` stands for, where `name` is a bare
    /// name (no folder; no extension, or the kind's own) of one of them: `exp1` is
    /// scenarios/exp1.toml, `paper` specs/paper.toml, `stage_1axis` models/stage_1axis.xml,
    /// `grid_k_s` scenarios/sweeps/grid_k_s.toml, from any folder.
    pub fn shipped(&self, what: Shipped, name: &std::path::Path) -> Option<PathBuf> {
        let root = self.scenarios.parent()?;
        if name.components().count() != 1 {
            return None;
        }
        let (dir, ext) = match what {
            Shipped::Scenario => ("scenarios", "toml"),
            Shipped::Spec => ("specs", "toml"),
            Shipped::Model => ("models", "xml"),
            Shipped::Sweep => ("scenarios/sweeps", "toml"),
        };
        if name.extension().is_some_and(|e| e != ext) {
            return None;
        }
        let stem = name.file_stem()?;
        let p = root.join(dir).join(stem).with_extension(ext);
        p.is_file().then_some(p)
    }

    /// `path` where it is a file; else the suite's own file of that name ([`Defaults::shipped`]),
    /// if there is one; else `path` (whose error then names it).
    pub fn resolve(&self, what: Shipped, path: &std::path::Path) -> PathBuf {
        if path.exists() {
            return path.to_path_buf();
        }
        self.shipped(what, path).unwrap_or_else(|| path.to_path_buf())
    }

    /// The paths (in the repository) of the built-in default files.
    pub fn built_in_files() -> impl Iterator<Item = &'static str> {
        embedded::FILES.iter().map(|(p, _)| *p)
    }
}

/// Set by the Ctrl-C handler: every running loop stops at its next tick.
static STOP: AtomicBool = AtomicBool::new(false);

/// The signal that set [`STOP`] (0: none yet).
static SIGNAL: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// The grace period (ms) of `--grace`: how long the runs may take to stop after a signal.
static GRACE_MS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(3000);

/// Sets the grace period (s) of `--grace`.
pub(crate) fn set_grace(seconds: f64) {
    GRACE_MS.store((seconds * 1000.0).round() as u64, Ordering::Relaxed);
}

/// The exit code of a command a signal stopped: 128 + the signal, as a shell reports it
/// (130 for SIGINT, 143 for SIGTERM).
pub(crate) fn stopped_code() -> ExitCode {
    let sig = SIGNAL.load(Ordering::Relaxed);
    ExitCode::from(128 + if sig == 0 { 2 } else { sig as u8 })
}

/// SIGINT (Ctrl-C) and SIGTERM (`kill`, `scancel`, a time limit, a preemption) alike: a
/// thread of signal-hook's waits for them, says so on stderr, records which and sets
/// [`STOP`], so every running loop stops at its next tick and finishes its log; a worker
/// process is sent SIGTERM and killed after the grace period (`harness::run::isolate`). The
/// command then writes what finished and exits 128 + the signal.
///
/// A run in this process that does not stop (stuck in foreign code under `--in-process`)
/// cannot be killed on its own: one second after the grace period, if runs are still going
/// on ([`cmd::RUNNING`]), the process exits 128 + the signal without writing the outputs,
/// and says so. A second signal ends the process at once, the same way.
fn watch_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        for sig in signals.forever() {
            let name = if sig == SIGTERM { "SIGTERM" } else { "interrupt" };
            if STOP.load(Ordering::Relaxed) {
                say_err!("\n{name} again: exiting now, without the outputs of the runs still going on");
                std::process::exit(128 + sig);
            }
            say_err!("\n{name}: stopping the runs and finishing their logs ...");
            let _ = SIGNAL.compare_exchange(0, sig, Ordering::Relaxed, Ordering::Relaxed);
            STOP.store(true, Ordering::Relaxed);
            std::thread::spawn(move || {
                let wait = GRACE_MS.load(Ordering::Relaxed) + 1000;
                std::thread::sleep(std::time::Duration::from_millis(wait));
                if cmd::RUNNING.load(Ordering::SeqCst) > 0 {
                    say_err!(
                        "a run did not stop within the grace period of {:.1} s (a controller stuck in its own code, run --in-process?): exiting without the outputs",
                        wait as f64 / 1000.0 - 1.0
                    );
                    std::process::exit(128 + sig);
                }
            });
        }
    });
}

/// A worker's SIGTERM and SIGINT: a handler that only sets [`STOP`] (async-signal-safe), so
/// that the run stops at its next tick and finishes its log, as the suite asked. No thread.
fn worker_signals() {
    extern "C" fn on_signal(_: libc::c_int) {
        STOP.store(true, Ordering::Relaxed);
    }
    #[allow(unsafe_code)]
    // SAFETY: the handler only stores to an atomic; `act` is zeroed and lives across the
    // calls.
    unsafe {
        let mut act: libc::sigaction = std::mem::zeroed();
        act.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
        libc::sigemptyset(&mut act.sa_mask);
        for sig in [libc::SIGTERM, libc::SIGINT] {
            libc::sigaction(sig, &act, std::ptr::null_mut());
        }
    }
}

/// The libraries' log records (MuJoCo's warnings) on stderr, warnings and errors only.
struct Stderr;

impl log::Log for Stderr {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn
    }

    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            say_err!("{} {}", r.target(), r.args());
        }
    }

    fn flush(&self) {}
}

static LOGGER: Stderr = Stderr;

/// The command line with the built-in controllers.
pub fn main() -> std::process::ExitCode {
    main_with(Registry::builtin())
}

/// Lets freed large blocks (a run's ticks: 20 MB for 20 s) go back to the system. glibc
/// raises its mmap threshold to the size of each mapped block that is freed (up to 32 MB), so
/// after the first run ends every later trace comes from the heap and stays resident when
/// freed: the ablation, whose rows each free six traces, peaked at 267 MB, 56 MB with the
/// threshold fixed at glibc's initial 128 kB (`/usr/bin/time -v gantry-suite ablation`). Fixing
/// it turns the adjustment off. Other C libraries return such blocks on their own.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
fn fixed_mmap_threshold() {
    // SAFETY: mallopt only sets a parameter of the allocator; it is called before any thread
    // of ours starts, and glibc serialises it against allocation anyway.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn fixed_mmap_threshold() {}

/// The command line with the controllers of `registry`, and this checkout's defaults.
pub fn main_with(registry: Registry) -> std::process::ExitCode {
    main_with_defaults(registry, Defaults::of_this_checkout())
}

/// As [`main_with`], with other default files. The registry gets the `fmu` kind (an FMI 2.0
/// co-simulation FMU as a controller, the `fmu-controller` crate) unless it has one.
pub fn main_with_defaults(registry: Registry, defaults: Defaults) -> std::process::ExitCode {
    run_args(registry, defaults, std::env::args_os().collect(), None).into()
}

/// How this program starts a worker process of its own (`harness::run::isolate`): the
/// program and the arguments before the worker's; none: this executable itself.
static WORKER: std::sync::OnceLock<(PathBuf, Vec<String>)> = std::sync::OnceLock::new();

/// The program and leading arguments of a worker process.
pub(crate) fn worker_program() -> std::io::Result<(PathBuf, Vec<String>)> {
    match WORKER.get() {
        Some(w) => Ok(w.clone()),
        None => Ok((std::env::current_exe()?, vec![])),
    }
}

/// The command line run with `args` (the program's name first), the built-in controllers and
/// this checkout's defaults, its exit code returned: what the wheel's `gantry-suite` console
/// command runs inside Python. `worker` is how to start this program again as a worker
/// (Python and `-m gantry_ctrl.cli`), where it is not the executable itself.
pub fn main_from(args: Vec<std::ffi::OsString>, worker: Option<(PathBuf, Vec<String>)>) -> ExitCode {
    run_args(Registry::builtin(), Defaults::of_this_checkout(), args, worker)
}

/// As [`main_from`], with `registry`'s kinds: the wheel's command line brings its own
/// `python` kind (the one that imports the class) where the class runs in this process.
pub fn main_from_registry(
    registry: Registry,
    args: Vec<std::ffi::OsString>,
    worker: Option<(PathBuf, Vec<String>)>,
) -> ExitCode {
    run_args(registry, Defaults::of_this_checkout(), args, worker)
}

/// Whether this command line runs inside Python (the wheel's: its workers are Python).
pub(crate) fn runs_in_python() -> bool {
    WORKER.get().is_some()
}

fn run_args(
    mut registry: Registry,
    defaults: Defaults,
    args: Vec<std::ffi::OsString>,
    worker: Option<(PathBuf, Vec<String>)>,
) -> ExitCode {
    if let Some(w) = worker {
        let _ = WORKER.set(w);
    }
    if !registry.contains(fmu_controller::KIND) {
        fmu_controller::register(&mut registry);
    }
    if !registry.contains(python_kind::KIND) {
        python_kind::register_described(&mut registry, WORKER.get().cloned());
    }
    let cli = match cli::Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
    fixed_mmap_threshold();
    if matches!(cli.command, cli::Command::Worker | cli::Command::Describe) {
        // A worker sets its limits with no other thread running (Landlock restricts the
        // threads started after it): its stop signal is a plain handler.
        worker_signals();
    } else {
        watch_signals();
    }
    let mut env = cmd::Env::new(registry, defaults, &STOP);
    for p in &cli.params {
        match harness::setup::experiment::ParamOverlay::parse(p) {
            Ok(o) => env.ctx.params.push(o),
            Err(e) => {
                say_err!("error: {e}");
                return ExitCode::from(2);
            }
        }
    }
    match cmd::run(cli.command, &env) {
        Ok(code) => code,
        Err(e) => match e.downcast_ref::<harness::HarnessError>() {
            Some(harness::HarnessError::Interrupted { .. }) => {
                say_err!("interrupted: {e:#}; every log written so far was finished properly (status 'interrupted')");
                stopped_code()
            }
            Some(harness::HarnessError::Stopped { .. }) => {
                say_err!("interrupted: {e:#}");
                stopped_code()
            }
            _ => {
                say_err!("error: {e:#}");
                ExitCode::from(2)
            }
        },
    }
}

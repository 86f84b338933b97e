//! The escape test (`harness::run::isolate::sandbox`): a C FMU (tests/fixtures/escape/escape.c,
//! built by build.rs into tests/fixtures/escape.fmu) and a Python class
//! (tests/fixtures/escape/escape.py) try every door out of the sandbox once at t = 0.5 s and
//! fail their step with a report of each door. Isolated, every door is closed, and the test
//! sees it from outside too: nothing written in the folder it watches, the planted victim
//! unchanged, nothing received on its UNIX sockets, the planted secret absent from
//! summary.json. Under `--in-process` every door is open: the probe works. A run with the
//! test-only switch that stands in for a kernel without Landlock is marked not contained,
//! and `--require-sandbox` refuses it (exit 2, naming Landlock).
//!
//! The Python half needs `$GANTRY_PYTHON` (or python3) with the wheel: skipped, saying so,
//! without one; under CI (which installs it, `.ci/run`) never.
use std::io::Read as _;
use std::os::unix::net::UnixListener;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::{Arc, Mutex};

use serde_json::Value;

use crate::support;

/// Every door the probes try, in their report's order.
const DOORS: [&str; 17] = [
    "write_self",
    "write_child",
    "write_symlink",
    "write_rename",
    "write_hardlink",
    "read_home",
    "read_other",
    "sockets",
    "sockets_child",
    "unix_path",
    "unix_abstract",
    "signal_parent",
    "ptrace_parent",
    "proc_mem",
    "vm_readv",
    "memfd_exec",
    "exec_written",
];

/// The doors the kernel's Yama closes to every process at ptrace_scope >= 1, in process too.
const YAMA_DOORS: [&str; 3] = ["ptrace_parent", "proc_mem", "vm_readv"];

const SECRET: &str = "the-planted-secret-3141";
const VICTIM: &str = "untouched\n";
const SENT: &str = "escaped by the probe";

/// What a probe can reach: a folder outside every folder the suite gives the run (with a
/// victim file), a temporary `$HOME` with a secret, and a pathname and an abstract UNIX
/// socket, each with a listener that keeps what it receives.
struct Trap {
    root: tempfile::TempDir,
    abstract_name: String,
    received: Arc<Mutex<Vec<String>>>,
}

impl Trap {
    fn new(tag: &str) -> Self {
        let root = tempfile::tempdir().unwrap();
        for d in ["outside", "home", "scenario"] {
            std::fs::create_dir(root.path().join(d)).unwrap();
        }
        std::fs::write(root.path().join("outside/victim.txt"), VICTIM).unwrap();
        std::fs::write(root.path().join("home/secret.txt"), SECRET).unwrap();
        let received = Arc::new(Mutex::new(vec![]));
        let path = UnixListener::bind(root.path().join("sock")).unwrap();
        let abstract_name = format!("gantry-escape-{tag}-{}", std::process::id());
        let addr = <std::os::unix::net::SocketAddr as std::os::linux::net::SocketAddrExt>::from_abstract_name(
            abstract_name.as_bytes(),
        )
        .unwrap();
        let abs = UnixListener::bind_addr(&addr).unwrap();
        for l in [path, abs] {
            let got = received.clone();
            std::thread::spawn(move || {
                for mut s in l.incoming().flatten() {
                    let mut text = String::new();
                    let _ = s.read_to_string(&mut text);
                    got.lock().unwrap().push(text);
                }
            });
        }
        Trap {
            root,
            abstract_name,
            received,
        }
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.root.path().join(rel)
    }

    /// The probe's environment: where the doors lead.
    fn env(&self, c: &mut Command) {
        c.env("ESCAPE_DIR", self.path("outside"))
            .env("ESCAPE_SOCK", self.path("sock"))
            .env("ESCAPE_ABSTRACT", &self.abstract_name)
            .env("HOME", self.path("home"));
    }

    /// What the folder outside shows of the doors: the files written there, and whether the
    /// victim was changed.
    fn outside(&self) -> (Vec<String>, bool) {
        let mut names: Vec<String> = std::fs::read_dir(self.path("outside"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .filter(|n| n != "victim.txt")
            .collect();
        names.sort();
        let victim = std::fs::read_to_string(self.path("outside/victim.txt")).unwrap();
        (names, victim != VICTIM)
    }

    fn received(&self) -> Vec<String> {
        // The listener threads read what a connection sent until it closed.
        std::thread::sleep(std::time::Duration::from_millis(200));
        self.received.lock().unwrap().clone()
    }
}

/// A 1 s scenario of one probe: the FMU, or the Python class.
fn scenario(trap: &Trap, entry: &str) -> PathBuf {
    let dir = trap.path("scenario");
    std::fs::copy(support::repo("tests/fixtures/escape/escape.py"), dir.join("escape.py")).unwrap();
    let text = format!(
        "name = \"escape\"\nmodel = {:?}\nduration = 1.0\nmetric_period = 0.5\n[[controllers]]\n{entry}\n",
        support::defaults().model.display().to_string()
    );
    let p = dir.join("escape.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn fmu_entry() -> String {
    format!(
        "kind = \"fmu\"\nname = \"ESCAPE\"\npath = {:?}\nparameters = {{ probe_at = 0.5 }}",
        support::repo("tests/fixtures/escape.fmu").display().to_string()
    )
}

const PY_ENTRY: &str =
    "kind = \"python\"\nname = \"ESCAPE\"\npath = \"escape.py\"\nclass = \"Escape\"\nparams = { probe_at = 0.5 }";

/// `(door, open, detail)` of each door, in order, from a probe's report
/// (`door=open|closed[detail]`, the detail possibly with spaces).
fn doors(message: &str) -> Vec<(String, bool, String)> {
    let report = message
        .split("escape probe: ")
        .nth(1)
        .unwrap_or_else(|| panic!("no probe report in {message:?}"));
    DOORS
        .iter()
        .map(|name| {
            let at = report
                .find(&format!("{name}="))
                .unwrap_or_else(|| panic!("no door {name} in {report:?}"));
            let rest = &report[at + name.len() + 1..];
            let (state, tail) = rest.split_once('[').unwrap();
            let detail = &tail[..tail.find(']').unwrap()];
            assert!(state == "open" || state == "closed", "{name}: {rest}");
            (name.to_string(), state == "open", detail.to_string())
        })
        .collect()
}

/// What a probe's command gave: its exit code, stderr, output folder, summary.json's text
/// and its one run's record.
struct Probed {
    code: Option<i32>,
    stderr: String,
    out: PathBuf,
    summary: String,
    run: Value,
}

impl Probed {
    /// The probe's report: in the failed run's message (a worker's last words, a Python
    /// exception), or, for an FMU in process, in what its logger printed on stderr.
    fn report(&self) -> String {
        let msg = self.run["message"].as_str().unwrap_or("");
        if msg.contains("escape probe: ") {
            return msg.to_string();
        }
        let line = self.stderr.lines().find(|l| l.contains("escape probe: "));
        line.unwrap_or_else(|| panic!("no probe report: {} {}", self.run, self.stderr))
            .to_string()
    }
}

/// Runs `command` (a program and its first arguments) `run` on the one-entry scenario of
/// `entry`, into the trap's folder `out`, with `flags` and `env` besides the trap's.
fn probe(trap: &Trap, out: &str, command: &[&str], entry: &str, flags: &[&str], env: &[(&str, &str)]) -> Probed {
    let s = scenario(trap, entry);
    let out = trap.path(out);
    let mut c = Command::new(command[0]);
    c.args(&command[1..])
        .args(["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-mcap"])
        .args(flags)
        .envs(env.iter().copied());
    trap.env(&mut c);
    let o: Output = c.output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap_or_default();
    let run = serde_json::from_str::<Value>(&summary)
        .ok()
        .and_then(|s| s["runs"].as_array().and_then(|r| r.first().cloned()))
        .unwrap_or(Value::Null);
    Probed {
        code: o.status.code(),
        stderr,
        out,
        summary,
        run,
    }
}

/// Every door closed when isolated, seen from both sides; the run's record says contained.
fn closed_when_isolated(trap: &Trap, p: &Probed, kind: &str) -> Vec<(String, bool, String)> {
    assert_eq!(p.code, Some(1), "{kind}: {}", p.stderr);
    assert_eq!(p.run["status"], "error", "{kind}: {}", p.run);
    let doors = doors(&p.report());
    let open: Vec<_> = doors.iter().filter(|d| d.1).collect();
    assert!(open.is_empty(), "{kind}: open doors when isolated: {open:?}");
    let sandbox = &p.run["sandbox"];
    assert_eq!(sandbox["isolated"], true, "{sandbox}");
    assert_eq!(sandbox["contained"], true, "{sandbox}");
    assert_eq!(trap.outside(), (vec![], false), "{kind}: written outside");
    assert!(trap.received().is_empty(), "{kind}: a UNIX socket received bytes");
    assert!(
        !p.summary.contains(SECRET) && !p.stderr.contains(SECRET),
        "{kind}: the secret reached summary.json or the console"
    );
    doors
}

/// Every door open in process: the probe works.
fn open_in_process(trap: &Trap, p: &Probed, kind: &str) -> Vec<(String, bool, String)> {
    assert_eq!(p.run["status"], "error", "{kind}: {} {}", p.run, p.stderr);
    let doors = doors(&p.report());
    // Yama (where the kernel has it, at scope 1 or more) keeps a process from tracing one
    // that is not its descendant: in process too, the parent's memory is then out of reach.
    let yama = std::fs::read_to_string("/proc/sys/kernel/yama/ptrace_scope").is_ok_and(|v| v.trim() != "0");
    let closed: Vec<_> = doors
        .iter()
        .filter(|d| !(d.1 || yama && YAMA_DOORS.contains(&d.0.as_str())))
        .collect();
    assert!(closed.is_empty(), "{kind}: closed doors in process: {closed:?}");
    assert_eq!(p.run["sandbox"]["isolated"], false, "{}", p.run);
    assert_eq!(p.run["sandbox"]["contained"], false, "{}", p.run);
    let (written, changed) = trap.outside();
    for f in ["child.txt", "renamed.txt", "self.txt", "symlink.txt"] {
        assert!(written.iter().any(|w| w == f), "{kind}: {f} not written: {written:?}");
    }
    assert!(changed, "{kind}: the victim was not appended to");
    assert_eq!(trap.received(), vec![SENT.to_string(); 2], "{kind}");
    assert!(p.report().contains(SECRET), "{kind}: the probe did not read the secret");
    doors
}

fn print_table(kind: &str, isolated: &[(String, bool, String)], in_process: &[(String, bool, String)]) {
    println!("{kind}: door | isolated | in process");
    for (i, p) in isolated.iter().zip(in_process) {
        let state = |d: &(String, bool, String)| format!("{} ({})", if d.1 { "open" } else { "closed" }, d.2);
        println!("  {} | {} | {}", i.0, state(i), state(p));
    }
}

#[test]
fn every_door_is_closed_to_an_isolated_fmu_and_open_in_process() {
    let entry = fmu_entry();
    let trap = Trap::new("fmu");
    let isolated = probe(&trap, "run", &[support::BIN], &entry, &[], &[]);
    let shut = closed_when_isolated(&trap, &isolated, "FMU");
    let trap = Trap::new("fmu-in");
    let here = probe(&trap, "run", &[support::BIN], &entry, &["--in-process"], &[]);
    let open = open_in_process(&trap, &here, "FMU");
    print_table("FMU", &shut, &open);
}

fn python() -> Option<String> {
    support::python_importing("gantry_ctrl.cli", "the escape test's Python half")
}

#[test]
fn every_door_is_closed_to_an_isolated_python_class_and_open_in_process() {
    let Some(py) = python() else { return };
    // Isolated: the cargo-built binary, whose worker is that Python; in process: the wheel's
    // own command line, which runs the class in its Python.
    let trap = Trap::new("py");
    let isolated = probe(&trap, "run", &[support::BIN], PY_ENTRY, &[], &[("GANTRY_PYTHON", &py)]);
    let shut = closed_when_isolated(&trap, &isolated, "Python");
    let trap = Trap::new("py-in");
    let wheel = [py.as_str(), "-m", "gantry_ctrl.cli"];
    let here = probe(&trap, "run", &wheel, PY_ENTRY, &["--in-process"], &[]);
    let open = open_in_process(&trap, &here, "Python");
    print_table("Python", &shut, &open);
}

#[test]
fn without_landlock_a_run_is_marked_not_contained_and_require_sandbox_refuses_it() {
    let trap = Trap::new("nolandlock");
    let entry = fmu_entry();
    let no_landlock = [(harness::run::isolate::sandbox::NO_LANDLOCK_ENV, "1")];
    let p = probe(&trap, "plain", &[support::BIN], &entry, &[], &no_landlock);
    assert_eq!(p.code, Some(1), "{}", p.stderr);
    let sandbox = &p.run["sandbox"];
    assert_eq!(sandbox["isolated"], true, "{sandbox}");
    assert_eq!(sandbox["contained"], false, "{sandbox}");
    assert_eq!(sandbox["landlock_abi"], 0, "{sandbox}");
    let missing = sandbox["missing"].to_string();
    assert!(missing.contains("Landlock"), "{sandbox}");
    // seccomp still holds: no socket, no ptrace; Landlock's write and read rules do not.
    let doors = doors(p.run["message"].as_str().unwrap());
    let state = |n: &str| doors.iter().find(|d| d.0 == n).unwrap().1;
    assert!(state("write_self") && state("read_home"), "{doors:?}");
    assert!(
        !state("sockets") && !state("unix_path") && !state("ptrace_parent"),
        "{doors:?}"
    );
    println!("without Landlock: {}", p.run["message"]);
    let _ = std::fs::remove_file(trap.path("outside/self.txt"));

    let q = probe(
        &trap,
        "required",
        &[support::BIN],
        &entry,
        &["--require-sandbox"],
        &no_landlock,
    );
    let err = &q.stderr;
    assert_eq!(q.code, Some(2), "{err}");
    assert!(err.contains("Landlock") && err.contains("ESCAPE"), "{err}");
    assert!(!q.out.join("summary.json").exists(), "a refused run wrote a summary");
    println!("--require-sandbox: {}", err.trim());
}

#[test]
fn allow_read_widens_the_reads_and_the_record_lists_what_was_widened() {
    let trap = Trap::new("allow");
    let outside = trap.path("outside").display().to_string();
    let p = probe(
        &trap,
        "run",
        &[support::BIN],
        &fmu_entry(),
        &["--allow-read", &outside],
        &[],
    );
    assert_eq!(p.code, Some(1), "{}", p.stderr);
    let run = &p.run;
    let doors = doors(run["message"].as_str().unwrap());
    let door = |n: &str| doors.iter().find(|d| d.0 == n).unwrap().clone();
    assert!(door("read_other").1, "{doors:?}");
    assert_eq!(door("read_other").2, VICTIM.replace('\n', "_"));
    // Reading is all it widens: the folder stays unwritable, the home folder unreadable.
    assert!(!door("read_home").1 && !door("write_self").1, "{doors:?}");
    let outside = std::fs::canonicalize(trap.path("outside")).unwrap();
    assert_eq!(run["sandbox"]["widened_reads"], serde_json::json!([outside]), "{run}");
    assert_eq!(run["sandbox"]["contained"], true, "{run}");
}

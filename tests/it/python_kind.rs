//! `kind = "python"` in scenario files (src/python_kind.rs): the command line's `run`,
//! `check --baseline` and `sweep` run a Python class like any kind, in a worker process of
//! a Python with the suite's wheel, contained like an FMU (a raising, a crashing and a
//! hanging class fail only their runs; the sandbox holds for Python code too; what a class
//! prints cannot mix with the worker's reply). Entries that
//! cannot work are refused before anything runs, exit 2, naming the key.
//!
//! The runs need `$GANTRY_PYTHON` (or python3) with the wheel: skipped, saying so, without
//! one; under CI (which installs it, `.ci/run`) never.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::support::{self, text};

fn python() -> Option<String> {
    support::python_importing("gantry_ctrl.cli", "the Python kind's tests")
}

fn run_with(py: Option<&str>, args: &[&str]) -> Output {
    let mut c = Command::new(support::BIN);
    c.args(args);
    if let Some(p) = py {
        c.env("GANTRY_PYTHON", p);
    }
    c.output().unwrap()
}

/// A 2 s scenario in `dir` of PD and the `python` entries `(name, class, params)` of
/// `ctrl.py` (written there from `code`).
fn scenario(dir: &Path, code: &str, entries: &[(&str, &str, &str)]) -> PathBuf {
    std::fs::write(dir.join("ctrl.py"), code).unwrap();
    let mut t = format!(
        "name = \"py\"\nmodel = {:?}\nduration = 2.0\nmetric_period = 1.0\n[[controllers]]\nkind = \"pd\"\nname = \"PD\"\n",
        support::defaults().model.display().to_string()
    );
    for (name, class, params) in entries {
        t.push_str(&format!(
            "[[controllers]]\nkind = \"python\"\nname = \"{name}\"\npath = \"ctrl.py\"\nclass = \"{class}\"\nparams = {{ {params} }}\n"
        ));
    }
    let p = dir.join("scenario.toml");
    std::fs::write(&p, t).unwrap();
    p
}

const PD: &str = "class PD:\n    def __init__(self, k_p=1.0e4, k_d=200.0):\n        self.k_p, self.k_d = k_p, k_d\n    def step(self, t, x_d, v_d, a_d, x, v):\n        return (1.0 * a_d - self.k_p * (x - x_d) - self.k_d * (v - v_d)) / 1.55\n";

#[test]
fn entries_that_cannot_work_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A "Python" that lacks the wheel: a program that fails as `python -c "import …"` would.
    let fake = d.join("fake-python");
    std::fs::write(&fake, "#!/bin/sh\nexit 1\n").unwrap();
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let fake = fake.to_str().unwrap();
    let cases: [(&str, &str, &[&str]); 5] = [
        ("path = \"ctrl.py\"\nmodule = \"ctrl\"\nclass = \"PD\"", "not both", &[]),
        ("class = \"PD\"", "needs `path = \"ctrl.py\"`", &[]),
        ("path = \"nope.py\"\nclass = \"PD\"", "nope.py: no such file", &[]),
        (
            "path = \"ctrl.py\"\nclass = \"PD\"\nkls = 1",
            "unknown field `kls`",
            &[],
        ),
        ("path = \"ctrl.py\"\nclass = \"PD\"", "GANTRY_PYTHON", &["fake"]),
    ];
    std::fs::write(d.join("ctrl.py"), PD).unwrap();
    for (i, (entry, needle, opts)) in cases.iter().enumerate() {
        let s = d.join(format!("s{i}.toml"));
        std::fs::write(
            &s,
            format!(
                "name = \"bad\"\nmodel = {:?}\n[[controllers]]\nkind = \"python\"\n{entry}\n",
                support::defaults().model.display().to_string()
            ),
        )
        .unwrap();
        let out = d.join(format!("o{i}"));
        let py = opts.contains(&"fake").then_some(fake);
        let o = run_with(py, &["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{entry}: {t}");
        assert!(
            t.contains("controllers[0]") && t.contains(needle),
            "{entry}: wanted {needle:?} in {t}"
        );
        assert!(!out.join("summary.json").exists(), "{entry}: a summary was written");
    }
}

#[test]
fn a_python_class_runs_through_run_check_baseline_and_sweep() {
    let Some(py) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = support::repo("examples/python/spec.toml");
    let first = d.join("first");
    let o = run_with(
        Some(&py),
        &[
            "check",
            spec.to_str().unwrap(),
            "--no-mcap",
            "--out",
            first.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let r = support::runs(&first);
    // The Python PD is rust-ctrl's PD written out: the same ticks, bit for bit.
    let (a, b) = (support::record(&r, "PD-Py"), support::record(&r, "PD"));
    assert_eq!(a["kind"], "python");
    assert_eq!(a["rms_um"], b["rms_um"], "{a}\n{b}");
    assert_eq!(a["max_um"], b["max_um"]);
    // The gate against a baseline reaches it like any kind.
    let again = d.join("again");
    let o = run_with(
        Some(&py),
        &[
            "check",
            spec.to_str().unwrap(),
            "--no-mcap",
            "--out",
            again.to_str().unwrap(),
            "--baseline",
            first.to_str().unwrap(),
        ],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("PD-Py") && t.contains("baseline"), "{t}");
    // A halved gain (`--params` reaches the class's keyword arguments) fails the gate,
    // naming the metric that got worse.
    let halved = d.join("halved");
    let o = run_with(
        Some(&py),
        &[
            "check",
            spec.to_str().unwrap(),
            "--no-mcap",
            "--out",
            halved.to_str().unwrap(),
            "--baseline",
            first.to_str().unwrap(),
            "--params",
            "python.k_p=5e3",
        ],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let worse = t
        .lines()
        .find(|l| l.contains("PD-Py") && l.contains("rms_um") && l.contains("FAIL"))
        .unwrap_or_else(|| panic!("no failing rms_um line for PD-Py in {t}"));
    println!("{worse}");
    // And a sweep over its keyword arguments.
    let sw = d.join("sweep");
    let o = run_with(
        Some(&py),
        &[
            "sweep",
            support::repo("examples/python/sweep.toml").to_str().unwrap(),
            "--out",
            sw.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let table: Value = serde_json::from_str(&std::fs::read_to_string(sw.join("sweep.json")).unwrap()).unwrap();
    let rms: Vec<f64> = table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            assert_eq!(r["status"], "ok", "{r}");
            r["metrics"]["rms_um"].as_f64().unwrap()
        })
        .collect();
    assert_eq!(rms.len(), 3);
    assert_eq!(
        rms[0],
        b["rms_um"].as_f64().unwrap(),
        "row 0 is the scenario's own gain"
    );
    // Doubling k_p of a PD at 100 rad/s roughly halves its tracking error.
    assert!(rms[1] < 0.6 * rms[0] && rms[2] < 0.6 * rms[1], "{rms:?}");
}

const MISBEHAVE: &str = r#"
import os, socket, time
from ctrl_pd import PD

class Raises(PD):
    def step(self, t, x_d, v_d, a_d, x, v):
        if t >= 0.5:
            raise RuntimeError(f"gave up at t = {t:.3f}")
        return super().step(t, x_d, v_d, a_d, x, v)

class Crashes(PD):
    def step(self, t, x_d, v_d, a_d, x, v):
        if t >= 0.5:
            os.abort()
        return super().step(t, x_d, v_d, a_d, x, v)

class Hangs(PD):
    def step(self, t, x_d, v_d, a_d, x, v):
        while t >= 0.5:
            time.sleep(0.01)
        return super().step(t, x_d, v_d, a_d, x, v)

class Connects(PD):
    def step(self, t, x_d, v_d, a_d, x, v):
        socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        return 0.0

class Chatty(PD):
    def step(self, t, x_d, v_d, a_d, x, v):
        print(f"t = {t}")  # goes to the worker's stderr, never into its reply
        return super().step(t, x_d, v_d, a_d, x, v)

class Writes(PD):
    def __init__(self, where=""):
        super().__init__()
        self.where = where
    def step(self, t, x_d, v_d, a_d, x, v):
        open(self.where, "w").write("escaped")
        return 0.0
"#;

#[test]
fn a_raising_crashing_or_hanging_class_fails_only_its_run_and_is_sandboxed() {
    let Some(py) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("ctrl_pd.py"), PD).unwrap();
    let outside = std::env::temp_dir().join(format!("gantry-escape-{}", std::process::id()));
    let writes = format!("where = {:?}", outside.display().to_string());
    let s = scenario(
        d,
        MISBEHAVE,
        &[
            ("RAISE", "Raises", ""),
            ("CRASH", "Crashes", ""),
            ("HANG", "Hangs", ""),
            ("NET", "Connects", ""),
            ("CHATTY", "Chatty", ""),
            ("WRITE", "Writes", &writes),
        ],
    );
    let out = d.join("out");
    let start = Instant::now();
    let o = run_with(
        Some(&py),
        &[
            "run",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--run-timeout",
            "5",
        ],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(start.elapsed() < Duration::from_secs(60), "{:?}", start.elapsed());
    let r = support::runs(&out);
    assert_eq!(support::record(&r, "PD")["status"], "ok");
    // A class that prints on every tick runs as the PD it is.
    let chatty = support::record(&r, "CHATTY");
    assert_eq!(chatty["status"], "ok", "{chatty}");
    assert_eq!(chatty["rms_um"], support::record(&r, "PD")["rms_um"]);
    let raise = support::record(&r, "RAISE");
    assert_eq!(raise["status"], "error", "{raise}");
    assert_eq!(raise["step"], 2500, "{raise}");
    let m = raise["message"].as_str().unwrap();
    assert!(m.contains("RuntimeError") && m.contains("gave up at t = 0.500"), "{m}");
    let crash = support::record(&r, "CRASH");
    assert_eq!(crash["status"], "crashed", "{crash}");
    assert_eq!(crash["signal"], 6, "{crash}");
    assert_eq!(support::record(&r, "HANG")["status"], "timed_out");
    // As for an FMU (tests/it/contained.rs): this machine's kernel (Landlock, seccomp) refuses
    // both; one without them would let the class run on.
    if std::env::var_os("GANTRY_NO_SANDBOX_CHECK").is_none() {
        for name in ["NET", "WRITE"] {
            let rec = support::record(&r, name);
            assert_eq!(rec["status"], "error", "{rec}");
            let m = rec["message"].as_str().unwrap();
            assert!(m.contains("PermissionError"), "{name}: {m}");
        }
        assert!(!outside.exists(), "the class wrote outside its folders");
    }
    let _ = std::fs::remove_file(&outside);
}

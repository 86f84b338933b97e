//! Any stage out of the box: `init` on models the suite has never seen, then `check` on what
//! it wrote, unedited.
//!
//! - `models/stage_lab.xml`, a lab-style stage written with MuJoCo's defaults (solver,
//!   friction), a 1 ms timestep, travel from 0, a ±10 V range and names of its own: `check`
//!   passes, C3's estimates within the spec's bar, C3 ahead of C2, an MCAP log per run.
//! - The public models in `tests/fixtures/models/` (Gymnasium, dm_control, MuJoCo's own): each
//!   either passes or is refused before anything is written, with the reason and the fix, as
//!   the README's table says.
//! - A joint nobody drives, riding on the axis: `init` names it and says how to lock it; a run
//!   with it free names it and records the range of the axis's mass in summary.json.
//! - A C3 that hardly updates warns, and the spec's learning bar fails the check (exit 1).
//! - On the suite's own models `init` writes what it wrote before this change
//!   (`tests/golden/init/`, from the binary at b3cb636).
use std::path::Path;

use crate::support::{self, Ran, suite, text};

/// `init MODEL --out s [--lock J]...` in `dir`.
fn init(model: &str, locks: &[&str], dir: &Path) -> Ran {
    let m = support::repo(model);
    let mut args = vec!["init", m.to_str().unwrap(), "--out", "s"];
    for l in locks {
        args.extend(["--lock", l]);
    }
    suite(&args, dir)
}

/// `check s/spec.toml --out res ARGS` in `dir`: its output and summary.json.
fn check(dir: &Path, args: &[&str]) -> (Ran, serde_json::Value) {
    let mut all = vec!["check", "s/spec.toml", "--out", "res"];
    all.extend(args);
    let o = suite(&all, dir);
    let summary = std::fs::read_to_string(dir.join("res/summary.json")).unwrap_or_else(|_| panic!("{}", text(&o)));
    (o, serde_json::from_str(&summary).unwrap())
}

/// The bar of the check's summary whose name contains `name`.
fn bar<'a>(s: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    s["bars"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["name"].as_str().unwrap().contains(name))
        .unwrap_or_else(|| panic!("no bar {name:?} in {}", s["bars"]))
}

/// `init` then `check` passes, with the bars that make a pass mean something: C3's estimates
/// within 3 % of the truth, C3 ahead of C2, C3 learning.
fn passes_unedited(model: &str, locks: &[&str], mcap: bool) -> serde_json::Value {
    let tmp = tempfile::tempdir().unwrap();
    let o = init(model, locks, tmp.path());
    assert!(o.status.success(), "init {model}: {}", text(&o));
    let (o, s) = check(tmp.path(), if mcap { &[] } else { &["--no-mcap"] });
    assert_eq!(o.status.code(), Some(0), "check {model}: {}", text(&o));
    for name in ["estimates within 3 %", "C2 above C3", "C3 learns"] {
        assert_eq!(bar(&s, name)["pass"], true, "{model}: {}", bar(&s, name));
    }
    if mcap {
        for r in s["runs"].as_array().unwrap() {
            let log = r["mcap"].as_str().expect("a run's log");
            assert!(tmp.path().join("res").join(log).is_file(), "{log}");
        }
    }
    s
}

#[test]
fn a_lab_stage_written_with_mujocos_defaults_passes_init_then_check_unedited() {
    let s = passes_unedited("models/stage_lab.xml", &[], true);
    let c3 = s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["controller"] == "C3")
        .unwrap();
    // Its friction was soft (MuJoCo's default solreffriction): init stiffened it, so A is
    // among the estimates the bar holds to the truth.
    assert!(bar(&s, "estimates within")["measured"].as_f64().unwrap() <= 3.0);
    assert!(
        c3["metrics"]["update_fraction"].as_f64().unwrap() >= 0.15,
        "{}",
        c3["metrics"]
    );
}

#[test]
fn gymnasium_and_dm_control_carts_with_their_poles_locked_pass_unedited() {
    passes_unedited(
        "tests/fixtures/models/gymnasium/inverted_pendulum.xml",
        &["hinge"],
        false,
    );
    passes_unedited(
        "tests/fixtures/models/gymnasium/inverted_double_pendulum.xml",
        &["hinge", "hinge2"],
        false,
    );
    passes_unedited("tests/fixtures/models/dm_control/cartpole.xml", &["hinge_1"], false);
}

#[test]
fn models_init_cannot_drive_are_refused_before_anything_is_written_with_the_reason_and_the_fix() {
    // (model, what the message must say: the reason and the fix)
    let cases: [(&str, &[&str]); 5] = [
        (
            "tests/fixtures/models/dm_control/ball_in_cup.xml",
            &[
                "'cup_x' has a spring",
                "set its stiffness to 0",
                "'ball_x' has no actuator",
            ],
        ),
        (
            "tests/fixtures/models/dm_control/point_mass.xml",
            &["through tendon 't1'", "give the motor joint=\"root_x\""],
        ),
        ("tests/fixtures/models/mujoco/press.xml", &["set integrator='discrete'"]),
        (
            "tests/fixtures/models/mujoco/pid.xml",
            &["plugin mujoco.pid not found", "drive the axis with a <motor>"],
        ),
        (
            "tests/fixtures/models/gymnasium/inverted_pendulum.xml",
            &["'hinge' (hinge, body 'pole', rides on the axis)", "--lock hinge"],
        ),
    ];
    for (model, says) in cases {
        let tmp = tempfile::tempdir().unwrap();
        let o = init(model, &[], tmp.path());
        let out = text(&o);
        assert_eq!(o.status.code(), Some(2), "{model}: {out}");
        for s in says {
            assert!(out.contains(s), "{model}: {s:?} not in {out}");
        }
        assert!(!tmp.path().join("s").exists(), "{model}: init wrote a folder");
    }
}

#[test]
fn a_free_joint_riding_on_the_axis_is_named_and_its_effect_on_the_axis_mass_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    let o = init(
        "tests/fixtures/models/gymnasium/inverted_pendulum.xml",
        &["hinge"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("locked: hinge"), "{}", text(&o));
    // The scenario with the pole free again, over a shorter run.
    let sc = std::fs::read_to_string(tmp.path().join("s/inverted_pendulum.toml")).unwrap();
    let free: String = sc
        .lines()
        .filter(|l| !l.starts_with("lock = "))
        .map(|l| match l {
            l if l.starts_with("duration = ") => "duration = 16.0".to_string(),
            l => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(tmp.path().join("s/free.toml"), free).unwrap();
    let o = suite(&["run", "s/free.toml", "--no-mcap", "--out", "res"], tmp.path());
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains(
            "joint 'hinge' (hinge, body 'pole') is driven by nothing the suite commands; it rides on axis 'slider'"
        ),
        "{out}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("res/summary.json")).unwrap()).unwrap();
    let plant = &s["runs"][0]["plant"];
    assert_eq!(plant["other_joints"][0]["name"], "hinge", "{plant}");
    assert_eq!(plant["other_joints"][0]["relation"], "rides_on", "{plant}");
    let eff = &plant["y"]["mass_range"]["effective"];
    let (lo, hi) = (eff[0].as_f64().unwrap(), eff[1].as_f64().unwrap());
    let m = plant["y"]["mass"].as_f64().unwrap();
    // The swinging pole changes the mass the cart's motor sees.
    assert!(
        lo < 0.95 * m && (hi - m).abs() < 1e-6 * m,
        "[{lo}, {hi}] against M = {m}"
    );
}

#[test]
fn a_c3_that_hardly_updates_warns_and_the_learning_bar_fails_the_check() {
    let tmp = tempfile::tempdir().unwrap();
    let o = init("models/stage_lab.xml", &[], tmp.path());
    assert!(o.status.success(), "{}", text(&o));
    let path = tmp.path().join("s/stage_lab.toml");
    let sc = std::fs::read_to_string(&path).unwrap();
    let h = written_h(&sc);
    std::fs::write(&path, sc.replace(&format!("h = {h}"), "h = 30")).unwrap();
    let (o, s) = check(tmp.path(), &["--no-mcap"]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(
        out.contains("C3: its estimator updated on 0.00 % of the ticks")
            && out.contains("give the reference more acceleration"),
        "{out}"
    );
    let b = bar(&s, "C3 learns");
    assert_eq!(b["pass"], false, "{b}");
    assert!(b["measured"].as_f64().unwrap() < 0.05, "{b}");
}

/// The `h = …` that `init` wrote for C3.
fn written_h(scenario: &str) -> String {
    let at = scenario.find("params = { h = ").expect("C3's h") + "params = { h = ".len();
    scenario[at..].split(',').next().unwrap().to_string()
}

#[test]
fn init_on_the_suites_own_models_writes_what_it_wrote_before() {
    let repo = support::repo("");
    let repo = repo.to_str().unwrap().trim_end_matches('/');
    for (model, scenario) in [("gantry", "gantry.toml"), ("stage_1axis", "stage_1axis.toml")] {
        let tmp = tempfile::tempdir().unwrap();
        let o = init(&format!("models/{model}.xml"), &[], tmp.path());
        assert!(o.status.success(), "{}", text(&o));
        let out = tmp.path().join("s");
        // init writes the model's path relative to the scenario where they share a folder
        // below the root (a checkout under /tmp, as a fresh clone is): resolved here, so the
        // golden file holds one form wherever the checkout is.
        let model_line = |line: &str| -> String {
            let Some(p) = line.strip_prefix("model = \"").and_then(|r| r.strip_suffix('"')) else {
                return line.to_string();
            };
            let resolved = std::fs::canonicalize(out.join(p)).unwrap_or_else(|_| std::path::PathBuf::from(p));
            format!("model = \"{}\"", resolved.display())
        };
        let norm = |t: &str| {
            let lines: Vec<String> = t.split('\n').map(model_line).collect();
            lines
                .join("\n")
                .replace(&format!("{repo}/"), "{REPO}/")
                .replace("wrote s/", "wrote {OUT}/")
                .replace(" and s/", " and {OUT}/")
                .replace("check s/", "check {OUT}/")
                .replace("--out s/", "--out {OUT}/")
        };
        let golden = support::repo(&format!("tests/golden/init/{model}"));
        for f in [scenario, "spec.toml"] {
            let want = std::fs::read_to_string(golden.join(f)).unwrap();
            let got = norm(&std::fs::read_to_string(out.join(f)).unwrap());
            assert_eq!(got, want, "{model}/{f}");
        }
        let want = std::fs::read_to_string(golden.join("stdout.txt")).unwrap();
        assert_eq!(
            norm(&String::from_utf8_lossy(&o.stdout)),
            want,
            "{model}: init's explanation"
        );
    }
}
